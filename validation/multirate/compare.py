#!/usr/bin/env python3
"""Multi-rate runs (coupling.substeps, docs/coupling.md) against the single-rate run of the same packing: the
changes of zeta_1, zeta_2, zeta_bar_5 and the frequency as fractions of the seed spread at Phi 0.58
(docs/results/README.md, "Convergence and seed spread": 0.0128, 0.0112, 0.0111, 9.6 Hz), and the largest
difference of the monitor's history after the release relative to its largest displacement there
(validation/convergence/table.py's monitor_difference).

  compare.py REFERENCE_RUN RUN [RUN...]

Each argument is a run folder (summary.json, monitor.csv). Prints one Markdown row per RUN.
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "convergence"))
import table  # noqa: E402  (the monitor reader and the interpolation of validation/convergence)

SPREAD = {"zeta_1": 0.0128, "zeta_2": 0.0112, "zeta_bar_5": 0.0111, "frequency_hz": 9.6}


def tolerance(folder):
    """coupling.tolerance from the run's config.resolved.yaml (a flow or block mapping line)."""
    with open(os.path.join(folder, "config.resolved.yaml")) as f:
        text = f.read()
    at = text.find("coupling:")
    at = text.find("tolerance:", at)
    return text[at + len("tolerance:"):].split()[0].strip(",}") if at >= 0 else "?"


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def main():
    reference = sys.argv[1]
    ref = summary(reference)
    print("| run | substeps | tolerance | " + " | ".join(f"{k} (change / spread)" for k in SPREAD) +
          " | monitor history, largest difference / amplitude | coupling it/step | wall [s] |")
    print("|" + " --- |" * (len(SPREAD) + 6))
    for run in sys.argv[2:]:
        s = summary(run)
        c = s["coupling"]
        cells = [f"{s[k]:.4g} ({(s[k] - ref[k]) / SPREAD[k]:+.2f})" for k in SPREAD]
        tol = tolerance(run)
        largest, _ = table.monitor_difference(table.monitor(reference), table.monitor(run))
        print(f"| {os.path.basename(os.path.normpath(run))} | {c['substeps']} | {tol} | " + " | ".join(cells) +
              f" | {largest:.3g} | {s['coupling_iterations_mean']:.4f} | {s['wall_s']:.0f} |")


if __name__ == "__main__":
    main()
