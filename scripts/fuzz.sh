#!/usr/bin/env bash
# Runs every libFuzzer target of a LAMINA_FUZZ=ON build for SECONDS seconds
# each, from its seed corpus; fails if any target crashes, leaks, times out
# or runs out of memory. Findings are written to BUILD_DIR/fuzz-findings/.
# The targets are the tests/fuzz/fuzz_*.cpp sources, each with a seed corpus
# in tests/fuzz/corpus/NAME/. The test command runs 20 s each; before calling
# parser work done, run the long campaign: scripts/fuzz.sh BUILD_DIR 600
# A unit slower than LAMINA_FUZZ_TIMEOUT seconds (default 30: a loaded
# machine makes millisecond inputs take seconds) counts as a hang.
#   scripts/fuzz.sh BUILD_DIR SECONDS [TARGET ...]
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 BUILD_DIR SECONDS [TARGET ...]" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
seconds=$2
shift 2
targets="$*"
if [ -z "$targets" ]; then
  for source in "$root"/tests/fuzz/fuzz_*.cpp; do
    name=$(basename "$source" .cpp)
    targets="$targets ${name#fuzz_}"
  done
fi
findings="$build/fuzz-findings"
mkdir -p "$findings"

failed=""
for target in $targets; do
  exe="$build/tests/fuzz/fuzz_$target"
  if [ ! -x "$exe" ]; then
    echo "fuzz.sh: $exe is missing (configure with -DLAMINA_FUZZ=ON and clang, then build)" >&2
    exit 1
  fi
  # New inputs go to a scratch corpus, so the checked-in seeds stay small.
  seeds="$root/tests/fuzz/corpus/$target"
  if [ ! -d "$seeds" ]; then
    echo "fuzz.sh: fuzz_$target has no seed corpus $seeds" >&2
    exit 1
  fi
  work="$build/fuzz-corpus/$target"
  mkdir -p "$work"
  echo "== fuzz_$target for ${seconds}s"
  if ! "$exe" "$work" "$seeds" \
      -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=16384 -timeout="${LAMINA_FUZZ_TIMEOUT:-30}" \
      -artifact_prefix="$findings/$target-" -print_final_stats=1 >"$build/fuzz-$target.log" 2>&1; then
    echo "fuzz_$target FAILED; last lines of $build/fuzz-$target.log:" >&2
    tail -n 40 "$build/fuzz-$target.log" >&2
    failed="$failed $target"
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/fuzz-$target.log" | tail -n 2
  fi
done
if [ -n "$failed" ]; then
  echo "fuzzing found problems in:$failed (inputs in $findings)" >&2
  exit 1
fi
echo "== fuzzing passed"
