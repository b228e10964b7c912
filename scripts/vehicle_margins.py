#!/usr/bin/env python3
"""Lag and delay margins of every law, measured in simulation (docs/controllers.md, "Margins").

For a scenario and each law of its track.controllers, bisects the largest true rotor lag
(track.plant.actuator.lag, both time constants) and, separately, the largest true measurement
delay (track.plant.measurement_delay) that the law survives, everything else as the scenario has
it (the law's own configuration, track.compensation included, stays as written: a law configured
for 30 ms that meets 60 ms is measured as such). A run survives when flatquad-track completes it
(no domain guard, no divergence) with a largest 3-D error of at most --bound times the law's
error at the scenario's own lag and delay (and at least --floor metres): bounded over the flight.

  scripts/vehicle_margins.py scenarios/paper-sim1-rigid.yaml --build build/release \\
      --json out/margins/sim1-rigid.json
  scripts/vehicle_margins.py scenarios/paper-sim1.yaml --plant rigid_body --rate 500 ...

--reversible-rotors measures the lag alone (rotors that push both ways; by default an added
actuator has the scenario's limits, thrust >= 0 unless it says otherwise). --plant rigid_body and
--rate turn a scenario written for the paper's plant into the same flight
on the rigid body at that control rate (the laws unchanged: "unmodelled"). --uncompensated drops
track.compensation (the laws configured for nothing); --ideal-base starts from a plant without
lag and delay (the margins of a law that models neither: "unmodelled"). The reference is planned once
(flatquad-plan --summary) and reloaded by every run. Each bisection starts from [0, --max-lag] or
[0, --max-delay] and stops at --resolution. Needs PyYAML (Debian: python3-yaml).
"""
import argparse
import concurrent.futures
import copy
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile

import yaml


def run_track(build, scenario_tree, plan_summary, law, workdir, tag):
    path = pathlib.Path(workdir) / f"{tag}.yaml"
    path.write_text(yaml.safe_dump(scenario_tree, sort_keys=False))
    out = pathlib.Path(workdir) / tag
    out.mkdir(exist_ok=True)
    proc = subprocess.run(
        [str(pathlib.Path(build) / "src/cli/flatquad-track"), str(path), "--plan", plan_summary,
         "-o", str(out), "--controller", law, "-q"],
        capture_output=True, text=True)
    summary = out / "summary.json"
    if not summary.exists():
        return {"ok": False, "max": math.inf, "rms": math.inf,
                "why": (proc.stderr or proc.stdout).strip().splitlines()[-1:]}
    s = json.loads(summary.read_text())
    c = s["controllers"][0]
    completed = c["status"] in ("ok", "collided")
    m = c.get("metrics", {})
    return {"ok": completed, "status": c["status"], "max": m.get("max_error_3d", math.inf),
            "rms": m.get("rms_error_3d", math.inf), "why": c.get("message", "")}


REVERSIBLE = False  # --reversible-rotors: rotors that push both ways (the lag alone)


def with_plant(tree, lag=None, delay=None):
    t = copy.deepcopy(tree)
    plant = t["track"].setdefault("plant", {})
    if lag is not None:
        act = dict(plant.get("actuator", {}) or {})
        if REVERSIBLE:
            act["thrust_min"] = -1000.0
        for k in ("lag_up", "lag_down"):
            act.pop(k, None)
        act["lag"] = float(lag)
        plant["actuator"] = act
    if delay is not None:
        plant["measurement_delay"] = float(delay)
    return t


def bisect(survives, hi, resolution):
    """The largest value in [0, hi] (to resolution) for which survives() holds, assuming it
    holds at 0 and is monotone; hi itself when it survives there."""
    if survives(hi):
        return hi, True
    lo = 0.0
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if survives(mid):
            lo = mid
        else:
            hi = mid
    return lo, False


def margins_for_law(args, tree, plan_summary, law, workdir):
    nominal = run_track(args.build, tree, plan_summary, law, workdir, f"{law}-nominal")
    row = {"law": law, "nominal": nominal}
    if not nominal["ok"]:
        row["lag"] = row["delay"] = None
        return row
    bound = max(args.bound * nominal["max"], args.floor)
    counter = [0]

    def trial(t):
        counter[0] += 1
        r = run_track(args.build, t, plan_summary, law, workdir, f"{law}-{counter[0]}")
        return r["ok"] and r["max"] <= bound

    plant = tree["track"].get("plant", {}) or {}
    row["lag"], row["lag_at_limit"] = bisect(lambda x: trial(with_plant(tree, lag=x)),
                                             args.max_lag, args.resolution)
    if tree["track"].get("integrator", {}).get("control_rate", "continuous") == "continuous":
        row["delay"], row["delay_at_limit"] = None, False  # delays need the sampled loop
    else:
        row["delay"], row["delay_at_limit"] = bisect(
            lambda x: trial(with_plant(tree, delay=x)), args.max_delay, args.resolution)
    row["bound"] = bound
    row["scenario_lag"] = (plant.get("actuator", {}) or {}).get("lag")
    row["scenario_delay"] = plant.get("measurement_delay", 0.0)
    return row


