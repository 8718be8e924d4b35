"""Draws the damage of a 3D run's snapshot in the reference slice through the axis (the lattice
layer nearest z = 0), to a PNG, from `particles.pvd` (VTK's Python module and matplotlib).

    python examples/damage_slice.py OUT_DIR [--time T] [--png FILE]

Each particle of the layer is a square of one spacing at its reference position, coloured by
its damage (the largest damage of its cell's faces). `--time` (s) picks the snapshot nearest it
(the last by default). For a finished run, `tlsph plot` draws the same map from `final.csv`
(`damage_map.png`); this reads a snapshot, so it also serves a run that was stopped.
"""

import argparse
import os
import xml.etree.ElementTree as ElementTree

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def snapshot(out, time):
    """The path of the snapshot of `particles.pvd` nearest `time` (the last if None), its time."""
    sets = [
        (float(d.get("timestep")), os.path.join(out, d.get("file")))
        for d in ElementTree.parse(os.path.join(out, "particles.pvd")).getroot().iter("DataSet")
    ]
    if time is None:
        return sets[-1][1], sets[-1][0]
    t, path = min(sets, key=lambda s: abs(s[0] - time))
    return path, t


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="a 3D run's output directory (holding particles.pvd)")
    parser.add_argument("--time", type=float, default=None, help="the time to show (s)")
    parser.add_argument("--png", default=None, help="the picture (default OUT/damage_slice.png)")
    args = parser.parse_args()
    path, t = snapshot(args.out, args.time)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput().GetPointData()
    x0 = vtk_to_numpy(data.GetArray("reference_position"))
    damage = vtk_to_numpy(data.GetArray("damage"))
    z = np.abs(x0[:, 2])
    layer = z <= z.min() * (1 + 1e-9) + 1e-12
    dx = 2.0 * z.min() if z.min() > 0 else np.diff(np.unique(x0[:, 0]))[0]
    x, y, d = x0[layer, 0], x0[layer, 1], damage[layer]
    fig, ax = plt.subplots(figsize=(10, 6.5))
    order = np.argsort(d)
    sc = ax.scatter(x[order] * 1e3, y[order] * 1e3, c=d[order], s=2.0, marker="s", cmap="inferno_r",
                    vmin=0.0, vmax=1.0, linewidths=0)
    fig.colorbar(sc, ax=ax, label="damage")
    ax.set_aspect("equal")
    ax.set_xlabel("X (mm, reference)")
    ax.set_ylabel("Y (mm, reference)")
    ax.set_title(f"damage in the slice Z = {z.min() * 1e3:.3f} mm at t = {t * 1e6:.2f} us "
                 f"({layer.sum()} particles, dx = {dx * 1e6:.0f} um)")
    png = args.png or os.path.join(args.out, "damage_slice.png")
    fig.savefig(png, dpi=130, bbox_inches="tight")
    print(f"{png}: {layer.sum()} particles at t = {t:.4g} s")


if __name__ == "__main__":
    main()
