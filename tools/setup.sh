#!/usr/bin/env bash
# Installs what qrl needs on a fresh Debian 12 machine (run as root) and builds it in Release.
#   ./tools/setup.sh            install packages + configure + build into build/
#   QRL_SKIP_APT=1 ./tools/setup.sh   build only
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${QRL_SKIP_APT:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  # openmpi and PETSc are optional (issue 17: studies over MPI ranks, --solver petsc); installed
  # here so that CI builds and tests them. libopenblas-dev matters: CHOLMOD's supernodal
  # factorisation runs its dense kernels through BLAS, and Debian's default libblas is the slow
  # reference implementation. valgrind runs the PETSc path's memory check (test petsc_valgrind).
  $SUDO apt-get install -y -qq --no-install-recommends \
    build-essential cmake libeigen3-dev libsuitesparse-dev libceres-dev libfmt-dev libgtest-dev \
    libcli11-dev nlohmann-json3-dev libopenblas-dev gnuplot-nox valgrind \
    pybind11-dev python3-dev python3-numpy python3-pytest python3-ase python3-matplotlib \
    openmpi-bin libopenmpi-dev libpetsc-real-dev >/dev/null
fi
# The Python module (python/) is built for Debian's interpreter, the one that sees python3-numpy
# and python3-pytest (a pyenv or virtualenv python3 first on PATH would not); QRL_PYTHON overrides.
python_args=()
if [ -n "${QRL_PYTHON:-}" ]; then
  python_args=(-DPython3_EXECUTABLE="$QRL_PYTHON")
elif [ -x /usr/bin/python3 ]; then
  python_args=(-DPython3_EXECUTABLE=/usr/bin/python3)
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${python_args[@]}" >/dev/null
cmake --build build -j"$(nproc)"
# As root, also install the Python package where Debian's python3 finds it (/usr/local/lib/
# python3.X/dist-packages), so that `python3 -c "import qrl"` works without PYTHONPATH; the build's
# own copy (build/python, what the tests use) stays as it is. Nothing to do when the module is off.
if [ "$(id -u)" -eq 0 ] && [ -z "${QRL_SKIP_INSTALL:-}" ]; then
  cmake --install build --component Python >/dev/null
fi
