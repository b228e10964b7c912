#!/usr/bin/env python3
"""Plots and tables of a flatquad-campaign output directory (docs/campaign.md, "Plots").

  plot_campaign.py DIR [-o OUT]    draws the figures into OUT (default DIR/plots/)
  plot_campaign.py DIR --table     prints summary.json as Markdown tables (the docs' tables)

flatquad-campaign runs this script itself at the end of a complete campaign or merge (unless
--no-plots). It needs Python 3 with numpy and matplotlib (Debian's python3-numpy and
python3-matplotlib; scripts/install-deps.sh installs them) and prints nothing on success.

Figures (PNG, 8 x 5 in at 100 dpi, no display needed):
  rms_hist.png            histogram of each controller's RMS 3-D error (successful runs)
  rms_cdf.png             their empirical CDFs, p95 marked
  failures.png            failure rate by cause, per controller and solver, Wilson 95 % bars
  rms_vs_<column>.png     RMS 3-D error against each sampled value, one per sampled column
  plan_time.png           empirical CDF of each solver's planning time (all valid runs)
  plan_cost.png           histogram of each solver's cost (verified plans)
  plan_cost_pairs.png     cost of one solver against the other on the same scenes (two solvers;
                          log axes when the costs span more than a decade)
Exit status: 0 done, 2 DIR is not a finished campaign directory.
"""

import argparse
import csv
import json
import math
import os
import sys

import numpy as np

FIG_SIZE = (8, 5)
DPI = 100
COLOURS = {"fb": "#1f77b4", "ff": "#2ca02c", "rfb": "#ff7f0e", "rff": "#d62728",
           "fb_dob": "#9467bd", "ff_dob": "#8c564b", "ipopt": "#1f77b4", "nlopt": "#ff7f0e"}


class CampaignError(Exception):
    pass


def load(directory):
    """(header, rows as lists of strings, summary dict) of a finished campaign directory."""
    runs = os.path.join(directory, "runs.csv")
    summary = os.path.join(directory, "summary.json")
    for path in (runs, summary):
        if not os.path.isfile(path):
            raise CampaignError(f"{directory}: not a finished campaign directory (no "
                                f"{os.path.basename(path)})")
    with open(runs, newline="") as f:
        table = list(csv.reader(f))
    if not table:
        raise CampaignError(f"{runs}: empty")
    with open(summary) as f:
        data = json.load(f)
    if data.get("format") != "flatquad-campaign-summary":
        raise CampaignError(f"{summary}: not a flatquad-campaign summary")
    return table[0], table[1:], data


def number(cell):
    try:
        return float(cell)
    except ValueError:
        return math.nan


def column(header, rows, name):
    i = header.index(name)
    return [r[i] for r in rows]


def controller_names(summary):
    return [c["name"] for c in summary.get("controllers", [])]


def solver_names(summary):
    return [s["solver"] for s in summary.get("planner", [])]


COMPLETED = ("ok", "collided")  # a collision is a failure cause, but the run completed


def ok_values(header, rows, controller, metric="rms_3d"):
    """The controller's `metric` over the runs it completed (ok or collided), in run order."""
    status = column(header, rows, "run_status")
    ctrl = column(header, rows, controller + ".status")
    values = column(header, rows, f"{controller}.{metric}")
    return np.array([number(v) for s, c, v in zip(status, ctrl, values)
                     if s == "ok" and c in COMPLETED])


def verified_values(header, rows, solver, metric):
    status = column(header, rows, "run_status")
    plan = column(header, rows, solver + ".status")
    values = column(header, rows, f"{solver}.{metric}")
    return np.array([number(v) for s, p, v in zip(status, plan, values)
                     if s == "ok" and p == "verified"])


def sampled_columns(header, rows):
    """The sampled columns (between seed and run_status) that hold numbers and vary."""
    out = []
    for name in header[header.index("seed") + 1:header.index("run_status")]:
        values = np.array([number(v) for v in column(header, rows, name)])
        finite = values[np.isfinite(values)]
        if finite.size >= 2 and np.ptp(finite) > 0 and not name.endswith("noise.seed"):
            out.append(name)
    return out


def ecdf(values):
    """(x sorted, F(x) = i/n for i = 1..n): the empirical CDF as a step function."""
    x = np.sort(np.asarray(values, dtype=float))
    return x, np.arange(1, x.size + 1) / x.size


def file_name(column_name):
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in column_name)


