#!/usr/bin/env bash
# Validation (not in CI; about 30 min on one core, and about 60 more for the paired variants at the end): do the
# preparation's shortcuts keep the packings' statistics?
#   validation/prep_shortcuts/run.sh [OUT]
# The small case base.yaml is prepared with seeds 1, 2 and 3 (the spread of the statistics between realisations)
# and, with seed 1, once per shortcut:
# - spc5: 5 steps per shortest contact instead of 7.5 (dt 1.5 times larger);
# - rest: a looser rest criterion, kinetic energy 1e-4 instead of 1e-5 and force balance 3 % instead of 1 %;
# - spc6: 6 steps per shortest contact (dt 1.25 times larger);
# - rest_ke, rest_fb: each half of the looser criterion alone;
# - fast: compression at 0.1 m/s instead of 0.05 m/s.
# table.py OUT then compares, per target, the packings' Phi profile, coordination, plate pressure, sliding fraction
# and rest time, and the work (steps, wall time), each shortcut against the seeds' spread.
set -euo pipefail
cd "$(dirname "$0")/../.."
pdamp=${PDAMP:-build/pdamp}
[ "$pdamp" = build/pdamp ] && make build > /dev/null
out=${1:-results/prep_shortcuts}
mkdir -p "$out"
here=validation/prep_shortcuts
# variant NAME SED_EXPRESSION [LINE...]: base.yaml edited by the sed expression, the lines appended to its last
# block (preparation)
variant() {
  local name=$1 edit=$2
  shift 2
  # done before, or failed (deterministic: it would fail again; delete the folder to retry)
  [ -e "$out/$name/summary.json" ] && return 0
  local case="$out/$name.yaml"
  sed "$edit" "$here/base.yaml" > "$case"
  for line in "$@"; do printf '  %s\n' "$line" >> "$case"; done
  rm -rf "$out/$name"
  "$pdamp" prepare "$case" --out "$out/$name" --quiet --no-plot > "$out/$name.log" 2>&1 || true
}
seed() { echo "s/^kind: packing$/kind: packing\nseed: $1/"; }
spc5='s/steps_per_contact: 7.5/steps_per_contact: 5/'
variant seed1 ''
variant seed2 "$(seed 2)"
variant seed3 "$(seed 3)"
variant spc5 "$spc5"
variant rest '' "rest_kinetic_energy: 1.0e-4" "rest_force_balance: 0.03"
variant fast '' "compression_speed: 0.1"
variant spc6 's/steps_per_contact: 7.5/steps_per_contact: 6/'
variant rest_ke '' "rest_kinetic_energy: 1.0e-4"
variant rest_fb '' "rest_force_balance: 0.03"
python3 "$here/table.py" "$out"

# Paired variants (2026-12-22): each on all three seeds, compared seed by seed with the reference of the same
# seed (paired.py), where everything up to the change is the reference's, bit for bit:
# - null: the rain's dt changed by 1.3e-5 of itself (preparation.steps_per_contact 7.4999): a new realisation
#   of the same protocol, the calibration of how far a change that changes nothing moves a statistic;
# - ramp40, ramp20: the weight put back onto each closed box over 40 or 20 ms (preparation.gravity_ramp);
# - phases6, phases10, phases15: the compression, closings and rests at 6, 10 and 15 steps per shortest contact, the rain
#   at 7.5 (docs/prepare.md, "The phases' time steps"); at 10 and 15 the 0.58 target jams while closing, so
#   their packings' statistics come from the packing files.
for s in 1 2 3; do
  seed_edit="$(seed "$s")"
  variant "null_s$s" "$seed_edit" "steps_per_contact: 7.4999"
  variant "ramp40_s$s" "$seed_edit" "gravity_ramp: 0.04"
  variant "ramp20_s$s" "$seed_edit" "gravity_ramp: 0.02"
  for spc in 6 10 15; do
    variant "phases${spc}_s$s" "$seed_edit;s/steps_per_contact: 7.5/steps_per_contact: $spc/" "steps_per_contact: 7.5"
  done
done
python3 "$here/paired.py" "$out" null ramp40 ramp20 phases6 phases10 phases15