def prepare(args, path):
    tree = yaml.safe_load(pathlib.Path(path).read_text())
    track = tree["track"]
    if args.uncompensated:
        track.pop("compensation", None)
    if args.ideal_base:
        plant = track.setdefault("plant", {})
        plant["measurement_delay"] = 0.0
        plant["input_delay"] = 0.0
        if "actuator" in plant:
            act = dict(plant["actuator"] or {})
            for k in ("lag_up", "lag_down"):
                act.pop(k, None)
            act["lag"] = 0.0
            plant["actuator"] = act
    if args.reversible_rotors and "actuator" in track.get("plant", {}):
        track["plant"]["actuator"] = dict(track["plant"]["actuator"] or {}, thrust_min=-1000.0)
    if args.plant:
        track.setdefault("plant", {})["model"] = args.plant
    if args.rate:
        track.setdefault("integrator", {})["control_rate"] = args.rate
    if args.laws:
        track["controllers"] = args.laws.split(",")
    return tree


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--laws", help="comma-separated (default: the scenario's)")
    ap.add_argument("--plant", choices=["paper", "rigid_body"])
    ap.add_argument("--rate", type=float, help="control rate [Hz] (a sampled loop)")
    ap.add_argument("--uncompensated", action="store_true")
    ap.add_argument("--ideal-base", action="store_true",
                    help="the base run without lag and delay (each bisection varies one of them "
                         "from zero, the other at zero)")
    ap.add_argument("--max-lag", type=float, default=0.2)
    ap.add_argument("--max-delay", type=float, default=0.1)
    ap.add_argument("--resolution", type=float, default=0.001)
    ap.add_argument("--bound", type=float, default=3.0)
    ap.add_argument("--floor", type=float, default=0.3)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--reversible-rotors", action="store_true",
                    help="rotors that push both ways (thrust_min -1000 N): the lag without the "
                         "floor of rotors that cannot pull")
    ap.add_argument("--json")
    args = ap.parse_args()
    global REVERSIBLE
    REVERSIBLE = args.reversible_rotors
    tree = prepare(args, args.scenario)
    laws = tree["track"].get("controllers", ["fb", "ff", "rfb", "rff"])
    with tempfile.TemporaryDirectory(prefix="flatquad-margins-") as work:
        # The scenario's directory for relative paths: write the variants next to a copy of it.
        plan_summary = str(pathlib.Path(work) / "plan.json")
        subprocess.run([str(pathlib.Path(args.build) / "src/cli/flatquad-plan"), args.scenario,
                        "-o", str(pathlib.Path(work) / "plan.csv"), "--summary", plan_summary,
                        "-q"], check=True)
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(lambda law: margins_for_law(
                args, tree, plan_summary, law, tempfile.mkdtemp(dir=work)), laws))
    result = {"scenario": args.scenario, "plant": args.plant, "rate": args.rate,
              "reversible_rotors": args.reversible_rotors,
              "uncompensated": args.uncompensated, "ideal_base": args.ideal_base, "bound": args.bound, "floor": args.floor,
              "resolution": args.resolution, "rows": rows}
    print("| law | nominal rms 3-D [m] | nominal max 3-D [m] | largest lag survived [ms] |"
          " largest delay survived [ms] |")
    print("|---|---|---|---|---|")
    for r in rows:
        def ms(x, at_limit):
            if x is None:
                return "-"
            return (">= " if at_limit else "") + f"{1e3 * x:.0f}"
        n = r["nominal"]
        if not n["ok"]:
            print(f"| {r['law']} | fails: {n.get('why')} | | | |")
            continue
        print(f"| {r['law']} | {n['rms']:.3g} | {n['max']:.3g} | "
              f"{ms(r['lag'], r.get('lag_at_limit'))} | {ms(r['delay'], r.get('delay_at_limit'))} |")
    if args.json:
        pathlib.Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        pathlib.Path(args.json).write_text(json.dumps(result, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