def draw(directory, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    header, rows, summary = load(directory)
    os.makedirs(out_dir, exist_ok=True)
    name = summary.get("campaign", "campaign")
    written = []

    def save(fig, base):
        path = os.path.join(out_dir, base + ".png")
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
        written.append(path)

    controllers = controller_names(summary)
    if controllers:
        data = {c: ok_values(header, rows, c) for c in controllers}
        every = np.concatenate([v for v in data.values() if v.size] or [np.zeros(1)])
        edges = np.linspace(every.min(), every.max() if every.max() > every.min() else every.min() + 1, 41)
        fig, ax = plt.subplots(figsize=FIG_SIZE)
        for c in controllers:
            if data[c].size:
                ax.hist(data[c], bins=edges, histtype="step", linewidth=1.5,
                        color=COLOURS.get(c), label=f"{c} (n = {data[c].size})")
        ax.set_xlabel("RMS 3-D position error [m]")
        ax.set_ylabel("runs")
        ax.set_title(f"{name}: RMS 3-D error of the successful runs")
        ax.legend()
        save(fig, "rms_hist")

        fig, ax = plt.subplots(figsize=FIG_SIZE)
        for c in controllers:
            if data[c].size:
                x, y = ecdf(data[c])
                ax.step(x, y, where="post", color=COLOURS.get(c), label=c)
                ax.axvline(np.percentile(data[c], 95), color=COLOURS.get(c), linestyle=":",
                           linewidth=1)
        ax.set_xlabel("RMS 3-D position error [m]")
        ax.set_ylabel("fraction of runs <= x")
        ax.set_title(f"{name}: empirical CDF (dotted: p95)")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, "rms_cdf")

        for col in sampled_columns(header, rows):
            status = column(header, rows, "run_status")
            xs = [number(v) for v in column(header, rows, col)]
            fig, ax = plt.subplots(figsize=FIG_SIZE)
            for c in controllers:
                ctrl = column(header, rows, c + ".status")
                rms = column(header, rows, c + ".rms_3d")
                pts = [(x, number(r)) for x, s, k, r in zip(xs, status, ctrl, rms)
                       if s == "ok" and k in COMPLETED]
                if pts:
                    p = np.array(pts)
                    ax.scatter(p[:, 0], p[:, 1], s=6, alpha=0.6, color=COLOURS.get(c), label=c)
            ax.set_xlabel(col)
            ax.set_ylabel("RMS 3-D position error [m]")
            ax.set_title(f"{name}: error against {col}")
            ax.legend()
            save(fig, "rms_vs_" + file_name(col))

    bars = []  # (label, cause, rate, lo, hi)
    for c in summary.get("controllers", []):
        for cause in c["failures"]["by_cause"]:
            bars.append((c["name"], cause["cause"], cause["rate"], *cause["wilson95"]))
    for s in summary.get("planner", []):
        for cause in s["failures"]["by_cause"]:
            bars.append((s["solver"], cause["cause"], cause["rate"], *cause["wilson95"]))
    for cause in summary["invalid_runs"]["by_cause"]:
        bars.append(("scenario", cause["cause"], cause["rate"], *cause["wilson95"]))
    fig, ax = plt.subplots(figsize=FIG_SIZE)
    if bars:
        y = np.arange(len(bars))
        rates = np.array([b[2] for b in bars])
        err = np.array([[b[2] - b[3] for b in bars], [b[4] - b[2] for b in bars]])
        ax.barh(y, rates, xerr=err, color=[COLOURS.get(b[0], "0.5") for b in bars], capsize=3)
        ax.set_yticks(y, [f"{b[0]}: {b[1]}" for b in bars])
        ax.invert_yaxis()
    else:
        ax.text(0.5, 0.5, "no failures", ha="center", va="center", transform=ax.transAxes)
        ax.set_yticks([])
    ax.set_xlabel("failure rate (Wilson 95 % interval)")
    ax.set_title(f"{name}: failures by cause")
    fig.tight_layout()
    save(fig, "failures")

    solvers = solver_names(summary)
    if solvers:
        fig, ax = plt.subplots(figsize=FIG_SIZE)
        for s in solvers:
            status = column(header, rows, "run_status")
            t = np.array([number(v) for v, st in zip(column(header, rows, s + ".plan_seconds"), status)
                          if st == "ok"])
            t = t[np.isfinite(t)]
            if t.size:
                x, y = ecdf(t)
                ax.step(x, y, where="post", color=COLOURS.get(s), label=f"{s} (n = {t.size})")
        ax.set_xscale("log")
        ax.set_xlabel("planning time [s] (building and solving, all solves)")
        ax.set_ylabel("fraction of runs <= x")
        ax.set_title(f"{name}: planning time")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, "plan_time")

        fig, ax = plt.subplots(figsize=FIG_SIZE)
        costs = {s: verified_values(header, rows, s, "cost") for s in solvers}
        every = np.concatenate([v for v in costs.values() if v.size] or [np.zeros(1)])
        edges = np.linspace(every.min(), every.max() if every.max() > every.min() else every.min() + 1, 41)
        for s in solvers:
            if costs[s].size:
                ax.hist(costs[s], bins=edges, histtype="step", linewidth=1.5, color=COLOURS.get(s),
                        label=f"{s} (verified: {costs[s].size})")
        ax.set_xlabel("cost J of the verified plan")
        ax.set_ylabel("runs")
        ax.set_title(f"{name}: cost")
        ax.legend()
        save(fig, "plan_cost")

        if len(solvers) == 2:
            a, b = solvers
            status = column(header, rows, "run_status")
            sa, sb = column(header, rows, a + ".status"), column(header, rows, b + ".status")
            ca, cb = column(header, rows, a + ".cost"), column(header, rows, b + ".cost")
            pts = np.array([(number(x), number(y)) for st, p, q, x, y in zip(status, sa, sb, ca, cb)
                            if st == "ok" and p == "verified" and q == "verified"])
            fig, ax = plt.subplots(figsize=FIG_SIZE)
            if pts.size:
                ax.scatter(pts[:, 0], pts[:, 1], s=8, alpha=0.6)
                lo, hi = pts.min(), pts.max()
                ax.plot([lo, hi], [lo, hi], color="0.5", linewidth=1, label="equal cost")
                if lo > 0 and hi / lo > 10:  # costs over decades: the bulk would sit in a corner
                    ax.set_xscale("log")
                    ax.set_yscale("log")
                ax.legend()
            ax.set_xlabel(f"cost, {a}")
            ax.set_ylabel(f"cost, {b}")
            ax.set_title(f"{name}: the same scenes, both verified")
            save(fig, "plan_cost_pairs")
    return written


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{digits}g}"


