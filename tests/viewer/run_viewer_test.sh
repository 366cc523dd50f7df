#!/usr/bin/env bash
# The viewer test, without a person: starts Xvfb on a free display, renders
# the CT head of data/ in lamina-viewer
# and with `lamina render` at the same view, size and transfer function, and
# checks the 3D view of each screenshot (its top-left 320x320 pixels) against
# the render: two views, one orthographic on black, one perspective, shaded,
# auto-classified, over a coloured background, and one with a ParaView preset
# picked by name from a collection, rescaled to the data, with an opacity;
# and an isosurface inside a faint volume;
# and the coarse level of the blob phantom against its full-resolution render.
#
#   run_viewer_test.sh LAMINA_VIEWER LAMINA VIEWER_CHECK OUT_DIR
set -euo pipefail
viewer=$1 lamina=$2 check=$3 out=$4
mkdir -p "$out"

display=""
for n in $(seq 90 140); do
  if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then display=$n; break; fi
done
[ -n "$display" ] || { echo "run_viewer_test: no free X display in :90..:140" >&2; exit 1; }
Xvfb ":$display" -screen 0 1280x1024x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
xvfb=$!
trap 'kill $xvfb 2>/dev/null; wait $xvfb 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  [ -e "/tmp/.X11-unix/X$display" ] && break
  kill -0 $xvfb 2>/dev/null || { echo "run_viewer_test: Xvfb :$display failed:" >&2; cat "$out/xvfb.log" >&2; exit 1; }
  sleep 0.1
done

volume=data/ct_head_vtk_headsq_64x64x93_i16.nrrd
[ -f "$volume" ] || { echo "run_viewer_test: $volume is missing (the repository's test data, data/README.md)" >&2; exit 1; }
views=("--azimuth 30 --elevation 20 --tf default"
       "--azimuth -60 --elevation 35 --perspective --zoom 1.3 --shading --tf auto --background 0.2,0.3,0.4"
       "--azimuth 30 --elevation 20 --opacity 0:0,600:0,900:0.3,1150:0.05,1300:0.9,4095:1"
       "--azimuth -40 --elevation 25 --shading --opacity 0:0,500:0,1200:0.02,4095:0.05 --iso 1300")
# Preset names hold spaces: the --tf of each view, kept whole.
tfs=("" "" "tests/data/paraview_sample_presets.json:Blue - Green - Orange" "")
# The last view: the isosurface inside a faint volume (the viewer extracts it on its worker first).
for v in 0 1 2 3; do
  read -r -a view <<<"${views[$v]}"
  tf=()
  [ -n "${tfs[$v]}" ] && tf=(--tf "${tfs[$v]}")
  DISPLAY=":$display" timeout 120 "$viewer" "$volume" "${view[@]}" "${tf[@]}" --width 320 --height 320 --mode slice3d \
    --no-planes --screenshot "$out/viewer-$v.png" --frames 3
  timeout 120 "$lamina" render "$volume" "${view[@]}" "${tf[@]}" --width 320 --height 320 --mode slice3d \
    --out "$out/render-$v.png" >/dev/null
  # The panel is the renderer's own frame over the background, drawn texel
  # for texel: only the float-to-8-bit rounding of the two paths may differ
  # (a one-pixel shift of the head gives an RMSE near 0.03).
  "$check" "$out/viewer-$v.png" "$out/render-$v.png" 0 0 0.004 0.05
done

# The coarse level (drawn while dragging and while the full resolution
# uploads) is the full-resolution image blurred, never moved: the blob
# phantom at 1/2 against `lamina render` (measured RMSE 0.0020; half a coarse
# voxel off costs about 0.01, see tests/render/coarse_level_render_test.cpp).
DISPLAY=":$display" timeout 120 "$viewer" phantom:blob --azimuth 30 --elevation 20 --tf default --width 320 \
  --height 320 --mode slice3d --no-planes --coarse 2 --show-coarse --screenshot "$out/viewer-coarse.png" --frames 3 \
  >"$out/viewer-coarse.txt"
cat "$out/viewer-coarse.txt"
grep -q "coarse level 1/2" "$out/viewer-coarse.txt" || { echo "run_viewer_test: the coarse level was not drawn" >&2; exit 1; }
timeout 120 "$lamina" render phantom:blob --azimuth 30 --elevation 20 --tf default --width 320 --height 320 \
  --mode slice3d --out "$out/render-coarse.png" >/dev/null
"$check" "$out/viewer-coarse.png" "$out/render-coarse.png" 0 0 0.005 0.05

# A DICOM folder opens in the viewer as in `lamina render` (pydicom's CT series, where installed).
dicom=/usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N
if [ -d "$dicom" ]; then
  DISPLAY=":$display" timeout 120 "$viewer" "$dicom" --azimuth 30 --elevation 20 --tf ct-skin-bone --width 320 \
    --height 320 --mode slice3d --no-planes --screenshot "$out/viewer-dicom.png" --frames 3
  timeout 120 "$lamina" render "$dicom" --azimuth 30 --elevation 20 --tf ct-skin-bone --width 320 --height 320 \
    --mode slice3d --out "$out/render-dicom.png" >/dev/null
  "$check" "$out/viewer-dicom.png" "$out/render-dicom.png" 0 0 0.004 0.05
else
  echo "run_viewer_test: $dicom is absent (python3-pydicom); skipping the DICOM view"
fi
