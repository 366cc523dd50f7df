# The ParaView plugin under pvbatch, against lamina's own renders.
#   pvbatch lamina_representation.py PLUGIN LAMINA VOLUME.vti WORKDIR
# (scripts/paraview_python.sh under xvfb-run; ctest: paraview_plugin).
# Each check prints its figures and fails the script with one line naming
# what differs:
#   match     the "lamina" representation with a ParaView preset and an
#             orthographic camera matches `lamina render` of the same
#             scene (transfer function exported from ParaView's objects);
#   occlusion an opaque flat plane ParaView draws through the volume ends
#             the rays: the picture equals lamina's CPU reference of the
#             volume's near half over the plane's colour;
#   contour   ParaView's opaque Contour of the data inside the volume ends
#             the rays: the picture equals lamina's CPU reference given the
#             contour's depth buffer as its rays' ends;
#   update    a new preset, opacity and perspective camera between frames
#             give what `lamina render` gives for them;
#   fallback  a cell array is one warning naming it and a picture from
#             ParaView's own mapper, not a crash.
import os
import sys

import numpy as np
import paraview.simple
from paraview.simple import (ColorBy, Contour, Delete, GetColorTransferFunction, GetOpacityTransferFunction,
                             Hide, LoadPlugin, Plane, PointDatatoCellData, Render, SaveScreenshot, Show,
                             XMLImageDataReader)
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
from vtkmodules.vtkImagingCore import vtkExtractVOI, vtkImageChangeInformation
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import paraview_scene as scene  # noqa: E402
from paraview_scene import export_tf, image_info, read_png, rmse_psnr, set_camera  # noqa: E402

plugin, lamina, volume_path, work = sys.argv[1:5]
SIZE = 256
# Bounds (docs/paraview-plugin.md): ParaView's 8-bit screenshot against
# lamina's PNG of the same frame, a quarter of an 8-bit step in RMSE (the
# same samples give the same bytes); the occlusion check against the CPU
# reference, where slice3d's and the reference's sampling differ and the
# near half's cut face interpolates only its own samples. An unoccluded
# volume or a plane drawn over it is near 20 dB.
MATCH_PSNR = 60.0
OCCLUSION_PSNR = 40.0
failures = []


def compare(name, ours, theirs, bound):
    a, b = read_png(ours), read_png(theirs)
    if a.shape != b.shape:
        failures.append(f"{name}: {ours} is {a.shape}, {theirs} is {b.shape}")
        return
    rmse, psnr = rmse_psnr(a, b)
    print(f"{name}: RMSE {rmse:.5f}, PSNR {psnr:.2f} dB (bound {bound} dB)")
    if not psnr >= bound:
        failures.append(f"{name}: PSNR {psnr:.2f} dB below {bound} dB ({ours} against {theirs})")
    return a



def lamina_render(out, volume, tf_path, *flags):
    scene.lamina_render(lamina, SIZE, out, volume, tf_path, *flags)


LoadPlugin(plugin, ns=globals())
# The cameras are set here; a first render must not reset them to ParaView's fit.
paraview.simple._DisableFirstRenderCameraReset()
dims, spacing, origin, image = image_info(volume_path)
info = (dims, spacing, origin)
array = image.GetPointData().GetScalars().GetName()
lo, hi = image.GetPointData().GetScalars().GetRange()

view = scene.black_view(SIZE)
reader = XMLImageDataReader(FileName=[volume_path])
display = scene.show_volume(reader, view, array, spacing)
lut = GetColorTransferFunction(array)
pwf = GetOpacityTransferFunction(array)


def classify(preset, knee, top):
    scene.classify(lut, pwf, (lo, hi), preset, knee, top)


def paraview_frame(name, azimuth, elevation, perspective):
    # ParaView's screenshot of the current scene and its transfer function as a preset file.
    set_camera(view, info, azimuth, elevation, perspective)
    Render(view)
    png = os.path.join(work, f"paraview_{name}.png")
    SaveScreenshot(png, view, ImageResolution=[SIZE, SIZE])
    tf_path = os.path.join(work, f"{name}_tf.json")
    export_tf(tf_path, lut, pwf, min(spacing))
    return png, tf_path


# match: a ParaView preset, an opacity ramp over the upper values, orthographic.
classify("Cool to Warm", 0.3, 0.6)
png, tf_path = paraview_frame("match", 30, 25, False)
lamina_render(os.path.join(work, "lamina_match.png"), volume_path, tf_path, "--azimuth", "30", "--elevation", "25")
first = compare("match", png, os.path.join(work, "lamina_match.png"), MATCH_PSNR)

# update: another preset, opacity and a perspective camera in the same session.
classify("Viridis (matplotlib)", 0.5, 0.9)
png, tf_path = paraview_frame("update", -60, 10, True)
lamina_render(os.path.join(work, "lamina_update.png"), volume_path, tf_path, "--azimuth", "-60", "--elevation", "10",
              "--perspective")
second = compare("update", png, os.path.join(work, "lamina_update.png"), MATCH_PSNR)
if first is not None and second is not None and np.array_equal(first, second):
    failures.append("update: the second frame is the first one")

