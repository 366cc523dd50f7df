#!/usr/bin/env bash
# The ParaView plugin's test (lamina_representation.py) under pvbatch on a
# private Xvfb display (Debian's ParaView renders through GLX).
#   run_paraview_test.sh PLUGIN LAMINA VOLUME_NAME OUT_DIR
# VOLUME_NAME is looked for in the repository's data/, then ../shared/data.
# Exit 77 (skipped) with the reason where the plugin was not built
# (ParaView's SDK absent) or ParaView's Python is missing.
set -euo pipefail
plugin=$1 lamina=$2 name=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
volume="$root/data/$name"
[ -f "$volume" ] || volume="$root/../shared/data/$name"
if [ -z "$plugin" ] || [ ! -f "$plugin" ]; then
  echo "skipped: the ParaView plugin was not built (ParaView's SDK, paraview-dev, not found, or LAMINA_PARAVIEW off)"
  exit 77
fi
[ -f "$volume" ] || { echo "run_paraview_test: no volume at $volume" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.png "$out"/*.json "$out"/*.vti

# A display no other server holds: no lock file, no socket (a server in
# another mount namespace shows only its abstract socket), tried from a
# random start so that concurrent test runs rarely meet; Xvfb reports it
# ready on -displayfd.
taken() { [ -e "/tmp/.X$1-lock" ] || [ -e "/tmp/.X11-unix/X$1" ] || grep -q "@/tmp/.X11-unix/X$1\$" /proc/net/unix; }
xvfb=""
trap 'kill $xvfb 2>/dev/null || true; wait $xvfb 2>/dev/null || true; rm -f "$out"/*.vti' EXIT
start_xvfb() {
  local first=$((400 + RANDOM % 400)) n
  for n in $(seq "$first" $((first + 50))); do
    taken "$n" && continue
    rm -f "$out/display"
    Xvfb ":$n" -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$out/display" >"$out/xvfb.log" 2>&1 &
    xvfb=$!
    for _ in $(seq 100); do
      [ -s "$out/display" ] && break
      kill -0 $xvfb 2>/dev/null || break
      sleep 0.1
    done
    if [ -s "$out/display" ] && kill -0 $xvfb 2>/dev/null; then display=$n; return 0; fi
    kill $xvfb 2>/dev/null || true; wait $xvfb 2>/dev/null || true
  done
  echo "run_paraview_test: Xvfb found no free display in :$first..:$((first + 50)):" >&2
  cat "$out/xvfb.log" >&2
  exit 1
}

# On this shared machine a new client now and then cannot open a display
# Xvfb has just made ready (pvbatch without the plugin too: "bad X server
# connection"); such a run is tried again on a fresh server, twice at most.
for attempt in 1 2 3; do
  start_xvfb
  set +e
  DISPLAY=":$display" PYTHONUNBUFFERED=1 "$root/scripts/paraview_python.sh" "$here/lamina_representation.py" \
    "$plugin" "$lamina" "$volume" "$out" 2>&1 | tee "$out/pvbatch.log"
  rc=${PIPESTATUS[0]}
  set -e
  kill $xvfb 2>/dev/null || true; wait $xvfb 2>/dev/null || true
  grep -q "bad X server connection" "$out/pvbatch.log" || exit "$rc"
  echo "run_paraview_test: pvbatch could not open display :$display (attempt $attempt)" >&2
done
exit 1
