#!/usr/bin/env bash
# Installs the Debian FEniCSx stack for /usr/bin/python3 when any piece is missing.
# Idempotent; works on Debian 12 (dolfinx 0.5.2) and Debian 13 (dolfinx 0.9.0).
set -euo pipefail
PY=/usr/bin/python3
PKGS="python3-dolfinx-real python3-gmsh python3-meshio python3-matplotlib python3-pytest python3-h5py python3-venv python3-wheel openmpi-bin"
if ! "$PY" -c "import dolfinx, gmsh, meshio, matplotlib, pytest, h5py, ensurepip, wheel" >/dev/null 2>&1 \
   || ! command -v mpirun >/dev/null 2>&1; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "setup: installing the Debian FEniCSx stack ($PKGS)"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $PKGS >/dev/null
fi
"$PY" -c "import dolfinx, sys; print(f'setup: dolfinx {dolfinx.__version__}, python {sys.version.split()[0]}')"
