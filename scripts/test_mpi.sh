#!/usr/bin/env bash
# Installs Open MPI and Boost.MPI if missing, builds hrcsim with HRCSIM_MPI into build-mpi/, and
# runs the MPI equality tests (tests/scripts/mpi_test.sh) against the plain build's hrcsim.
#   scripts/test_mpi.sh [PLAIN_BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
plain=${1:-$here/build}
mpi=${MPI_BUILD_DIR:-$here/build-mpi}
"$here/scripts/install_packages.sh" libboost-mpi-dev libopenmpi-dev openmpi-bin
cmake -S "$here" -B "$mpi" -DCMAKE_BUILD_TYPE=Release -DHRCSIM_MPI=ON -DHRCSIM_BUILD_TESTS=OFF -DHRCSIM_PYTHON=OFF >/dev/null
cmake --build "$mpi" -j2 --target hrcsim
# mpirun's own notices about the deliberately failing job are noise here; failures still show.
"$here/tests/scripts/mpi_test.sh" "$mpi/app/hrcsim" "$plain/app/hrcsim" 2>&1 |
  grep -v -e '^-*$' -e '^Primary job' -e '^a non-zero exit' -e '^mpirun detected' -e '^the job' \
          -e 'Process name' -e 'Exit code' -e 'terminated normally' -e 'Per user-direction'
exit "${PIPESTATUS[0]}"
