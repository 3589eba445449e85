#!/usr/bin/env python3
"""How the powder column of a damper run moves: for every particle snapshot of damper.pvd, the powder's top and
bottom surfaces along z (the mean, over square columns of width 2 r_max, of the highest particle top and of the
lowest particle bottom, as pdamp prepare measures a bed's surface) and, given the cavity's z range, the gaps
between the powder and the cavity's lid and floor. A gas-filled packing (pdamp prepare, method: fill) settles under
gravity during the run, and the gap under the lid shows how far.

  powder_column.py RUN_DIR [--cavity ZMIN ZMAX] [--csv OUT.csv]

Prints one line per snapshot: t [s], bottom [m], top [m] (and gap_floor, gap_lid [m] with --cavity).
Needs python3-meshio and python3-numpy (Debian).
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ElementTree

import meshio
import numpy as np


def column_surfaces(points, radius):
    """Mean over columns of the highest top and the lowest bottom of the particles whose centres lie in them."""
    cell = 2.0 * radius.max()
    lo = points[:, :2].min(axis=0)
    index = np.floor((points[:, :2] - lo) / cell).astype(int)
    keys = index[:, 0] * (index[:, 1].max() + 1) + index[:, 1]
    tops, bottoms = {}, {}
    for k, z, r in zip(keys, points[:, 2], radius):
        tops[k] = max(tops.get(k, -np.inf), z + r)
        bottoms[k] = min(bottoms.get(k, np.inf), z - r)
    return float(np.mean(list(bottoms.values()))), float(np.mean(list(tops.values())))


def particle_snapshots(run_dir):
    tree = ElementTree.parse(os.path.join(run_dir, "damper.pvd"))
    for data in tree.getroot().iter("DataSet"):
        if data.get("part") == "0":
            yield float(data.get("timestep")), os.path.join(run_dir, data.get("file"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir")
    parser.add_argument("--cavity", nargs=2, type=float, metavar=("ZMIN", "ZMAX"))
    parser.add_argument("--csv")
    args = parser.parse_args()
    rows = []
    for t, path in particle_snapshots(args.run_dir):
        mesh = meshio.read(path)
        radius = np.asarray(mesh.point_data["radius"]).reshape(-1)
        bottom, top = column_surfaces(np.asarray(mesh.points), radius)
        row = [t, bottom, top]
        if args.cavity:
            row += [bottom - args.cavity[0], args.cavity[1] - top]
        rows.append(row)
    if not rows:
        sys.exit(f"powder_column.py: no particle snapshots in {args.run_dir}/damper.pvd")
    header = "t,bottom,top" + (",gap_floor,gap_lid" if args.cavity else "")
    lines = [header] + [",".join(f"{v:.6g}" for v in row) for row in rows]
    print("\n".join(lines))
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
