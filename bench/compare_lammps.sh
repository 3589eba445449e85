#!/usr/bin/env bash
# Runs the powder benchmark of issue 2 in pdamp and in LAMMPS on the identical jammed packing, walls, contact law
# and time step, and prints both throughputs (particle-steps per second) and their ratio, for 1 and 2 cores.
#
#   bench/compare_lammps.sh [--particles N] [--steps N] [--rounds N]
#
# LAMMPS is Debian's package `lammps` (installed here if missing), with pair_style gran/hooke/history and
# fix wall/gran hooke/history. It has no OpenMP package, so 2 cores means 2 MPI ranks; pdamp uses 2 OpenMP
# threads. The measurements alternate between the codes, and the medians are reported (the machine is shared).
set -euo pipefail
cd "$(dirname "$0")/.."

particles=32000
steps=400
rounds=3
while [ $# -gt 0 ]; do
  case "$1" in
    --particles) particles=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    *) echo "usage: $0 [--particles N] [--steps N] [--rounds N]" >&2; exit 2 ;;
  esac
done

if ! command -v lmp > /dev/null; then
  echo "compare_lammps: installing Debian's lammps package"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps > /dev/null
fi
make build > /dev/null 2>&1 || { echo "compare_lammps: make build failed" >&2; exit 1; }

out="results/bench_dem_${particles}"
mkdir -p "$out"
# Builds (or reuses) the packing, writes packing.data and in.bench for LAMMPS, and a first pdamp measurement.
build/pdamp bench dem --particles "$particles" --steps "$steps" --repeats 3 --threads 1,2 --out "$out" > "$out/pdamp_0.log"

lammps_rate() {  # ranks -> particle-steps/s of the timed run (the last "Loop time" line)
  local ranks=$1 log="$out/lammps_$1.log"
  if [ "$ranks" -eq 1 ]; then
    (cd "$out" && lmp -in in.bench -log none > "lammps_$ranks.log" 2>&1)
  else
    (cd "$out" && mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in in.bench -log none > "lammps_$ranks.log" 2>&1)
  fi
  awk '/^Loop time/ {t=$4; n=$9; a=$12} END {printf "%.6g\n", n*a/t}' "$log"
}
pdamp_rate() {  # threads -> particle-steps/s
  build/pdamp bench dem --particles "$particles" --steps "$steps" --repeats 3 --threads "$1" --out "$out" \
    | awk -v t="$1" '$0 ~ "threads " t ":" {print $7}'
}
median() { sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }

declare -A samples
for round in $(seq 1 "$rounds"); do
  for cores in 1 2; do
    p=$(pdamp_rate "$cores")
    l=$(lammps_rate "$cores")
    samples[pdamp_$cores]+="$p "
    samples[lammps_$cores]+="$l "
    # The ratio within a round: the machine's speed drifts over minutes, less between two neighbouring runs.
    samples[ratio_$cores]+="$(awk -v p="$p" -v l="$l" 'BEGIN {printf "%.4f", p / l}') "
    echo "round $round, $cores core(s): pdamp $p, LAMMPS $l" >&2
  done
done

echo "compare_lammps: $particles particles, jammed packing (see $out/packing_box.yaml), $steps steps per sample, $rounds rounds"
printf "%-6s %22s %22s %8s %22s\n" cores "pdamp [p-steps/s]" "LAMMPS [p-steps/s]" ratio "median round ratio"
for cores in 1 2; do
  p=$(echo "${samples[pdamp_$cores]}" | tr ' ' '\n' | grep . | median)
  l=$(echo "${samples[lammps_$cores]}" | tr ' ' '\n' | grep . | median)
  r=$(echo "${samples[ratio_$cores]}" | tr ' ' '\n' | grep . | median)
  awk -v c="$cores" -v p="$p" -v l="$l" -v r="$r" 'BEGIN {printf "%-6s %22.4g %22.4g %8.2f %22.2f\n", c, p, l, p / l, r}'
done
