#!/usr/bin/env python3
"""Do the preparation's shortcuts keep the packings' statistics? The table of validation/prep_shortcuts/run.sh.

  table.py OUT

OUT: run.sh's output folder, with one preparation folder per variant (seed1, seed2, seed3 and the shortcuts,
each prepared with seed 1). Prints, as Markdown:
- the work of each variant: the bed's steps, the rests' steps, the particle-steps of both (the bed's counted at its
  full particle count, an upper bound for the rain) against seed 1's, and the wall time (which depends on what
  else ran);
- per target and statistic, the three seeds' spread (largest minus smallest) and each shortcut's change against
  seed 1, as a fraction of that spread. A shortcut keeps the statistics where every fraction is at most 1: it
  moves them by no more than another realisation of the same protocol would.
The statistics: the deposited bed's density, and per packing its plate pressure, mean coordination, sliding
fraction, the largest slice deviation of its density profile from its mean, and its rest time.
"""
import json
import os
import sys

SEEDS = ["seed1", "seed2", "seed3"]
SHORTCUTS = ["spc5", "spc6", "rest", "rest_ke", "rest_fb", "fast"]
STATS = [
    ("top_pressure_pa", "plate pressure [Pa]", "{:.4g}"),
    ("mean_coordination", "coordination", "{:.3f}"),
    ("sliding_fraction", "sliding fraction", "{:.3f}"),
    ("profile_deviation", "profile: largest slice - mean", "{:.4f}"),
    ("relaxation_time_s", "rest time [s]", "{:.3f}"),
]


def load(out, name):
    path = os.path.join(out, name, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        summary = json.load(f)
    if summary.get("status") != "ok":
        return None
    with open(os.path.join(out, name, "resolved.yaml")) as f:  # dt = shortest contact / steps per contact
        derived = {}
        for line in f:
            key, _, value = line.strip().partition(":")
            if key in ("shortest_contact_time", "steps_per_shortest_contact"):
                derived[key] = float(value)
    summary["dt"] = derived["shortest_contact_time"] / derived["steps_per_shortest_contact"]
    for packing in summary["packings"]:
        profile = packing["density_profile"]
        mean = sum(profile) / len(profile)
        packing["profile_deviation"] = max(abs(x - mean) for x in profile)
    return summary


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    out = sys.argv[1]
    runs = {name: load(out, name) for name in SEEDS + SHORTCUTS}
    missing = [name for name, s in runs.items() if s is None]
    if missing:
        print(f"not (yet) done or failed: {', '.join(missing)}\n")
    runs = {name: s for name, s in runs.items() if s is not None}
    if "seed1" not in runs:
        raise SystemExit(f"{out}/seed1: no ok summary.json")
    ref = runs["seed1"]

    # The work: the bed's steps (rain, compression) and the packings' rests on their copies of the bed (closing
    # and rest), each rest's particle-steps counted with its own particle count.
    print("| variant | dt [us] | bed steps | rest steps | bed + rests [particle-steps] | against seed 1 | wall [s] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    work = {}
    for name, s in runs.items():
        dt = s["dt"]
        rest_steps = sum(p["relaxation_time_s"] / dt for p in s["packings"])
        work[name] = s["n_steps"] * s["packings"][-1]["n_particles"] + sum(
            p["relaxation_time_s"] / dt * p["n_particles"] for p in s["packings"])
        print(f"| {name} | {1e6 * dt:.3f} | {s['n_steps']} | {rest_steps:.0f} | {work[name]:.3g} | "
              f"{work[name] / work['seed1']:.2f} | {s['wall_s']:.0f} |")
    print()

    seeds = [runs[name] for name in SEEDS if name in runs]
    shortcuts = [name for name in SHORTCUTS if name in runs]
    header = "| target | statistic | " + " | ".join(SEEDS[:len(seeds)]) + " | seed spread | " + \
        " | ".join(f"{name} (change / spread)" for name in shortcuts) + " |"
    print(header)
    print("|" + " --- |" * (header.count("|") - 1))
    worst = {name: 0.0 for name in shortcuts}
    bed = [s["deposition"]["density"] for s in seeds]
    spread = max(bed) - min(bed)
    cells = []
    for name in shortcuts:
        change = runs[name]["deposition"]["density"] - ref["deposition"]["density"]
        fraction = abs(change) / spread if spread > 0 else float("inf")
        worst[name] = max(worst[name], fraction)
        cells.append(f"{runs[name]['deposition']['density']:.4f} ({fraction:.2f})")
    print("| bed | deposited Phi | " + " | ".join(f"{x:.4f}" for x in bed) + f" | {spread:.4f} | " +
          " | ".join(cells) + " |")
    for i, packing in enumerate(ref["packings"]):
        target = packing["target_packing_density"]
        for key, label, fmt in STATS:
            values = [s["packings"][i][key] for s in seeds]
            spread = max(values) - min(values)
            cells = []
            for name in shortcuts:
                value = runs[name]["packings"][i][key]
                fraction = abs(value - packing[key]) / spread if spread > 0 else float("inf")
                if key != "relaxation_time_s":  # the rest time is the work, not a statistic of the packing
                    worst[name] = max(worst[name], fraction)
                cells.append(f"{fmt.format(value)} ({fraction:.2f})")
            print(f"| {target:.2f} | {label} | " + " | ".join(fmt.format(v) for v in values) +
                  f" | {fmt.format(spread)} | " + " | ".join(cells) + " |")
    print()
    for name in shortcuts:
        verdict = "keeps" if worst[name] <= 1.0 else "changes"
        print(f"- {name}: largest change {worst[name]:.2f} of the seed spread (rest time not counted): {verdict} "
              "the statistics")
    return 0


if __name__ == "__main__":
    sys.exit(main())
