#!/usr/bin/env bash
# The scaling tables of docs/performance.md (issue 12): the coupled step's cost and split (bench_coupled_step)
# against particle count, mesh size and threads. Run it on a quiet machine: nothing else may run beside it.
#   bench/scaling.sh [OUT=results/scaling] [ROUNDS=5] [STEPS=20]
# Rows:
#   particles: D50 2 mm (about 4,200), 1 mm (34,000), 0.5 mm (270,000) and 0.25 mm (2.2 million) at h = 1 mm,
#              2 threads. The 1 mm packing is PACKING_1MM (a packing file of `pdamp prepare`, e.g. the 0.58 one
#              of examples/packing_phi.yaml) or else the bench's jammed packing at 0.58; the 0.5 and 0.25 mm ones
#              are it scaled by 1/2 and 1/4 and tiled 2 x 2 x 2 and 4 x 4 x 4 (bench/tile_packing.py). The 2 mm
#              packing is PACKING_2MM (e.g. the 0.58 one of validation/prep_shortcuts) or else jammed at 0.58
#              with the protocol's compression friction 0.15 (with the powder's 0.4 it jams first, at 0.47 mm overlap);
#   mesh:      h = 2 mm (walls one element thick, cavity 16 x 16 mm), 1 mm, 0.5 mm with D50 1 mm, 2 threads;
#   threads:   1 and 2 with D50 1 mm, h = 1 mm.
# Each run's output goes to OUT/<row>.txt; the last lines of each are the split (docs/performance.md).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/scaling}
rounds=${2:-5}
steps=${3:-20}
bench=build/bench/bench_coupled_step
[ -x "$bench" ] || make build > /dev/null
mkdir -p "$out"
run() {  # name, env..., -- args
  local name=$1; shift
  echo "== $name" >&2
  /usr/bin/time -v env "$@" 2> "$out/$name.time" > "$out/$name.txt" || { cat "$out/$name.time" >&2; return 1; }
  grep -E "Maximum resident" "$out/$name.time" >> "$out/$name.txt"
  tail -4 "$out/$name.txt" >&2
}
if [ -n "${PACKING_2MM:-}" ]; then
  run d50_2 PDAMP_D50_MM=2 "$bench" "$PACKING_2MM" "$rounds" "$steps" 2
else
  run d50_2 PDAMP_D50_MM=2 PDAMP_JAM_FRICTION=0.15 "$bench" jammed:0.58 "$rounds" "$steps" 2
fi
if [ -n "${PACKING_1MM:-}" ]; then
  p1=$PACKING_1MM
  run d50_1.0 PDAMP_D50_MM=1.0 "$bench" "$p1" "$rounds" "$steps" 2
else
  p1=$out/jammed_1mm.csv
  run d50_1.0 PDAMP_D50_MM=1.0 PDAMP_WRITE_PACKING="$p1" "$bench" jammed:0.58 "$rounds" "$steps" 2
fi
python3 bench/tile_packing.py "$p1" "$out/tiled_0.5mm.csv" --n 2 >&2
run d50_0.5_tiled PDAMP_D50_MM=0.5 "$bench" "$out/tiled_0.5mm.csv" "$rounds" "$steps" 2
python3 bench/tile_packing.py "$p1" "$out/tiled_0.25mm.csv" --n 4 >&2
run d50_0.25_tiled PDAMP_D50_MM=0.25 "$bench" "$out/tiled_0.25mm.csv" "$rounds" "$steps" 2
run h_2 PDAMP_MESH_MM=2 "$bench" jammed:0.58 "$rounds" "$steps" 2
run h_1 "$bench" "$p1" "$rounds" "$steps" 2
run h_0.5 PDAMP_MESH_MM=0.5 "$bench" "$p1" "$rounds" "$steps" 2
run threads_1 "$bench" "$p1" "$rounds" "$steps" 1
run threads_2 "$bench" "$p1" "$rounds" "$steps" 2
