#!/usr/bin/env python3
"""The convergence table of the default damper's damping figures (docs/results/README.md, "Convergence"), from
the folders validation/convergence/run.sh writes and the packing-density study's 0.58 variant (the reference:
coupling tolerance 1e-3, dt 2.5 us, Newton 1e-2 / 1e-5, one substep, packing seed 1).

  table.py REFERENCE_RUN OUT [SEED_RUN...]

REFERENCE_RUN: the folder of the reference run (its summary.json); OUT: run.sh's output folder; SEED_RUN: more
runs of other seeds on the same settings, e.g. one made outside run.sh. Prints, as
Markdown, one row per run found (the reference, the convergence variants, the seeds' 0.58 runs), then the seed
spread (the largest minus the smallest of the three seeds) and each setting's change against the reference as a
fraction of that spread.
"""
import bisect
import csv
import glob
import json
import os
import sys

FIGURES = ["zeta_1", "zeta_2", "zeta_bar_5", "frequency_hz"]


def load(folder):
    path = os.path.join(folder, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        summary = json.load(f)
    return summary if summary.get("status") == "ok" else None


def monitor(folder):
    """The monitor's ux against t, or None when the run wrote none."""
    path = os.path.join(folder, "monitor.csv")
    if not os.path.exists(path):
        return None
    t, u = [], []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            t.append(float(r["t"]))
            u.append(float(r["ux"]))
    return t, u


def monitor_difference(ref, other, after=6.0e-3):
    """Largest and root-mean-square difference of the monitor's ux after the release (t > after), the other
    run interpolated linearly onto the reference's times, relative to the reference's largest |ux| there."""
    (t_ref, u_ref), (t, u) = ref, other
    diffs, peak = [], 0.0
    for ti, ui in zip(t_ref, u_ref):
        if ti <= after or ti > t[-1]:
            continue
        k = min(max(bisect.bisect_left(t, ti), 1), len(t) - 1)
        w = (ti - t[k - 1]) / (t[k] - t[k - 1])
        diffs.append((1 - w) * u[k - 1] + w * u[k] - ui)
        peak = max(peak, abs(ui))
    if not diffs or peak == 0:
        return float("nan"), float("nan")
    return max(abs(d) for d in diffs) / peak, (sum(d * d for d in diffs) / len(diffs)) ** 0.5 / peak


def row(name, s):
    meta = s.get("packing_meta", {})
    return (f"| {name} | {s['phi']:.4f} | {meta.get('top_pressure_pa', float('nan')):.4g} | "
            + " | ".join(f"{s[k]:.4g}" for k in FIGURES)
            + f" | {s['coupling_iterations_mean']:.4f} | {s['wall_s']:.0f} |")


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    reference, out = sys.argv[1], sys.argv[2]
    ref = load(reference)
    if ref is None:
        raise SystemExit(f"{reference}: no ok summary.json")
    print("| run | Phi | plate pressure [Pa] | zeta_1 | zeta_2 | zeta_bar_5 | f [Hz] | coupling it/step | wall [s] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    print(row("reference (seed 1; tol 1e-3, dt 2.5 us, Newton 1e-2/1e-5, 1 substep)", ref))
    settings = []
    for folder in sorted(glob.glob(os.path.join(out, "convergence", "variants", "*"))):
        s = load(folder)
        if s is not None:
            settings.append((os.path.basename(folder), s))
            print(row(os.path.basename(folder), s))
    seeds = [("seed 1", ref)]
    seed_folders = sorted(glob.glob(os.path.join(out, "seed*", "study", "variants", "*"))) + sys.argv[3:]
    for folder in seed_folders:
        s = load(folder)
        if s is not None:
            seeds.append((os.path.basename(folder), s))
            print(row(os.path.basename(folder), s))
    if len(seeds) < 2:
        print("\nNo seed spread yet: fewer than two seeds have run.")
        return 0
    spread = {k: max(s[k] for _, s in seeds) - min(s[k] for _, s in seeds) for k in FIGURES}
    print(f"\nSeed spread over {len(seeds)} seeds (largest minus smallest): "
          + ", ".join(f"{k} {spread[k]:.4g}" for k in FIGURES))
    # The monitor history after the release against the reference's, relative to its largest amplitude there;
    # the seeds' rows give the scale of a different realisation.
    ref_monitor = monitor(reference)
    print("\n| setting | " + " | ".join(f"change of {k} / seed spread" for k in FIGURES) +
          " | monitor ux after the release: largest / rms difference against the reference |")
    print("| --- |" + " --- |" * (len(FIGURES) + 1))
    folders = dict((os.path.basename(f), f) for f in glob.glob(os.path.join(out, "convergence", "variants", "*")))
    folders.update((os.path.basename(f), f) for f in seed_folders)
    for name, s in settings + seeds[1:]:
        history = monitor(folders[name]) if ref_monitor else None
        largest, rms = monitor_difference(ref_monitor, history) if history else (float("nan"), float("nan"))
        print(f"| {name} | " + " | ".join(
            f"{(s[k] - ref[k]) / spread[k]:+.3f}" if spread[k] > 0 else "nan" for k in FIGURES) +
            f" | {largest:.3g} / {rms:.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
