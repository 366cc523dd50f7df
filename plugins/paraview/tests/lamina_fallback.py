# What the lamina representation cannot render is one warning in
# ParaView's output naming the reason, and ParaView's own volume mapper
# draws it instead, without a crash.
#   pvbatch lamina_fallback.py PLUGIN LAMINA VOLUME.vti WORKDIR
# (run_paraview_test.sh; ctest: paraview_plugin_fallback, and
# paraview_plugin_gl32 with LAMINA_EXPECT_GL_FALLBACK=1 under a Mesa told to
# give OpenGL 3.2, where lamina, which needs 3.3 core, must hand the volume
# over too).
#   non-image  a rectilinear grid of the volume's samples (ParaView offers
#              its image representations, lamina among them, for one);
#   gl         (LAMINA_EXPECT_GL_FALLBACK) the volume itself.
import os
import sys

import paraview.simple
from paraview.simple import (GetColorTransferFunction, GetOpacityTransferFunction, LoadPlugin, Render,
                             SaveScreenshot, XMLImageDataReader, XMLRectilinearGridReader)
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
from vtkmodules.vtkCommonDataModel import vtkRectilinearGrid
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkImagingCore import vtkExtractVOI
from vtkmodules.vtkIOXML import vtkXMLRectilinearGridWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import paraview_scene as scene  # noqa: E402

plugin, lamina, volume_path, work = sys.argv[1:5]
expect_gl = os.environ.get("LAMINA_EXPECT_GL_FALLBACK") == "1"
SIZE = 128
failures = []

LoadPlugin(plugin, ns=globals())
paraview.simple._DisableFirstRenderCameraReset()
info, array, value_range = scene.volume_info(volume_path)
dims, spacing, origin = info

if expect_gl:
    source = XMLImageDataReader(FileName=[volume_path])
    wanted = "3.3"
else:
    # Every other sample of the volume as a rectilinear grid.
    _, _, _, image = scene.image_info(volume_path)
    voi = vtkExtractVOI()
    voi.SetInputData(image)
    voi.SetVOI(0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1)
    voi.SetSampleRate(2, 2, 2)
    voi.Update()
    sampled = voi.GetOutput()
    grid = vtkRectilinearGrid()
    grid.SetDimensions(sampled.GetDimensions())
    for axis, setter in enumerate((grid.SetXCoordinates, grid.SetYCoordinates, grid.SetZCoordinates)):
        coordinates = vtkDoubleArray()
        for i in range(sampled.GetDimensions()[axis]):
            coordinates.InsertNextValue(sampled.GetOrigin()[axis] + i * sampled.GetSpacing()[axis])
        setter(coordinates)
    grid.GetPointData().ShallowCopy(sampled.GetPointData())
    grid_path = os.path.join(work, "rectilinear.vtr")
    writer = vtkXMLRectilinearGridWriter()
    writer.SetFileName(grid_path)
    writer.SetInputData(grid)
    writer.Write()
    source = XMLRectilinearGridReader(FileName=[grid_path])
    wanted = "vtkRectilinearGrid, not image data"

view = scene.black_view(SIZE)
shown_output = vtkOutputWindow.GetInstance()
messages = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(messages)
display = scene.show_volume(source, view, array, spacing)
scene.classify(GetColorTransferFunction(array), GetOpacityTransferFunction(array), value_range, "Cool to Warm", 0.3,
               0.6)
scene.set_camera(view, info, 30, 25, False)
Render(view)
picture = os.path.join(work, "fallback_gl.png" if expect_gl else "fallback_rectilinear.png")
SaveScreenshot(picture, view, ImageResolution=[SIZE, SIZE])
vtkOutputWindow.SetInstance(shown_output)
output = messages.GetOutput()
lines = [line for line in output.splitlines() if "lamina cannot render this volume" in line]
print("fallback:", lines[0] if lines else "none")
if len(lines) != 1 or wanted not in lines[0] or "ParaView's own volume mapper" not in lines[0]:
    failures.append(f"expected one warning naming {wanted!r} in ParaView's output, got: {output.strip()!r}")
covered = (scene.read_png(picture).max(axis=2) > 0).mean()
print(f"ParaView's own mapper covered {covered:.1%} of the view")
if covered < 0.05:
    failures.append(f"ParaView's own mapper drew {covered:.1%} of the view ({picture})")
if failures:
    raise RuntimeError("\n".join(failures))
