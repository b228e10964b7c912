#!/usr/bin/env python3
"""Figures of a flatquad-track run with track.replan (docs/replanning.md).

  scripts/plot_replanning.py OUT_DIR [-o FIG_DIR] [--gif] [--controller NAME] [--quiet]

Reads OUT_DIR/summary.json, replans.csv, replan_obstacles.csv, replan_segments.csv and the
track_<controller>.csv files flatquad-track wrote, and draws into FIG_DIR (default
OUT_DIR/figures):

  replan_path_xy.png/.svg   the x-y plane: each obstacle's track (its true centre over time, its
                            cross-section at the times it was seen and at the flown path's
                            closest approach), the sequence of replanned segments (each from its
                            splice time, coloured by it), the flown paths
  replan_latency.png/.svg   histogram of the wall time of every replan that solved
  replan_flight.gif         (--gif) the flight animated: the vehicle, its current reference
                            segment, the obstacles where they are (grey until the planner knows
                            them), matplotlib's Pillow writer
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import animation  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def load(directory, controller):
    summary = json.load(open(os.path.join(directory, "summary.json")))
    if "replan" not in summary:
        sys.exit(f"plot_replanning: {directory}/summary.json has no 'replan' (track.replan unset)")
    names = [c["name"] for c in summary["controllers"]]
    if controller is None:
        controller = "fb_dob" if "fb_dob" in names else names[0]
    if controller not in names:
        sys.exit(f"plot_replanning: no controller {controller} in {directory} ({', '.join(names)})")
    flights = {}
    for name in names:
        rows = read_rows(os.path.join(directory, f"track_{name}.csv"))
        flights[name] = [(float(r["t"]), float(r["x"]), float(r["y"])) for r in rows]
    obstacles = {}
    for r in read_rows(os.path.join(directory, "replan_obstacles.csv")):
        obstacles.setdefault(r["obstacle"], []).append(
            (float(r["t"]), float(r["x"]), float(r["y"]), r["known"] == "1"))
    segments = {}
    for r in read_rows(os.path.join(directory, "replan_segments.csv")):
        segments.setdefault(int(r["segment"]), []).append(
            (float(r["splice_t"]), float(r["t"]), float(r["x"]), float(r["y"])))
    replans = read_rows(os.path.join(directory, "replans.csv"))
    geometry = {o["name"]: o for o in summary["plan"]["obstacles"]}
    return summary, controller, flights, obstacles, segments, replans, geometry


def outline(ob, cx, cy, n=200):
    """The obstacle's cross-section at its centre's height: |x/a|^p + |y/b|^q = 1."""
    a, b = ob["semi_axes"][0], ob["semi_axes"][1]
    p, q = ob["exponents"][0], ob["exponents"][1]
    xs, ys = [], []
    for k in range(n + 1):
        s = 2 * math.pi * k / n
        c, d = math.cos(s), math.sin(s)
        xs.append(cx + a * math.copysign(abs(c) ** (2 / p), c))
        ys.append(cy + b * math.copysign(abs(d) ** (2 / q), d))
    return xs, ys


def draw(directory, out_dir, controller, gif, quiet):
    summary, controller, flights, obstacles, segments, replans, geometry = load(directory, controller)
    os.makedirs(out_dir, exist_ok=True)
    written = []

    def save(fig, base):
        for ext in ("png", "svg"):
            path = os.path.join(out_dir, f"{base}.{ext}")
            fig.savefig(path, dpi=120, bbox_inches="tight")
            written.append(path)
        plt.close(fig)

    t_end = max(s[-1][1] for s in segments.values())
    cmap = plt.get_cmap("viridis")
    # the x-y plane
    fig, ax = plt.subplots(figsize=(7, 8))
    for k in sorted(segments):
        seg = segments[k]
        ax.plot([s[2] for s in seg], [s[3] for s in seg], lw=0.8, alpha=0.7,
                color=cmap(seg[0][0] / t_end), label="replanned segments" if k == 1 else None)
    for name, track in obstacles.items():
        ob = geometry.get(name)
        ax.plot([p[1] for p in track], [p[2] for p in track], "k--", lw=0.8)
        if ob is None:
            continue
        seen = next((p for p in track if p[3]), None)
        for p in [track[0], track[len(track) // 2], seen]:
            if p is None:
                continue
            xs, ys = outline(ob, p[1], p[2])
            ax.plot(xs, ys, color="tab:red" if p is seen else "0.5", lw=1.0)
        ax.annotate(name, (track[0][1], track[0][2]), fontsize=8)
    for name, f in flights.items():
        ax.plot([p[1] for p in f], [p[2] for p in f], lw=1.6 if name == controller else 0.8,
                label=f"flown ({name})")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(f"{summary['scenario']}: replanned segments (colour: splice time), obstacle "
                 "tracks (dashed;\nred: where the planner first knew it)", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    save(fig, "replan_path_xy")
    # latency histogram
    lat = [1e3 * float(r["wall_seconds"]) for r in replans
           if float(r["t"]) > 0 and r["status"] not in ("kept", "not attempted")]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    if lat:
        ax.hist(lat, bins=40, color="tab:blue")
    rp = summary["replan"]
    ax.set_xlabel("replan wall time [ms]")
    ax.set_ylabel("replans")
    p50, p99 = rp["latency_p50_seconds"], rp["latency_p99_seconds"]
    ax.set_title(f"{len(lat)} solved replans at {rp['rate']:g} Hz: p50 "
                 f"{1e3 * p50 if p50 is not None else float('nan'):.2f} ms, p99 "
                 f"{1e3 * p99 if p99 is not None else float('nan'):.2f} ms", fontsize=9)
    save(fig, "replan_latency")
    if gif:
        path = os.path.join(out_dir, "replan_flight.gif")
        animate(summary, controller, flights, obstacles, segments, geometry, path)
        written.append(path)
    if not quiet:
        for p in written:
            print(p)


def animate(summary, controller, flights, obstacles, segments, geometry, path, fps=20):
    flight = flights[controller]
    fig, ax = plt.subplots(figsize=(5, 6))
    xs = [p[1] for p in flight] + [p[1] for t in obstacles.values() for p in t]
    ys = [p[2] for p in flight] + [p[2] for t in obstacles.values() for p in t]
    ax.set_xlim(min(xs) - 1, max(xs) + 1)
    ax.set_ylim(min(ys) - 1, max(ys) + 1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    trail, = ax.plot([], [], "tab:blue", lw=1.5)
    vehicle, = ax.plot([], [], "o", color="tab:blue")
    ref, = ax.plot([], [], "tab:green", lw=1, ls="--")
    shapes = {name: ax.plot([], [], lw=1.5)[0] for name in obstacles}
    title = ax.set_title("")
    splices = sorted((seg[0][0], k) for k, seg in segments.items())
    t_end = flight[-1][0]
    frames = int(t_end * fps) + 1

    def frame(i):
        t = min(t_end, i / fps)
        done = [p for p in flight if p[0] <= t]
        trail.set_data([p[1] for p in done], [p[2] for p in done])
        if done:
            vehicle.set_data([done[-1][1]], [done[-1][2]])
        current = max((k for s, k in splices if s <= t), default=0)
        seg = [s for s in segments[current] if s[1] >= t]
        ref.set_data([s[2] for s in seg], [s[3] for s in seg])
        for name, track in obstacles.items():
            p = min(track, key=lambda q: abs(q[0] - t))
            if name in geometry:
                ox, oy = outline(geometry[name], p[1], p[2])
                shapes[name].set_data(ox, oy)
                shapes[name].set_color("tab:red" if p[3] else "0.6")
        title.set_text(f"{summary['scenario']} ({controller}), t = {t:.2f} s, segment {current}")
        return [trail, vehicle, ref, title] + list(shapes.values())

    anim = animation.FuncAnimation(fig, frame, frames=frames, blit=False)
    anim.save(path, writer=animation.PillowWriter(fps=fps), dpi=80)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("directory", help="a flatquad-track output directory (track.replan set)")
    parser.add_argument("-o", "--output", help="figure directory (default DIR/figures)")
    parser.add_argument("--controller", help="the flight the animation follows (default fb_dob)")
    parser.add_argument("--gif", action="store_true", help="also write replan_flight.gif")
    parser.add_argument("--quiet", action="store_true", help="print nothing")
    a = parser.parse_args(argv)
    draw(a.directory, a.output or os.path.join(a.directory, "figures"), a.controller, a.gif,
         a.quiet)


if __name__ == "__main__":
    main(sys.argv[1:])
