#!/usr/bin/env python3
"""The tables of the docs that come from the tools' outputs, regenerated in place.

A generated table sits between two markers in a Markdown file:

  <!-- generated: KIND ARGS -->
  | ... the table ... |
  <!-- end generated -->

KIND ARGS say what to draw it from (paths relative to the repository's root):

  tracking DIR        one row per controller from DIR/summary.json (flatquad-track's summary)
  planning DIR,DIR..  one row per plan from each DIR/plan.json (flatquad-plan's summary)
  sweep FILE          the observer bandwidth table from scripts/observer_sweep.py's JSON
  replanning DIR      the replanning counts and clearances of DIR/summary.json and
                      DIR/replans.csv (flatquad-track with track.replan; timings are left out:
                      they are the benchmarks' business, docs/performance.md)

Paths that start with out/ name the main job's output directory: --out DIR reads them from DIR
instead (FLATQUAD_OUT of scripts/main.sh).

  scripts/report_tables.py --write docs/controllers.md docs/reproduction.md   # regenerate
  scripts/report_tables.py --check docs/controllers.md docs/reproduction.md   # compare

--check exits 1 (listing each difference) when a number in a fresh table differs from the
committed one by more than --rtol relative (default 0.02: the noise-driven runs are seeded and
repeat bit for bit on one machine, but other compilers and BLAS builds move the last digits) or a
word differs. Exit code 2 for bad arguments or a missing input.
"""

import argparse
import json
import math
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
BLOCK = re.compile(r"(<!-- generated: (?P<spec>[^>]*?) -->\n)(?P<body>.*?)(<!-- end generated -->)",
                   re.S)
NAMES = {"fb": "FB", "ff": "FF", "rfb": "RFB", "rff": "RFF", "fb_dob": "fb_dob",
         "ff_dob": "ff_dob"}


class ReportError(Exception):
    pass


def number(v, digits=3):
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


OUT = "out"


def resolve(path):
    if path == "out" or path.startswith("out/"):
        path = OUT + path[3:]
    return os.path.join(ROOT, path)


def load_json(path):
    full = resolve(path)
    try:
        with open(full, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror}); run scripts/main.sh first") from None


