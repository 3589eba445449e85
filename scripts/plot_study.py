#!/usr/bin/env python3
"""Plots a pdamp study (study.csv and the variants' folders) to PNG.

--decay FILE  the monitor displacement against time of every variant, overlaid (variants/<label>/monitor.csv)
--trend FILE  each --y key against the varied key --x: one line per combination of the --group keys, the mean
              over the rows sharing an x (seeds) with min/max error bars
--spread K=V  (with --trend) a seed spread measured elsewhere, e.g. zeta_1=0.0128,zeta_bar_5=0.0112 (the largest
              minus the smallest of three packing seeds, docs/results/README.md): a point of one realisation gets
              an error bar of that length, centred on it
Rows whose status is not ok are left out when study.csv has a status column.
"""
import argparse
import csv
import os
import sys


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def ok_rows(rows):
    return [r for r in rows if r.get("status", "ok") == "ok"]


def read_monitor(path, component):
    t, u = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t.append(1e3 * float(row["t"]))
            u.append(1e3 * float(row[component]))
    return t, u


def plot_decay(plt, rows, variants_dir, component, png_path):
    fig, ax = plt.subplots(figsize=(9, 5))
    n_lines = 0
    for row in ok_rows(rows):
        path = os.path.join(variants_dir, row["label"], "monitor.csv")
        if not os.path.isfile(path):
            continue
        t, u = read_monitor(path, component)
        ax.plot(t, u, linewidth=0.9, label=row["label"])
        n_lines += 1
    if n_lines == 0:
        plt.close(fig)
        print("plot_study.py: no monitor.csv of a finished variant, decay plot skipped", file=sys.stderr)
        return
    ax.set_xlabel("t [ms]")
    ax.set_ylabel(f"monitor {component} [mm]")
    ax.set_title("decay of the monitor displacement")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7, ncol=max(1, n_lines // 12))
    fig.tight_layout()
    # Written beside and renamed into place: a killed plot never leaves half a PNG.
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    plt.close(fig)


def error_bars(by_x, xs, spread=None):
    """Mean, and the distances down to the smallest and up to the largest value, of the values at each x of xs;
    a point of one value gets half the given seed spread on either side, when one is given."""
    mean = [sum(by_x[x]) / len(by_x[x]) for x in xs]
    low = [m - min(by_x[x]) for m, x in zip(mean, xs)]
    high = [max(by_x[x]) - m for m, x in zip(mean, xs)]
    if spread is not None:
        low = [spread / 2 if len(by_x[x]) == 1 else d for d, x in zip(low, xs)]
        high = [spread / 2 if len(by_x[x]) == 1 else d for d, x in zip(high, xs)]
    return mean, low, high


def plot_trend(plt, rows, x_key, y_keys, group_keys, png_path, spread=None):
    spread = spread or {}
    rows = ok_rows(rows)
    x_numeric = all(number(r[x_key]) is not None for r in rows)
    categories = []  # x values in order of appearance when they are not numbers (e.g. gravity vectors)
    for r in rows:
        if r[x_key] not in categories:
            categories.append(r[x_key])
    x_of = (lambda text: number(text)) if x_numeric else (lambda text: float(categories.index(text)))
    fig, axes = plt.subplots(len(y_keys), 1, figsize=(8, 3.2 * len(y_keys)), sharex=True, squeeze=False)
    n_points = 0
    for ax, y_key in zip(axes[:, 0], y_keys):
        groups = {}
        for r in rows:
            y = number(r.get(y_key))
            if y is None:
                continue
            group = tuple(r[k] for k in group_keys)
            groups.setdefault(group, {}).setdefault(r[x_key], []).append(y)
        for group, by_x in groups.items():
            xs = sorted(by_x, key=x_of)
            mean, low, high = error_bars(by_x, xs, spread.get(y_key))
            label = ", ".join(f"{k} = {v}" for k, v in zip(group_keys, group)) or None
            # Categories (e.g. gravity vectors) have no order between them: markers only, no connecting line.
            ax.errorbar([x_of(x) for x in xs], mean, yerr=[low, high], marker="o", capsize=3, label=label,
                        linestyle="-" if x_numeric else "none")
            n_points += len(xs)
        ax.set_ylabel(y_key)
        ax.grid(True, alpha=0.3)
        if group_keys and groups:
            ax.legend(loc="best", fontsize=7)
    if n_points == 0:
        plt.close(fig)
        print("plot_study.py: no values to plot against " + x_key + ", trend plot skipped", file=sys.stderr)
        return
    bottom = axes[-1, 0]
    bottom.set_xlabel(x_key)
    if not x_numeric:
        bottom.set_xticks(range(len(categories)))
        bottom.set_xticklabels(categories, rotation=20, fontsize=8)
    else:
        # Positive values over more than two decades (plate pressures from 30 Pa to 30 kPa): a log axis, so
        # that the small ones do not crowd at zero.
        xs = [number(r[x_key]) for r in rows]
        if xs and min(xs) > 0 and max(xs) > 100 * min(xs):
            bottom.set_xscale("log")
    note = " (mean, min to max over seeds)" if "seed" in rows[0] else ""
    if spread:
        note = " (error bars: a seed spread measured elsewhere)"
    axes[0, 0].set_title(f"against {x_key}" + note)
    fig.tight_layout()
    # Written beside and renamed into place: a killed plot never leaves half a PNG.
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    plt.close(fig)


def parse_spread(text):
    spread = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        if number(value) is None or number(value) < 0:
            raise SystemExit(f"plot_study.py: --spread {item!r}: expected KEY=VALUE with VALUE a number >= 0")
        spread[key] = number(value)
    return spread


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study_csv")
    parser.add_argument("variants_dir")
    parser.add_argument("--x", required=True, help="varied key on the x axis of the trend plot")
    parser.add_argument("--y", default="", help="comma-separated collected keys of the trend plot")
    parser.add_argument("--group", default="", help="comma-separated other varied keys: one line per combination")
    parser.add_argument("--component", default="ux", help="monitor.csv column of the decay plot")
    parser.add_argument("--decay", help="PNG of the decay curves")
    parser.add_argument("--trend", help="PNG of the collected values against x")
    parser.add_argument("--spread", default="", help="KEY=VALUE,...: seed spreads for single-realisation points")
    args = parser.parse_args()
    spread = parse_spread(args.spread)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_study.py: warning: python3-matplotlib is not installed, no plots "
              "(study.csv and study.md are written; apt-get install python3-matplotlib)", file=sys.stderr)
        return 3
    with open(args.study_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"{args.study_csv}: no rows", file=sys.stderr)
        return 1
    if args.decay:
        plot_decay(plt, rows, args.variants_dir, args.component, args.decay)
    if args.trend and args.y:
        plot_trend(plt, rows, args.x, [k for k in args.y.split(",") if k],
                   [k for k in args.group.split(",") if k], args.trend, spread)
    return 0


if __name__ == "__main__":
    sys.exit(main())
