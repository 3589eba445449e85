#!/usr/bin/env python3
"""Overlays the rows of several pdamp studies (their study.csv files) against one collected or varied key.

    plot_studies.py --x packing_meta.top_pressure_pa --y zeta_1,zeta_bar_5 --log-x --out FILE.png \\
        "k_N x 1, Phi 0.50-0.60=docs/results/phi_protocol/study.csv" "k_N x 4=docs/results/phi_4k/study.csv"

Each study is one line through its ok rows, sorted by x; docs/results/README.md uses it to put studies that
reach the same plate pressure by different routes on one axis.
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows_of(path):
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("status", "ok") == "ok"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("studies", nargs="+", help="LABEL=study.csv")
    parser.add_argument("--x", required=True)
    parser.add_argument("--y", required=True, help="comma-separated keys, one panel each")
    parser.add_argument("--log-x", action="store_true")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    y_keys = [k for k in args.y.split(",") if k]
    fig, axes = plt.subplots(len(y_keys), 1, figsize=(8, 3.2 * len(y_keys)), sharex=True, squeeze=False)
    for spec in args.studies:
        label, _, path = spec.rpartition("=")
        rows = sorted(rows_of(path), key=lambda r: float(r[args.x]))
        xs = [float(r[args.x]) for r in rows]
        for ax, key in zip(axes[:, 0], y_keys):
            ax.plot(xs, [float(r[key]) for r in rows], "o-", label=label)
    for ax, key in zip(axes[:, 0], y_keys):
        ax.set_ylabel(key)
        ax.grid(True, alpha=0.3)
        if args.log_x:
            ax.set_xscale("log")
    axes[0, 0].legend(fontsize="small")
    axes[-1, 0].set_xlabel(args.x)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
