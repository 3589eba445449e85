#!/usr/bin/env python3
"""Re-analyse finished runs with this pdamp's decay analysis, without running them again.

    scripts/reanalyze.py [--pdamp PATH] [--dry-run] RUN_DIR...

Each RUN_DIR is a damper or structure run folder (its monitor.csv and summary.json). The analysis of
`pdamp analyze --partial` (docs/analysis.md) replaces zeta_1, zeta_2, zeta_bar_5, frequency_hz and the
`damping` block of summary.json; `reanalysed` records the date and the values replaced. The file is written
under a temporary name and renamed into place. Every change is printed; --dry-run prints and writes nothing.
A study over such folders rebuilds its tables and plots from them when it is run again (it skips the
variants that are done, docs/study.md).
"""
import argparse
import datetime
import json
import os
import subprocess
import sys

KEYS = ("zeta_1", "zeta_2", "zeta_bar_5", "frequency_hz")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="run folders")
    parser.add_argument("--pdamp", default=os.path.join(os.path.dirname(__file__), "..", "build", "pdamp"))
    parser.add_argument("--dry-run", action="store_true")
    args = parser.parse_args()
    failed = 0
    for run in args.runs:
        summary_path = os.path.join(run, "summary.json")
        monitor = os.path.join(run, "monitor.csv")
        if not (os.path.isfile(summary_path) and os.path.isfile(monitor)):
            print(f"{run}: no summary.json and monitor.csv, skipped", file=sys.stderr)
            failed += 1
            continue
        with open(summary_path) as f:
            summary = json.load(f)
        if summary.get("status") != "ok" or "damping" not in summary:
            print(f"{run}: status {summary.get('status')!r}, no damping to re-analyse, skipped", file=sys.stderr)
            continue
        # The release time is read from config.resolved.yaml beside monitor.csv, as the run did.
        out = subprocess.run([args.pdamp, "analyze", monitor, "--partial"], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"{run}: pdamp analyze failed: {out.stderr.strip()}", file=sys.stderr)
            failed += 1
            continue
        damping = json.loads(out.stdout)
        before = {k: summary.get(k) for k in KEYS}
        changes = [f"{k} {before[k]} -> {damping.get(k)}" for k in KEYS if before[k] != damping.get(k)]
        print(f"{run}: " + ("; ".join(changes) if changes else "unchanged"))
        if args.dry_run or not changes:
            continue
        for k in KEYS:
            summary[k] = damping.get(k)
        summary["damping"] = {k: v for k, v in damping.items() if k not in ("monitor", "component", "start_from")}
        summary.setdefault("reanalysed", []).append(
            {"date": datetime.date.today().isoformat(), "replaced": before})
        partial = summary_path + f".{os.getpid()}.part"
        with open(partial, "w") as f:
            json.dump(summary, f, indent=2)
            f.write("\n")
        os.replace(partial, summary_path)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