def table_tracking(directory):
    s = load_json(os.path.join(directory, "summary.json"))
    rows = ["| controller | rms ex | rms ey | rms ez | rms 3-D | max 3-D | rms velocity [m/s] | "
            "max u1 [N] | max \\|u2\\|, \\|u3\\| [N m] | flown clearance [m] | status |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in s["controllers"]:
        m = c["metrics"]
        rms = m["rms_error"]
        u = m["max_abs_input"]
        clearance = (c.get("clearance") or {}).get("min_distance")
        rows.append(f"| {NAMES.get(c['name'], c['name'])} | {number(rms[0])} | {number(rms[1])} | "
                    f"{number(rms[2])} | {number(m['rms_error_3d'])} | "
                    f"{number(m['max_error_3d'])} | {number(m['rms_velocity_error'])} | "
                    f"{number(u[0])} | {number(u[1])}, {number(u[2])} | {number(clearance)} | "
                    f"{c['status']} |")
    return "\n".join(rows) + "\n"


def table_planning(directories):
    rows = ["| scenario | cost | status | objective | horizon [s] | free variables | rows at the end | "
            "solves, iterations | KKT solver | planned clearance [m] |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for directory in directories.split(","):
        s = load_json(os.path.join(directory, "plan.json"))
        solver = s["solver"]
        v = s["verification"]
        kkt = solver.get("linear_solver", "-")
        rows.append(f"| {os.path.basename(directory.rstrip('/'))} | {s['cost']} | {s['status']} | "
                    f"{number(s['objective'], 6)} | {number(s['horizon'], 6)} | "
                    f"{s['num_variables']} | {s['num_constraints']} | "
                    f"{solver['solves']}, {solver['total_iterations']} | {solver['name']}"
                    f"{' (' + kkt + ')' if solver['name'] == 'ipopt' else ''} | "
                    f"{number(v.get('min_obstacle_clearance'))} |")
    return "\n".join(rows) + "\n"


def table_sweep(path):
    s = load_json(path)
    runs = s["runs"]
    controllers = []
    for r in runs:
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    header = "| bandwidth translational / rotational [rad/s] |"
    line = "|---|"
    for c in controllers:
        header += f" {c} rms 3-D [m] | {c} max 3-D [m] | {c} peak \\|u2\\|, \\|u3\\| [N m] |"
        line += "---|---|---|"
    rows = [header, line]
    bandwidths = sorted({(r["bandwidth_translational"], r["bandwidth_rotational"]) for r in runs})
    for bt, br in bandwidths:
        row = f"| {bt:g} / {br:g} |"
        for c in controllers:
            r = next(x for x in runs if x["controller"] == c and x["bandwidth_translational"] == bt)
            u = r["max_abs_input"]
            failed = "" if r["status"] in ("ok", "collided") else f" ({r['status']})"
            row += (f" {number(r['rms_error_3d'])}{failed} | {number(r['max_error_3d'])} | "
                    f"{number(u[1])}, {number(u[2])} |")
        rows.append(row)
    return "\n".join(rows) + "\n"


def table_replanning(directory):
    s = load_json(os.path.join(directory, "summary.json"))
    r = s["replan"]
    full = resolve(os.path.join(directory, "replans.csv"))
    try:
        with open(full, encoding="utf-8") as f:
            lines = [line.rstrip("\n").split(",") for line in f if line.strip()]
    except OSError as e:
        raise ReportError(f"{directory}/replans.csv: cannot read ({e.strerror})") from None
    header, records = lines[0], [dict(zip(lines[0], row)) for row in lines[1:]]
    for column in ("t", "accepted", "kept", "solves", "iterations", "rows", "predicted_rows"):
        if column not in header:
            raise ReportError(f"{directory}/replans.csv: no column '{column}'")
    solved = [x for x in records[1:] if x["kept"] == "0" and x["status"] != "not attempted"]
    rejected = [x for x in solved if x["accepted"] == "0"]
    rows = ["| | |", "|---|---|"]
    frozen = r.get("frozen_plan")
    if frozen:
        verdict = "it collides" if frozen["collides"] else "clear"
        rows.append(f"| the plan made once at t0 for the obstacles where they start | clearance "
                    f"{number(frozen['clearance'])} m to {frozen['obstacle']} at t = "
                    f"{frozen['t']:.2f} s: {verdict} |")
    sightings = ", ".join(f"{x['obstacle']} at t = {x['t']:.2f} s" for x in r["sightings"])
    if sightings and math.isfinite(r["sensing_radius"] or math.inf):
        rows.append(f"| sightings | {sightings} |")
    rejected_at = (" at t = " + ", ".join(f"{float(x['t']):.2f}" for x in rejected) + " s"
                   ) if rejected else ""
    rows.append(f"| updates at {r['rate']:g} Hz | {r['updates']}: {r['solved']} solved "
                f"({r['accepted']} accepted, {r['rejected']} rejected{rejected_at}), "
                f"{r['kept']} kept |")
    if solved:
        solves = sum(int(x["solves"]) for x in solved)
        iterations = sum(int(x["iterations"]) for x in solved)
        one = sum(1 for x in solved if x["solves"] == "1")
        most_rows = max(int(x["rows"]) for x in solved)
        predicted = sum(int(x["predicted_rows"]) for x in solved)
        rows.append(f"| solves of the solved updates | {solves} ({one} of {len(solved)} verified "
                    f"or rejected after one solve), {iterations} iterations; at most {most_rows} "
                    f"rows; {predicted} rows predicted before the first solve |")
    clear = ", ".join(f"{c['name']} {number((c.get('clearance') or {}).get('min_distance'))} m"
                      for c in s["controllers"])
    rows.append(f"| flown path's smallest clearance to the obstacles where they are | {clear} |")
    return "\n".join(rows) + "\n"


KINDS = {"tracking": table_tracking, "planning": table_planning, "sweep": table_sweep,
         "replanning": table_replanning}


def generate(spec):
    parts = spec.split()
    if not parts or parts[0] not in KINDS or len(parts) != 2:
        raise ReportError(f"unknown generated table '{spec}' (expected one of "
                          f"{', '.join(k + ' PATH' for k in KINDS)})")
    return KINDS[parts[0]](parts[1])


def tokens(text):
    return re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?|[A-Za-z_]+", text)


def differences(old, new, rtol):
    a, b = tokens(old), tokens(new)
    if len(a) != len(b):
        return [f"the table's shape changed ({len(a)} -> {len(b)} entries)"]
    out = []
    for x, y in zip(a, b):
        try:
            fx, fy = float(x), float(y)
        except ValueError:
            if x != y:
                out.append(f"'{x}' -> '{y}'")
            continue
        if abs(fx - fy) > rtol * max(abs(fx), abs(fy)) and abs(fx - fy) > 1e-12:
            out.append(f"{x} -> {y}")
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="regenerate the tables in place")
    mode.add_argument("--check", action="store_true", help="compare the tables, change nothing")
    p.add_argument("--rtol", type=float, default=0.02)
    p.add_argument("--out", default="out", help="the main job's output directory (default out)")
    p.add_argument("files", nargs="+")
    args = p.parse_args(argv)
    global OUT
    OUT = args.out.rstrip("/") or "/"
    failed = False
    try:
        for path in args.files:
            with open(path, encoding="utf-8") as f:
                text = f.read()
            count = 0

            def replace(match):
                nonlocal count, failed
                count += 1
                fresh = generate(match.group("spec"))
                if args.check:
                    diff = differences(match.group("body"), fresh, args.rtol)
                    if diff:
                        failed = True
                        print(f"{path}: table '{match.group('spec')}' is stale: "
                              + "; ".join(diff[:8]) + (" ..." if len(diff) > 8 else ""),
                              file=sys.stderr)
                return match.group(1) + fresh + match.group(4)

            updated = BLOCK.sub(replace, text)
            if count == 0:
                print(f"report_tables: warning: {path}: no generated table", file=sys.stderr)
            if args.write and updated != text:
                tmp = path + ".tmp"
                with open(tmp, "w", encoding="utf-8") as f:
                    f.write(updated)
                os.replace(tmp, path)
    except (ReportError, KeyError, StopIteration) as e:
        print(f"report_tables: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"report_tables: {e.filename}: {e.strerror}", file=sys.stderr)
        return 2
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
