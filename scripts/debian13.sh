#!/usr/bin/env bash
# Runs the test suite on Debian 13 "trixie" (dolfinx 0.9) inside a debootstrap chroot.
#
#   scripts/debian13.sh                 build/refresh the chroot, then `make test` inside
#   scripts/debian13.sh --prepare       build/refresh the chroot only
#   scripts/debian13.sh -- CMD ARGS...  run CMD in the checkout inside the chroot
#
# DEBIAN13_ROOT: the chroot (default .chroot/trixie in the checkout, git-ignored);
# an existing root is reused. DEBIAN13_MIRROR: the Debian mirror. DEBIAN13_BIND: host folders
# (colon-separated, absolute) bind-mounted at the same path inside, e.g. the folder holding a
# peer's file for `bench peers` (docs/peers.md).
# Needs root, debootstrap (installed if missing) and ≈ 3.3 GB of disk.
# The checkout is bind-mounted at /mnt/main; every mount is undone on exit.
set -euo pipefail
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
ROOT=${DEBIAN13_ROOT:-$REPO/.chroot/trixie}
MIRROR=${DEBIAN13_MIRROR:-http://deb.debian.org/debian}

mode=test
case "${1:-}" in
  --prepare) mode=prepare ;;
  --) shift; mode=run ;;
  "") ;;
  *) echo "usage: $0 [--prepare | -- CMD ARGS...]" >&2; exit 2 ;;
esac
[ "$(id -u)" = 0 ] || { echo "debian13: needs root (debootstrap, chroot, mount)" >&2; exit 1; }
ROOT=$(mkdir -p "$ROOT" && cd "$ROOT" && pwd -P)

# 1. Base system. debootstrap removes $ROOT/debootstrap when it completes,
#    so its presence (or a missing apt) means an interrupted run: redo it.
if [ ! -x "$ROOT/usr/bin/apt-get" ] || [ -d "$ROOT/debootstrap" ]; then
  command -v debootstrap >/dev/null || { apt-get update -qq; apt-get install -y -qq debootstrap >/dev/null; }
  echo "debian13: debootstrap trixie into $ROOT"
  debootstrap --variant=minbase --include=make trixie "$ROOT" "$MIRROR" >/dev/null
fi
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"   # apt inside needs DNS
mkdir -p "$ROOT/mnt/main"

# 2. Mounts, undone in reverse order on any exit. Open MPI needs /dev/shm, hwloc /sys.
MOUNTED=()
cleanup() {
  local i
  for ((i = ${#MOUNTED[@]} - 1; i >= 0; i--)); do
    umount "${MOUNTED[i]}" 2>/dev/null || umount -l "${MOUNTED[i]}" || true
  done
}
trap cleanup EXIT
bind() {  # bind SRC DEST-inside-root
  mount --bind "$1" "$ROOT$2"
  MOUNTED+=("$ROOT$2")
}
mount -t proc proc "$ROOT/proc"; MOUNTED+=("$ROOT/proc")
bind /sys /sys
bind /dev /dev
bind /dev/pts /dev/pts
bind /dev/shm /dev/shm
bind "$REPO" /mnt/main
IFS=: read -r -a EXTRA <<< "${DEBIAN13_BIND:-}"
for dir in "${EXTRA[@]}"; do
  [ -n "$dir" ] || continue
  if [ ! -d "$dir" ] || [ "${dir:0:1}" != / ]; then
    echo "debian13: DEBIAN13_BIND: '$dir' is not an absolute folder" >&2
    exit 2
  fi
  mkdir -p "$ROOT$dir"
  bind "$dir" "$dir"
done

# A clean environment: the host's PETSC_DIR or pyenv python must not leak in.
# Open MPI 5 (trixie) takes oversubscription from PRRTE, not from OMPI_MCA_rmaps_*,
# and its TCP transport warns about the host's interfaces unless kept on loopback.
in_root() {
  chroot "$ROOT" /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    HOME=/root LANG=C.UTF-8 DEBIAN_FRONTEND=noninteractive \
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    PRTE_MCA_rmaps_default_mapping_policy=:oversubscribe OMPI_MCA_btl_tcp_if_include=lo \
    bash -c 'cd /mnt/main && "$@"' in_root "$@"
}

# 3. The FEniCSx stack: the project's own installer, as on any Debian host.
in_root bash scripts/setup.sh
touch "$ROOT/.ready"

case $mode in
  prepare) ;;
  test) in_root make test ;;
  run) in_root "$@" ;;
esac
