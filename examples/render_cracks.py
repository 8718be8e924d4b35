"""Renders the crack surface of a run's `cracks.pvd` (the open and cut cell faces) as ParaView
would show it, to a PNG, with VTK's Python module (`pip install vtk`).

    python examples/render_cracks.py OUT_DIR [--time T] [--mirror y z] [--png FILE]

The faces of the last dataset of the series (or of the one nearest `--time`, in s) are drawn
coloured by the time they were cut (faces still open but not cut are grey). `--mirror` reflects
the surface in the symmetry planes through the axis (`y`, `z` or both) so that a quarter disc is
shown whole. The camera looks at the crack from ahead of the impact, tilted so that the surface's
relief shows.
"""

import argparse
import os
import xml.etree.ElementTree as ElementTree

import vtk


def dataset(out, time):
    """The path of the dataset of `cracks.pvd` nearest `time` (the last if None), and its time."""
    pvd = os.path.join(out, "cracks.pvd")
    sets = [
        (float(d.get("timestep")), os.path.join(out, d.get("file")))
        for d in ElementTree.parse(pvd).getroot().iter("DataSet")
    ]
    if not sets:
        raise SystemExit(f"{pvd} lists no datasets")
    if time is None:
        return sets[-1][1], sets[-1][0]
    t, path = min(sets, key=lambda s: abs(s[0] - time))
    return path, t


def mirrored(source, axes):
    """The surface reflected in the planes normal to `axes` through the origin, with the original."""
    plane = {"x": vtk.vtkReflectionFilter.USE_X_MIN, "y": vtk.vtkReflectionFilter.USE_Y_MIN,
             "z": vtk.vtkReflectionFilter.USE_Z_MIN}
    for axis in axes:
        reflect = vtk.vtkReflectionFilter()
        reflect.SetInputConnection(source.GetOutputPort())
        reflect.SetPlane(plane[axis])
        reflect.SetCenter(0.0)
        reflect.CopyInputOn()
        source = reflect
    return source


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="a run's output directory (holding cracks.pvd)")
    parser.add_argument("--time", type=float, default=None, help="the time to show (s)")
    parser.add_argument("--mirror", nargs="*", default=[], choices=["x", "y", "z"])
    parser.add_argument("--png", default=None, help="the picture (default OUT/cracks.png)")
    parser.add_argument("--size", type=int, nargs=2, default=[1400, 1000])
    args = parser.parse_args()

    path, t = dataset(args.out, args.time)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid.GetNumberOfCells() == 0:
        raise SystemExit(f"{path}: no open or cut faces at t = {t:.3g} s")
    cut_time = grid.GetCellData().GetArray("cut_time")
    # Cut times in us; faces open but not cut are NaN there and drawn in the NaN colour.
    us = vtk.vtkDoubleArray()
    us.SetName("cut_time_us")
    for k in range(cut_time.GetNumberOfTuples()):
        us.InsertNextValue(cut_time.GetValue(k) * 1e6)
    grid.GetCellData().AddArray(us)
    source = vtk.vtkPassThrough()
    source.SetInputData(grid)
    source = mirrored(source, args.mirror)
    surface = vtk.vtkDataSetSurfaceFilter()
    surface.SetInputConnection(source.GetOutputPort())
    surface.Update()
    finite = [v for v in (us.GetValue(k) for k in range(us.GetNumberOfTuples())) if v == v]
    lo, hi = (min(finite), max(finite)) if finite else (0.0, 1.0)

    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.667, 0.0)
    lut.SetTableRange(lo, hi)
    lut.SetNanColor(0.75, 0.75, 0.75, 1.0)
    lut.Build()
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(surface.GetOutputPort())
    mapper.SetScalarModeToUseCellFieldData()
    mapper.SelectColorArray("cut_time_us")
    mapper.SetLookupTable(lut)
    mapper.SetScalarRange(lo, hi)
    mapper.SetUseLookupTableScalarRange(True)
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)

    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("cut at (us)")
    bar.SetNumberOfLabels(5)
    bar.SetMaximumWidthInPixels(110)
    bar.SetMaximumHeightInPixels(args.size[1] // 2)
    bar.UnconstrainedFontSizeOn()
    bar.GetTitleTextProperty().SetFontSize(20)
    bar.GetLabelTextProperty().SetFontSize(18)
    bar.GetTitleTextProperty().ItalicOff()
    bar.GetLabelTextProperty().ItalicOff()
    bar.GetTitleTextProperty().SetColor(0, 0, 0)
    bar.GetLabelTextProperty().SetColor(0, 0, 0)
    title = vtk.vtkTextActor()
    title.SetInput(f"open and cut faces at t = {t * 1e6:.2f} us ({grid.GetNumberOfCells()} faces"
                   f"{', mirrored in ' + ' and '.join(args.mirror) if args.mirror else ''})")
    title.GetTextProperty().SetColor(0, 0, 0)
    title.GetTextProperty().SetFontSize(22)
    title.SetDisplayPosition(20, args.size[1] - 40)
    axes = vtk.vtkCubeAxesActor()
    axes.SetBounds(surface.GetOutput().GetBounds())
    axes.SetXTitle("X (m)")
    axes.SetYTitle("Y (m)")
    axes.SetZTitle("Z (m)")
    for k in range(3):
        axes.GetTitleTextProperty(k).SetColor(0, 0, 0)
        axes.GetLabelTextProperty(k).SetColor(0, 0, 0)
    axes.GetXAxesLinesProperty().SetColor(0, 0, 0)
    axes.GetYAxesLinesProperty().SetColor(0, 0, 0)
    axes.GetZAxesLinesProperty().SetColor(0, 0, 0)

    renderer = vtk.vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    renderer.AddActor(actor)
    renderer.AddActor(axes)
    renderer.AddViewProp(bar)
    renderer.AddViewProp(title)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.AddRenderer(renderer)
    window.SetSize(*args.size)
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(*surface.GetOutput().GetCenter())
    bounds = surface.GetOutput().GetBounds()
    extent = max(bounds[3] - bounds[2], bounds[5] - bounds[4], bounds[1] - bounds[0])
    centre = surface.GetOutput().GetCenter()
    camera.SetPosition(centre[0] + 1.6 * extent, centre[1] - 0.9 * extent, centre[2] + 0.8 * extent)
    camera.SetViewUp(0, 0, 1)
    renderer.ResetCamera()
    camera.Zoom(1.1)
    axes.SetCamera(camera)
    window.Render()
    image = vtk.vtkWindowToImageFilter()
    image.SetInput(window)
    image.Update()
    writer = vtk.vtkPNGWriter()
    png = args.png or os.path.join(args.out, "cracks.png")
    writer.SetFileName(png)
    writer.SetInputConnection(image.GetOutputPort())
    writer.Write()
    print(f"{png}: {grid.GetNumberOfCells()} faces at t = {t:.4g} s")


if __name__ == "__main__":
    main()
