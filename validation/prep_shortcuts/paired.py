#!/usr/bin/env python3
"""Paired comparison of preparation variants with the reference, seed by seed (validation/prep_shortcuts/run.sh).

  paired.py OUT [--reference NAME] VARIANT [VARIANT...]

OUT holds the reference's seed1, seed2, seed3 and, per variant, VARIANT_s1, VARIANT_s2, VARIANT_s3 (preparation
folders). With --reference NAME the pairs are made with NAME_s1, NAME_s2, NAME_s3 instead (a ramp at 10 steps
per contact against the step at 10, say); the scale stays the reference's seed spread. A variant on seed s differs from the reference on seed s only from its change on, so the pair shows
what the change does; the seeds' spread (largest minus smallest of the reference's three) is the scale, as the
rule of docs/prepare.md asks. Prints, as Markdown, per target and statistic the reference's three values, their
spread, and per variant its three changes and their mean as fractions of the spread; then each variant's
closings and rests, their work against the reference's (simulated rest time x particles: a variant at another dt
takes as many more steps as its dt is shorter), and its largest change. A
variant that failed at a target (the closing jammed, say) is read from the packing files it wrote before.
"""
import json
import os
import re
import sys

TARGETS = (0.50, 0.52, 0.54, 0.56, 0.58)
STATS = [("top_pressure_pa", "top_pressure", "plate pressure [Pa]", "{:.4g}"),
         ("mean_coordination", "mean_coordination", "coordination", "{:.3f}"),
         ("sliding_fraction", "sliding_fraction", "sliding fraction", "{:.3f}"),
         ("profile", "density_profile", "profile: largest slice - mean", "{:.4f}")]


def deviation(profile):
    mean = sum(profile) / len(profile)
    return max(abs(x - mean) for x in profile)


def header(path):
    """The `# key: value` lines of a packing file, as numbers or lists (the rest as text)."""
    out = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, _, value = line[2:].strip().partition(": ")
            try:
                out[key] = json.loads(value)
            except ValueError:
                out[key] = value
    return out


def load(folder):
    """Per target: the statistics, the closing and rest time, the particle count; None where it has none. A
    folder that is not there is read from its committed records: FOLDER_summary.json, and for a failed run
    FOLDER_packings.json (the headers of the packing files it wrote; docs/results/prep_shortcuts)."""
    path = os.path.join(folder, "summary.json")
    if not os.path.exists(path):
        path = folder + "_summary.json"
    if not os.path.exists(path):
        return None
    with open(path) as f:
        summary = json.load(f)
    out = {}
    if summary.get("status") == "ok":
        for p in summary["packings"]:
            t = round(p["target_packing_density"], 2)
            out[t] = {"top_pressure_pa": p["top_pressure_pa"], "mean_coordination": p["mean_coordination"],
                      "sliding_fraction": p["sliding_fraction"], "profile": deviation(p["density_profile"]),
                      "rest": p["relaxation_time_s"], "n": p["n_particles"]}
        return out
    headers = None
    if not os.path.isdir(folder) and os.path.exists(folder + "_packings.json"):
        with open(folder + "_packings.json") as f:
            headers = json.load(f)
    for name in summary.get("packing_files", []):
        h = headers[name] if headers is not None else header(os.path.join(folder, name))
        t = round(h["target_packing_density"], 2)
        rest = re.search(r"relaxation_time: ([0-9.eE+-]+)", str(h.get("preparation", "")))
        out[t] = {"top_pressure_pa": h["top_pressure"], "mean_coordination": h["mean_coordination"],
                  "sliding_fraction": h["sliding_fraction"], "profile": deviation(h["density_profile"]),
                  "rest": float(rest.group(1)) if rest else None, "n": h["n_particles"]}
    out["failed"] = summary.get("reason", "")
    return out


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    out, variants = sys.argv[1], sys.argv[2:]
    base = {s: load(os.path.join(out, f"seed{s}")) for s in (1, 2, 3)}
    if any(r is None for r in base.values()):
        raise SystemExit(f"{out}: the reference's seed1, seed2 and seed3 are needed")
    ref = base
    if variants[0] == "--reference":
        name, variants = variants[1], variants[2:]
        ref = {s: load(os.path.join(out, f"{name}_s{s}")) or {} for s in (1, 2, 3)}
    runs = {v: {s: load(os.path.join(out, f"{v}_s{s}")) for s in (1, 2, 3)} for v in variants}
    print("| target | statistic | reference, seeds 1 / 2 / 3 | spread | " +
          " | ".join(f"{v}: change / spread, seeds 1 / 2 / 3 (mean)" for v in variants) + " |")
    print("|" + " --- |" * (4 + len(variants)))
    worst = {v: (0.0, "") for v in variants}
    for t in TARGETS:
        for key, _, label, fmt in STATS:
            scale = [base[s][t][key] for s in (1, 2, 3)]
            spread = max(scale) - min(scale)
            values = [ref[s][t][key] if t in ref[s] else float("nan") for s in (1, 2, 3)]
            cells = []
            for v in variants:
                changes = []
                for s in (1, 2, 3):
                    run = runs[v][s]
                    if run is None or t not in run or t not in ref[s]:
                        changes.append(None)
                        continue
                    changes.append((run[t][key] - ref[s][t][key]) / spread)
                known = [c for c in changes if c is not None]
                mean = sum(known) / len(known) if known else None
                for c in known + ([mean] if mean is not None else []):
                    if abs(c) > worst[v][0]:
                        worst[v] = (abs(c), f"{label} at {t:.2f}")
                text = " / ".join("-" if c is None else f"{c:+.2f}" for c in changes)
                cells.append(text + ("" if mean is None else f" ({mean:+.2f})"))
            print(f"| {t:.2f} | {label} | " + " / ".join(fmt.format(x) for x in values) +
                  f" | {fmt.format(spread)} | " + " | ".join(cells) + " |")
    print()
    for v in variants:
        rests, ratios, failures = [], [], []
        for s in (1, 2, 3):
            run = runs[v][s]
            if run is None:
                failures.append(f"seed {s} not run")
                continue
            if "failed" in run:
                failures.append(f"seed {s} failed: {run['failed']}")
                continue
            common = [t for t in TARGETS if t in run and t in ref[s] and ref[s][t]["rest"] is not None]
            rests.append("/".join(f"{run[t]['rest']:.3f}" for t in TARGETS if t in run))
            if common:
                ratios.append(sum(run[t]["rest"] * run[t]["n"] for t in common) /
                              sum(ref[s][t]["rest"] * ref[s][t]["n"] for t in common))
        line = f"- {v}: largest change {worst[v][0]:.2f} of the spread ({worst[v][1]})"
        if rests:
            line += f"; closings and rests {', '.join(rests)} s"
        if ratios:
            line += ", their work against the reference's " + ", ".join(f"{r:.2f}" for r in ratios)
        if failures:
            line += "; " + "; ".join(failures)
        print(line)
    print("- reference closings and rests: " + ", ".join(
        "/".join(f"{ref[s][t]['rest']:.3f}" for t in TARGETS if t in ref[s] and ref[s][t]["rest"] is not None)
        for s in (1, 2, 3)) + " s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
