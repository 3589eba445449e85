#!/usr/bin/env python3
"""The damper's zeta_bar_5 and frequency against Phi and against the plate pressure, for the studies' protocol
(docs/results/phi_protocol, seed 1) and its converged form (closed boxes at 10 steps per shortest contact,
docs/results/prep_shortcuts/full_size/phases10_s1_*), from the committed records.
    validation/prep_shortcuts/plot_converged_scan.py [OUT.png]"""
import csv
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    root, "docs/results/prep_shortcuts/full_size/phi_scan_converged.png")

reference = []
with open(os.path.join(root, "docs/results/phi_protocol/study.csv")) as f:
    for row in csv.DictReader(f):
        reference.append((float(row["phi"]), float(row["packing_meta.top_pressure_pa"]) / 1e3,
                          float(row["zeta_bar_5"]), float(row["frequency_hz"])))
converged = []
for path in sorted(glob.glob(os.path.join(root, "docs/results/prep_shortcuts/full_size/phases10_s1_phi*_summary.json"))):
    s = json.load(open(path))
    converged.append((s["packing_meta"]["packing_density"], s["packing_meta"]["top_pressure_pa"] / 1e3,
                      s["zeta_bar_5"], s["frequency_hz"]))
converged.sort()

fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex="col")
for data, label, style in ((reference, "studies' protocol (7.5 steps per contact)", "o-"),
                           (converged, "converged (closed boxes at 10)", "s-")):
    phi = [d[0] for d in data]
    p = [d[1] for d in data]
    axes[0][0].plot(phi, [d[2] for d in data], style, label=label)
    axes[1][0].plot(phi, [d[3] for d in data], style)
    axes[0][1].semilogx(p, [d[2] for d in data], style)
    axes[1][1].semilogx(p, [d[3] for d in data], style)
axes[0][0].set_ylabel("zeta_bar_5")
axes[1][0].set_ylabel("frequency [Hz]")
axes[1][0].set_xlabel("packing density Phi")
axes[1][1].set_xlabel("plate pressure of the packing [kPa]")
axes[0][0].legend(fontsize=8)
for ax in axes.flat:
    ax.grid(True, alpha=0.3)
fig.suptitle("D50 1 mm, seed 1: the damper on the studies' packings and on converged ones")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(out)
