#!/usr/bin/env python3
"""Reads pdamp's ParaView output with an independent reader (meshio) and prints what it found, one fact per line,
for the C++ tests to compare with what was written. Floats are printed with repr, which round-trips exactly.

  check_vtu.py FILE.vtu   ->  points N / point x y z / cells TYPE COUNT / connectivity TYPE i... /
                              point_data NAME NCOMP v... / cell_data NAME NCOMP v...
  check_vtu.py FILE.pvd   ->  dataset TIMESTEP PART FILE N_POINTS, one per data set, each file read with meshio
"""
import os
import sys
import xml.etree.ElementTree as ElementTree

import meshio
import numpy


def values(array):
    return " ".join(repr(float(v)) for v in numpy.asarray(array, dtype=float).ravel())


def components(array):
    shape = numpy.asarray(array).shape
    return 1 if len(shape) == 1 else int(numpy.prod(shape[1:]))


def dump_vtu(path):
    mesh = meshio.read(path)
    print("points", len(mesh.points))
    for x in mesh.points:
        print("point", values(x))
    for block in mesh.cells:
        print("cells", block.type, len(block.data))
        print("connectivity", block.type, " ".join(str(int(i)) for i in block.data.ravel()))
    for name, array in mesh.point_data.items():
        print("point_data", name, components(array), values(array))
    for name, blocks in mesh.cell_data.items():
        joined = numpy.concatenate([numpy.asarray(b) for b in blocks])
        print("cell_data", name, components(joined), values(joined))


def dump_pvd(path):
    root = ElementTree.parse(path).getroot()
    if root.get("type") != "Collection":
        sys.exit(f"{path}: VTKFile type {root.get('type')!r}, expected 'Collection'")
    folder = os.path.dirname(path)
    for dataset in root.iter("DataSet"):
        file = dataset.get("file")
        mesh = meshio.read(os.path.join(folder, file))
        print("dataset", repr(float(dataset.get("timestep"))), dataset.get("part"), file, len(mesh.points))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_vtu.py FILE.vtu|FILE.pvd")
    (dump_pvd if sys.argv[1].endswith(".pvd") else dump_vtu)(sys.argv[1])
