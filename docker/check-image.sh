#!/usr/bin/env bash
# Checks a built image: the test suite passes inside it, and the default command (the demo)
# writes its files into a mounted folder. Run through docker/build-local.sh (`make check-docker`),
# or by hand against any daemon: IMAGE=fenics-granular docker/check-image.sh [OUTDIR]
set -euo pipefail
IMAGE=${IMAGE:-fenics-granular}
# OUTDIR (default: a new folder under /tmp) must start empty, so old files cannot pass the check.
OUTDIR=${1:-$(mktemp -d /tmp/fenics-granular-docker-out.XXXXXX)}
mkdir -p "$OUTDIR" && OUTDIR=$(cd "$OUTDIR" && pwd)
[ -z "$(ls -A "$OUTDIR")" ] || { echo "check-image: $OUTDIR is not empty" >&2; exit 2; }

timed() {  # timed LABEL CMD...: run CMD, print its wall time
  local t0=$SECONDS
  echo "check-image: $1"
  shift
  "$@"
  echo "check-image: ... $((SECONDS - t0)) s"
}

timed "tests: docker run --rm $IMAGE make test" \
  docker run --rm "$IMAGE" make test
timed "demo: docker run --rm -v $OUTDIR:/out $IMAGE" \
  docker run --rm -v "$OUTDIR:/out" "$IMAGE"

# The demo must have written something, no empty file, and every XDMF the HDF5 files it references.
mapfile -t files < <(find "$OUTDIR" -type f | sort)
[ ${#files[@]} -gt 0 ] || { echo "check-image: FAIL: the demo wrote nothing into $OUTDIR" >&2; exit 1; }
status=0
for f in "${files[@]}"; do
  [ -s "$f" ] || { echo "check-image: FAIL: empty $f" >&2; status=1; }
  case $f in
    *.xdmf)   # every HDF5 file it references (mesh.h5, frames/frame_*.h5) must be there
      for h5 in $(grep -o '>[^<>:]*\.h5:' "$f" | tr -d '>:' | sort -u); do
        [ -s "$(dirname "$f")/$h5" ] || { echo "check-image: FAIL: $f without its $h5" >&2; status=1; }
      done ;;
  esac
done
echo "check-image: the demo wrote ${#files[@]} files into $OUTDIR:"
printf '  %s\n' "${files[@]#"$OUTDIR"/}"
exit $status
