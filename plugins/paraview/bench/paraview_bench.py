# ParaView's frame time with the "lamina" representation against its own
# volume mappers, same data, view and transfer function, in one pvbatch
# run, each image's error against lamina's CPU reference.
#   pvbatch paraview_bench.py PLUGIN LAMINA VOLUME.vti OUT_DIR [ROUNDS]
# (scripts/paraview_bench.sh). One view per renderer, each keeping its own
# textures; every round renders each view once, in turn, so the renderers
# share the machine's load alike; the figures are medians over the rounds,
# after one frame that uploads the volume. Writes OUT_DIR/paraview_bench.json
# and each renderer's picture. Where lamina's frame goes: the same rounds
# time a view with nothing shown (ParaView's own work per frame) and, after
# them, `lamina render` of the same scene times slice3d alone (--frames).
import json
import os
import statistics
import subprocess
import sys
import time

from paraview.simple import (GetColorTransferFunction, GetOpacityTransferFunction, LoadPlugin,
                             Render, SaveScreenshot, XMLImageDataReader)
import paraview.simple

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import paraview_scene as scene  # noqa: E402

plugin, lamina, volume_path, out = sys.argv[1:5]
rounds = int(sys.argv[5]) if len(sys.argv) > 5 else 7
SIZE = 512
AZIMUTH, ELEVATION = 30, 25
# (name, representation, ParaView's VolumeRenderingMode)
RENDERERS = [("lamina", "lamina", None), ("ParaView default (Smart)", "Volume", "Smart"),
             ("GPU ray cast", "Volume", "GPU Based"), ("fixed-point ray cast", "Volume", "Ray Cast Only")]

LoadPlugin(plugin, ns=globals())
paraview.simple._DisableFirstRenderCameraReset()
info, array, value_range = scene.volume_info(volume_path)
spacing = info[1]
reader = XMLImageDataReader(FileName=[volume_path])
lut = GetColorTransferFunction(array)
pwf = GetOpacityTransferFunction(array)

empty_view = scene.black_view(SIZE)
scene.set_camera(empty_view, info, AZIMUTH, ELEVATION, False)
views = []
for name, representation, mode in RENDERERS:
    view = scene.black_view(SIZE)
    display = scene.show_volume(reader, view, array, spacing, representation)
    if mode:
        display.VolumeRenderingMode = mode
    scene.set_camera(view, info, AZIMUTH, ELEVATION, False)
    views.append(view)
scene.classify(lut, pwf, value_range, "Cool to Warm", 0.3, 0.6)

tf_path = os.path.join(out, "bench_tf.json")
scene.export_tf(tf_path, lut, pwf, min(spacing))
reference = os.path.join(out, "reference.png")
scene.lamina_render(lamina, SIZE, reference, volume_path, tf_path, "--mode", "reference", "--azimuth", str(AZIMUTH),
                    "--elevation", str(ELEVATION))

first_frame = {}
for (name, _, _), view in zip(RENDERERS, views):
    start = time.perf_counter()
    Render(view)
    first_frame[name] = time.perf_counter() - start
times = {name: [] for name, _, _ in RENDERERS}
empty_times = []
for _ in range(rounds):
    for (name, _, _), view in zip(RENDERERS, views):
        start = time.perf_counter()
        view.StillRender()
        times[name].append(time.perf_counter() - start)
    start = time.perf_counter()
    empty_view.StillRender()
    empty_times.append(time.perf_counter() - start)
command = [lamina, "render", volume_path, "--tf", tf_path, "--tf-absolute", "--width", str(SIZE), "--height", str(SIZE),
           "--azimuth", str(AZIMUTH), "--elevation", str(ELEVATION), "--frames", str(rounds), "--json", "--out",
           os.path.join(out, "lamina_render.png")]
standalone = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)

results = []
reference_pixels = scene.read_png(reference)
for (name, representation, mode), view in zip(RENDERERS, views):
    picture = os.path.join(out, name.split(" (")[0].replace(" ", "_") + ".png")
    SaveScreenshot(picture, view, ImageResolution=[SIZE, SIZE])
    rmse, psnr = scene.rmse_psnr(scene.read_png(picture), reference_pixels)
    results.append({"renderer": name, "representation": representation, "mode": mode,
                    "first_frame_s": first_frame[name], "median_frame_s": statistics.median(times[name]),
                    "frames_s": times[name], "rmse": rmse, "psnr_db": psnr, "picture": picture})

lamina_median = results[0]["median_frame_s"]
split = {"paraview_empty_view_median_s": statistics.median(empty_times),
         "lamina_render_median_s": standalone["frame_ms"]["median"] / 1e3}
print(f"{volume_path}, {SIZE}x{SIZE}, azimuth {AZIMUTH}, elevation {ELEVATION}, {rounds} rounds; "
      f"error against lamina's CPU reference")
print(f"{'renderer':28} {'first frame':>12} {'median frame':>13} {'x lamina':>9} {'RMSE':>8} {'PSNR':>9}")
for r in results:
    print(f"{r['renderer']:28} {r['first_frame_s'] * 1e3:10.0f}ms {r['median_frame_s'] * 1e3:11.0f}ms "
          f"{r['median_frame_s'] / lamina_median:9.2f} {r['rmse']:8.4f} {r['psnr_db']:7.2f}dB")
print(f"where lamina's frame goes: ParaView with nothing shown {split['paraview_empty_view_median_s'] * 1e3:.0f} ms, "
      f"`lamina render` of the scene (slice3d alone, after the rounds) {split['lamina_render_median_s'] * 1e3:.0f} ms")
with open(os.path.join(out, "paraview_bench.json"), "w") as f:
    json.dump({"volume": volume_path, "size": SIZE, "rounds": rounds, "results": results, "split": split}, f, indent=1)
