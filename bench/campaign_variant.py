#!/usr/bin/env python3
"""Re-plans runs of a plan campaign with a changed scenario key, paired with the campaign's own
rows: the same scenes, the planner as the campaign ran it against the variant
(docs/campaign.md, "Reproducing one run"; docs/planner.md, Section 3, for what it measured).

    python3 bench/campaign_variant.py out/forest --set plan.verify.obstacle_window=0.75 \\
        --solver ipopt --runs failed --jobs 2
    python3 bench/campaign_variant.py out/forest --set ... --runs verified --sample 30 --seed 1

For each chosen run it writes the run's scenario with `flatquad-campaign scenario`, sets the
keys of --set (YAML values, python3-yaml), plans it with `flatquad-plan --solver S` and prints
one line per run, then the paired summary: how many the variant verifies, the medians of
iterations and planner time (setup + solve, from plan.json) before and after, and the relative
cost difference where both verified. --runs: failed (the solver's rows not verified), verified,
all, or a comma-separated list of run indices; --first N keeps runs 0 .. N-1 only; --sample N
picks N of them at random (--seed).
The "before" columns are the campaign's cells (its times are those of its own machine and
load); iterations, solves and costs are deterministic, so they compare exactly.
"""
import argparse
import concurrent.futures
import csv
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def set_key(doc, path, value):
    node = doc
    keys = path.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def plan_one(args, run, tmp):
    scenario = os.path.join(tmp, "run%s.yaml" % run)
    subprocess.run([args.campaign, "scenario", os.path.join(args.dir, "campaign.yaml"), "--run",
                    run, "-o", scenario], check=True, capture_output=True)
    with open(scenario, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    for key, value in args.set:
        set_key(doc, key, value)
    with open(scenario, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    summary = os.path.join(tmp, "run%s.json" % run)
    subprocess.run([args.plan, scenario, "-o", os.path.join(tmp, "run%s.csv" % run), "--summary",
                    summary, "--solver", args.solver, "-q"], capture_output=True)
    with open(summary, encoding="utf-8") as f:
        j = json.load(f)
    return {"status": j["status"], "iterations": j["solver"]["total_iterations"],
            "solves": j["solver"]["solves"], "cost": j["objective"] if j["verified"] else None,
            "seconds": j["setup_seconds"] + j["solve_seconds"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", help="a plan campaign's output directory (runs.csv, campaign.yaml)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario key path and YAML value (repeatable)")
    ap.add_argument("--solver", default="ipopt")
    ap.add_argument("--runs", default="failed")
    ap.add_argument("--first", type=int, default=0,
                    help="only runs with an index below this (a campaign still running)")
    ap.add_argument("--sample", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    build = os.path.join(REPO, "build", "release", "src", "cli")
    ap.add_argument("--plan", default=os.path.join(build, "flatquad-plan"))
    ap.add_argument("--campaign", default=os.path.join(build, "flatquad-campaign"))
    args = ap.parse_args()
    pairs = []
    for item in args.set:
        if "=" not in item:
            sys.exit("--set: expected KEY=VALUE, got '%s'" % item)
        key, value = item.split("=", 1)
        pairs.append((key, yaml.safe_load(value)))
    args.set = pairs

    with open(os.path.join(args.dir, "runs.csv"), newline="", encoding="utf-8") as f:
        rows = {r["run"]: r for r in csv.DictReader(f)}
    s = args.solver
    if s + ".status" not in next(iter(rows.values())):
        sys.exit("%s: the campaign has no %s columns" % (args.dir, s))
    ok = [k for k, r in rows.items()
          if r["run_status"] == "ok" and (args.first <= 0 or int(k) < args.first)]
    if args.runs == "failed":
        chosen = [k for k in ok if rows[k][s + ".status"] != "verified"]
    elif args.runs == "verified":
        chosen = [k for k in ok if rows[k][s + ".status"] == "verified"]
    elif args.runs == "all":
        chosen = ok
    else:
        chosen = [k.strip() for k in args.runs.split(",")]
        for k in chosen:
            if k not in rows:
                sys.exit("--runs: run %s is not in %s/runs.csv" % (k, args.dir))
    chosen.sort(key=int)
    if args.sample and args.sample < len(chosen):
        chosen = sorted(random.Random(args.seed).sample(chosen, args.sample), key=int)

    with tempfile.TemporaryDirectory(prefix="flatquad-variant-") as tmp:
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            results = dict(zip(chosen, pool.map(lambda k: plan_one(args, k, tmp), chosen)))

    print("| run | before: status, iterations (solves), cost, time [s] | after | cost change |")
    print("|---|---|---|---|")
    changes = []
    for k in chosen:
        r, a = rows[k], results[k]
        before_cost = float(r[s + ".cost"]) if r[s + ".status"] == "verified" else None
        change = ""
        if before_cost is not None and a["cost"] is not None:
            changes.append((a["cost"] - before_cost) / before_cost)
            change = "%+.2e" % changes[-1]
        print("| %s | %s, %s (%s), %s, %.2f | %s, %d (%d), %s, %.2f | %s |" % (
            k, r[s + ".status"], r[s + ".iterations"], r[s + ".solves"],
            "%.6g" % before_cost if before_cost is not None else "-",
            float(r[s + ".plan_seconds"]), a["status"], a["iterations"], a["solves"],
            "%.6g" % a["cost"] if a["cost"] is not None else "-", a["seconds"], change))
    n = len(chosen)
    verified = sum(1 for k in chosen if results[k]["status"] == "verified")
    before_verified = sum(1 for k in chosen if rows[k][s + ".status"] == "verified")
    med = statistics.median
    print()
    print("%s, %s: %d runs; verified before %d, after %d" % (
        s, ", ".join("%s=%s" % p for p in args.set) or "no change", n, before_verified, verified))
    if n:
        print("iterations p50 %g -> %g; time p50 %.3g -> %.3g s, sum %.4g -> %.4g s" % (
            med([int(rows[k][s + ".iterations"]) for k in chosen]),
            med([results[k]["iterations"] for k in chosen]),
            med([float(rows[k][s + ".plan_seconds"]) for k in chosen]),
            med([results[k]["seconds"] for k in chosen]),
            sum(float(rows[k][s + ".plan_seconds"]) for k in chosen),
            sum(results[k]["seconds"] for k in chosen)))
    if changes:
        print("both verified %d: cost change p50 %+.2e, min %+.2e, max %+.2e; within 1e-4: %d" % (
            len(changes), med(changes), min(changes), max(changes),
            sum(1 for c in changes if abs(c) <= 1e-4)))


if __name__ == "__main__":
    main()
