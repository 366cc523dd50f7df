#!/usr/bin/env bash
# Issue 13's splat speed-up timed in one run: builds issue 13's starting
# point (commit 2560ef4) from this checkout's history into $BASELINE_DIR
# (default /tmp/lamina-2560ef4; reused when built), then alternates its
# `lamina render --mode splat` with this build's at the bench view (512x512,
# azimuth 30, elevation 20) over ROUNDS rounds (default 3), and prints each
# side's median and the ratio. The points are the bench's: the old one's
# fastest (engine and head at 0.5 samples per voxel, RMSE 0.0288 and 0.0497
# in docs/bench then) against today's fastest with no more error (engine 0.5,
# head 0.25: RMSE 0.0093 and 0.0290 in docs/bench now).
# Usage: scripts/splat_baseline.sh [DATA_DIR]   (default ../shared/data)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=${1:-$root/../shared/data}
baseline=${BASELINE_DIR:-/tmp/lamina-2560ef4}
rounds=${ROUNDS:-3}
engine=$data/ct_engine_256x256x128_u8.vti
head=$data/ct_head_vtk_headsq_64x64x93_i16.nrrd
for f in "$engine" "$head"; do
  [[ -f $f ]] || { echo "splat_baseline: $f: not found (pass the shared data folder)" >&2; exit 1; }
done
if [[ ! -x $baseline/build/lamina ]]; then
  rm -rf "$baseline"
  git clone -q "$root" "$baseline"
  git -C "$baseline" checkout -q 2560ef4
  LAMINA_BUILD_DIR=$baseline/build "$baseline/scripts/build.sh" -DLAMINA_TESTS=OFF -DLAMINA_BENCHMARKS=OFF >&2
fi
"$root/scripts/build.sh" -DLAMINA_TESTS=OFF -DLAMINA_BENCHMARKS=OFF >&2

# The median frame of one `lamina render` (one warm-up frame, then N).
frame_ms() {
  local lamina=$1 volume=$2 distance=$3 frames=$4
  "$lamina" render "$volume" --mode splat --sample-distance "$distance" --azimuth 30 --elevation 20 \
    --frames "$frames" --json --out "$baseline/splat.png" |
    python3 -c 'import json, sys; print(json.loads(sys.stdin.readlines()[-1])["frame_ms"]["median"])'
}

results=$(mktemp)
for ((r = 0; r < rounds; ++r)); do
  echo "engine old $(frame_ms "$baseline/build/lamina" "$engine" 2 3)" >>"$results"
  echo "engine new $(frame_ms "$root/build/lamina" "$engine" 2 5)" >>"$results"
  echo "head old $(frame_ms "$baseline/build/lamina" "$head" 3 3)" >>"$results"
  echo "head new $(frame_ms "$root/build/lamina" "$head" 6 5)" >>"$results"
done
python3 - "$results" <<'EOF'
import statistics, sys
times = {}
for line in open(sys.argv[1]):
    dataset, side, ms = line.split()
    times.setdefault(dataset, {}).setdefault(side, []).append(float(ms))
for dataset, sides in times.items():
    old, new = statistics.median(sides["old"]), statistics.median(sides["new"])
    print(f"{dataset}: issue 13's start {old:.0f} ms, now {new:.0f} ms: {old / new:.1f}x (target 5x) "
          f"{'PASS' if old / new >= 5 else 'FAIL'}; rounds old {sides['old']}, new {sides['new']}")
EOF
rm -f "$results"
