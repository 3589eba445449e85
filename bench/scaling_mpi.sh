#!/usr/bin/env bash
# Strong scaling of the decomposed powder against threads at the same core count (docs/scaling.md): the jammed
# packing of `pdamp bench dem` stepped by bench_distributed_dem as 1 rank x 1 thread, 1 rank x 2 threads and
# 2 ranks x 1 thread, the three alternating in each round.
#   bench/scaling_mpi.sh BUILD_DIR_WITH_MPI PACKING_FOLDER [ROUNDS] [STEPS] [BLOCKS]
# BUILD_DIR_WITH_MPI: a Release build with -DPDAMP_MPI=ON and benchmarks on; PACKING_FOLDER: `pdamp bench dem
# --out` of it (packing.csv). Run it on a quiet machine.
set -euo pipefail
build=$1 folder=$2 rounds=${3:-3} steps=${4:-200} blocks=${5:-5}
bench="$build/bench/bench_distributed_dem"
run() {  # ranks threads
  OMP_NUM_THREADS=$2 OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=false \
    mpirun -np "$1" --oversubscribe --allow-run-as-root --bind-to none "$bench" "$folder" "$steps" "$blocks"
}
for r in $(seq 1 "$rounds"); do
  echo "== round $r"
  run 1 1
  run 1 2
  run 2 1
done
