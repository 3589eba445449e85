#!/usr/bin/env python3
"""`mpirun -np N pdamp run` of a powder case and of a damper case against the same cases on one process
(docs/scaling.md).

Usage: cli_on_ranks.py PDAMP MPIEXEC N SOURCE_DIR SCRATCH
The decomposed run must write the same folder (every file, one row per series interval, one snapshot per
interval as a .pvtu of one piece per rank, the pieces together holding every particle once) and agree with the serial run: every column of energy.csv and walls.csv
within 1e-9 of its scale (the closure's: the largest term's), the summary's counts equal. The damper likewise:
monitor.csv, coupling.csv and energy.csv within 1e-9 of their scales, the same damping ratios, the mesh
snapshots and the particles' pieces in damper.pvd. A structure case and --resume on N ranks are refused with a
message naming the limitation, a non-zero exit and no summary.json, as is `pdamp study` (prepare_on_ranks.py
tests `pdamp prepare` on ranks). Both cases stopped after a step and resumed
from their per-rank checkpoints give the uninterrupted run's files byte for byte; a resume on another number
of ranks is refused. Exits non-zero on any failure.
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


def compare_tables(folder_a, folder_b, name, whole_scale=lambda column: "closure" in column):
    """Every column of two CSV series within 1e-9 of its scale: its largest value, or for the columns
    whole_scale picks (a closure, a difference of the ledger's terms) the table's largest value."""
    head_a, rows_a = table(folder_a, name)
    head_b, rows_b = table(folder_b, name)
    check(head_a == head_b and len(rows_a) == len(rows_b), f"{folder_b}/{name}: columns or row count differ")
    largest = max(abs(x) for r in rows_a for x in r[1:])
    for c, column in enumerate(head_a):
        scale = largest if whole_scale(column) else max(max(abs(r[c]) for r in rows_a), 1e-30)
        worst = max(abs(ra[c] - rb[c]) for ra, rb in zip(rows_a, rows_b))
        check(worst <= 1e-9 * scale, f"{folder_b}/{name} {column}: differs by {worst:.3e} (scale {scale:.3e})")


for name in ("energy.csv", "walls.csv", "trajectories.csv"):
    compare_tables(serial, ranks, name)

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

# The coupled damper: a small filled beam (256 particles of 1 mm on a grid, 400 steps), bent and released.
damper_case = os.path.join(scratch, "damper.yaml")
with open(damper_case, "w") as f:
    f.write("""kind: damper
time: {dt: 2.5e-6, duration: 1.0e-3}
mesh:
  box:
    size: [0.006, 0.006, 0.020]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.002], size: [0.004, 0.004, 0.016]}
loads:
  - face_set: load
    pressure: 2.0e5
    curve: [[0, 0], [2.0e-4, 1], [2.5e-4, 1], [2.5e-4, 0]]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
packing:
  generate:
    distribution: {d50: 1.0e-3}
    arrangement: grid
    region: {min: [0.001, 0.001, 0.002], max: [0.005, 0.005, 0.018]}
