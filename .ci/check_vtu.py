#!/usr/bin/env python3
"""Check the ParaView output of a tlsph run with meshio.

Usage: check_vtu.py OUT_DIR

Reads OUT_DIR/particles.pvd, loads every VTU it lists with meshio.read and
checks that every snapshot has the same, non-zero number of points, one
vertex cell per point, and the point fields a tlsph run writes, each with one
entry per point. Prints one summary line on success; exits non-zero with a
message naming the problem otherwise.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

try:
    import meshio
    import numpy as np
except ImportError as e:
    print(f"vtu check FAILED: {e} (pip install meshio)", file=sys.stderr)
    sys.exit(1)

# name -> accepted per-point shapes (after the leading point axis)
REQUIRED = {
    "velocity": [(3,)],
    "stress": [(9,), (3, 3)],
    "pressure": [(), (1,)],
    "density": [(), (1,)],
    "plastic_strain": [(), (1,)],
    "damage": [(), (1,)],
    "body": [(), (1,)],
}


class CheckError(Exception):
    """A problem with the output, reported as one line."""


def snapshot_files(out_dir):
    """The VTU files listed in OUT_DIR/particles.pvd, in order."""
    pvd = out_dir / "particles.pvd"
    if not pvd.is_file():
        raise CheckError(f"{pvd} does not exist")
    try:
        root = ET.parse(pvd).getroot()
    except ET.ParseError as e:
        raise CheckError(f"{pvd} is not valid XML: {e}")
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise CheckError(f'{pvd}: expected <VTKFile type="Collection">')
    files = []
    for ds in root.iter("DataSet"):
        name = ds.get("file")
        if not name:
            raise CheckError(f"{pvd}: DataSet without a file attribute")
        try:
            float(ds.get("timestep", ""))
        except ValueError:
            raise CheckError(f"{pvd}: {name} has a bad timestep {ds.get('timestep')!r}")
        files.append(pvd.parent / name)
    if not files:
        raise CheckError(f"{pvd} lists no snapshots")
    return files


def check_snapshot(path):
    """Reads one VTU with meshio, checks it and returns the mesh."""
    if not path.is_file():
        raise CheckError(f"{path} is listed in particles.pvd but does not exist")
    try:
        mesh = meshio.read(str(path), file_format="vtu")
    except Exception as e:  # meshio raises many kinds of errors
        raise CheckError(f"meshio could not read {path}: {type(e).__name__}: {e}")
    n = len(mesh.points)
    if n == 0:
        raise CheckError(f"{path} has no points")
    kinds = {block.type for block in mesh.cells}
    if kinds != {"vertex"}:
        raise CheckError(f"{path}: expected only vertex cells, found {sorted(kinds)}")
    conn = np.sort(np.concatenate([block.data.ravel() for block in mesh.cells]))
    if not np.array_equal(conn, np.arange(n)):
        raise CheckError(f"{path}: vertex cells do not reference each point exactly once")
    for name, shapes in REQUIRED.items():
        if name not in mesh.point_data:
            raise CheckError(f"{path} lacks point field '{name}'")
        arr = mesh.point_data[name]
        if arr.shape[0] != n or tuple(arr.shape[1:]) not in shapes:
            want = " or ".join(str((n,) + s) for s in shapes)
            raise CheckError(f"{path}: field '{name}' has shape {arr.shape}, expected {want}")
    return mesh


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        files = snapshot_files(Path(sys.argv[1]))
        n_points = None
        fields = set()
        for path in files:
            mesh = check_snapshot(path)
            n = len(mesh.points)
            if n_points is None:
                n_points = n
                fields = set(mesh.point_data)
            elif n != n_points:
                raise CheckError(f"{path} has {n} points, the first snapshot has {n_points}")
    except CheckError as e:
        print(f"vtu check FAILED: {e}", file=sys.stderr)
        return 1
    print(
        f"vtu check: {len(files)} snapshots, {n_points} points, "
        f"fields: {', '.join(sorted(fields))}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
