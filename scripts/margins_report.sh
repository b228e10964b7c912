#!/usr/bin/env bash
# The lag and delay margins table of docs/controllers.md ("Vehicles that fly"): three runs of
# scripts/vehicle_margins.py on Simulation 1 (today's laws on the rigid body; the rigid design
# unmodelled; the rigid design as shipped, configured for 30 ms / 10 ms), then the table on stdout.
#
#   scripts/margins_report.sh [BUILD_DIR]     (default build/release; about 3 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=${FLATQUAD_OUT:-out}/margins
mkdir -p "$out"
python=/usr/bin/python3
m() { "$python" scripts/vehicle_margins.py --build "$build" --reversible-rotors "$@" > /dev/null; }
m scenarios/paper-sim1.yaml --plant rigid_body --rate 500 --json "$out/today-unmodelled.json"
m scenarios/paper-sim1-rigid.yaml --uncompensated --ideal-base --json "$out/rigid-unmodelled.json"
m scenarios/paper-sim1-rigid.yaml --json "$out/rigid-configured.json"
"$python" - "$out" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
runs = [json.loads((out / f"{n}.json").read_text())
        for n in ("today-unmodelled", "rigid-unmodelled", "rigid-configured")]
rows = [{r["law"]: r for r in run["rows"]} for run in runs]
def ms(r, key):
    if not r or not r["nominal"]["ok"]:
        return "fails"
    x = r.get(key)
    return "-" if x is None else ((">= " if r.get(key + "_at_limit") else "") + f"{1e3 * x:.0f}")
print("| law | today's laws unmodelled: lag [ms] | delay [ms] | the rigid design unmodelled: "
      "lag [ms] | delay [ms] | the rigid design configured for 30 / 10 ms: lag [ms] | delay [ms] |")
print("|---|---|---|---|---|---|---|")
for law in ["fb", "ff", "rfb", "rff", "fb_dob", "ff_dob"]:
    cells = [ms(t.get(law), k) for t in rows for k in ("lag", "delay")]
    print(f"| {law} | " + " | ".join(cells) + " |")
PY
