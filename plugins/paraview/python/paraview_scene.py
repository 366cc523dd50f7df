# A scene shared by the plugin's test and its benchmark under pvbatch:
# lamina's camera (SPEC 4) set on a ParaView view, ParaView's transfer
# function written as a preset file for `lamina render`, images compared as
# lamina's tests do (RMSE and PSNR of the displayed 8-bit colours).
import json
import math
import subprocess

import numpy as np
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy


def rmse_psnr(a, b):
    rmse = math.sqrt(np.mean((a - b) ** 2))
    return rmse, float("inf") if rmse == 0 else 20 * math.log10(1.0 / rmse)


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return pixels.astype(np.float64) / 255.0


def lamina_render(lamina, size, out, volume, tf_path, *flags):
    command = [lamina, "render", volume, "--tf", tf_path, "--tf-absolute", "--width", str(size), "--height",
               str(size), "--out", out, *flags]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"lamina render failed: {' '.join(command)}: {result.stderr.strip()}")


def export_tf(path, lut, pwf, unit_distance):
    # ParaView's own objects, node for node, as a ParaView preset file.
    ctf, opacity = lut.GetClientSideObject(), pwf.GetClientSideObject()
    rgb, points = [], []
    for i in range(ctf.GetSize()):
        node = [0.0] * 6
        ctf.GetNodeValue(i, node)
        rgb += node[:4]
    for i in range(opacity.GetSize()):
        node = [0.0] * 4
        opacity.GetNodeValue(i, node)
        points += node
    spaces = {0: "RGB", 1: "HSV", 2: "Lab", 3: "Diverging", 4: "Lab/CIEDE2000", 5: "Step"}
    preset = {"Name": "from ParaView", "ColorSpace": spaces[ctf.GetColorSpace()], "RGBPoints": rgb, "Points": points,
              "OpacityUnitDistance": unit_distance}
    with open(path, "w") as f:
        json.dump(preset, f)


def rotate(v, axis, degrees):
    # Rodrigues' formula: lamina's camera (SPEC 4) is built from these turns.
    v, k = np.array(v, float), np.array(axis, float) / np.linalg.norm(axis)
    t = math.radians(degrees)
    return v * math.cos(t) + np.cross(k, v) * math.sin(t) + k * np.dot(k, v) * (1 - math.cos(t))


def set_camera(view, info, azimuth, elevation, perspective):
    # lamina's camera for --azimuth/--elevation: the box (half a sample
    # beyond the outer samples) centred, its bounding sphere filling the height.
    dims, spacing, origin = info
    center = np.array(origin) + (np.array(dims) - 1) * np.array(spacing) / 2
    radius = np.linalg.norm(np.array(dims) * np.array(spacing)) / 2
    to_eye = rotate([0, 0, 1], [0, 1, 0], azimuth)
    right = rotate([1, 0, 0], [0, 1, 0], azimuth)
    to_eye = rotate(to_eye, -right, elevation)
    forward = -to_eye / np.linalg.norm(to_eye)
    up = np.cross(right, forward)
    # The eye where lamina puts it: its slice planes are spaced from the eye.
    distance = radius / math.sin(math.radians(15)) if perspective else 2 * radius
    view.CameraFocalPoint = list(center)
    view.CameraPosition = list(center - distance * forward)
    view.CameraViewUp = list(up / np.linalg.norm(up))
    view.CameraParallelProjection = 0 if perspective else 1
    view.CameraParallelScale = radius
    view.CameraViewAngle = 30


def image_info(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    return image.GetDimensions(), image.GetSpacing(), image.GetOrigin(), image


def classify(lut, pwf, value_range, preset, knee, top):
    # A ParaView preset over the data range; opacity 0 up to the knee (a
    # fraction of the range), rising to `top` at the maximum.
    lo, hi = value_range
    lut.ApplyPreset(preset, True)
    lut.RescaleTransferFunction(lo, hi)
    pwf.Points = [lo, 0.0, 0.5, 0.0, lo + knee * (hi - lo), 0.0, 0.5, 0.0, hi, top, 0.5, 0.0]


def volume_info(path):
    # The image's (dims, spacing, origin), its scalar array's name and range.
    dims, spacing, origin, image = image_info(path)
    scalars = image.GetPointData().GetScalars()
    return (dims, spacing, origin), scalars.GetName(), scalars.GetRange()


def black_view(size):
    # A pvbatch view of size x size on black, without the orientation axes
    # and without FXAA, which a parallel ParaView runs over the composited
    # image only (a single process's image would not be smoothed alike).
    from paraview.simple import CreateView
    view = CreateView("RenderView")
    view.ViewSize = [size, size]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0, 0, 0]
    view.UseFXAA = 0
    return view


def show_volume(source, view, array, spacing, representation="lamina"):
    # The source shown as a volume coloured by the point array, its opacity
    # unit distance the smallest spacing (lamina's default).
    from paraview.simple import ColorBy, Show
    display = Show(source, view)
    display.SetRepresentationType(representation)
    ColorBy(display, ("POINTS", array))
    display.ScalarOpacityUnitDistance = min(spacing)
    return display


def write_ray_ends(path, view, size):
    # The view's depth buffer as lamina's ray ends (`lamina render --ray-end`):
    # a one-channel PFM (rows from the bottom, as GL's) of each pixel's depth
    # along the view from the camera's position, in world units; +inf where
    # nothing is drawn. Window depth z is clip z = 2 z - 1 at the pixel's
    # centre, taken to world by the inverse of the camera's projection * view.
    from vtkmodules.vtkCommonCore import vtkFloatArray
    window = view.GetRenderWindow()
    buffer = vtkFloatArray()
    window.GetZbufferData(0, 0, size - 1, size - 1, buffer)
    z = vtk_to_numpy(buffer).reshape(size, size).astype(np.float64)
    camera = view.GetActiveCamera()
    matrix = camera.GetCompositeProjectionTransformMatrix(1.0, -1, 1)
    to_world = np.linalg.inv(np.array([[matrix.GetElement(r, c) for c in range(4)] for r in range(4)]))
    centres = (np.arange(size) + 0.5) / size * 2 - 1
    x, y = np.meshgrid(centres, centres)
    clip = np.stack([x, y, 2 * z - 1, np.ones_like(z)], axis=-1) @ to_world.T
    eye = np.array(camera.GetPosition())
    forward = np.array(camera.GetFocalPoint()) - eye
    forward /= np.linalg.norm(forward)
    depth = (clip[..., :3] / clip[..., 3:] - eye) @ forward
    depth[z >= 1.0] = np.inf
    with open(path, "wb") as f:
        f.write(f"Pf\n{size} {size}\n-1.0\n".encode())
        f.write(depth.astype("<f4").tobytes())
