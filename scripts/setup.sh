#!/usr/bin/env bash
# Installs the Debian FEniCSx stack for /usr/bin/python3 when any piece is missing.
# Idempotent; works on Debian 12 (dolfinx 0.5.2) and Debian 13 (dolfinx 0.9.0).
#
# libopenblas0-serial: Debian's apt line for dolfinx leaves the *reference* BLAS/LAPACK as the
# system alternative, and MUMPS runs its dense kernels on it (2.5x slower Newton iterations).
# The serial OpenBLAS takes over the alternative on install (priority 100 > 10) and uses one
# thread per MPI rank, which is what a rank-per-core run wants.
# python3-sphinx, python3-myst-parser: `make docs` and its test (tests/test_docs.py).
# python3-flake8: the linter the suite runs (tests/test_lint.py, configured in .flake8).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
PKGS="python3-dolfinx-real python3-gmsh python3-meshio python3-matplotlib python3-pytest python3-h5py
  python3-venv python3-wheel python3-sphinx python3-myst-parser python3-flake8 openmpi-bin libopenblas0-serial"
MODS="dolfinx, gmsh, meshio, matplotlib, pytest, h5py, ensurepip, wheel, sphinx, myst_parser, flake8"
if ! "$PY" -c "import $MODS" >/dev/null 2>&1 \
   || ! command -v mpirun >/dev/null 2>&1 \
   || ! dpkg -s libopenblas0-serial >/dev/null 2>&1; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "setup: installing the Debian FEniCSx stack ($PKGS)"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $PKGS >/dev/null
fi
"$PY" - <<'PY'
import dolfinx, sys
from fenics_granular.blas import loaded_blas
libs, reference = loaded_blas()
print(f"setup: dolfinx {dolfinx.__version__}, python {sys.version.split()[0]}, BLAS/LAPACK {', '.join(libs) or '?'}")
if reference:
    print("setup: warning: the reference BLAS/LAPACK is loaded; MUMPS runs 2.5x slower "
          "(see `update-alternatives --display libblas.so.3-x86_64-linux-gnu`)")
PY
