#!/usr/bin/env bash
# The ParaView plugin's test (lamina_representation.py) under pvbatch on a
# private Xvfb display (../pvbatch_xvfb.sh).
#   run_paraview_test.sh PLUGIN LAMINA VOLUME_NAME OUT_DIR
# VOLUME_NAME is a file of the repository's data/; a missing one fails the test.
# Exit 77 (skipped) with the reason where the plugin was not built
# (ParaView's SDK absent) or ParaView's Python is missing.
set -euo pipefail
plugin=$1 lamina=$2 name=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
volume="$root/data/$name"
[ -f "$volume" ] || { echo "run_paraview_test: $volume: no such file (the repository's data/)" >&2; exit 1; }
if [ -z "$plugin" ] || [ ! -f "$plugin" ]; then
  echo "skipped: the ParaView plugin was not built (ParaView's SDK, paraview-dev, not found, or LAMINA_PARAVIEW off)"
  exit 77
fi
[ -f "$volume" ] || { echo "run_paraview_test: no volume at $volume" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.png "$out"/*.json "$out"/*.vti
trap 'rm -f "$out"/*.vti' EXIT
"$here/../pvbatch_xvfb.sh" "$out" "$here/lamina_representation.py" "$plugin" "$lamina" "$volume" "$out"
