#!/usr/bin/env python3
"""`mpirun -np N pdamp prepare` against the same preparation on one process (docs/scaling.md, "The
preparation on ranks").

Usage: prepare_on_ranks.py PDAMP MPIEXEC N SCRATCH
The case: a cohesive rain with its own deposition stiffness, two targets, 336 particles, about 119,000 steps.
On ranks the powder's trajectories part from one process's by rounding (the sums over the ranks are added in
another order), and a granular bed is chaotic, so the comparison is statistical. The bounds are about twice
the spread of one process's preparations over the seeds 1 to 5 (box density of the deposited bed 0.445 to
0.469, its height 35.4 to 36.7 mm, the packings' counts 215 to 233, their coordination 4.09 to 4.44):
- the same files (each phase's snapshot a .pvtu of one piece per rank, the pieces holding every particle once);
- every packing within the preparation's tolerance of its target (the protocol's own check), every particle
  in the box, the ids distinct, the count within 6 % of one process's;
- the deposited bed's box density within 0.02 and its height within 5 % of one process's;
- the mean coordination of each packing within 15 % of one process's.
Stopped during the rain and during the first packing's rest and resumed on N ranks, the preparation writes
the uninterrupted run's files byte for byte; a resume on N + 1 ranks or on one process is refused, naming
the counts. The bed cache: the bed the ranks save is read by one process and by the ranks. A target below the
deposited bed's density fails on the ranks as in one process. The gas fill runs on the ranks too. Exits
non-zero on any failure.
"""
import csv
import json
import os
import shutil
import subprocess
import sys

import meshio

pdamp, mpiexec, n_ranks, scratch = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
mpirun = [mpiexec, "-np", n_ranks, "--oversubscribe", "--allow-run-as-root"]
env = dict(os.environ, OMP_NUM_THREADS="1")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
case = os.path.join(scratch, "prepare.yaml")
with open(case, "w") as f:
    f.write("""kind: packing
packing_density: [0.51, 0.53]
threads: 1
cavity: {size: [0.010, 0.010, 0.020]}
preparation: {deposition: rain, surface_energy: 0.34, rolling_friction: 0.1, stiffness: 11284,
              compression: {friction: 0.1}, closing_strain: 0.15, tolerance: 0.004}
powder:
  stiffness: 22568
  distribution: {d50: 2.0e-3}
""")


def prepare(folder, launch, *extra):
    return subprocess.run(launch + [pdamp, "prepare", case, "--out", folder, "--quiet", "--no-plot"] + list(extra),
                          capture_output=True, text=True, env=env, timeout=600)


def packing(folder, name):
    """The particles of a packing file: (id, x, y, z, r) rows after its # header."""
    with open(os.path.join(folder, name)) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head = rows[0]
    return [dict(zip(head, (float(x) for x in r))) for r in rows[1:]]


serial, ranks = os.path.join(scratch, "serial"), os.path.join(scratch, "ranks")
one = prepare(serial, [], "--vtu")
check(one.returncode == 0, f"one process: exit {one.returncode}, {one.stderr[-300:]}")
many = prepare(ranks, mpirun, "--vtu")
check(many.returncode == 0, f"{n_ranks} ranks: exit {many.returncode}, {many.stderr[-300:]}")

# The same files, each snapshot a .pvtu of one piece per rank: the deposited bed, and each target's bed as
# compressed to it and its packing at rest.
snapshots = sorted(x[:-4] for x in os.listdir(serial) if x.endswith(".vtu"))
check(snapshots == ["deposited_bed"] + [f"packing_phi{t}_{phase}" for t in ("0.510", "0.530")
                                        for phase in ("compressed", "relaxed")], f"one process's snapshots {snapshots}")
expected = sorted([x for x in os.listdir(serial) if not x.endswith(".vtu")] + [s + ".pvtu" for s in snapshots] +
                  [f"{s}_r{r}.vtu" for s in snapshots for r in range(int(n_ranks))])
check(sorted(os.listdir(ranks)) == expected, f"files: {sorted(os.listdir(ranks))} against {expected}")
a = json.load(open(os.path.join(serial, "summary.json")))
b = json.load(open(os.path.join(ranks, "summary.json")))
check(b["status"] == "ok" and b["ranks"] == int(n_ranks), f"summary: status {b['status']}, ranks {b.get('ranks')}")
if a["status"] != "ok" or b["status"] != "ok":
    for f in failures:
        print("FAILED:", f)
    print(f"one process: {a['status']} {a.get('reason', '')}\n{n_ranks} ranks: {b['status']} {b.get('reason', '')}")
    sys.exit(1)
