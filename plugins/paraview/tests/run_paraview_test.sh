#!/usr/bin/env bash
# A ParaView plugin test script under pvbatch on a private Xvfb display
# (../pvbatch_xvfb.sh), with RANKS > 1 as an MPI job of that many ranks.
#   run_paraview_test.sh PLUGIN LAMINA VOLUME_NAME OUT_DIR SCRIPT.py [RANKS]
# The script gets PLUGIN LAMINA VOLUME OUT_DIR [RANKS]. VOLUME_NAME is a file
# of the repository's data/; a missing one fails the test. Exit 77 (skipped)
# with the reason where the plugin was not built (ParaView's SDK absent),
# ParaView's Python is missing, or an MPI test finds no mpiexec.
set -euo pipefail
plugin=$1 lamina=$2 name=$3 out=$4 script=$5 ranks=${6:-1}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
volume="$root/data/$name"
[ -f "$volume" ] || { echo "run_paraview_test: $volume: no such file (the repository's data/)" >&2; exit 1; }
if [ -z "$plugin" ] || [ ! -f "$plugin" ]; then
  echo "skipped: the ParaView plugin was not built (ParaView's SDK, paraview-dev, not found, or LAMINA_PARAVIEW off)"
  exit 77
fi
args=("$plugin" "$lamina" "$volume" "$out")
if [ "$ranks" -gt 1 ]; then
  command -v mpiexec >/dev/null || { echo "skipped: no mpiexec (Open MPI) for the $ranks-rank test"; exit 77; }
  export LAMINA_MPI_RANKS=$ranks
  args+=("$ranks")
fi
mkdir -p "$out"
rm -f "$out"/*.png "$out"/*.json "$out"/*.vti "$out"/*.vtr "$out"/*.pfm
trap 'rm -f "$out"/*.vti "$out"/*.vtr "$out"/*.pfm' EXIT
"$here/../pvbatch_xvfb.sh" "$out" "$here/$script" "${args[@]}"
