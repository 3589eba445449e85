#!/usr/bin/env bash
# Validation (not in CI; ~10 min): the paper's empty beam (examples/beam_empty.yaml, h = 1 mm, 80,133 free DOFs)
# is loaded, released at 6 ms and oscillates freely until 30 ms. The frequency measured from monitor.csv (zero
# crossings of u_x about its mean after the release) must agree with `pdamp modes` within 0.5 %.
set -euo pipefail
cd "$(dirname "$0")/.."
make build > /dev/null 2>&1
out=${1:-results/validation_beam_free_vibration}
build/pdamp run examples/beam_empty.yaml --out "$out" --quiet
build/pdamp modes examples/beam_empty.yaml --count 2 --threads 2 > "$out/modes.csv"
/usr/bin/python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f"{out}/monitor.csv")))
t = [float(r["t"]) for r in rows if float(r["t"]) > 6.5e-3]
u = [float(r["ux"]) for r in rows if float(r["t"]) > 6.5e-3]
mean = sum(u) / len(u)
crossings = [t[k - 1] + (t[k] - t[k - 1]) * (u[k - 1] - mean) / (u[k - 1] - u[k])
             for k in range(1, len(t)) if (u[k - 1] - mean < 0) != (u[k] - mean < 0)]
measured = 0.5 * (len(crossings) - 1) / (crossings[-1] - crossings[0])
modes = [float(line.split(",")[1]) for line in open(f"{out}/modes.csv") if line[0].isdigit()]
deviation = measured / modes[0] - 1
result = {"measured_hz": measured, "modes_hz": modes[0], "relative_deviation": deviation,
          "half_periods": len(crossings) - 1, "limit": 5e-3, "ok": abs(deviation) < 5e-3}
json.dump(result, open(f"{out}/validation.json", "w"), indent=2)
print(json.dumps(result))
sys.exit(0 if result["ok"] else 1)
PY
