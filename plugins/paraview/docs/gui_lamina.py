# Run by the ParaView GUI (paraview --script=gui_lamina.py, from
# gui_screenshot.sh): loads the plugin, opens the CT engine and shows it
# with the "lamina" representation and a ParaView preset.
import os

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetOpacityTransferFunction,
                             LoadPlugin, Render, Show, XMLImageDataReader)

LoadPlugin(os.environ["LAMINA_PLUGIN"], ns=globals())
view = GetActiveViewOrCreate("RenderView")
reader = XMLImageDataReader(registrationName=os.path.basename(os.environ["LAMINA_VOLUME"]),
                            FileName=[os.environ["LAMINA_VOLUME"]])
display = Show(reader, view)
display.SetRepresentationType("lamina")
ColorBy(display, ("POINTS", "ImageFile"))
lut = GetColorTransferFunction("ImageFile")
lut.ApplyPreset("Cool to Warm", True)
pwf = GetOpacityTransferFunction("ImageFile")
pwf.Points = [0, 0, 0.5, 0, 76, 0, 0.5, 0, 255, 0.6, 0.5, 0]
view.ResetCamera()
view.CameraPosition = [600, 500, 700]
view.ResetCamera()
Render(view)
