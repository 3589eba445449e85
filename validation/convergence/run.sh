#!/usr/bin/env bash
# Validation (not in CI; about 2.5 h on 2 threads): the convergence of the default damper's damping figures.
#   validation/convergence/run.sh [PACKINGS] [OUT]
# PACKINGS: the packings/ folder of a packing-density study (examples/studies/phi_d50_1mm.yaml) to reuse; without
# it the convergence study prepares its own. OUT (default results/convergence_default) receives convergence/
# (coupling tolerance, dt, Newton; about 25 min) and seeds/ (three packing seeds, each prepared; about 1.5 h).
# Both are studies, so a rerun resumes where the last one stopped.
set -euo pipefail
cd "$(dirname "$0")/../.."
pdamp=${PDAMP:-build/pdamp}
[ "$pdamp" = build/pdamp ] && make build > /dev/null
packings=${1:-}
out=${2:-results/convergence_default}
mkdir -p "$out/convergence"
if [ -n "$packings" ] && [ ! -e "$out/convergence/packings" ]; then cp -r "$packings" "$out/convergence/packings"; fi
"$pdamp" study validation/convergence/convergence.yaml --out "$out/convergence"
"$pdamp" study validation/convergence/seeds.yaml --out "$out/seeds"
