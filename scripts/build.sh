#!/usr/bin/env bash
# Configures and builds lamina into $LAMINA_BUILD_DIR (default build/).
# Extra arguments are passed to cmake's configure step. Compiles go through
# ccache, with paths taken relative to the checkout, so a second clone or a
# second build type reuses what an earlier build compiled. LAMINA_DEPS picks
# the packages installed first (scripts/deps.sh: render or test, the default).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LAMINA_BUILD_DIR:-$root/build}
"$root/scripts/deps.sh" "${LAMINA_DEPS:-test}"
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER_LAUNCHER=ccache \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
