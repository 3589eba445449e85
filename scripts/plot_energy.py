#!/usr/bin/env python3
"""Plots a pdamp energy ledger (energy.csv) to PNG: state terms, accumulated terms and the closure."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path: str, png_path: str) -> int:
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"{csv_path}: no rows", file=sys.stderr)
        return 1
    t = [1e3 * float(r["t"]) for r in rows]
    series = lambda key: [float(r[key]) for r in rows]  # noqa: E731
    ref = series("gravitational")[0]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    kinetic = [a + b for a, b in zip(series("kinetic_translational"), series("kinetic_rotational"))]
    springs = [a + b + c for a, b, c in zip(series("normal_spring"), series("tangential_spring"), series("rolling_spring"))]
    top.plot(t, kinetic, label="kinetic")
    top.plot(t, [g - ref for g in series("gravitational")], label="gravitational (relative to t=0)")
    top.plot(t, springs, label="contact springs")
    top.plot(t, series("adhesion"), label="adhesion potential")
    top.set_ylabel("energy [J]")
    top.legend(loc="best", fontsize=8)
    top.set_title("pdamp energy ledger")
    for key, label in [("dissipated_normal", "dissipated: normal"), ("dissipated_friction", "dissipated: friction"),
                       ("dissipated_rolling", "dissipated: rolling"), ("dissipated_adhesion", "dissipated: adhesion"),
                       ("wall_work", "work of walls"), ("closure", "closure (error)")]:
        bottom.plot(t, series(key), label=label)
    bottom.set_xlabel("t [ms]")
    bottom.set_ylabel("accumulated [J]")
    bottom.legend(loc="best", fontsize=8)
    fig.tight_layout()
    # Written beside and renamed into place: a killed plot never leaves half a PNG.
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: plot_energy.py energy.csv energy.png", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
