#!/usr/bin/env python3
"""Where the energy of a damper run goes after the release: from the row of energy.csv nearest to the release
time (summary.json's release_time_s, else --release) to the end of the run, the powder's dissipation by friction,
by impacts (normal damping), by rolling resistance and adhesion, the powder's loss of potential energy (a powder
that falls in its cavity turns that into dissipation too), and the structure's mechanical energy (kinetic plus
strain) at the release, which the ring-down has to lose.

  release_energy.py RUN_DIR [RUN_DIR ...] [--release T] [--markdown]

One line per run: the run folder's name, then the energies in mJ. With --markdown, a table. The friction share of
the dissipation after the release is what the damping mechanism of docs/model.md (sliding in lasting contacts)
predicts to dominate where the powder damps; a dissipation that merely follows the powder's fall is no damping of
the beam.
"""
import argparse
import csv
import json
import os
import sys


def read_energy(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in row.items()} for row in rows]


def budget(run_dir, release):
    summary_path = os.path.join(run_dir, "summary.json")
    if release is None and os.path.exists(summary_path):
        with open(summary_path) as f:
            release = json.load(f).get("release_time_s")
    if release is None:
        raise SystemExit(f"{run_dir}: no release time (summary.json's release_time_s, or --release)")
    rows = read_energy(os.path.join(run_dir, "energy.csv"))
    start = min(rows, key=lambda r: abs(r["t"] - release))
    end = rows[-1]

    def gain(key):
        return 1e3 * (end[key] - start[key])

    return {
        "run": os.path.basename(os.path.normpath(run_dir)),
        "from_s": start["t"],
        "to_s": end["t"],
        "structure_at_release": 1e3 * (start["structure_kinetic"] + start["structure_strain"]),
        "friction": gain("powder_dissipated_friction"),
        "normal": gain("powder_dissipated_normal"),
        "rolling": gain("powder_dissipated_rolling"),
        "adhesion": gain("powder_dissipated_adhesion"),
        "fall": -gain("powder_gravitational"),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--release", type=float, default=None, help="release time [s]")
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    keys = ["structure_at_release", "friction", "normal", "rolling", "adhesion", "fall"]
    budgets = [budget(run, args.release) for run in args.runs]
    if args.markdown:
        print("| run | structure at release [mJ] | friction [mJ] | impacts [mJ] | rolling [mJ] | adhesion [mJ] "
              "| powder's fall [mJ] | friction share |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for b in budgets:
        dissipated = b["friction"] + b["normal"] + b["rolling"] + b["adhesion"]
        share = b["friction"] / dissipated if dissipated > 0 else float("nan")
        if args.markdown:
            print(f"| {b['run']} | " + " | ".join(f"{b[k]:.3g}" for k in keys) + f" | {share:.2f} |")
        else:
            print(b["run"], " ".join(f"{k}={b[k]:.4g}" for k in keys), f"friction_share={share:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