analysis: {from: 2.5e-4, stop_when_decayed: true}
output: {snapshot_interval: 2.5e-4, series_interval: 2.5e-5}
""")
# stop_when_decayed: this decay stays above the noise floor, so the run goes its whole 400 steps; on the ranks
# the check is collective every period, which must neither hang nor end the ranks at different steps.
serial_d, ranks_d = os.path.join(scratch, "damper_serial"), os.path.join(scratch, "damper_ranks")
subprocess.run([pdamp, "run", damper_case, "--out", serial_d, "--quiet", "--no-plot"], check=True, env=env)
subprocess.run(mpirun + [pdamp, "run", damper_case, "--out", ranks_d, "--quiet", "--no-plot"], check=True, env=env)
particle_shots = sorted(x[:-4] for x in os.listdir(serial_d) if x.startswith("particles_") and x.endswith(".vtu"))
expected = sorted([x for x in os.listdir(serial_d) if not x.startswith("particles_")] +
                  [s + ".pvtu" for s in particle_shots] +
                  [f"{s}_r{r}.vtu" for s in particle_shots for r in range(int(n_ranks))])
check(sorted(os.listdir(ranks_d)) == expected, f"damper files: {sorted(os.listdir(ranks_d))} against {expected}")
a = json.load(open(os.path.join(serial_d, "summary.json")))
b = json.load(open(os.path.join(ranks_d, "summary.json")))
check(b["status"] == "ok" and b["ranks"] == int(n_ranks), f"damper summary: {b['status']}, {b.get('ranks')}")
for key in ("n_particles", "n_steps", "n_free_dofs", "coupling_iterations_max"):
    check(a[key] == b[key], f"damper summary {key}: {a[key]} against {b[key]}")
for key in ("zeta_1", "zeta_2", "frequency_hz", "tip_release_m", "coupling_iterations_mean"):
    check(abs(a[key] - b[key]) <= 1e-9 * abs(a[key]), f"damper summary {key}: {a[key]} against {b[key]}")
r = b.get("interface_reduction", {})
check(r.get("reductions", 0) >= b["n_steps"] and 0 < r.get("bytes_sent", 0) <= r.get("bytes_dense", 0),
      f"damper summary interface_reduction: {r}")
# A displacement component's scale is the displacement's (uy and uz of the monitor are rounding beside ux).
compare_tables(serial_d, ranks_d, "monitor.csv", lambda column: True)
for name in ("coupling.csv", "energy.csv"):
    compare_tables(serial_d, ranks_d, name)
# damper.pvd: the same times, part 0 the particles' collections of pieces, part 1 the mesh.
pvd_a = ElementTree.parse(os.path.join(serial_d, "damper.pvd")).getroot()
pvd_b = ElementTree.parse(os.path.join(ranks_d, "damper.pvd")).getroot()
sets_a = [(d.get("timestep"), d.get("part"), d.get("file")) for d in pvd_a.iter("DataSet")]
sets_b = [(d.get("timestep"), d.get("part"), d.get("file")) for d in pvd_b.iter("DataSet")]
check([(t, p, f.replace(".vtu", ".pvtu") if f.startswith("particles_") else f) for t, p, f in sets_a] == sets_b,
      f"damper.pvd: {sets_b} against {sets_a}")
check(len(particle_shots) >= 3, f"damper: {len(particle_shots)} snapshots")
for name in particle_shots:
    mesh_a = meshio.read(os.path.join(serial_d, name + ".vtu"))
    ids, counts = [], 0
    for piece in range(int(n_ranks)):
        mesh_b = meshio.read(os.path.join(ranks_d, f"{name}_r{piece}.vtu"))
        ids += mesh_b.point_data["id"].tolist()
        counts += int(sum(mesh_b.point_data["contact_count"]))
    check(sorted(ids) == sorted(mesh_a.point_data["id"].tolist()), f"damper {name}: the pieces hold other ids")
    check(counts == int(sum(mesh_a.point_data["contact_count"])),
          f"damper {name}: contact counts (faces included) {counts} against "
          f"{int(sum(mesh_a.point_data['contact_count']))}")

# What is not there yet is refused, naming it, with no summary claiming a run.
refused = os.path.join(scratch, "refused")
structure = subprocess.run(mpirun + [pdamp, "run", os.path.join(source, "examples", "beam_empty_coarse.yaml"),
                                     "--out", refused, "--quiet", "--no-plot"],
                           capture_output=True, text=True, env=env)
check(structure.returncode != 0 and "only powder and damper cases (kind: dem, damper) run on several ranks"
      in structure.stderr, f"structure on {n_ranks} ranks: exit {structure.returncode}, {structure.stderr.strip()[:300]}")
check(not os.path.exists(os.path.join(refused, "summary.json")), "structure refused but a summary.json was written")
study = subprocess.run(mpirun + [pdamp, "study", os.path.join(source, "examples", "study_beam_stiffness.yaml"),
                                 "--out", os.path.join(scratch, "refused_study"), "--no-plot"],
                       capture_output=True, text=True, env=env)
check(study.returncode != 0 and "only pdamp run (kind: dem and damper cases) and pdamp prepare run on several ranks"
      in study.stderr, f"study on {n_ranks} ranks: exit {study.returncode}, {study.stderr.strip()[:300]}")
check(not os.path.exists(os.path.join(scratch, "refused_study")), "study refused but its folder was written")

# Checkpoints per rank: stopped after a step, each rank's checkpoint_rR.bin; --resume on the same ranks gives
# the uninterrupted run's files byte for byte; on another number of ranks it is refused, naming both.
def stopped_and_resumed(case, folder, step, reference, files):
    stop = subprocess.run(mpirun + [pdamp, "run", case, "--out", folder, "--quiet", "--no-plot",
                                    "--stop-after-step", str(step)], capture_output=True, text=True, env=env)
    check(stop.returncode == 130, f"{case} stopped after step {step}: exit {stop.returncode}, {stop.stderr[-300:]}")
    written = sorted(x for x in os.listdir(folder) if x.startswith("checkpoint"))
    check(written == [f"checkpoint_r{r}.bin" for r in range(int(n_ranks))], f"{folder}: checkpoints {written}")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    check(summary["status"] == "interrupted" and f"mpirun -np {n_ranks} pdamp run --resume" in summary["reason"],
          f"{folder}: interrupted summary {summary['status']}: {summary['reason']}")
    other = str(int(n_ranks) + 1)
    wrong = subprocess.run([mpiexec, "-np", other, "--oversubscribe", "--allow-run-as-root", pdamp, "run",
                            "--resume", folder, "--quiet", "--no-plot"], capture_output=True, text=True, env=env)
    check(wrong.returncode != 0 and f"a run on {n_ranks} ranks, not {other}" in wrong.stderr,
          f"--resume on {other} ranks: exit {wrong.returncode}, {wrong.stderr.strip()[:300]}")
    go_on = subprocess.run(mpirun + [pdamp, "run", "--resume", folder, "--quiet", "--no-plot"],
                           capture_output=True, text=True, env=env)
    check(go_on.returncode == 0, f"--resume {folder}: exit {go_on.returncode}, {go_on.stderr[-300:]}")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    check(summary["status"] == "ok" and summary["resumed_from_step"] == step, f"{folder}: resumed summary")
    check(not any(x.startswith("checkpoint") for x in os.listdir(folder)), f"{folder}: checkpoints left")
    for name in files:
        with open(os.path.join(folder, name), "rb") as f, open(os.path.join(reference, name), "rb") as g:
            check(f.read() == g.read(), f"{folder}/{name}: not the uninterrupted run's bytes")


stopped_and_resumed(case, os.path.join(scratch, "resumed"), 5000, ranks,
                    ["energy.csv", "walls.csv", "trajectories.csv", "particles.pvd", "particles_00003_r0.vtu"])
stopped_and_resumed(damper_case, os.path.join(scratch, "damper_resumed"), 150, ranks_d,
                    ["monitor.csv", "coupling.csv", "energy.csv", "damper.pvd", "particles_00004_r1.vtu"])

for f in failures:
    print("FAILED:", f)
print(f"{n_ranks} ranks against one process: {'ok' if not failures else f'{len(failures)} failures'}")
sys.exit(1 if failures else 0)