def interval(w):
    return f"[{fmt(w[0], 3)}, {fmt(w[1], 3)}]"


def table(directory):
    """summary.json as Markdown tables (what docs/campaign.md and docs/reproduction.md show)."""
    _, _, s = load(directory)
    out = [f"{s['campaign']}: {s['runs']} runs (seed {s['seed']}, hash {s['hash']}), "
           f"{s['valid_runs']} valid", ""]
    if s.get("controllers"):
        out += ["| controller | ok / runs | not ok, by cause | not ok [Wilson 95 %] | mean | std | "
                "p50 | p95 | p99 | max | CVaR95 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in s["controllers"]:
            d = c["rms_error_3d"]
            f = c["failures"]
            causes = ", ".join(f"{b['cause']} {b['count']}" for b in f["by_cause"]) or "-"
            out.append(f"| {c['name']} | {c['ok']} / {c['runs']} | {causes} | {fmt(f['rate'], 3)} "
                       f"{interval(f['wilson95'])} | {fmt(d['mean'])} | {fmt(d['std'])} | "
                       f"{fmt(d['p50'])} | {fmt(d['p95'])} | {fmt(d['p99'])} | {fmt(d['max'])} | "
                       f"{fmt(d['cvar95'])} |")
        out += ["", "| a - b (RMS 3-D error) | pairs | mean difference [95 % CI] | "
                "a lower in [Wilson 95 %] |", "|---|---|---|---|"]
        for c in s["comparisons"]:
            out.append(f"| {c['a']} - {c['b']} | {c['pairs']} | {fmt(c['mean_difference'])} "
                       f"{interval(c['ci95'])} | {fmt(c['a_lower']['rate'], 3)} "
                       f"{interval(c['a_lower']['wilson95'])} |")
    if s.get("planner"):
        out += ["", "| solver | verified [Wilson 95 %] | failures by cause | cost p50 | cost p95 | "
                "iterations p50 | time p50 [s] | time p95 [s] | time max [s] |",
                "|---|---|---|---|---|---|---|---|---|"]
        for p in s["planner"]:
            v = p["verified"]
            causes = ", ".join(f"{c['cause']} {c['count']}" for c in p["failures"]["by_cause"]) or "-"
            out.append(f"| {p['solver']} | {v['count']} / {p['runs']} = {fmt(v['rate'], 3)} "
                       f"{interval(v['wilson95'])} | {causes} | {fmt(p['cost']['p50'])} | "
                       f"{fmt(p['cost']['p95'])} | {fmt(p['iterations']['p50'])} | "
                       f"{fmt(p['plan_seconds']['p50'], 3)} | {fmt(p['plan_seconds']['p95'], 3)} | "
                       f"{fmt(p['plan_seconds']['max'], 3)} |")
        for c in s.get("planner_comparisons", []):
            out += ["", f"{c['a']} - {c['b']} cost over the {c['both_verified']} scenes both verified: "
                    f"mean {fmt(c['mean_difference'])} {interval(c['ci95'])}, {c['a']} lower in "
                    f"{fmt(c['a_lower']['rate'], 3)} {interval(c['a_lower']['wilson95'])}; only "
                    f"{c['a']} verified {c['only_a_verified']}, only {c['b']} {c['only_b_verified']}"]
    if s["invalid_runs"]["count"]:
        out += ["", "invalid runs: " + ", ".join(f"{c['cause']} {c['count']}"
                                                 for c in s["invalid_runs"]["by_cause"])]
    return "\n".join(out) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("directory", help="a flatquad-campaign output directory")
    parser.add_argument("-o", "--output", help="figure directory (default DIR/plots)")
    parser.add_argument("--table", action="store_true", help="print Markdown tables instead")
    args = parser.parse_args(argv)
    try:
        if args.table:
            sys.stdout.write(table(args.directory))
        else:
            draw(args.directory, args.output or os.path.join(args.directory, "plots"))
    except CampaignError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
