#!/usr/bin/env bash
# Regenerates every table in docs/ that comes from the tools' outputs (scripts/report_tables.py):
# runs the main job (scripts/main.sh, unless FLATQUAD_REUSE_OUT=1 and out/ is there), the
# nominal, 500 Hz and fast-pole variants, the observer bandwidth sweeps (scripts/observer_sweep.py), then rewrites the marked tables in place.
# Commit the result with the change that moved the numbers.
#
#   scripts/regenerate_docs.sh            everything
#   scripts/regenerate_docs.sh --check    compare instead of rewriting (exit 1 when stale)
#   FLATQUAD_OUT=DIR, FLATQUAD_BIN=DIR     output directory, prebuilt tools (as scripts/main.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=--write
[[ "${1:-}" == "--check" ]] && mode=--check
python=/usr/bin/python3
out=${FLATQUAD_OUT:-out}
if [[ "${FLATQUAD_REUSE_OUT:-0}" != "1" || ! -f "$out/paper-sim1/summary.json" ]]; then
  FLATQUAD_OUT="$out" scripts/main.sh > /dev/null
fi
bin=${FLATQUAD_BIN:-build/release/src/cli}
track=$bin/flatquad-track
plan=$bin/flatquad-plan
# the nominal plant, and Simulation 2's worst case sampled at 500 Hz (zero-order hold)
mkdir -p "$out/nominal-tracking" "$out/repro"
"$plan" scenarios/nominal-tracking.yaml -o "$out/nominal-tracking/plan.csv" \
  --summary "$out/nominal-tracking/plan.json" --quiet
"$track" scenarios/nominal-tracking.yaml --plan "$out/nominal-tracking/plan.json" \
  -o "$out/nominal-tracking" --quiet
sed 's/control_rate: continuous/control_rate: 500/' scenarios/paper-sim2-min-time.yaml \
  > "$out/repro/paper-sim2-min-time-500hz.yaml"
"$track" "$out/repro/paper-sim2-min-time-500hz.yaml" --plan "$out/paper-sim2-min-time/plan.json" \
  -o "$out/repro/paper-sim2-min-time-500hz" --quiet
# Simulation 1 flown by the rigid body with lagging rotors and an old measurement, every law
# configured for that vehicle (the plan of paper-sim1; exit code 1 when a law fails, as ff_dob
# does there: that is a result, reported in the table)
"$track" scenarios/paper-sim1-rigid.yaml --plan "$out/paper-sim1/plan.json" \
  -o "$out/repro/paper-sim1-rigid" --quiet 2> /dev/null || [[ $? -eq 1 ]]
# Simulation 1 as printed with faster tracking poles (the plan of paper-sim1)
"$track" scenarios/paper-sim1-fast-poles.yaml --plan "$out/paper-sim1/plan.json" \
  -o "$out/repro/paper-sim1-fast-poles" --quiet 2> /dev/null
"$python" scripts/observer_sweep.py --track "$track" --scenario scenarios/paper-sim2-min-time.yaml \
  --plan "$out/paper-sim2-min-time/plan.json" -o "$out/observer-sweep/paper-sim2-min-time.json"
"$python" scripts/observer_sweep.py --track "$track" --scenario scenarios/paper-sim1-hover.yaml \
  --plan "$out/paper-sim1/plan.json" -o "$out/observer-sweep/paper-sim1-hover.json"
"$python" scripts/report_tables.py "$mode" --out "$out" docs/controllers.md docs/reproduction.md \
  docs/replanning.md
if [[ "$mode" == --check ]]; then echo "regenerate_docs: tables checked"; else echo "regenerate_docs: tables rewritten"; fi
