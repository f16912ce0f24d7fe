#!/usr/bin/env bash
# `make check-paraview`: open the plane-strain XDMF in real ParaView (Debian's pvbatch under
# xvfb-run: the Debian build has no offscreen rendering), save a PNG of the accumulated plastic
# shear strain at the last step, and print the PNG's path. Installs ParaView if missing and runs
# the demo first if no results are there.
#
#   ARRAY        array to colour by (default eps_s)
#   RESULTS      folder searched for the XDMF holding ARRAY (default ${OUT:-results}/plane_strain)
#   DEMO         command that writes RESULTS when they are missing (default: make demo)
#   PNG          picture to write (default RESULTS/paraview_ARRAY.png)
set -euo pipefail
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$REPO"
ARRAY=${ARRAY:-eps_s}
RESULTS=${RESULTS:-${OUT:-results}/plane_strain}
DEMO=${DEMO:-make demo}

if ! command -v pvbatch >/dev/null || ! command -v xvfb-run >/dev/null || ! command -v xauth >/dev/null; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "check-paraview: installing paraview, python3-paraview, xvfb, xauth"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    paraview python3-paraview xvfb xauth >/dev/null
fi

# dolfinx names the XDMF attribute after the function: find the file that holds ARRAY.
find_xdmf() {
  [ -d "$RESULTS" ] || return 0
  grep -l -s "Attribute Name=\"$ARRAY\"" $(find "$RESULTS" -name '*.xdmf' | awk -F/ '{print NF, $0}' | sort -n | cut -d' ' -f2-) /dev/null | head -1   # shallowest first
}
xdmf=$(find_xdmf)
if [ -z "$xdmf" ]; then
  echo "check-paraview: no XDMF with '$ARRAY' under $RESULTS; running: $DEMO"
  $DEMO
  xdmf=$(find_xdmf)
  [ -n "$xdmf" ] || { echo "check-paraview: FAIL: '$DEMO' wrote no XDMF with '$ARRAY' under $RESULTS" >&2; exit 1; }
fi
PNG=${PNG:-$(dirname "$xdmf")/paraview_$ARRAY.png}
rm -f "$PNG"

# xvfb-run -a can race another Xvfb for the same display number, and under load its X server
# may not be up when pvbatch connects; pvbatch then aborts (SIGABRT, 134; or xvfb-run's own 5
# when its clean-up trips over it): try up to three times. Other failures are final.
for attempt in 1 2 3; do
  rc=0
  xvfb-run -a -s '-screen 0 1024x768x24' \
    pvbatch scripts/paraview_render.py "$xdmf" "$PNG" --array "$ARRAY" || rc=$?
  { [ $rc -eq 134 ] || [ $rc -eq 5 ]; } && [ $attempt -lt 3 ] || break
  echo "check-paraview: pvbatch aborted (X server race?), retrying" >&2
  sleep 2
done
[ $rc -eq 0 ] || { echo "check-paraview: FAIL: pvbatch exited with $rc" >&2; exit 1; }
[ -s "$PNG" ] || { echo "check-paraview: FAIL: no picture at $PNG" >&2; exit 1; }
echo "$(cd "$(dirname "$PNG")" && pwd)/$(basename "$PNG")"
