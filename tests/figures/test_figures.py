#!/usr/bin/env python3
"""End-to-end test of the figures: plans and tracks a short scenario with the real command-line
tools, renders every figure with scripts/plot_figures.py without a display, and checks

  - every figure exists as PNG and SVG, the PNG with the documented size (inches x dpi, read from
    its IHDR header) and visible content (non-white pixels, the controllers' colours), the SVG
    well formed, of the documented size in points, with its axis labels, legends and units;
  - what the figures draw agrees with the planner and tracker: the reference the script
    interpolates between plan samples equals the tracker's x_ref (computed from the exact spline),
    the initial collocation points it reconstructs are among the planner's, and the obstacles drawn
    with the margin are the constraints the verified plan satisfies (and touches);
  - bad input gives exit code 2 and a message, and --table prints one row per controller.

CTest: figures_render. Usage:
  test_figures.py --plan PLAN_EXE --track TRACK_EXE --scenario YAML --work DIR
"""

import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
PLOT = os.path.join(SCRIPTS, "plot_figures.py")
sys.path.insert(0, SCRIPTS)

# The documented sizes in inches (docs/reproduction.md, the script's header).
SIZES = {
    "fig05_position_x": (8, 6), "fig06_position_y": (8, 6), "fig07_position_z": (8, 6),
    "fig08_velocity_x": (8, 6), "fig09_velocity_y": (8, 6), "fig10_velocity_z": (8, 6),
    "fig11_attitude": (12, 6), "fig12_angular_rates": (12, 6), "fig13_path_xy": (10, 8),
    "fig14_min_time": (14, 8), "fig15_min_effort": (14, 8), "fig16_path_3d": (9, 8),
    "overview": (16, 12),
}
DPI = 80
CONTROLLER_RGB = {"fb": (31, 119, 180), "ff": (44, 160, 44), "rfb": (255, 127, 14),
                  "rff": (214, 39, 40), "fb_dob": (148, 103, 189), "ff_dob": (23, 190, 207)}

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL: {message}", file=sys.stderr)
    return condition


def run(cmd, expect=0):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY",
                                                             "MPLBACKEND")}
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != expect:
        print(p.stdout, p.stderr, sep="\n", file=sys.stderr)
        raise SystemExit(f"FAIL: {' '.join(cmd)}: exit {p.returncode}, expected {expect}")
    return p


def png_size(path):
    """Width and height from the PNG signature and IHDR chunk, read by hand."""
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def check_png(name, path, controllers):
    w_in, h_in = SIZES[name]
    size = png_size(path)
    if not check(size is not None, f"{path}: not a PNG"):
        return
    check(size == (w_in * DPI, h_in * DPI),
          f"{path}: expected {w_in * DPI} x {h_in * DPI} px, got {size[0]} x {size[1]}")
    import matplotlib.image as mpimg
    rgb = (mpimg.imread(path)[:, :, :3] * 255).astype(int)
    ink = np.mean(np.any(rgb < 235, axis=2))
    check(ink > 0.02, f"{path}: almost blank ({100 * ink:.2f} % of pixels not white)")
    if name.startswith(("fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11",
                        "fig12")):  # time plots with error panels: every controller visible
        for c in controllers:
            near = np.sum(np.all(np.abs(rgb - np.array(CONTROLLER_RGB[c])) < 40, axis=2))
            check(near >= 20, f"{path}: controller {c} not drawn ({near} pixels of its colour)")


def svg_text(root):
    return " ".join(t.strip() for el in root.iter() for t in [el.text or ""] if t.strip())


