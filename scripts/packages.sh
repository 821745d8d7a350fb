# The Debian packages each part of hrcsim needs, in one place; sourced by the scripts that install
# them (scripts/install_packages.sh installs those missing). For a machine without root, this is
# the list to give an administrator, or to find under other names (README, "Without root").
# shellcheck shell=bash disable=SC2034

# Building and running hrcsim; GoogleTest because the build configures its tests.
hrcsim_core_packages=(g++ cmake ninja-build libboost-dev libboost-math-dev libeigen3-dev libcli11-dev
  nlohmann-json3-dev libgtest-dev libnlopt-cxx-dev librandom123-dev libssl-dev)
# The Python module's build: present before configuring, or the module is not built.
hrcsim_module_packages=(pybind11-dev python3-pybind11 python3-dev)
# The rest of the plain build and its suite: the Python module, the plots, the SimPy cross-check
# and the Python tests (needed from the suite on, not by the build).
hrcsim_test_packages=("${hrcsim_module_packages[@]}" gnuplot-nox python3-simpy python3-numpy
  python3-pandas python3-scipy python3-pytest python3-matplotlib jupyter-nbconvert python3-ipykernel
  python3-venv python3-setuptools python3-wheel)
# The HTML reports in a real browser (scripts/test_browser.sh).
hrcsim_browser_packages=(chromium chromium-driver python3-selenium)
# hrcsim-mpi and its checks (scripts/test_mpi.sh).
hrcsim_mpi_packages=(libboost-mpi-dev libopenmpi-dev openmpi-bin)
# The clang sanitizer build and libFuzzer (scripts/fuzz.sh).
hrcsim_clang_packages=(clang libclang-rt-dev)
