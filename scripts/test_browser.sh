#!/usr/bin/env bash
# The HTML reports in a real browser: installs Debian's chromium, chromium-driver and
# python3-selenium when missing, then runs tests/scripts/report_browser_test.py on BUILD_DIR's hrcsim.
#   scripts/test_browser.sh BUILD_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
source "$here/scripts/packages.sh"
"$here/scripts/install_packages.sh" "${hrcsim_browser_packages[@]}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
/usr/bin/python3 "$here/tests/scripts/report_browser_test.py" "$build/app/hrcsim" "$work"
