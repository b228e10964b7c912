#!/usr/bin/env python3
"""Iterations, solves, optimum and wall time of flatquad-plan on every scenario, as shipped and
with each of the planner's "doing less" options switched (docs/performance.md, "Planning by
doing less"):

  baseline        the scenario as it is
  obstacle_free   plan.initial_guess.kind: obstacle_free (scenarios without waypoints)
  predict_rows    plan.screening.predict_rows: true (flat method only)
  warm_duals      plan.verify.warm_start_multipliers: true
  every_start     plan.initial_guess.abandon_margin: 1e9 (multi-start scenarios: no start
                  abandoned, the behaviour before abandon_margin)
  obstacle_window plan.verify.obstacle_window: 0.75 (flat method, scenarios with obstacles)

    python3 bench/plan_levers.py --plan build/release/src/cli/flatquad-plan
    python3 bench/plan_levers.py --plan ... --runs 5 --variants baseline,obstacle_free \\
        scenarios/paper-sim1.yaml bench/scenarios/*.yaml

Each variant is written as a temporary copy of the scenario (python3-yaml) and planned --runs
times; the table gives the summary's status, objective, total iterations (solves), abandoned
starts and the median wall time of the whole process, and the objective's relative difference
from the baseline's.
"""
import argparse
import copy
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VARIANTS = ["baseline", "obstacle_free", "predict_rows", "warm_duals", "every_start",
            "obstacle_window"]


def variant(doc, name):
    """The scenario document with variant `name`, or None when it does not apply."""
    d = copy.deepcopy(doc)
    plan = d["plan"]
    guess = plan.setdefault("initial_guess", {})
    if name == "baseline":
        if not guess:
            del plan["initial_guess"]
        return d
    if name == "obstacle_free":
        if "waypoints" in guess or guess.get("kind", "straight_line") != "straight_line":
            return None
        guess["kind"] = "obstacle_free"
        return d
    if not guess:
        del plan["initial_guess"]
    if name == "predict_rows":
        if plan.get("method", "flat") != "flat":
            return None
        plan.setdefault("screening", {})["predict_rows"] = True
        return d
    if name == "warm_duals":
        plan.setdefault("verify", {})["warm_start_multipliers"] = True
        return d
    if name == "every_start":
        if int(plan.get("initial_guess", {}).get("multi_start", 0)) == 0:
            return None
        plan["initial_guess"]["abandon_margin"] = 1e9
        return d
    if name == "obstacle_window":
        if plan.get("method", "flat") != "flat" or not plan.get("obstacles"):
            return None
        plan.setdefault("verify", {})["obstacle_window"] = 0.75
        return d
    raise ValueError(name)


def run(plan_exe, doc, runs, tmp, solver):
    path = os.path.join(tmp, "scenario.yaml")
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    times, summary, code = [], None, 0
    for _ in range(runs):
        summary_path = os.path.join(tmp, "plan.json")
        if os.path.exists(summary_path):
            os.remove(summary_path)
        t0 = time.perf_counter()
        command = [plan_exe, path, "-o", os.path.join(tmp, "plan.csv"), "--summary", summary_path,
                   "-q"] + (["--solver", solver] if solver else [])
        p = subprocess.run(command, capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        code = p.returncode
        if not os.path.exists(summary_path):
            return None, p.stderr.strip().splitlines()[-1:] or ["exit %d" % code], 0.0
        with open(summary_path, encoding="utf-8") as f:
            summary = json.load(f)
    return summary, None, statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plan", required=True, help="the flatquad-plan executable")
    ap.add_argument("--runs", type=int, default=1, help="runs per variant (median wall time)")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--solver", default="", help="flatquad-plan --solver (ipopt or nlopt)")
    ap.add_argument("scenarios", nargs="*")
    args = ap.parse_args()
    names = args.variants.split(",")
    for n in names:
        if n not in VARIANTS:
            sys.exit(f"plan_levers: unknown variant '{n}' (expected one of {', '.join(VARIANTS)})")
    files = args.scenarios or sorted(glob.glob(os.path.join(REPO, "scenarios", "*.yaml"))) + sorted(
        glob.glob(os.path.join(REPO, "bench", "scenarios", "*.yaml")))
    print("| scenario | variant | status | objective | rel. to baseline | iterations (solves) "
          "| abandoned | wall ms |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            with open(f, encoding="utf-8") as fh:
                doc = yaml.safe_load(fh)
            base_objective = None
            for n in names:
                d = variant(doc, n)
                if d is None:
                    continue
                s, error, wall = run(args.plan, d, args.runs, tmp, args.solver)
                label = os.path.splitext(os.path.basename(f))[0]
                if s is None:
                    print(f"| {label} | {n} | no plan: {' '.join(error)[:80]} | | | | | |")
                    continue
                obj = s["objective"]
                if n == "baseline":
                    base_objective = obj
                rel = ("" if base_objective is None or n == "baseline" else
                       f"{(obj - base_objective) / max(abs(base_objective), 1e-12):+.1e}")
                solver = s["solver"]
                print(f"| {label} | {n} | {s['status']} | {obj:.10g} | {rel} "
                      f"| {solver['total_iterations']} ({solver['solves']}) "
                      f"| {solver.get('starts_abandoned', 0)} | {1e3 * wall:.0f} |", flush=True)


if __name__ == "__main__":
    main()
