#!/usr/bin/env python3
"""Plots the decay of a damper run: the monitor displacement (monitor.csv, column t and the chosen component)
against time, the release time and the analysed minima from summary.json, and optionally a measured curve
(CSV with columns t,u in s and m) overlaid.

  plot_decay.py monitor.csv summary.json out.png [measured.csv]
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def main(monitor_path, summary_path, png_path, measured_path=None):
    rows = read_columns(monitor_path)
    if not rows:
        print(f"{monitor_path}: no rows", file=sys.stderr)
        return 1
    with open(summary_path) as f:
        summary = json.load(f)
    component = summary.get("monitor_component", "ux")
    t = [1e3 * float(r["t"]) for r in rows]
    u = [1e6 * float(r[component]) for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, u, lw=0.8, label=f"pdamp, {component}")
    damping = summary.get("damping", {})
    minima = [e for e in damping.get("extrema", []) if e.get("kind") == "min"]
    if minima:
        ax.plot([1e3 * e["t_s"] for e in minima], [1e6 * e["x_m"] for e in minima], "v", ms=4, label="minima analysed")
    release = summary.get("release_time_s")
    if release:
        ax.axvline(1e3 * release, color="0.6", ls="--", lw=0.8, label="release")
    if measured_path:
        measured = read_columns(measured_path)
        ax.plot([1e3 * float(r["t"]) for r in measured], [1e6 * float(r["u"]) for r in measured], lw=0.8,
                label="measured")

    def fmt(key):
        v = summary.get(key)
        return "n/a" if v is None else f"{v:.4f}"

    ax.set_title(f"decay: zeta_1 {fmt('zeta_1')}, zeta_2 {fmt('zeta_2')}, zeta_bar_5 {fmt('zeta_bar_5')}", fontsize=10)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("monitor displacement [um]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    # Written beside and renamed into place: a killed plot never leaves half a PNG.
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    return 0


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
