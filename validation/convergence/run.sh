#!/usr/bin/env bash
# Validation (not in CI; about 2 h on 2 threads): the convergence of the default damper's damping figures.
#   validation/convergence/run.sh [PACKINGS] [OUT]
# PACKINGS: the packings/ folder of the packing-density study (examples/studies/phi_d50_1mm.yaml, seed 1) to
# reuse; without it the convergence study prepares its own. OUT (default results/convergence_default) receives:
# - convergence/: coupling tolerance 1e-5, dt 1.25 us, strict Newton tolerances, one at a time, on the 0.58
#   packing (validation/convergence/convergence.yaml; about 25 min). Its reference is the packing-density
#   study's 0.58 variant.
# - seed2/, seed3/: examples/packing_phi.yaml prepared with seeds 2 and 3 (sizes, grid offsets, initial
#   velocities; all eleven targets, about 30 min each), and the default damper on each one's 0.58 packing
#   (about 6 min each). The other targets' packings are there for the seed spread of the whole curve.
# All are studies, so a rerun resumes where the last one stopped. JOBS=2 runs two cases side by side with one
# thread each (the convergence variants, then both seeds at once): about a quarter more cases per hour than
# one case on two threads, with the wall times of the runs no longer those of a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
pdamp=${PDAMP:-build/pdamp}
[ "$pdamp" = build/pdamp ] && make build > /dev/null
jobs=${JOBS:-1}
threads=$((2 / jobs))
[ "$threads" -ge 1 ] || threads=1
packings=${1:-}
out=${2:-results/convergence_default}
mkdir -p "$out/convergence"
if [ -n "$packings" ] && [ ! -e "$out/convergence/packings" ]; then cp -r "$packings" "$out/convergence/packings"; fi
seed_study() {
  local seed=$1
  local dir="$out/seed$seed"
  mkdir -p "$dir"
  sed "s/^kind: packing$/kind: packing\nseed: $seed/" examples/packing_phi.yaml > "$dir/packing_phi.yaml"
  cat > "$dir/study.yaml" <<YAML
# The packing-density protocol with packing seed $seed; the default damper on its 0.58 packing.
kind: study
base: $root/examples/studies/damper_prepared_base.yaml
prepare: packing_phi.yaml
vary:
  packing.file: ["{prepared}/packing_phi0.580.csv"]
label: "seed${seed}_{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, packing_meta.sliding_fraction,
          zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, energy.dissipated_friction,
          energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
YAML
  "$pdamp" study "$dir/study.yaml" --out "$dir/study" --threads "$threads" > "$dir/study.log" 2>&1
}
if [ "$jobs" -ge 2 ]; then
  seed_study 2 & seed_study 3 & wait
else
  seed_study 2; seed_study 3
fi
tail -n 3 "$out"/seed*/study.log
# The convergence study after the seeds: its variants are short and resume one by one, the seeds' preparations
# are long and start again from the beginning when stopped.
"$pdamp" study validation/convergence/convergence.yaml --out "$out/convergence" --jobs "$jobs" --threads "$threads"
