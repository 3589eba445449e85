#!/usr/bin/env bash
# Strong scaling of the coupled damper on ranks against threads at the same core count (docs/scaling.md): the
# paper's beam (80,133 free DOFs, hex8 of 1 mm) with its cavity filled by 35,640 spheres of 1 mm on a 1 mm grid
# (Phi 0.52; a timing case, not a study's packing), the first 300 steps of the paper's load ramp, run by
# `pdamp run` as 1 rank x 1 thread, 1 rank x 2 threads and 2 ranks x 1 thread, alternating in each round. Each
# run's summary.json gives ms_per_step (set-up excluded) and the split of the coupled step.
#   bench/scaling_coupled_mpi.sh BUILD_DIR_WITH_MPI SCRATCH [ROUNDS]
# Run it on a quiet machine.
set -euo pipefail
build=$1 scratch=$2 rounds=${3:-3}
pdamp="$build/pdamp"
mkdir -p "$scratch"
cat > "$scratch/grid_damper.yaml" <<'CASE'
kind: damper
threads: 1
time: {dt: 2.5e-6, duration: 7.5e-4, rho_inf: 0.8}
mesh:
  box:
    size: [0.020, 0.020, 0.132]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.002], size: [0.018, 0.018, 0.110]}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp:
  - {node_set: clamp}
loads:
  - face_set: load
    pressure: 1.0e5
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27}
packing:
  generate:
    distribution: {d50: 1.0e-3}
    arrangement: grid
    region: {min: [0.001, 0.001, 0.002], max: [0.019, 0.019, 0.112]}
analysis: {from: 0.0}
output: {snapshot_interval: 0}
CASE
report() {  # label folder
  /usr/bin/python3 - "$1" "$2/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2])); c = s["coupling"]; n = s["n_steps"]
r = s.get("interface_reduction", {})
print(f"{sys.argv[1]}: {s['ms_per_step']:.2f} ms/step (rank 0: particles {1e3 * c['particle_s'] / n:.2f}, faces "
      f"{1e3 * c['face_s'] / n:.2f}, structure {1e3 * c['structure_s'] / n:.2f} ms/step); set-up {s['setup_s']:.1f} s; "
      f"{s['n_particles']} particles; reduction {r}")
PY
}
run() {  # ranks threads label
  local out="$scratch/run_$3"
  rm -rf "$out"
  OMP_NUM_THREADS=$2 OPENBLAS_NUM_THREADS=$2 mpirun -np "$1" --oversubscribe --allow-run-as-root --bind-to none \
    "$pdamp" run "$scratch/grid_damper.yaml" --out "$out" --threads "$2" --quiet --no-plot
  report "$3" "$out"
}
for r in $(seq 1 "$rounds"); do
  echo "== round $r"
  run 1 1 "1 rank x 1 thread"
  run 1 2 "1 rank x 2 threads"
  run 2 1 "2 ranks x 1 thread"
done
