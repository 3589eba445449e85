#!/usr/bin/env python3
"""`mpirun -np N pdamp run` of a powder case against the same case on one process (docs/scaling.md).

Usage: cli_on_ranks.py PDAMP MPIEXEC N SOURCE_DIR SCRATCH
The decomposed run must write the same folder (every file, one row per series interval, one snapshot per
interval as a .pvtu of one piece per rank, the pieces together holding every particle once) and agree with the serial run: every column of energy.csv and walls.csv
within 1e-9 of its scale (the closure's: the largest term's), the summary's counts equal. A damper case and --resume on N ranks are refused
with a message naming the limitation, a non-zero exit and no summary.json. Exits non-zero on any failure.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
from xml.etree import ElementTree

import meshio

pdamp, mpiexec, n_ranks, source, scratch = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5]
mpirun = [mpiexec, "-np", n_ranks, "--oversubscribe", "--allow-run-as-root"]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
case = os.path.join(scratch, "settle.yaml")
with open(os.path.join(source, "examples", "demo_dem.yaml")) as f:
    text = f.read().replace("duration: 0.15 ", "duration: 0.03 ").replace("count: 1000", "count: 600")
with open(case, "w") as f:
    f.write(text)

serial, ranks = os.path.join(scratch, "serial"), os.path.join(scratch, "ranks")
env = dict(os.environ, OMP_NUM_THREADS="1")
subprocess.run([pdamp, "run", case, "--out", serial, "--quiet", "--no-plot"], check=True, env=env)
subprocess.run(mpirun + [pdamp, "run", case, "--out", ranks, "--quiet", "--no-plot"], check=True, env=env)

# The same files, except that each snapshot is a .pvtu of one piece per rank.
snapshots = sorted(x[:-4] for x in os.listdir(serial) if x.endswith(".vtu"))
expected = sorted([x for x in os.listdir(serial) if not x.endswith(".vtu")] + [s + ".pvtu" for s in snapshots] +
                  [f"{s}_r{r}.vtu" for s in snapshots for r in range(int(n_ranks))])
check(sorted(os.listdir(ranks)) == expected, f"files: {sorted(os.listdir(ranks))} against {expected}")
a = json.load(open(os.path.join(serial, "summary.json")))
b = json.load(open(os.path.join(ranks, "summary.json")))
check(b["status"] == "ok" and b["ranks"] == int(n_ranks), f"summary: status {b['status']}, ranks {b.get('ranks')}")
for key in ("n_particles", "n_steps", "n_walls"):
    check(a[key] == b[key], f"summary {key}: {a[key]} against {b[key]}")


def table(folder, name):
    with open(os.path.join(folder, name)) as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in row] for row in rows[1:]]


for name in ("energy.csv", "walls.csv", "trajectories.csv"):
    head_a, rows_a = table(serial, name)
    head_b, rows_b = table(ranks, name)
    check(head_a == head_b and len(rows_a) == len(rows_b), f"{name}: columns or row count differ")
    largest = max(abs(x) for r in rows_a for x in r[1:])
    for c, column in enumerate(head_a):
        # The closure is a difference of the ledger's terms: its scale is theirs.
        scale = largest if column == "closure" else max(max(abs(r[c]) for r in rows_a), 1e-30)
        worst = max(abs(ra[c] - rb[c]) for ra, rb in zip(rows_a, rows_b))
        check(worst <= 1e-9 * scale, f"{name} {column}: differs by {worst:.3e} (scale {scale:.3e})")

check(len(snapshots) >= 3, f"{len(snapshots)} snapshots")
for name in snapshots:
    mesh_a = meshio.read(os.path.join(serial, name + ".vtu"))
    collection = ElementTree.parse(os.path.join(ranks, name + ".pvtu")).getroot()
    pieces = [p.get("Source") for p in collection.iter("Piece")]
    check(pieces == [f"{name}_r{r}.vtu" for r in range(int(n_ranks))], f"{name}.pvtu lists {pieces}")
    arrays = [a.get("Name") for a in collection.find("PUnstructuredGrid/PPointData")]
    check(arrays == list(mesh_a.point_data.keys()), f"{name}.pvtu names {arrays}, the pieces hold "
          f"{list(mesh_a.point_data.keys())}")
    ids, counts = [], 0
    for piece in pieces:
        mesh_b = meshio.read(os.path.join(ranks, piece))
        ids += mesh_b.point_data["id"].tolist()
        counts += int(sum(mesh_b.point_data["contact_count"]))
    check(sorted(ids) == sorted(mesh_a.point_data["id"].tolist()), f"{name}: the pieces hold other particles")
    check(counts == int(sum(mesh_a.point_data["contact_count"])),
          f"{name}: contact counts {counts} against {int(sum(mesh_a.point_data['contact_count']))}")

# What is not there yet is refused, naming it, with no summary claiming a run.
refused = os.path.join(scratch, "refused")
damper = subprocess.run(mpirun + [pdamp, "run", os.path.join(source, "examples", "demo_damper.yaml"), "--out",
                                  refused, "--quiet", "--no-plot"], capture_output=True, text=True, env=env)
check(damper.returncode != 0 and "only powder cases (kind: dem) run on several ranks" in damper.stderr,
      f"damper on {n_ranks} ranks: exit {damper.returncode}, {damper.stderr.strip()[:300]}")
check(not os.path.exists(os.path.join(refused, "summary.json")), "damper refused but a summary.json was written")
resume = subprocess.run(mpirun + [pdamp, "run", "--resume", ranks, "--quiet"], capture_output=True, text=True,
                        env=env)
check(resume.returncode != 0 and "writes no checkpoints yet" in resume.stderr,
      f"--resume on {n_ranks} ranks: exit {resume.returncode}, {resume.stderr.strip()[:300]}")

for f in failures:
    print("FAILED:", f)
print(f"{n_ranks} ranks against one process: {'ok' if not failures else f'{len(failures)} failures'}")
sys.exit(1 if failures else 0)
