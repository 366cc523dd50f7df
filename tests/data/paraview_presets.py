"""Exports ParaView's built-in presets and ParaView's own colours for them.

Run under ParaView's Python (scripts/paraview_python.sh):
  paraview_presets.py OUTDIR LO,HI
(one argument: pvbatch takes a lone negative number for a flag)
writes
  OUTDIR/presets.json     every built-in preset, as one ParaView preset file;
  OUTDIR/colors.json      for every colour map: applied to a colour transfer
                          function whose range is [LO, HI] with rescaling (as
                          ParaView applies a preset), then evaluated by its
                          VTK object (not discretised) at the values "x".
"""
import json
import sys

from paraview import servermanager as sm
from paraview import simple

out = sys.argv[1]
lo, hi = (float(v) for v in sys.argv[2].split(","))
presets = sm.vtkSMTransferFunctionPresets.GetInstance()
exported = [json.loads(presets.GetPresetAsString(i)) for i in range(presets.GetNumberOfPresets())]
with open(out + "/presets.json", "w") as f:
    json.dump(exported, f)

# Generic positions (never exactly on a point, where Step jumps), and the ends.
count = 61
xs = [lo] + [lo + (i + 0.4142) * (hi - lo) / count for i in range(count)] + [hi]
def color_at(vtk_lut, x):
    rgb = [0.0, 0.0, 0.0]
    vtk_lut.GetColor(x, rgb)
    return rgb


lut = simple.GetColorTransferFunction("lamina")
lut.Discretize = 0
colors = {}
for preset in exported:
    if "RGBPoints" not in preset:
        continue
    # A preset without a colour space is RGB (VTK's default), not whatever
    # the previous one left behind.
    lut.ColorSpace = "RGB"
    lut.RescaleTransferFunction(lo, hi)
    lut.ApplyPreset(preset["Name"], True)
    # ParaView 5.11 calls VTK's LAB_CIEDE2000 "Lab/CIEDE2000" and does not
    # take the "CIELAB" that its own preset is written with.
    if preset.get("ColorSpace") == "CIELAB":
        lut.ColorSpace = "Lab/CIEDE2000"
    vtk_lut = lut.GetClientSideObject()
    colors[preset["Name"]] = {
        "ColorSpace": str(lut.ColorSpace),
        "RGBPoints": list(lut.RGBPoints),
        "rgb": [color_at(vtk_lut, x) for x in xs],
    }
with open(out + "/colors.json", "w") as f:
    json.dump({"range": [lo, hi], "x": xs, "presets": colors}, f)
