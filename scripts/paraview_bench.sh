#!/usr/bin/env bash
# ParaView with the lamina plugin against ParaView's own volume mappers
# (plugins/paraview/bench/paraview_bench.py): frame times and each image's
# error against lamina's CPU reference, at 512x512 on the CT engine.
#   scripts/paraview_bench.sh [BUILD_DIR] [ROUNDS]
# BUILD_DIR (default build) must hold lamina and the plugin
# (scripts/build.sh -DLAMINA_PARAVIEW=ON). Writes BUILD_DIR/paraview_bench/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
rounds=${2:-7}
plugin=$build/lib/paraview-plugins/LaminaPlugin/LaminaPlugin.so
[ -f "$plugin" ] || { echo "paraview_bench: no plugin at $plugin (build with -DLAMINA_PARAVIEW=ON)" >&2; exit 1; }
volume=$root/data/ct_engine_256x256x128_u8.vti
[ -f "$volume" ] || { echo "paraview_bench: $volume: no such file" >&2; exit 1; }
out=$build/paraview_bench
mkdir -p "$out"
"$root/plugins/paraview/pvbatch_xvfb.sh" "$out" "$root/plugins/paraview/bench/paraview_bench.py" \
  "$plugin" "$build/lamina" "$volume" "$out" "$rounds"
