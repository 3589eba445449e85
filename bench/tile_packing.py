#!/usr/bin/env python3
"""Scale a packing CSV (id,x,y,z,r, relative to its box's lower corner; a pdamp packing file's '#' header is
skipped) by 1/n and tile it n x n x n times into the same box: a packing of n^3 as many particles of an n times
smaller powder, at the same packing density. The tiles meet at plane interfaces, which are looser than the bulk
(like a wall layer), so such a packing stands in for a prepared one only where the cost per step and the memory
matter, not its physics (bench/scaling.sh, docs/performance.md "Scaling tables").
  bench/tile_packing.py IN.csv OUT.csv --n 2 --box 0.018 0.018 0.110"""
import argparse
import csv

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("inp")
parser.add_argument("out")
parser.add_argument("--n", type=int, default=2)
parser.add_argument("--box", type=float, nargs=3, default=[0.018, 0.018, 0.110])
args = parser.parse_args()
with open(args.inp) as f:
    rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
n = args.n
with open(args.out, "w") as f:
    f.write("id,x,y,z,r\n")
    next_id = 0
    for i in range(n):
        for j in range(n):
            for k in range(n):
                shift = (i * args.box[0] / n, j * args.box[1] / n, k * args.box[2] / n)
                for row in rows:
                    x = float(row["x"]) / n + shift[0]
                    y = float(row["y"]) / n + shift[1]
                    z = float(row["z"]) / n + shift[2]
                    f.write(f"{next_id},{x!r},{y!r},{z!r},{float(row['r']) / n!r}\n")
                    next_id += 1
print(f"{args.out}: {next_id} particles")