da, db = a["deposition"], b["deposition"]
check(abs(da["box_density"] - db["box_density"]) <= 0.02,
      f"deposited box density {db['box_density']:.4f} against {da['box_density']:.4f}")
check(abs(da["height_m"] - db["height_m"]) <= 0.05 * da["height_m"],
      f"deposited height {db['height_m']:.5g} against {da['height_m']:.5g}")
for pa, pb in zip(a["packings"], b["packings"]):
    target = pa["target_packing_density"]
    check(abs(pb["packing_density"] - target) <= 0.004, f"target {target}: Phi {pb['packing_density']:.5f}")
    check(abs(pb["n_particles"] - pa["n_particles"]) <= 0.06 * pa["n_particles"],
          f"target {target}: {pb['n_particles']} particles against {pa['n_particles']}")
    check(abs(pb["mean_coordination"] - pa["mean_coordination"]) <= 0.15 * pa["mean_coordination"],
          f"target {target}: coordination {pb['mean_coordination']:.3f} against {pa['mean_coordination']:.3f}")
    name = f"packing_phi{target:.3f}.csv"
    rows = packing(ranks, name)
    ids = [int(r["id"]) for r in rows]
    check(len(set(ids)) == len(ids) == pb["n_particles"], f"{name}: {len(ids)} rows, {len(set(ids))} ids")
    size = (0.010, 0.010, 0.020)
    outside = [r for r in rows if not all(0 < r[k] < s for k, s in zip("xyz", size))]
    check(not outside, f"{name}: {len(outside)} particles outside the box")
print(f"one process: deposited {da['box_density']:.4f}, packings "
      f"{[(p['packing_density'], p['n_particles'], round(p['mean_coordination'], 3)) for p in a['packings']]}")
print(f"{n_ranks} ranks:   deposited {db['box_density']:.4f}, packings "
      f"{[(p['packing_density'], p['n_particles'], round(p['mean_coordination'], 3)) for p in b['packings']]}")

# The snapshots' pieces hold every particle once.
for s in snapshots:
    whole = meshio.read(os.path.join(serial, s + ".vtu"))
    ids = []
    for r in range(int(n_ranks)):
        ids += meshio.read(os.path.join(ranks, f"{s}_r{r}.vtu")).point_data["id"].astype(int).ravel().tolist()
    check(len(ids) == len(set(ids)), f"{s}: a particle in two pieces")
    check(abs(len(ids) - len(whole.points)) <= 0.03 * len(whole.points),
          f"{s}: {len(ids)} particles in the pieces against {len(whole.points)}")

# Stopped and resumed on the same ranks: the uninterrupted run's files, byte for byte.
files = ["packing_phi0.510.csv", "packing_phi0.530.csv", "compression.csv"]
# The second also writes a checkpoint by wall time every 60 ms: each rank reads its own clock, and all must
# write at the same step (else they wait for each other in different collectives).
for step, every in ((40100, []), (80100, ["--checkpoint-minutes", "0.001"])):
    folder = os.path.join(scratch, f"resumed_{step}")
    stop = prepare(folder, mpirun, "--stop-after-step", str(step), *every)
    check(stop.returncode == 130, f"stopped after step {step}: exit {stop.returncode}, {stop.stderr[-300:]}")
    written = sorted(x for x in os.listdir(folder) if x.startswith("checkpoint"))
    check(written == [f"checkpoint_r{r}.bin" for r in range(int(n_ranks))], f"{folder}: checkpoints {written}")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    check(summary["status"] == "interrupted" and f"mpirun -np {n_ranks} pdamp prepare" in summary["reason"],
          f"{folder}: interrupted summary {summary['status']}: {summary['reason']}")
    other = str(int(n_ranks) + 1)
    wrong = prepare(folder, [mpiexec, "-np", other, "--oversubscribe", "--allow-run-as-root"], "--resume")
    check(wrong.returncode != 0 and f"a preparation on {n_ranks} ranks, not {other}" in wrong.stderr,
          f"--resume on {other} ranks: exit {wrong.returncode}, {wrong.stderr.strip()[-300:]}")
    alone = prepare(folder, [], "--resume")
    check(alone.returncode != 0 and f"a preparation on {n_ranks} ranks; go on with mpirun -np {n_ranks}"
          in alone.stderr, f"--resume in one process: exit {alone.returncode}, {alone.stderr.strip()[-300:]}")
    go_on = prepare(folder, mpirun, "--resume")
    check(go_on.returncode == 0, f"--resume {folder}: exit {go_on.returncode}, {go_on.stderr[-300:]}")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    # The checkpoint comes at the first step after the request at which no phase checks anything.
    check(summary["status"] == "ok" and step < summary["resumed_from_step"] <= step + 100,
          f"{folder}: resumed summary {summary['status']}, from step {summary['resumed_from_step']}")
    check(not any(x.startswith("checkpoint") for x in os.listdir(folder)), f"{folder}: checkpoints left")
    for name in files:
        with open(os.path.join(folder, name), "rb") as f, open(os.path.join(ranks, name), "rb") as g:
            check(f.read() == g.read(), f"{folder}/{name}: not the uninterrupted run's bytes")

