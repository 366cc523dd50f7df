"""Conformance vectors for the colour spaces ParaView's presets use beyond
SPEC 2's four: Step, CIELAB (VTK's LAB_CIEDE2000) and HSV unwrapped (how
ParaView reads "HSV"), plus NanColor. Computed by VTK itself, the VTK that
ParaView 5.11 ships (vtkColorTransferFunction.GetColor):

  scripts/paraview_python.sh tests/data/make_tf_vectors.py tests/data/tf_vectors_paraview.json

Same format as data/tf_vectors.json; every case states HSVWrap.
"""
import json
import math
import sys

from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

SETTERS = {"Step": "SetColorSpaceToStep", "CIELAB": "SetColorSpaceToLabCIEDE2000", "HSV": "SetColorSpaceToHSV"}

cases = [
    ("step", "Step", [0, 1, 0, 0, 100, 0, 1, 0, 255, 0, 0, 1]),
    ("step-equal-x", "Step", [0, 0.2, 0.4, 0.6, 50, 1, 1, 0, 50, 0, 1, 1, 200, 0.9, 0.1, 0.3]),
    ("cielab-red-blue", "CIELAB", [0, 1, 0, 0, 255, 0, 0, 1]),
    ("cielab-white-black-yellow", "CIELAB", [0, 1, 1, 1, 100, 0, 0, 0, 255, 1, 0.9, 0.1]),
    ("cielab-off-grid", "CIELAB", [-50, 0.13, 0.72, 0.41, 37, 0.95, 0.31, 0.66, 300, 0.2, 0.25, 0.9]),
    ("cielab-same-grid-colour", "CIELAB", [0, 0.5, 0.5, 0.5, 100, 0.51, 0.49, 0.5]),
    ("hsv-unwrapped", "HSV", [0, 0, 0, 1, 255, 1, 0, 0]),
    ("hsv-unwrapped-grey", "HSV", [0, 0.231, 0.298, 0.753, 128, 0.865, 0.865, 0.865, 255, 0.706, 0.016, 0.149]),
]
xs = [-20.0 + 5.0 * i for i in range(65)] + [37.5, 49.999, 50.0, 50.001, 99.9, 100.0, 100.1]
out = []
for name, space, points in cases:
    ctf = vtkColorTransferFunction()
    getattr(ctf, SETTERS[space])()
    ctf.SetHSVWrap(0)
    ctf.AllowDuplicateScalarsOn()
    ctf.SetNanColor(0.25, 0.5, 0.75)
    for i in range(0, len(points), 4):
        ctf.AddRGBPoint(*points[i:i + 4])
    rgb = []
    for x in xs:
        c = [0.0, 0.0, 0.0]
        ctf.GetColor(x, c)
        rgb.append(c)
    nan = [0.0, 0.0, 0.0]
    ctf.GetColor(math.nan, nan)
    out.append({"name": name, "ColorSpace": space, "HSVWrap": False, "NanColor": [0.25, 0.5, 0.75],
                "RGBPoints": points, "x": xs, "rgb": rgb, "nan_rgb": nan})
about = ("Colour vectors computed by vtkColorTransferFunction.GetColor of the VTK in ParaView 5.11 "
         "(HSVWrap off, duplicate x allowed), with tests/data/make_tf_vectors.py.")
with open(sys.argv[1], "w") as f:
    json.dump({"about": about, "cases": out}, f, indent=1)
