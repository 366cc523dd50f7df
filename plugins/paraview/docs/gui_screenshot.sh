#!/usr/bin/env bash
# A screenshot of the ParaView GUI on Xvfb with the CT engine shown by the
# "lamina" representation (docs/paraview-plugin.md).
#   gui_screenshot.sh BUILD_DIR OUT.png
# Needs xwd (x11-apps) and netpbm.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=$(cd "$1" && pwd)
png=$2
export LAMINA_PLUGIN=$build/lib/paraview-plugins/LaminaPlugin/LaminaPlugin.so
export LAMINA_VOLUME=$root/data/ct_engine_256x256x128_u8.vti
[ -f "$LAMINA_VOLUME" ] || { echo "gui_screenshot: $LAMINA_VOLUME: no such file" >&2; exit 1; }
private=${LAMINA_PARAVIEW_PYTHON:-/opt/lamina/paraview-python}
[ -d "$private/paraview" ] && export PYTHONPATH="$private${PYTHONPATH:+:$PYTHONPATH}"
work=$(mktemp -d)
trap 'kill $gui 2>/dev/null || true; kill $xvfb 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT
Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp 3>"$work/display" >"$work/xvfb.log" 2>&1 &
xvfb=$!
for _ in $(seq 100); do [ -s "$work/display" ] && break; sleep 0.1; done
export DISPLAY=":$(cat "$work/display")"
# A home of its own: no settings or recent files of the user's, no welcome dialog.
mkdir -p "$work/.config/ParaView"
echo '{"settings": {"GeneralSettings": {"ShowWelcomeDialog": 0}}}' >"$work/.config/ParaView/ParaView-UserSettings.json"
HOME=$work paraview --script="$here/gui_lamina.py" >"$work/paraview.log" 2>&1 &
gui=$!
# The GUI starts, runs the script and draws its first frames.
sleep "${LAMINA_GUI_WAIT:-40}"
kill -0 $gui 2>/dev/null || { echo "gui_screenshot: paraview exited:" >&2; cat "$work/paraview.log" >&2; exit 1; }
xwd -root -silent >"$work/screen.xwd"
xwdtopnm "$work/screen.xwd" 2>/dev/null | pnmtopng >"$png"
echo "wrote $png"