# The bed cache: saved by the ranks, read by one process and by the ranks.
cache = os.path.join(scratch, "beds")
for folder, launch in (("cache_save", mpirun), ("cache_one", []), ("cache_ranks", mpirun)):
    run = prepare(os.path.join(scratch, folder), launch, "--bed-cache", cache)
    check(run.returncode == 0, f"{folder}: exit {run.returncode}, {run.stderr[-300:]}")
    if run.returncode == 0:
        summary = json.load(open(os.path.join(scratch, folder, "summary.json")))
        check(summary["deposition"]["from_bed_cache"] == (folder != "cache_save"), f"{folder}: from_bed_cache")
        for p in summary["packings"]:
            check(abs(p["packing_density"] - p["target_packing_density"]) <= 0.004, f"{folder}: {p['packing_density']}")

# A target below the density the bed settles into fails on every rank at the same check: rank 0's summary says
# failed with the reason, no packing file, a non-zero exit, and the job ends.
loose = os.path.join(scratch, "loose.yaml")
with open(case) as f, open(loose, "w") as g:
    g.write(f.read().replace("packing_density: [0.51, 0.53]", "packing_density: [0.30, 0.51]"))
failed_dir = os.path.join(scratch, "failed")
failed = subprocess.run(mpirun + [pdamp, "prepare", loose, "--out", failed_dir, "--quiet", "--no-plot"],
                        capture_output=True, text=True, env=env, timeout=300)
summary = json.load(open(os.path.join(failed_dir, "summary.json")))
check(failed.returncode != 0 and summary["status"] == "failed" and
      "packing_density 0.3: below the density the bed settles into" in summary["reason"],
      f"a loose target on {n_ranks} ranks: exit {failed.returncode}, {summary['status']}: {summary['reason'][:200]}")
check(not any(x.endswith(".csv") for x in os.listdir(failed_dir)), f"{failed_dir}: a packing file written")

# The gas fill on ranks.
fill_case = os.path.join(scratch, "fill.yaml")
with open(fill_case, "w") as f:
    f.write("""kind: packing
packing_density: [0.45]
threads: 1
cavity: {size: [0.010, 0.010, 0.020]}
preparation: {method: fill}
powder:
  distribution: {d50: 2.0e-3}
""")
fills = {}
for folder, launch in (("fill_one", []), ("fill_ranks", mpirun)):
    run = subprocess.run(launch + [pdamp, "prepare", fill_case, "--out", os.path.join(scratch, folder), "--quiet",
                                   "--no-plot"], capture_output=True, text=True, env=env)
    check(run.returncode == 0, f"{folder}: exit {run.returncode}, {run.stderr[-300:]}")
    if run.returncode == 0:
        fills[folder] = json.load(open(os.path.join(scratch, folder, "summary.json")))["packings"][0]
if len(fills) == 2:
    fa, fb = fills["fill_one"], fills["fill_ranks"]
    check(fa["n_particles"] == fb["n_particles"], f"fill: {fb['n_particles']} particles against {fa['n_particles']}")
    check(abs(fb["packing_density"] - 0.45) <= 1e-3, f"fill on ranks: Phi {fb['packing_density']}")
    check(fb["max_overlap_m"] <= 2 * fa["max_overlap_m"] + 1e-6, f"fill overlap {fb['max_overlap_m']} against {fa['max_overlap_m']}")

for f in failures:
    print("FAILED:", f)
print(f"pdamp prepare on {n_ranks} ranks against one process: {'ok' if not failures else f'{len(failures)} failures'}")
sys.exit(1 if failures else 0)
