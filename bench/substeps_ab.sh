#!/usr/bin/env bash
# The default damper run (issue 12's target: at most 180 s on 2 threads) with 1 and with M powder steps per
# structural step (coupling.substeps, docs/coupling.md), alternating, on a quiet machine: nothing else may run
# beside it.
#   bench/substeps_ab.sh PACKING [ROUNDS=1] [M=4] [OUT=results/substeps_ab]
# PACKING: the packing file, e.g. the 0.58 one of the packing-density study (<study out>/packings/
# packing_phi0.580.csv). Each round runs substeps 1 and then M, whole runs of 12,000 powder steps with the
# default output; prints each run's wall time and its split (setup, particles, faces, structure, output) from
# summary.json, then the median of each and their ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
packing=$(realpath "$1")
rounds=${2:-1}
m=${3:-4}
out=${4:-results/substeps_ab}
pdamp=${PDAMP:-build/pdamp}
[ "$pdamp" = build/pdamp ] && make build > /dev/null
mkdir -p "$out"
for substeps in 1 "$m"; do
  sed -e "s#\"{prepared}/packing_phi0.580.csv\"#\"$packing\"#" \
      -e "s#coupling: {tolerance: 1.0e-3, predictor: taylor}#coupling: {tolerance: 1.0e-3, predictor: taylor, substeps: $substeps}#" \
      examples/studies/damper_prepared_base.yaml > "$out/m$substeps.yaml"
  grep -q "substeps: $substeps" "$out/m$substeps.yaml" || { echo "could not set substeps in $out/m$substeps.yaml" >&2; exit 1; }
done
for ((round = 1; round <= rounds; ++round)); do
  for substeps in 1 "$m"; do
    run="$out/m${substeps}_r$round"
    rm -rf "$run"
    "$pdamp" run "$out/m$substeps.yaml" --out "$run" --threads 2 --quiet --no-plot > "$run.log" 2>&1
    python3 - "$run/summary.json" "$substeps" "$round" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["coupling"]
parts = (f"setup {s['setup_s']:.1f}, particles {c['particle_s']:.1f}, faces {c['face_s']:.1f}, structure "
         f"{c['structure_s']:.1f} (solve {c['solve_s']:.1f}), restore {c['restore_s']:.1f}, output {s['output_s']:.1f}")
print(f"substeps {sys.argv[2]} round {sys.argv[3]}: wall {s['wall_s']:.1f} s, zeta_bar_5 {s['zeta_bar_5']:.4g}; {parts}")
PY
  done
done | tee "$out/runs.txt"
python3 - "$out/runs.txt" "$m" <<'PY'
import re, statistics, sys
walls = {}
for line in open(sys.argv[1]):
    m = re.match(r"substeps (\d+) round \d+: wall ([\d.]+) s", line)
    if m:
        walls.setdefault(m.group(1), []).append(float(m.group(2)))
one, many = statistics.median(walls["1"]), statistics.median(walls[sys.argv[2]])
print(f"median wall: substeps 1 {one:.1f} s, substeps {sys.argv[2]} {many:.1f} s, ratio {many / one:.3f}")
PY
