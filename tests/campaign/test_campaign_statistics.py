#!/usr/bin/env python3
"""summary.json of flatquad-campaign against numpy on the written runs.csv.

Runs two small campaigns of the test scenario with the real tool (a tracking campaign with
diverging runs and invalid scenarios, a planning campaign with two solvers and failing solves),
reads runs.csv with the csv module, and recomputes every statistic independently: numpy's mean,
std (ddof = 1) and percentiles (method "linear"), CVaR95 as the Rockafellar-Uryasev minimum
min_c c + mean(max(0, x - c)) / 0.05 evaluated on a grid of every sample value, Wilson intervals
from their quadratic's roots, and the paired comparisons.

CTest: campaign_statistics_numpy. Usage: test_campaign_statistics.py --campaign EXE --work DIR
"""

import csv
import json
import math
import os
import sys

import numpy as np

from campaign_checks import arguments, check, finish, run_campaign

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "short-track.yaml")
Z = 1.959963984540054


def close(a, b, what, rtol=1e-12, atol=1e-15):
    if a is None or b is None:
        check(a is None and b is None, f"{what}: {a} != {b}")
        return
    check(math.isclose(a, b, rel_tol=rtol, abs_tol=atol), f"{what}: tool {a} != numpy {b}")


def wilson(k, n):
    """The roots p of (k/n - p)^2 = z^2 p (1 - p) / n, solved as a quadratic in p."""
    phat = k / n
    a = 1 + Z * Z / n
    b = -(2 * phat + Z * Z / n)
    c = phat * phat
    disc = math.sqrt(max(b * b - 4 * a * c, 0.0))
    return max(0.0, (-b - disc) / (2 * a)), min(1.0, (-b + disc) / (2 * a))


def cvar95(x):
    x = np.asarray(x)
    c = x[:, None]
    return float(np.min(c[:, 0] + np.maximum(0.0, x[None, :] - c).sum(axis=1) / (0.05 * x.size)))


def check_distribution(tool, values, what):
    v = np.asarray(values, dtype=float)
    check(tool["count"] == v.size, f"{what}.count: {tool['count']} != {v.size}")
    if v.size == 0:
        return
    close(tool["mean"], float(np.mean(v)), what + ".mean")
    close(tool["std"], float(np.std(v, ddof=1)) if v.size > 1 else None, what + ".std")
    close(tool["min"], float(np.min(v)), what + ".min")
    close(tool["max"], float(np.max(v)), what + ".max")
    for p in (50, 90, 95, 99):
        close(tool[f"p{p}"], float(np.percentile(v, p, method="linear")), f"{what}.p{p}")
    close(tool["cvar95"], cvar95(v), what + ".cvar95", rtol=1e-11)


def check_proportion(tool, k, n, what):
    check(tool["count"] == k, f"{what}.count: {tool['count']} != {k}")
    close(tool["rate"], k / n, what + ".rate")
    lo, hi = wilson(k, n)
    close(tool["wilson95"][0], lo, what + ".wilson95[0]", rtol=1e-10, atol=1e-14)
    close(tool["wilson95"][1], hi, what + ".wilson95[1]", rtol=1e-10, atol=1e-14)


def check_failures(tool, statuses, ok_word, what):
    n = len(statuses)
    bad = [s for s in statuses if s != ok_word]
    check_proportion(tool, len(bad), n, what)
    causes = sorted(set(bad))
    check([c["cause"] for c in tool["by_cause"]] == causes, f"{what}: causes {tool['by_cause']}")
    for c in tool["by_cause"]:
        check_proportion(c, bad.count(c["cause"]), n, f"{what}[{c['cause']}]")


def check_paired(tool, a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    d = a - b
    check(tool["pairs"] == d.size, f"{what}.pairs")
    close(tool["mean_difference"], float(np.mean(d)), what + ".mean_difference")
    s = float(np.std(d, ddof=1))
    close(tool["std_difference"], s, what + ".std_difference")
    half = Z * s / math.sqrt(d.size)
    close(tool["ci95"][0], float(np.mean(d)) - half, what + ".ci95[0]", rtol=1e-10, atol=1e-14)
    close(tool["ci95"][1], float(np.mean(d)) + half, what + ".ci95[1]", rtol=1e-10, atol=1e-14)
    check_proportion(tool["a_lower"], int(np.sum(a < b)), d.size, what + ".a_lower")
    check(tool["ties"] == int(np.sum(a == b)), what + ".ties")


def results(exe, work, name, text):
    out, _ = run_campaign(exe, work, name, text, flags=("-q", "--no-plots"))
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out, "summary.json")) as f:
        return rows, json.load(f)


