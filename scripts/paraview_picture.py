"""Renders the last step of a slurry run with ParaView, as a user would see it on opening
slurry.xmf: ParaView's default camera (looking down -z), which shows the x-y plane face-on.
  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch scripts/paraview_picture.py results/advect docs/paraview_advect.png [ARRAY]
ARRAY is a cell array's name as ParaView shows it ("c [1]"); the first one by default.
"""
import os
import sys

from paraview import simple as pv

out_dir, png = sys.argv[1], sys.argv[2]
reader = pv.XDMFReader(FileNames=[os.path.join(out_dir, "slurry.xmf")])
reader.UpdatePipelineInformation()
t = reader.TimestepValues[-1]
reader.UpdatePipeline(t)
array = sys.argv[3] if len(sys.argv) > 3 else reader.CellData.keys()[0]

view = pv.CreateView("RenderView")
view.ViewSize = [640, 560]
view.ViewTime = t
view.OrientationAxesVisibility = 1
view.Background = [1.0, 1.0, 1.0]
view.UseColorPaletteForBackground = 0
shown = pv.Show(reader, view)
shown.SetRepresentationType("Surface")  # ParaView shows a one-layer 3-D image as Outline by default
pv.ColorBy(shown, ("CELLS", array))
shown.RescaleTransferFunctionToDataRange(False, True)
bar = pv.GetScalarBar(pv.GetColorTransferFunction(array), view)
bar.Title = array
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
bar.Visibility = 1
label = pv.Text(Text=f"{os.path.basename(os.path.normpath(out_dir))}: {array} at t = {t:g} s")
label_shown = pv.Show(label, view)
label_shown.Color = [0.0, 0.0, 0.0]
label_shown.WindowLocation = "Upper Center"
label_shown.FontSize = 14
pv.Render(view)
view.ResetCamera(False)  # ParaView's default direction, -z: face-on to x-y
pv.Render(view)
pv.SaveScreenshot(png, view, ImageResolution=view.ViewSize, CompressionLevel="9")
print(f"slurry: {png}: {array} at t = {t:g} s, {view.ViewSize[0]} x {view.ViewSize[1]} px")
