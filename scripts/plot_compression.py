#!/usr/bin/env python3
"""Plots a pdamp compression record (compression.csv of `pdamp prepare` with a list of targets) to PNG.

Four panels against the packing density Phi of the cavity's box: plate pressure, mean coordination, fraction
of sliding contacts and largest overlap. Lines are the bed along the compression; markers are the packings
taken from it, after their relaxation in the closed box.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path: str, png_path: str) -> int:
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    bed = [r for r in rows if not r["packing"]]
    made = [r for r in rows if r["packing"]]
    if not bed and not made:
        print(f"{csv_path}: no rows", file=sys.stderr)
        return 1
    panels = [
        ("plate_pressure_pa", "plate pressure [kPa]", 1e-3),
        ("coordination", "mean coordination", 1.0),
        ("sliding_fraction", "sliding contacts [%]", 100.0),
        ("max_overlap_m", "largest pair overlap [um]", 1e6),
    ]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (key, label, scale) in zip(axes.flat, panels):
        ax.plot([float(r["phi"]) for r in bed], [scale * float(r[key]) for r in bed], "-", lw=1.2,
                label="bed along the compression")
        ax.plot([float(r["phi"]) for r in made], [scale * float(r[key]) for r in made], "o", ms=5,
                label="packings (closed box, relaxed)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("packing density of the cavity's box")
    axes[0][0].legend(loc="best", fontsize=8)
    fig.suptitle("pdamp prepare: one bed compressed through every target")
    fig.tight_layout()
    # Written beside and renamed into place: a killed plot never leaves half a PNG.
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: plot_compression.py compression.csv out.png", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
