# The lamina representation under `mpiexec -np N pvbatch`: ParaView gives
# each rank its piece of the image (neighbours share a layer of samples,
# with ghost layers around it), every rank renders its part of the whole
# box, and IceT's ordered compositing puts the parts together.
#   mpiexec -np N pvbatch lamina_mpi.py PLUGIN LAMINA VOLUME.vti WORKDIR N
# (run_paraview_test.sh; ctest: paraview_plugin_mpi). Each frame is compared
# with `lamina render` of the same scene, which is the single-rank
# screenshot byte for byte (lamina_representation.py, "match"):
#   ortho     a preset, an orthographic camera looking across the pieces' seams;
#   shaded    another preset, perspective, shading on: the parts' gradients
#             at the seams read the ghost layers.
import os
import sys

import paraview.simple
from paraview.simple import (GetColorTransferFunction, GetOpacityTransferFunction, LoadPlugin, Render, SaveScreenshot,
                             XMLImageDataReader)
from vtkmodules.vtkParallelCore import vtkMultiProcessController

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import paraview_scene as scene  # noqa: E402

plugin, lamina, volume_path, work, ranks = sys.argv[1:6]
SIZE = 256
# ParaView composites the ranks' 8-bit images (IceT), so a pixel where parts
# meet rounds once per part; a layer of samples drawn by two ranks, or by
# none, is far below this (docs/paraview-plugin.md).
MPI_PSNR = 50.0
failures = []

processes = vtkMultiProcessController.GetGlobalController().GetNumberOfProcesses()
if processes != int(ranks):
    raise RuntimeError(f"pvbatch runs on {processes} ranks, not {ranks}: mpiexec did not start an MPI job")

LoadPlugin(plugin, ns=globals())
paraview.simple._DisableFirstRenderCameraReset()
info, array, value_range = scene.volume_info(volume_path)
spacing = info[1]
view = scene.black_view(SIZE)
reader = XMLImageDataReader(FileName=[volume_path])
display = scene.show_volume(reader, view, array, spacing)
lut = GetColorTransferFunction(array)
pwf = GetOpacityTransferFunction(array)


def frame(name, preset, knee, top, azimuth, elevation, perspective, *flags):
    scene.classify(lut, pwf, value_range, preset, knee, top)
    scene.set_camera(view, info, azimuth, elevation, perspective)
    Render(view)
    png = os.path.join(work, f"mpi_{name}.png")
    SaveScreenshot(png, view, ImageResolution=[SIZE, SIZE])
    tf_path = os.path.join(work, f"mpi_{name}_tf.json")
    scene.export_tf(tf_path, lut, pwf, min(spacing))
    reference = os.path.join(work, f"lamina_mpi_{name}.png")
    camera = ["--azimuth", str(azimuth), "--elevation", str(elevation)] + (["--perspective"] if perspective else [])
    scene.lamina_render(lamina, SIZE, reference, volume_path, tf_path, *camera, *flags)
    a, b = scene.read_png(png), scene.read_png(reference)
    rmse, psnr = scene.rmse_psnr(a, b)
    print(f"{name} ({processes} ranks): RMSE {rmse:.5f}, PSNR {psnr:.2f} dB (bound {MPI_PSNR} dB)")
    if not psnr >= MPI_PSNR:
        failures.append(f"{name}: PSNR {psnr:.2f} dB below {MPI_PSNR} dB ({png} against {reference})")


frame("ortho", "Cool to Warm", 0.3, 0.6, 30, 25, False)
# lamina's headlight with lamina render's coefficients.
display.Shade = 1
display.Ambient, display.Diffuse, display.Specular, display.SpecularPower = 0.3, 0.7, 0.2, 20.0
frame("shaded", "Viridis (matplotlib)", 0.5, 0.9, -60, 10, True, "--shading")

if failures:
    raise RuntimeError("\n".join(failures))