def check_svg(name, path, expected_texts):
    w_in, h_in = SIZES[name]
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        check(False, f"{path}: not well-formed XML: {e}")
        return
    check(root.tag == "{http://www.w3.org/2000/svg}svg", f"{path}: root is {root.tag}, not svg")
    width, height = root.get("width", ""), root.get("height", "")
    check(width.endswith("pt") and abs(float(width[:-2]) - 72 * w_in) < 0.01
          and height.endswith("pt") and abs(float(height[:-2]) - 72 * h_in) < 0.01,
          f"{path}: expected {72 * w_in} x {72 * h_in} pt, got {width} x {height}")
    text = svg_text(root)
    for t in expected_texts:
        check(t in text, f"{path}: expected the text {t!r}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--plan", required=True)
    parser.add_argument("--track", required=True)
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()

    shutil.rmtree(args.work, ignore_errors=True)
    runs = os.path.join(args.work, "short")
    figures = os.path.join(args.work, "figures")
    os.makedirs(runs)
    run([args.plan, args.scenario, "-o", os.path.join(runs, "plan.csv"), "--summary",
         os.path.join(runs, "plan.json"), "--quiet"])
    run([args.track, args.scenario, "--plan", os.path.join(runs, "plan.json"), "-o", runs,
         "--quiet"])
    controllers = ["fb", "ff", "rfb", "rff", "fb_dob", "ff_dob"]

    # Every figure, no display: Sim 1 and both Sim 2 roles from the same short run.
    p = run([sys.executable, PLOT, "--sim1", runs, "--min-time", runs, "--min-effort", runs,
             "-o", figures, "--dpi", str(DPI)])
    for name in SIZES:
        for fmt in ("png", "svg"):
            path = os.path.join(figures, f"{name}.{fmt}")
            if check(os.path.isfile(path) and os.path.getsize(path) > 1000,
                     f"{path}: missing or empty"):
                check(path in p.stdout, f"{path}: not listed in the script's output")
        check_png(name, os.path.join(figures, f"{name}.png"), controllers)
    with open(os.path.join(runs, "plan.json"), encoding="utf-8") as f:
        plan = json.load(f)
    legend = ["desired (plan)", "FB", "FF", "RFB", "RFF", "FB+DOB", "FF+DOB"]
    texts = {n: legend + ["t [s]"] for n in SIZES if n.startswith("fig0") or n.startswith("fig1")}
    texts["fig05_position_x"] += ["x [m]"]
    texts["fig06_position_y"] += ["y [m]"]
    texts["fig07_position_z"] += ["z [m]"]
    points = plan["collocation"]["points"]
    texts["fig13_path_xy"] = legend + ["x [m]", "y [m]", f"collocation points ({points})",
                                       "post", "crate", "distance margin 0.1 m",
                                       "FB+DOB flown: "]
    texts["fig14_min_time"] += ["[N]", "[N m]", "[deg/s]", "bound"]
    texts["fig16_path_3d"] = legend + ["x [m]", "y [m]", "z [m]"]
    texts["overview"] = ["x [m]", "t [s]"]
    for name in SIZES:
        check_svg(name, os.path.join(figures, f"{name}.svg"), texts.get(name, []))

    # What is drawn agrees with the tools.
    import plot_figures as pf
    r = pf.Run(runs)
    for c in controllers:
        tr = r.tracks[c]
        for q in ("x", "y", "z"):
            gap = np.max(np.abs(pf.reference(r, q, tr["t"]) - tr[q + "_ref"]))
            check(gap < 1e-6, f"reference {q} between plan samples differs from the tracker's "
                              f"x_ref by {gap:.3g} m")
        # the plotted position error is the tracker's
        e = pf.tracking_error(r, c, "x")
        check(np.max(np.abs(e - (tr["x"] - tr["x_ref"]))) < 1e-9, "e_x is not x - x_ref")
    initial, added = pf.split_collocation(r)
    check(initial.size == points, f"expected the {points} initial collocation points among the "
                                  f"planner's, found {initial.size}")
    check(initial.size + added.size == len(plan["collocation_times"]),
          "initial + added collocation points do not make up the planner's")
    value, kind = r.margin()
    check((value, kind) == (0.1, "distance"), f"margin read as {value} {kind}")
    tolerance = plan["verification"]["tolerance"]
    h_min = {}
    for ob in r.obstacles():
        h = pf.constraint_value(ob, value, kind, r.plan["x"], r.plan["y"], r.plan["z"])
        h_min[ob["name"]] = float(np.min(h))
        check(h_min[ob["name"]] >= -tolerance,
              f"{ob['name']}: the verified plan is inside the drawn constraint (h = "
              f"{h_min[ob['name']]:.3g})")
    check(min(h_min.values()) < 1e-2,
          f"no drawn constraint touches the plan (min h = {h_min}); the planner reports "
          f"{plan['verification']['min_obstacle_clearance']} m clearance")

    # Bad input and the table.
    bad = run([sys.executable, PLOT, "--sim1", os.path.join(args.work, "nowhere"), "-o",
               figures], expect=2)
    check("expected a run directory" in bad.stderr, f"bad input message: {bad.stderr!r}")
    table = run([sys.executable, PLOT, "--table", runs]).stdout
    names = [["FB"], ["FF"], ["RFB"], ["RFF"], ["FB_DOB"], ["FF_DOB"]]
    rows = [line for line in table.splitlines() if line.split()[:1] in names]
    check(len(rows) == 6, f"--table: expected 6 controller rows, got {len(rows)}:\n{table}")
    # the table's clearance is the summary's
    with open(os.path.join(runs, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    for entry, line in zip(summary["controllers"], rows):
        d = entry["clearance"]["min_distance"]
        check(line.split()[-2] == f"{d:.3g}", f"--table clearance {line.split()[-2]} != {d:.3g}")

    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print(f"figures: {len(SIZES)} figures x 2 formats checked in {figures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
