#!/usr/bin/env python3
"""scripts/linear_margins.py against the closed loop: the delay margin of the linearized loop at
hover is where flatquad-track's hover (tests/simulation/data/hover-margins.yaml: the paper's
plant, a 1 cm offset, the controller at 2 kHz) stops settling under an input delay.

For FB (the paper's gains, delay margin 59.4 ms on the horizontal loop) and fb_dob (the default
observers, 11.6 ms), the delay is bisected in simulation to 0.25 ms: a delay is stable when the
error's envelope over the last second is below its envelope over the second before. The two must
agree within 1.5 ms once the zero-order hold's half period (0.25 ms) is added to the simulated
delay. Two independent formulations: a frequency response of a hand-written state space, and the
nonlinear model integrated with the law in the loop.

CTest: linear_margins_against_simulation. Usage: test_linear_margins.py --bin DIR --work DIR
"""
import argparse
import csv
import importlib.util
import math
import os
import pathlib
import subprocess
import sys

import yaml

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
spec = importlib.util.spec_from_file_location("linear_margins", ROOT / "scripts/linear_margins.py")
lm = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lm)


def settles(bin_dir, work, base, plan, law, delay):
    tree = yaml.safe_load(base.read_text())
    tree["track"]["controllers"] = [law]
    tree["track"]["plant"]["input_delay"] = float(delay)
    path = work / f"{law}-{delay:.6f}.yaml"
    path.write_text(yaml.safe_dump(tree))
    out = work / f"{law}-{delay:.6f}"
    subprocess.run([str(bin_dir / "flatquad-track"), str(path), "--plan", str(plan), "-o",
                    str(out), "-q"], capture_output=True)
    rows = list(csv.DictReader(open(out / f"track_{law}.csv")))
    if len(rows) < 600:  # stopped early: a guard or divergence
        return False
    e = [math.sqrt(sum(float(r[k]) ** 2 for k in ("ex", "ey", "ez"))) for r in rows]
    return max(e[-100:]) < max(e[-200:-100])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    bin_dir, work = pathlib.Path(args.bin), pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    base = HERE / "data/hover-margins.yaml"
    plan = work / "plan.json"
    subprocess.run([str(bin_dir / "flatquad-plan"), str(base), "-o", str(work / "plan.csv"),
                    "--summary", str(plan), "-q"], check=True)
    vehicle, gx, gz, observer, _ = lm.scenario_settings(str(base))
    failures = 0
    for law in ("fb", "fb_dob"):
        obs = observer if law.endswith("_dob") else None
        h = lm.loop_margins(*lm.horizontal_loop(vehicle, gx, obs))
        v = lm.loop_margins(*lm.vertical_loop(vehicle, gz, obs))
        linear = min(h[4], v[4])
        lo, hi = 0.0, 2.0 * linear
        if settles(bin_dir, work, base, plan, law, hi):
            print(f"{law}: still settles at twice the linear margin {1e3 * hi:.2f} ms")
            failures += 1
            continue
        while hi - lo > 2.5e-4:
            mid = 0.5 * (lo + hi)
            if settles(bin_dir, work, base, plan, law, mid):
                lo = mid
            else:
                hi = mid
        simulated = 0.5 * (lo + hi) + 0.5 / 2000.0
        ok = abs(simulated - linear) <= 1.5e-3
        failures += not ok
        print(f"{law}: linear delay margin {1e3 * linear:.2f} ms, simulated {1e3 * simulated:.2f} "
              f"ms: {'agree' if ok else 'DISAGREE'}")
    print(f"{2 - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
