"""Render one field of a dolfinx XDMF file at its last time step to a PNG, with ParaView.

    xvfb-run -a -s '-screen 0 1024x768x24' pvbatch scripts/paraview_render.py \
        results/plane_strain/eps_s.xdmf out.png [--array eps_s] [--time T]

Default: the accumulated plastic shear strain ``eps_s`` (dimensionless). Debian's ParaView has
no offscreen rendering, hence xvfb-run. Also imported by scripts/paraview_state.py (GUI).

Traps of dolfinx files in ParaView 5.11, handled here:
- the reader needs an absolute path (a bare name is mangled into 'x.xdmfx.h5');
- the XDMF 2 reader ("XDMF Reader" in the GUI) segfaults on dolfinx 0.9 files, which declare
  the XInclude namespace as https://www.w3.org/2001/XInclude; the XDMF 3 temporal reader
  (Xdmf3ReaderT, "Xdmf3 Reader (T)") reads 0.5 and 0.9 files alike;
- a file holding several functions comes as co-planar blocks; colouring the whole reader
  draws the first block on top (a uniform picture), so the block holding the wanted array
  is extracted first.
"""
import argparse
import os
import sys

from paraview import servermanager
from paraview import simple as pv

DEFAULT_ARRAY = "eps_s"
DEFAULT_CMAP = "Viridis (matplotlib)"


class RenderError(Exception):
    """A file or array that cannot be shown; the message says which."""


def open_field(path, array):
    """The block of a dolfinx XDMF file that holds `array`, as a ParaView source.

    Returns (source, association, times) with association "CELLS" (e.g. DG0) or "POINTS" (P1).
    """
    path = os.path.abspath(path)
    if not os.path.isfile(path):
        raise RenderError(f"no such file: {path}")
    reader = pv.Xdmf3ReaderT(FileName=[path])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) or [0.0]
    reader.UpdatePipeline(times[-1])
    found = list(_blocks_with(servermanager.Fetch(reader), array))
    if not found:
        names = sorted(set(reader.CellData.keys()) | set(reader.PointData.keys()))
        raise RenderError(f"no array {array!r} in {path}; arrays: {names}")
    block, association = found[0]
    source = reader if block is None else pv.ExtractBlock(Input=reader,
                                                          Selectors=[f"/Root/{block}"])
    source.UpdatePipeline(times[-1])
    return source, association, times


def field_names(path):
    """Names of the arrays (dolfinx functions) in an XDMF file."""
    reader = pv.Xdmf3ReaderT(FileName=[os.path.abspath(path)])
    reader.UpdatePipelineInformation()  # fills the array selection lists, reads no data
    names = sorted(set(reader.CellArrays) | set(reader.PointArrays))
    pv.Delete(reader)
    return names


def _blocks_with(data, array):
    """(selector name or None, "CELLS"/"POINTS") of each block of `data` that carries `array`."""
    if data.IsA("vtkMultiBlockDataSet"):
        blocks = []
        for i in range(data.GetNumberOfBlocks()):
            meta = data.GetMetaData(i) if data.HasMetaData(i) else None
            name = meta.Get(data.NAME()) if meta and meta.Has(data.NAME()) else f"Block{i}"
            blocks.append((name, data.GetBlock(i)))
    else:
        blocks = [(None, data)]
    for name, block in blocks:
        if block is None:
            continue
        if block.GetCellData().HasArray(array):
            yield name, "CELLS"
        elif block.GetPointData().HasArray(array):
            yield name, "POINTS"


def show_field(source, array, association, view, cmap=DEFAULT_CMAP):
    """Colour `array` (magnitude if a vector) over the data range at the view time."""
    display = pv.Show(source, view)
    display.Representation = "Surface"
    pv.ColorBy(display, (association, array))
    display.RescaleTransferFunctionToDataRange(False, True)
    lut = pv.GetColorTransferFunction(array)
    lut.ApplyPreset(cmap, True)
    display.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = array
    bar.ComponentTitle = ""
    view.InteractionMode = "2D"
    view.OrientationAxesVisibility = 0
    pv.ResetCamera(view)
    return display


def data_range(source, array, association):
    info = source.CellData if association == "CELLS" else source.PointData
    return info[array].GetRange(-1)


def distinct_colours(png):
    """How many different RGB colours the saved picture has (a uniform one has 1 or 2)."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy as np

    r = vtkPNGReader()
    r.SetFileName(png)
    r.Update()
    pixels = vtk_to_numpy(r.GetOutput().GetPointData().GetScalars())[:, :3]
    return len(np.unique(pixels, axis=0))


def render(xdmf, png, array=DEFAULT_ARRAY, time=None, size=(1000, 1200), cmap=DEFAULT_CMAP):
    source, association, times = open_field(xdmf, array)
    t = times[-1] if time is None else time
    source.UpdatePipeline(t)
    view = pv.CreateRenderView()
    view.ViewSize = list(size)
    view.ViewTime = t
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    display = show_field(source, array, association, view, cmap)
    bar = pv.GetScalarBar(display.LookupTable, view)
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]  # dark on the white background
    bar.TitleFontSize = bar.LabelFontSize = 16
    bar.ScalarBarLength = 0.5
    bar.WindowLocation = "Any Location"
    bar.Position = [0.78, 0.25]
    label = pv.Text(Text=f"{array} at t = {t:g}")  # pseudo-time or s, as the scene says
    text = pv.Show(label, view)
    text.Color = [0.0, 0.0, 0.0]
    text.WindowLocation = "Upper Center"
    pv.Render(view)
    pv.SaveScreenshot(os.path.abspath(png), view, ImageResolution=list(size))
    lo, hi = data_range(source, array, association)
    return dict(time=t, steps=len(times), range=(lo, hi), association=association)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("xdmf", help="dolfinx XDMF file")
    p.add_argument("png", help="picture to write")
    p.add_argument("--array", default=DEFAULT_ARRAY,
                   help=f"array to colour by (default {DEFAULT_ARRAY}: accumulated plastic shear "
                        "strain)")
    p.add_argument("--time", type=float, help="time step to show (default: the last)")
    p.add_argument("--size", type=int, nargs=2, default=[1000, 1200], metavar=("W", "H"),
                   help="picture size in pixels")
    p.add_argument("--cmap", default=DEFAULT_CMAP, help="ParaView colour-map preset")
    args = p.parse_args(argv)
    try:
        info = render(args.xdmf, args.png, args.array, args.time, args.size, args.cmap)
    except RenderError as exc:
        raise SystemExit(f"paraview_render: {exc}")
    colours = distinct_colours(args.png)
    print(f"paraview_render: {args.array} ({info['association'].lower()}) at t = {info['time']:g} "
          f"({info['steps']} steps in file), range [{info['range'][0]:.4g}, "
          f"{info['range'][1]:.4g}], {colours} colours -> {os.path.abspath(args.png)}")
    if colours < 16:  # the grey-block trap, or an empty scene
        raise SystemExit("paraview_render: the picture is (nearly) uniform")


if __name__ == "__main__":
    main(sys.argv[1:])
