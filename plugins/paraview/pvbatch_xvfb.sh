#!/usr/bin/env bash
# Runs a Python script under pvbatch (scripts/paraview_python.sh) on a
# private Xvfb display: Debian's ParaView renders through GLX.
#   pvbatch_xvfb.sh LOG_DIR SCRIPT.py [ARGS...]
# LOG_DIR receives Xvfb's log and pvbatch's output (pvbatch.log). With
# LAMINA_MPI_RANKS=N, pvbatch runs as an MPI job of N ranks (Open MPI's
# mpiexec, as Debian's ParaView is built with), all on this display.
set -euo pipefail
out=$1
shift
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out"

# A display no other server holds: no lock file, no socket (a server in
# another mount namespace shows only its abstract socket), tried from a
# random start so that concurrent test runs rarely meet; Xvfb reports it
# ready on -displayfd.
taken() { [ -e "/tmp/.X$1-lock" ] || [ -e "/tmp/.X11-unix/X$1" ] || grep -q "@/tmp/.X11-unix/X$1\$" /proc/net/unix; }
xvfb=""
trap 'kill $xvfb 2>/dev/null || true; wait $xvfb 2>/dev/null || true' EXIT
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
  echo "pvbatch_xvfb: Xvfb found no free display in :$first..:$((first + 50)):" >&2
  cat "$out/xvfb.log" >&2
  exit 1
}

launch=()
if [ -n "${LAMINA_MPI_RANKS:-}" ]; then
  launch=(mpiexec -n "$LAMINA_MPI_RANKS" --oversubscribe)
  [ "$(id -u)" -eq 0 ] && launch+=(--allow-run-as-root)
fi

# On this shared machine a new client now and then cannot open a display
# Xvfb has just made ready (pvbatch without the plugin too: "bad X server
# connection"); such a run is tried again on a fresh server, twice at most.
for attempt in 1 2 3; do
  start_xvfb
  set +e
  DISPLAY=":$display" PYTHONUNBUFFERED=1 "${launch[@]}" "$root/scripts/paraview_python.sh" "$@" 2>&1 | tee "$out/pvbatch.log"
  rc=${PIPESTATUS[0]}
  set -e
  kill $xvfb 2>/dev/null || true; wait $xvfb 2>/dev/null || true
  grep -q "bad X server connection" "$out/pvbatch.log" || exit "$rc"
  echo "pvbatch_xvfb: pvbatch could not open display :$display (attempt $attempt)" >&2
done
exit 1
