#!/usr/bin/env bash
# Installs Open MPI and Boost.MPI if missing, turns HRCSIM_MPI on in the plain build and builds
# its hrcsim-mpi (the plain build's objects with the MPI backend linked in: two files compile),
# and runs the MPI equality tests (tests/scripts/mpi_test.sh) against that build's hrcsim.
#   scripts/test_mpi.sh [BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
source "$here/scripts/packages.sh"
"$here/scripts/install_packages.sh" "${hrcsim_mpi_packages[@]}"
cmake -S "$here" -B "$build" -DHRCSIM_MPI=ON >/dev/null
cmake --build "$build" -j2 --target hrcsim-mpi
# mpirun's own notices about the deliberately failing job are noise here; failures still show.
"$here/tests/scripts/mpi_test.sh" "$build/app/hrcsim-mpi" "$build/app/hrcsim" 2>&1 |
  grep -v -e '^-*$' -e '^Primary job' -e '^a non-zero exit' -e '^mpirun detected' -e '^the job' \
          -e 'Process name' -e 'Exit code' -e 'terminated normally' -e 'Per user-direction'
exit "${PIPESTATUS[0]}"
