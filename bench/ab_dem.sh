#!/usr/bin/env bash
# Compares pdamp builds on the DEM benchmark, alternating them so that the shared machine's drift hits all
# alike (docs/performance.md). Uses the packing of bench/compare_lammps.sh (results/bench_dem_32000/).
#
#   bench/ab_dem.sh THREADS ROUNDS BINARY...      e.g. bench/ab_dem.sh 1 5 /tmp/pdamp_old build/pdamp
#
# Prints, per binary, the median over the rounds of each run's median block rate, the best block, and all runs.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 3 ] || { echo "usage: $0 THREADS ROUNDS BINARY..." >&2; exit 2; }
threads=$1 rounds=$2
shift 2
out=results/bench_dem_32000
[ -f "$out/packing.csv" ] || { echo "ab_dem: no packing in $out; run bench/compare_lammps.sh first" >&2; exit 1; }
declare -A best medians
for _ in $(seq "$rounds"); do
  for binary in "$@"; do
    line=$("$binary" bench dem --particles 32000 --steps 100 --repeats 7 --threads "$threads" --out "$out" 2>&1 \
      | grep "threads $threads:")
    medians[$binary]+="$(echo "$line" | awk '{print $7}') "
    best[$binary]+="$(echo "$line" | sed 's/.*max \([0-9.e+]*\)).*/\1/') "
  done
done
for binary in "$@"; do
  median=$(echo "${medians[$binary]}" | tr ' ' '\n' | grep . | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}')
  top=$(echo "${best[$binary]}" | tr ' ' '\n' | grep . | sort -g | tail -1)
  echo "$binary: median $median particle-steps/s, best block $top; runs: ${medians[$binary]}"
done