def test_tracking(exe, work):
    rows, s = results(exe, work, "track", f"""
name: statistics-track
base: {SCENARIO}
mode: track
runs: 160
seed: 99
set: {{track.plant.disturbances.x: "A*cos(w*t)"}}
parameters:
  A: {{uniform: [0, 2]}}
  w: {{uniform: [1, 3]}}
sample:
  vehicle.mass: {{normal: {{mean: 0.5, std: 0.3}}}}
  track.divergence_limit: {{lognormal: {{mu: -1.5, sigma: 1.0}}}}
  track.plant.arm_length_error: {{choice: [0, 0.1, 0.3]}}
""")
    check(len(rows) == 160 and s["runs"] == 160, "160 runs")
    valid = [r for r in rows if r["run_status"] == "ok"]
    check(s["valid_runs"] == len(valid), "valid_runs")
    check_failures(s["invalid_runs"], [r["run_status"] for r in rows], "ok", "invalid_runs")
    check(s["invalid_runs"]["count"] > 0, "some invalid scenarios (negative masses)")
    names = [c["name"] for c in s["controllers"]]
    check(names == ["fb", "rff"], f"controllers {names}")
    for c in s["controllers"]:
        n = c["name"]
        statuses = [r[n + ".status"] for r in valid]
        check(c["runs"] == len(valid), f"{n}.runs")
        check_failures(c["failures"], statuses, "ok", n + ".failures")
        check(c["failures"]["count"] > 0, f"{n}: some runs diverged")
        # completed runs (a collision is a failure cause, but its errors count)
        done = [r for r in valid if r[n + ".status"] in ("ok", "collided")]
        check(c["completed"] == len(done), f"{n}.completed")
        check(c["ok"] == sum(r[n + ".status"] == "ok" for r in valid), f"{n}.ok")
        check_distribution(c["rms_error_3d"], [float(r[n + ".rms_3d"]) for r in done], n + ".rms")
        check_distribution(c["max_error_3d"], [float(r[n + ".max_3d"]) for r in done], n + ".max")
        check_distribution(c["min_clearance"], [float(r[n + ".clearance"]) for r in done
                                                if r[n + ".clearance"]], n + ".clearance")
    comp = s["comparisons"]
    check(len(comp) == 1 and comp[0]["a"] == "fb" and comp[0]["b"] == "rff", "one comparison")
    completed = ("ok", "collided")
    both = [r for r in valid if r["fb.status"] in completed and r["rff.status"] in completed]
    check_paired(comp[0], [float(r["fb.rms_3d"]) for r in both],
                 [float(r["rff.rms_3d"]) for r in both], "fb-rff")
    check_distribution(s["run_seconds"], [float(r["run_seconds"]) for r in rows], "run_seconds")


def test_planning(exe, work):
    rows, s = results(exe, work, "plan", f"""
name: statistics-plan
base: {SCENARIO}
mode: plan
runs: 24
seed: 5
solvers: [ipopt, nlopt]
sample:
  plan.goal.position[1]: {{uniform: [0.5, 1.5]}}
  plan.solver.max_iterations: {{choice: [4, 300]}}
""")
    valid = [r for r in rows if r["run_status"] == "ok"]
    names = [p["solver"] for p in s["planner"]]
    check(names == ["ipopt", "nlopt"], f"solvers {names}")
    for p in s["planner"]:
        n = p["solver"]
        statuses = [r[n + ".status"] for r in valid]
        check(p["runs"] == len(valid), f"{n}.runs")
        check_proportion(p["verified"], statuses.count("verified"), len(valid), n + ".verified")
        check_failures(p["failures"], statuses, "verified", n + ".failures")
        ver = [r for r in valid if r[n + ".status"] == "verified"]
        for key, col in (("cost", "cost"), ("horizon", "horizon"), ("iterations", "iterations"),
                         ("solves", "solves"), ("min_clearance", "min_clearance")):
            check_distribution(p[key], [float(r[f"{n}.{col}"]) for r in ver], f"{n}.{key}")
        check_distribution(p["plan_seconds"], [float(r[n + ".plan_seconds"]) for r in valid],
                           n + ".plan_seconds")
    check(s["planner"][0]["failures"]["count"] > 0, "ipopt fails with 4 iterations")
    check(s["planner"][0]["verified"]["count"] > 0, "ipopt verifies with 300")
    c = s["planner_comparisons"][0]
    both = [r for r in valid if r["ipopt.status"] == "verified" and r["nlopt.status"] == "verified"]
    check(c["both_verified"] == len(both), "both_verified")
    check_paired(c, [float(r["ipopt.cost"]) for r in both], [float(r["nlopt.cost"]) for r in both],
                 "ipopt-nlopt cost")


def main():
    args = arguments()
    test_tracking(args.campaign, args.work)
    test_planning(args.campaign, args.work)
    return finish("campaign statistics against numpy")


if __name__ == "__main__":
    sys.exit(main())
