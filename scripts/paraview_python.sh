#!/usr/bin/env bash
# Runs a Python script under ParaView's own Python, offscreen:
#   scripts/paraview_python.sh SCRIPT.py [ARGS...]
# pvpython where it exists, else pvbatch with python3-paraview's modules
# (installed, or unpacked by scripts/install_paraview_python.sh). Exit code
# 77 with a message when ParaView's Python is not there.
set -euo pipefail
private=${LAMINA_PARAVIEW_PYTHON:-/opt/lamina/paraview-python}
# ParaView 5.11 reads raw appended .vti data only with expat's reparse
# deferral off (plugins/paraview/expat_reparse_off.cpp): the build's library
# (the tests name it; by hand, build/'s) is preloaded where it exists.
compat=${LAMINA_EXPAT_COMPAT:-$(cd "$(dirname "$0")/.." && pwd)/build/lib/liblamina_expat_compat.so}
if [[ -f "$compat" ]]; then export LD_PRELOAD="$compat${LD_PRELOAD:+:$LD_PRELOAD}"; fi
if command -v pvpython >/dev/null 2>&1; then exec pvpython --force-offscreen-rendering "$@"; fi
if command -v pvbatch >/dev/null 2>&1; then
  if dpkg-query -W -f='${Status}' python3-paraview 2>/dev/null | grep -q "install ok installed"; then
    exec pvbatch --force-offscreen-rendering "$@"
  fi
  if [[ -d "$private/paraview" ]]; then
    export PYTHONPATH="$private${PYTHONPATH:+:$PYTHONPATH}"
    exec pvbatch --force-offscreen-rendering "$@"
  fi
fi
echo "ParaView's Python is not installed (pvpython, or pvbatch with python3-paraview's modules; see scripts/install_paraview_python.sh)" >&2
exit 77
