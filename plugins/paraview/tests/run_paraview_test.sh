#!/usr/bin/env bash
# The ParaView plugin's test (lamina_representation.py) under pvbatch on a
# private Xvfb display (Debian's ParaView renders through GLX).
#   run_paraview_test.sh PLUGIN LAMINA VOLUME OUT_DIR
# Exit 77 (skipped) with the reason where the plugin was not built
# (ParaView's SDK absent) or ParaView's Python is missing.
set -euo pipefail
plugin=$1 lamina=$2 volume=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
if [ -z "$plugin" ] || [ ! -f "$plugin" ]; then
  echo "skipped: the ParaView plugin was not built (ParaView's SDK, paraview-dev, not found, or LAMINA_PARAVIEW off)"
  exit 77
fi
[ -f "$volume" ] || { echo "run_paraview_test: no volume at $volume" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.png "$out"/*.json "$out"/*.vti

display=""
for n in $(seq 150 250); do
  if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then display=$n; break; fi
done
[ -n "$display" ] || { echo "run_paraview_test: no free X display in :150..:250" >&2; exit 1; }
Xvfb ":$display" -screen 0 1280x1024x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
xvfb=$!
trap 'kill $xvfb 2>/dev/null; wait $xvfb 2>/dev/null || true; rm -f "$out"/*.vti' EXIT
for _ in $(seq 100); do
  [ -e "/tmp/.X11-unix/X$display" ] && break
  kill -0 $xvfb 2>/dev/null || { echo "run_paraview_test: Xvfb :$display failed:" >&2; cat "$out/xvfb.log" >&2; exit 1; }
  sleep 0.1
done
DISPLAY=":$display" PYTHONUNBUFFERED=1 "$root/scripts/paraview_python.sh" "$here/lamina_representation.py" \
  "$plugin" "$lamina" "$volume" "$out"
