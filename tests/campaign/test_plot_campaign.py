#!/usr/bin/env python3
"""The plots of a campaign: flatquad-campaign draws them itself at the end (with
scripts/plot_campaign.py), and they show what runs.csv holds.

Runs a tracking campaign and a two-solver planning campaign of the test scenario with the real
tool, then checks
  - the figure files, each a PNG of the documented 800 x 500 pixels with visible content, each
    controller's colour present in its curves;
  - the data the script plots equal runs.csv read independently (numpy.genfromtxt): the
    successful runs' errors, the empirical CDF, the sampled columns;
  - --table prints summary.json's numbers; a directory without results exits 2 in words;
  - a missing interpreter is a warning of the tool, not a failure of the campaign.

CTest: campaign_plots. Usage: test_plot_campaign.py --campaign EXE --work DIR
"""

import csv
import os
import sys

import numpy as np

from campaign_checks import arguments, check, finish, run, run_campaign

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
SCENARIO = os.path.join(HERE, "short-track.yaml")
sys.path.insert(0, SCRIPTS)
import plot_campaign  # noqa: E402


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    check(head[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def pixels(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image
    return (matplotlib.image.imread(path)[:, :, :3] * 255).round().astype(int)


def has_colour(img, hex_colour, tolerance=40):
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
    return bool(np.any(np.all(np.abs(img - rgb) <= tolerance, axis=2)))


def genfromtxt_column(runs_csv, name):
    """A column of runs.csv read by numpy (not by the script's csv parsing)."""
    header = open(runs_csv).readline().rstrip("\n").split(",")
    data = np.genfromtxt(runs_csv, delimiter=",", skip_header=1, dtype=str, comments=None)
    return data[:, header.index(name)]


def test_tracking(exe, work):
    out, _ = run_campaign(exe, work, "track", f"""
name: plots-track
base: {SCENARIO}
mode: track
runs: 60
seed: 4
sample:
  vehicle.mass: {{uniform: [0.45, 0.55]}}
  track.divergence_limit: {{choice: [0.01, 100]}}
""")
    plots = os.path.join(out, "plots")
    expected = {"rms_hist.png", "rms_cdf.png", "failures.png", "rms_vs_vehicle.mass.png",
                "rms_vs_track.divergence_limit.png"}
    check(os.path.isdir(plots) and set(os.listdir(plots)) == expected,
          f"figures {sorted(os.listdir(plots)) if os.path.isdir(plots) else None}")
    for name in expected:
        path = os.path.join(plots, name)
        if not check(os.path.isfile(path), path):
            continue
        check(png_size(path) == (800, 500), f"{name}: {png_size(path)} pixels, expected 800 x 500")
        img = pixels(path)
        check(np.mean(np.any(img < 200, axis=2)) > 0.005, f"{name}: nearly blank")
    cdf = pixels(os.path.join(plots, "rms_cdf.png"))
    for c in ("fb", "rff"):
        check(has_colour(cdf, plot_campaign.COLOURS[c]), f"rms_cdf.png: no {c} curve")

    header, rows, summary = plot_campaign.load(out)
    runs_csv = os.path.join(out, "runs.csv")
    status = genfromtxt_column(runs_csv, "run_status")
    for c in ("fb", "rff"):
        st = genfromtxt_column(runs_csv, c + ".status")
        rms = genfromtxt_column(runs_csv, c + ".rms_3d")
        expected_values = np.array([float(v) for s, k, v in zip(status, st, rms) if s == "ok" and k == "ok"])
        got = plot_campaign.ok_values(header, rows, c)
        check(got.size == expected_values.size and np.array_equal(got, expected_values),
              f"{c}: the plotted errors are not runs.csv's")
        check(0 < got.size < 60, f"{c}: expected some failed runs, got {got.size} ok of 60")
        x, y = plot_campaign.ecdf(got)
        check(np.array_equal(x, np.sort(expected_values)), f"{c}: ECDF abscissae")
        # F(x_i) = #(values <= x_i) / n for distinct values.
        for xi, yi in zip(x, y):
            if np.sum(x == xi) == 1:
                check(abs(yi - np.sum(expected_values <= xi) / x.size) < 1e-15, f"{c}: ECDF at {xi}")
    check(plot_campaign.sampled_columns(header, rows) == ["vehicle.mass", "track.divergence_limit"],
          f"sampled columns {plot_campaign.sampled_columns(header, rows)}")

    p = run(["/usr/bin/python3", os.path.join(SCRIPTS, "plot_campaign.py"), out, "--table"])
    for c in summary["controllers"]:
        line = next((l for l in p.stdout.splitlines() if l.startswith(f"| {c['name']} |")), "")
        check(plot_campaign.fmt(c["rms_error_3d"]["mean"]) in line and
              plot_campaign.fmt(c["rms_error_3d"]["cvar95"]) in line and
              f"{c['ok']} / {c['runs']}" in line, f"--table row of {c['name']}: {line}")

    empty = os.path.join(work, "empty")
    os.makedirs(empty, exist_ok=True)
    p = run(["/usr/bin/python3", os.path.join(SCRIPTS, "plot_campaign.py"), empty], expect=2)
    check("not a finished campaign directory" in p.stderr, f"bad directory: {p.stderr}")


def test_planning(exe, work):
    out, _ = run_campaign(exe, work, "plan", f"""
name: plots-plan
base: {SCENARIO}
mode: plan
runs: 12
seed: 8
solvers: [ipopt, nlopt]
sample:
  plan.goal.position[1]: {{uniform: [0.5, 1.5]}}
""")
    plots = os.path.join(out, "plots")
    expected = {"failures.png", "plan_time.png", "plan_cost.png", "plan_cost_pairs.png"}
    check(os.path.isdir(plots) and set(os.listdir(plots)) == expected,
          f"planning figures {sorted(os.listdir(plots)) if os.path.isdir(plots) else None}")
    img = pixels(os.path.join(plots, "plan_time.png"))
    for s in ("ipopt", "nlopt"):
        check(has_colour(img, plot_campaign.COLOURS[s]), f"plan_time.png: no {s} curve")
    header, rows, _ = plot_campaign.load(out)
    cost = plot_campaign.verified_values(header, rows, "ipopt", "cost")
    # Failure messages hold commas (quoted cells): read with csv.DictReader here.
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        records = list(csv.DictReader(f))
    expected_cost = np.array([float(r["ipopt.cost"]) for r in records if r["ipopt.status"] == "verified"])
    check(np.array_equal(cost, expected_cost) and cost.size > 0, "ipopt costs are runs.csv's")


def test_missing_python(exe, work):
    _, p = run_campaign(exe, work, "nopython", f"base: {SCENARIO}\nmode: track\nruns: 2\n",
                        env={"FLATQUAD_PYTHON": "/nonexistent/python3"})
    check("warning: plots not drawn" in p.stderr and "plot_campaign.py" in p.stderr,
          f"missing interpreter: {p.stderr}")


def main():
    args = arguments()
    test_tracking(args.campaign, args.work)
    test_planning(args.campaign, args.work)
    test_missing_python(args.campaign, args.work)
    return finish("campaign plots")


if __name__ == "__main__":
    sys.exit(main())
