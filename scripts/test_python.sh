#!/usr/bin/env bash
# The Python face, on the build scripts/setup.sh made: the pytest suite (against the CLI of the
# same build), the notebook executed end to end, and the README's offline virtual-environment
# install, imported from outside the source tree.
#   scripts/test_python.sh [build-dir]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
python=/usr/bin/python3 # Debian's: it has pybind11's module ABI, NumPy, pandas, pytest, nbconvert
if [ ! -d "$build/python/hrcsim" ]; then
  echo "test_python: $build/python/hrcsim is missing (pybind11-dev and python3-dev not found at configure time?)" >&2
  exit 1
fi
export PYTHONPATH=$build/python HRCSIM_BUILD_DIR=$build
"$python" -m pytest -q -p no:cacheprovider "$here/tests/python"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$here/docs/notebooks" && MPLBACKEND=Agg "$python" -m nbconvert --to notebook --execute \
  --ExecutePreprocessor.timeout=600 --output "$work/replicate.ipynb" replicate.ipynb >/dev/null 2>&1) ||
  { echo "test_python: docs/notebooks/replicate.ipynb failed to execute" >&2; exit 1; }
echo "test_python: docs/notebooks/replicate.ipynb executed"

# The README's install: a venv that sees Debian's NumPy and pandas, pip without network.
"$python" -m venv --system-site-packages "$work/venv"
(cd "$work" && cp -r "$here/python" pkg && rm -rf pkg/build pkg/*.egg-info &&
  "$work/venv/bin/pip" install --quiet --no-build-isolation --no-index ./pkg >/dev/null)
(cd "$work" && unset PYTHONPATH && "$work/venv/bin/python" -c \
  "import hrcsim; assert hrcsim.__file__.startswith('$work/venv'); assert len(hrcsim.run(subjects=2)) == 6")
echo "test_python: pip install into a venv (offline) and import: ok"
