#!/usr/bin/env bash
# The packing preparation on ranks against threads at the same core count (docs/scaling.md, "The preparation
# on ranks"): the whole protocol of examples/packing_quick.yaml (the paper's powder scaled to D50 = 2.5 mm in
# the paper's cavity, about 2,200 particles; grid drop, settling, compression, closing and rest), and the same
# powder at D50 = 1.25 mm (about 17,000 particles) stopped after 20,000 steps of its deposition. Each set-up,
# 1 rank x 1 thread, 1 rank x 2 threads and 2 ranks x 1 thread, alternating in each round; the whole command's
# wall time, and for the whole protocol the summary's steps.
#   bench/scaling_prepare_mpi.sh BUILD_DIR_WITH_MPI SOURCE_DIR SCRATCH [ROUNDS]
# Run it on a quiet machine.
set -euo pipefail
build=$1 source=$2 scratch=$3 rounds=${4:-2}
pdamp="$build/pdamp"
mkdir -p "$scratch"
sed 's/d50: 2.5e-3/d50: 1.25e-3/' "$source/examples/packing_quick.yaml" > "$scratch/packing_17k.yaml"
run() {  # ranks threads label case extra...
  local ranks=$1 threads=$2 label=$3 case=$4
  shift 4
  local out="$scratch/out_$(basename "$case" .yaml)_${ranks}x${threads}.csv"
  rm -f "${out%.csv}".*
  local start end
  start=$(date +%s.%N)
  OMP_NUM_THREADS=$threads mpirun -np "$ranks" --oversubscribe --allow-run-as-root --bind-to none \
    "$pdamp" prepare "$case" --out "$out" --threads "$threads" --quiet --no-plot "$@" || true
  end=$(date +%s.%N)
  /usr/bin/python3 - "$label" "$(basename "$case")" "${out%.csv}.summary.json" "$start" "$end" <<'PY'
import json, sys
s = json.load(open(sys.argv[3]))
wall = float(sys.argv[5]) - float(sys.argv[4])
steps = s.get("n_steps") or s.get("checkpoint_step")
print(f"{sys.argv[2]} {sys.argv[1]}: {wall:.2f} s whole command, status {s['status']}, {steps} steps, "
      f"{1e3 * wall / steps:.3f} ms/step")
PY
}
for r in $(seq 1 "$rounds"); do
  echo "== round $r"
  for setup in "1 1 1-rank-x-1-thread" "1 2 1-rank-x-2-threads" "2 1 2-ranks-x-1-thread"; do
    set -- $setup
    run "$1" "$2" "$3" "$source/examples/packing_quick.yaml"
  done
  for setup in "1 1 1-rank-x-1-thread" "1 2 1-rank-x-2-threads" "2 1 2-ranks-x-1-thread"; do
    set -- $setup
    run "$1" "$2" "$3" "$scratch/packing_17k.yaml" --stop-after-step 20000 --checkpoint-minutes 0
  done
done
