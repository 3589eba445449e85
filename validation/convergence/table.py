#!/usr/bin/env python3
"""The convergence table of the default damper's damping figures (docs/results/README.md, "Convergence"), from
the folders validation/convergence/run.sh writes and the packing-density study's 0.58 variant (the reference:
coupling tolerance 1e-3, dt 2.5 us, Newton 1e-2 / 1e-5, one substep, packing seed 1).

  table.py REFERENCE_RUN OUT

REFERENCE_RUN: the folder of the reference run (its summary.json); OUT: run.sh's output folder. Prints, as
Markdown, one row per run found (the reference, the convergence variants, the seeds' 0.58 runs), then the seed
spread (the largest minus the smallest of the three seeds) and each setting's change against the reference as a
fraction of that spread.
"""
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


def row(name, s):
    meta = s.get("packing_meta", {})
    return (f"| {name} | {s['phi']:.4f} | {meta.get('top_pressure_pa', float('nan')):.4g} | "
            + " | ".join(f"{s[k]:.4g}" for k in FIGURES)
            + f" | {s['coupling_iterations_mean']:.4f} | {s['wall_s']:.0f} |")


def main():
    if len(sys.argv) != 3:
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
    for folder in sorted(glob.glob(os.path.join(out, "seed*", "study", "variants", "*"))):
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
    print("\n| setting | " + " | ".join(f"change of {k} / seed spread" for k in FIGURES) + " |")
    print("| --- |" + " --- |" * len(FIGURES))
    for name, s in settings:
        print(f"| {name} | " + " | ".join(
            f"{(s[k] - ref[k]) / spread[k]:+.3f}" if spread[k] > 0 else "nan" for k in FIGURES) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
