#!/usr/bin/env python3
"""Multi-rate runs (coupling.substeps, docs/coupling.md) against the single-rate run of the same packing: the
changes of zeta_1, zeta_2, zeta_bar_5 and the frequency as fractions of the seed spread at Phi 0.58
(docs/results/README.md, "Convergence and seed spread": 0.0128, 0.0112, 0.0111, 9.6 Hz), and the largest
difference of the monitor's history after the release relative to its largest displacement there
(validation/convergence/table.py's monitor_difference), and the frequency over the first six half periods after
the release, which is steadier than the analysis's (that one averages every half period above the noise floor,
while the frequency rises as the amplitude falls).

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


def frequency_first_half_periods(folder, n_half=6, release=6.0e-3, settle=0.025):
    """The frequency over the first n_half half periods after the release [Hz]: the monitor's crossings of its
    late mean (after `settle`), crossings closer than 0.2 ms merged (jitter), interpolated linearly."""
    t, u = table.monitor(folder)
    late = [x for ti, x in zip(t, u) if ti > settle]
    mean = sum(late) / len(late)
    crossings = []
    for i in range(1, len(t)):
        if t[i] > release + 5.0e-4 and (u[i - 1] - mean) * (u[i] - mean) < 0:
            w = (u[i - 1] - mean) / (u[i - 1] - u[i])
            c = t[i - 1] + w * (t[i] - t[i - 1])
            if not crossings or c - crossings[-1] > 2.0e-4:
                crossings.append(c)
    if len(crossings) <= n_half:
        return float("nan")
    return n_half / 2.0 / (crossings[n_half] - crossings[0])


def main():
    reference = sys.argv[1]
    ref = summary(reference)
    print("| run | substeps | tolerance | " + " | ".join(f"{k} (change / spread)" for k in SPREAD) +
          " | f over 6 half periods [Hz] (change) | monitor history, largest difference / amplitude"
          " | coupling it/step | wall [s] |")
    print("|" + " --- |" * (len(SPREAD) + 7))
    f6_ref = frequency_first_half_periods(reference)
    for run in sys.argv[2:]:
        s = summary(run)
        c = s["coupling"]
        cells = [f"{s[k]:.4g} ({(s[k] - ref[k]) / SPREAD[k]:+.2f})" for k in SPREAD]
        tol = tolerance(run)
        largest, _ = table.monitor_difference(table.monitor(reference), table.monitor(run))
        f6 = frequency_first_half_periods(run)
        print(f"| {os.path.basename(os.path.normpath(run))} | {c['substeps']} | {tol} | " + " | ".join(cells) +
              f" | {f6:.2f} ({f6 - f6_ref:+.2f}) | {largest:.3g} | {s['coupling_iterations_mean']:.4f}"
              f" | {s['wall_s']:.0f} |")


if __name__ == "__main__":
    main()