# occlusion: a flat white plane across the view at the face of the near
# half's box (looking down -z, the near half is the upper k), drawn by
# ParaView; lamina's rays end on it.
k0 = dims[2] // 2
voi = vtkExtractVOI()
voi.SetInputData(image)
voi.SetVOI(0, dims[0] - 1, 0, dims[1] - 1, k0, dims[2] - 1)
shift = vtkImageChangeInformation()
shift.SetInputConnection(voi.GetOutputPort())
shift.SetOutputExtentStart(0, 0, 0)
shift.SetOutputOrigin(origin[0], origin[1], origin[2] + k0 * spacing[2])
writer = vtkXMLImageDataWriter()
near_half = os.path.join(work, "near_half.vti")
writer.SetFileName(near_half)
writer.SetInputConnection(shift.GetOutputPort())
writer.Write()
plane_z = origin[2] + (k0 - 0.5) * spacing[2]
span = 4 * np.linalg.norm(np.array(dims) * np.array(spacing))
plane = Plane(Origin=[origin[0] - span, origin[1] - span, plane_z], Point1=[origin[0] + span, origin[1] - span, plane_z],
              Point2=[origin[0] - span, origin[1] + span, plane_z])
surface = Show(plane, view)
surface.ColorArrayName = ["POINTS", ""]
surface.AmbientColor = surface.DiffuseColor = [1, 1, 1]
surface.Ambient, surface.Diffuse, surface.Specular = 1.0, 0.0, 0.0
classify("Cool to Warm", 0.3, 0.6)
png, tf_path = paraview_frame("occlusion", 0, 0, False)
# The near half's box is the whole volume's cut at the plane, its camera the whole's.
lamina_render(os.path.join(work, "reference_occlusion.png"), near_half, tf_path, "--mode", "reference", "--background",
              "1,1,1", "--zoom", str(np.linalg.norm(np.array([dims[0], dims[1], dims[2] - k0]) * spacing) /
                                    np.linalg.norm(np.array(dims) * spacing)))
compare("occlusion", png, os.path.join(work, "reference_occlusion.png"), OCCLUSION_PSNR)
Hide(plane, view)
Delete(plane)

# contour: ParaView's Contour of the same data, opaque white, inside the
# translucent volume, on a white background. Its depth buffer, drawn alone,
# gives lamina's CPU reference the same ray ends (--ray-end); the volume in
# front of the surface shows, what lies behind it does not.
contour = Contour(Input=reader, ContourBy=["POINTS", array], Isosurfaces=[lo + 0.7 * (hi - lo)])
surface = Show(contour, view)
surface.ColorArrayName = ["POINTS", ""]
surface.AmbientColor = surface.DiffuseColor = [1, 1, 1]
surface.Ambient, surface.Diffuse, surface.Specular = 1.0, 0.0, 0.0
view.Background = [1, 1, 1]
classify("Cool to Warm", 0.3, 0.6)
Hide(reader, view)
set_camera(view, info, 30, 25, False)
Render(view)
depth_path = os.path.join(work, "contour_depth.pfm")
scene.write_ray_ends(depth_path, view, SIZE)
Show(reader, view)
png, tf_path = paraview_frame("contour", 30, 25, False)
reference = os.path.join(work, "reference_contour.png")
lamina_render(reference, volume_path, tf_path, "--mode", "reference", "--background", "1,1,1", "--azimuth", "30",
              "--elevation", "25", "--ray-end", depth_path)
compare("contour", png, reference, OCCLUSION_PSNR)
Hide(contour, view)
Delete(contour)
view.Background = [0, 0, 0]

# fallback: a cell array. ParaView's output (Python's print too) is caught
# while it renders.
shown_output = vtkOutputWindow.GetInstance()
messages = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(messages)
cells = PointDatatoCellData(Input=reader)
Hide(reader, view)
cell_display = Show(cells, view)
cell_display.SetRepresentationType("lamina")
ColorBy(cell_display, ("CELLS", array))
set_camera(view, info, 30, 25, False)
Render(view)
SaveScreenshot(os.path.join(work, "paraview_fallback.png"), view, ImageResolution=[SIZE, SIZE])
vtkOutputWindow.SetInstance(shown_output)
output = messages.GetOutput()
wanted = f"'{array}' is a cell array"
if wanted not in output or "ParaView's own volume mapper" not in output:
    failures.append(f"fallback: no message naming the cell array in ParaView's output: {output.strip()!r}")
elif output.count(wanted) != 1:
    failures.append(f"fallback: the message came {output.count(wanted)} times")
if read_png(os.path.join(work, "paraview_fallback.png")).max() == 0:
    failures.append("fallback: ParaView's own mapper drew nothing")
print("fallback:", next(line for line in output.splitlines() if wanted in line) if wanted in output else "none")

# pvbatch exits 1 on an exception; sys.exit would crash ParaView's own
# teardown (a script with the plain "Volume" representation does too).
if failures:
    raise RuntimeError("\n".join(failures))
