#!/usr/bin/python3
"""The paper's figures (Abadi et al. 2019, Figures 5-15), a 3-D view and an overview sheet, drawn
from what flatquad-plan and flatquad-track write.

Each run directory holds one scenario's outputs:

    plan.csv       flatquad-plan -o           (the reference, docs/cli.md "plan.csv")
    plan.json      flatquad-plan --summary    (obstacles, margin, bounds, collocation times)
    track_*.csv    flatquad-track -o DIR      (one per controller)
    summary.json   flatquad-track -o DIR      (metrics and statuses; embeds the plan summary)

Usage:

    plot_figures.py --sim1 DIR [--min-time DIR] [--min-effort DIR] -o FIGDIR
                    [--formats png,svg] [--dpi 150] [--controllers fb,ff,rfb,rff] [-q]
    plot_figures.py --table DIR [DIR ...]        print the tracking metrics, draw nothing

Figures (one per file, FIGDIR/<name>.png and .svg; sizes in inches, pixels = inches x dpi):

    fig05_position_x  fig06_position_y  fig07_position_z                    8 x 6
    fig08_velocity_x  fig09_velocity_y  fig10_velocity_z                    8 x 6
    fig11_attitude    fig12_angular_rates                                  12 x 6
    fig13_path_xy     (Simulation 1, the path in the x-y plane)            10 x 8
    fig14_min_time    fig15_min_effort  (Simulation 2)                     14 x 8
    fig16_path_3d     (Simulation 1, a 3-D view)                            9 x 8
    overview          (one sheet with the main panels)                     16 x 12

Figures 5-12: desired (the plan) against each controller, with the error in a lower panel.
Figure 13: the obstacles drawn as the constraints see them at the flight altitude (the superellipsoid
(19) cut at the altitude where the plan comes closest to each obstacle, with the safety margin of
(20)), the nominal obstacle at that altitude, its full-size footprint, and the collocation points.

Needs only Python 3, numpy and matplotlib (Debian's python3-matplotlib); the Agg backend is forced,
so no display is needed. Angles are radians in the files and degrees on the axes (labelled so).
"""

import argparse
import json
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")  # before pyplot: never needs a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# ---- Styles and sizes ---------------------------------------------------------------------------

CONTROLLER_ORDER = ["fb", "ff", "rfb", "rff", "fb_dob", "ff_dob"]
CONTROLLER_STYLE = {
    "fb": dict(color="tab:blue", linestyle=(0, (5, 2)), label="FB"),
    "ff": dict(color="tab:green", linestyle=(0, (1, 1.5)), label="FF"),
    "rfb": dict(color="tab:orange", linestyle="-", label="RFB"),
    "rff": dict(color="tab:red", linestyle=(0, (6, 2, 1, 2)), label="RFF"),
    "fb_dob": dict(color="tab:purple", linestyle="-", label="FB+DOB"),
    "ff_dob": dict(color="tab:cyan", linestyle=(0, (3, 1, 1, 1)), label="FF+DOB"),
}
DESIRED_STYLE = dict(color="black", linewidth=2.2, alpha=0.55, label="desired (plan)")

# Figure sizes in inches; the PNG is exactly size x dpi pixels (no tight bounding box).
FIGURE_SIZES = {
    "fig05_position_x": (8, 6),
    "fig06_position_y": (8, 6),
    "fig07_position_z": (8, 6),
    "fig08_velocity_x": (8, 6),
    "fig09_velocity_y": (8, 6),
    "fig10_velocity_z": (8, 6),
    "fig11_attitude": (12, 6),
    "fig12_angular_rates": (12, 6),
    "fig13_path_xy": (10, 8),
    "fig14_min_time": (14, 8),
    "fig15_min_effort": (14, 8),
    "fig16_path_3d": (9, 8),
    "overview": (16, 12),
}

plt.rcParams.update({
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 9,
    "legend.framealpha": 0.85,
    "svg.fonttype": "none",  # text stays text in the SVG
    "svg.hashsalt": "flatquad",  # deterministic ids in the SVG
})


class FigureError(Exception):
    """A run directory or file that cannot be drawn, with the reason."""


# ---- Reading the outputs ------------------------------------------------------------------------

PLAN_COLUMNS = ["t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "jx", "jy", "jz", "sx",
                "sy", "sz", "theta", "phi", "theta_dot", "phi_dot", "u1", "u2", "u3"]
TRACK_COLUMNS = ["t", "x_ref", "y_ref", "z_ref", "x", "y", "z", "vx", "vy", "vz", "theta", "phi",
                 "theta_dot", "phi_dot", "u1", "u2", "u3", "ex", "ey", "ez"]


def read_csv(path, columns):
    """A CSV with a header as a dict column -> numpy array; checks the documented columns."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            header = f.readline().strip().split(",")
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except OSError as e:
        raise FigureError(f"{path}: cannot read: {e.strerror}") from None
    except ValueError as e:
        raise FigureError(f"{path}: not a numeric CSV: {e}") from None
    missing = [c for c in columns if c not in header]
    if missing:
        raise FigureError(f"{path}: expected the columns {','.join(columns)}; "
                          f"missing {','.join(missing)}")
    if data.shape[0] < 2 or data.shape[1] != len(header):
        raise FigureError(f"{path}: expected at least 2 rows of {len(header)} numbers, "
                          f"got {data.shape[0]} rows of {data.shape[1]}")
    return {name: data[:, i] for i, name in enumerate(header)}


def read_json(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise FigureError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise FigureError(f"{path}: not JSON: {e}") from None


class Run:
    """One scenario's outputs: plan samples, plan summary, tracking samples and summary."""

    def __init__(self, directory, controllers=None):
        self.directory = directory
        if not os.path.isdir(directory):
            raise FigureError(f"{directory}: expected a run directory (plan.csv, track_*.csv)")
        self.plan = read_csv(os.path.join(directory, "plan.csv"), PLAN_COLUMNS)
        self.track_summary = None
        summary_path = os.path.join(directory, "summary.json")
        if os.path.exists(summary_path):
            self.track_summary = read_json(summary_path)
        plan_json = os.path.join(directory, "plan.json")
        if os.path.exists(plan_json):
            self.plan_summary = read_json(plan_json)
        elif self.track_summary is not None and isinstance(self.track_summary.get("plan"), dict):
            self.plan_summary = self.track_summary["plan"]
        else:
            self.plan_summary = {}
        self.name = self.plan_summary.get("scenario") or os.path.basename(
            os.path.normpath(directory))
        self.tracks = {}
        wanted = controllers or CONTROLLER_ORDER
        for c in wanted:
            path = os.path.join(directory, f"track_{c}.csv")
            if os.path.exists(path):
                self.tracks[c] = read_csv(path, TRACK_COLUMNS)
        if controllers and not self.tracks:
            raise FigureError(f"{directory}: none of track_{{{','.join(controllers)}}}.csv exists")
        self.status = {}
        if self.track_summary:
            for entry in self.track_summary.get("controllers", []):
                self.status[entry.get("name")] = entry

    # -- plan summary accessors (the keys flatquad-plan writes, docs/cli.md) --
    def vehicle(self):
        v = self.plan_summary.get("vehicle") or {}
        inertia = v.get("inertia") or [None, None, None]
        return dict(mass=v.get("mass"), ix=inertia[0], iy=inertia[1], arm=v.get("arm_length"),
                    gravity=v.get("gravity") or 9.81)

    def obstacles(self):
        return self.plan_summary.get("obstacles") or []

    def margin(self):
        m = self.plan_summary.get("safety_margin") or {}
        return float(m.get("value") or 0.0), m.get("kind") or "level_set"

    def bounds(self):
        return self.plan_summary.get("bounds") or {}

    def collocation_times(self):
        return np.asarray(self.plan_summary.get("collocation_times") or [], dtype=float)

    def horizon(self):
        return float(self.plan["t"][-1] - self.plan["t"][0])

    def clearance(self, c):
        """(distance [m], time [s]) of controller c's flown path to the closest nominal obstacle,
        from summary.json, or None."""
        s = self.status.get(c) or {}
        cl = s.get("clearance") or {}
        d, t = cl.get("min_distance"), cl.get("t")
        if isinstance(d, (int, float)) and isinstance(t, (int, float)):
            return float(d), float(t)
        return None

    def label(self, c):
        style = CONTROLLER_STYLE.get(c, dict(label=c.upper()))
        s = self.status.get(c)
        if s and not s.get("ok", True):
            t = s.get("failure_time")
            when = f" at {t:.2f} s" if isinstance(t, (int, float)) else ""
            return f"{style['label']} (failed{when})"
        return style["label"]


# ---- Reference at the tracking samples ----------------------------------------------------------

def hermite(ts, y, dy, tq):
    """Cubic Hermite interpolation of samples (ts, y, dy/dt) at tq; held constant outside."""
    tq = np.clip(tq, ts[0], ts[-1])
    i = np.clip(np.searchsorted(ts, tq, side="right") - 1, 0, len(ts) - 2)
    h = ts[i + 1] - ts[i]
    s = (tq - ts[i]) / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    return h00 * y[i] + h10 * h * dy[i] + h01 * y[i + 1] + h11 * h * dy[i + 1]


def reference(run, quantity, tq):
    """The planned value of a quantity at the times tq, from plan.csv and its derivative column
    (fourth-order accurate between samples; exact at them)."""
    p = run.plan
    derivative = {"x": "vx", "y": "vy", "z": "vz", "vx": "ax", "vy": "ay", "vz": "az",
                  "theta": "theta_dot", "phi": "phi_dot"}
    if quantity in derivative:
        dy = p[derivative[quantity]]
    elif quantity in ("theta_dot", "phi_dot"):
        # theta'' = (l/Iy) u2, phi'' = (l/Ix) u3, eqs. (10)-(11)
        v = run.vehicle()
        inertia = v["iy"] if quantity == "theta_dot" else v["ix"]
        torque = p["u2"] if quantity == "theta_dot" else p["u3"]
        dy = (torque * v["arm"] / inertia if v["arm"] and inertia
              else np.gradient(p[quantity], p["t"]))
    else:
        dy = np.gradient(p[quantity], p["t"])
    return hermite(p["t"], p[quantity], dy, tq)


# ---- Obstacles as the constraints see them -----------------------------------------------------

def constraint_surface(ob, margin_value, margin_kind):
    """Centre, semi-axes, exponents and level of the surface h = 0 of eq. (20): level 1 + R_s for
    the paper's level-set margin, semi-axes + d for a distance margin (docs/scenario.md)."""
    c = np.asarray(ob["center"], dtype=float)
    a = np.asarray(ob["semi_axes"], dtype=float)
    e = np.asarray(ob.get("exponents", [2, 2, 2]), dtype=float)
    level = 1.0
    if margin_kind == "distance":
        a = a + margin_value
    else:
        level = 1.0 + margin_value
    return c, a, e, level


def constraint_value(ob, margin_value, margin_kind, x, y, z):
    """h(p) of eq. (20) (>= 0 outside the obstacle and its margin), vectorised."""
    c, a, e, level = constraint_surface(ob, margin_value, margin_kind)
    return (np.abs((x - c[0]) / a[0]) ** e[0] + np.abs((y - c[1]) / a[1]) ** e[1]
            + np.abs((z - c[2]) / a[2]) ** e[2] - level)


def cross_section(ob, margin_value, margin_kind, z, n=4001):
    """The cut of the surface h = 0 at altitude z, as arrays (x, y), or None when the plane z
    misses it. sum_i |(p_i - c_i)/a_i|^e_i = level is cut to the superellipse
    |(x-cx)/ax|^ex + |(y-cy)/ay|^ey = level - |(z-cz)/az|^ez = rho, drawn exactly through
    x = cx + ax rho^(1/ex) sgn(cos s)|cos s|^(2/ex), likewise y with sin s."""
    c, a, e, level = constraint_surface(ob, margin_value, margin_kind)
    rho = level - abs((z - c[2]) / a[2]) ** e[2]
    if rho <= 0:
        return None
    s = np.linspace(0.0, 2.0 * np.pi, n)
    cs, sn = np.cos(s), np.sin(s)
    x = c[0] + a[0] * rho ** (1.0 / e[0]) * np.sign(cs) * np.abs(cs) ** (2.0 / e[0])
    y = c[1] + a[1] * rho ** (1.0 / e[1]) * np.sign(sn) * np.abs(sn) ** (2.0 / e[1])
    return x, y


def critical_altitude(run, ob):
    """The altitude at which the plan comes closest to the obstacle's constraint (smallest h)."""
    value, kind = run.margin()
    p = run.plan
    h = constraint_value(ob, value, kind, p["x"], p["y"], p["z"])
    return float(p["z"][int(np.argmin(h))])


def obstacle_name(ob, k):
    return ob.get("name") or f"obstacle {k + 1}"


# ---- Drawing helpers ----------------------------------------------------------------------------

def plot_controllers(ax, run, fn, **extra):
    for c in CONTROLLER_ORDER:
        if c in run.tracks:
            style = dict(CONTROLLER_STYLE[c])
            style["label"] = run.label(c)
            style.update(extra)
            ax.plot(run.tracks[c]["t"], fn(c, run.tracks[c]), linewidth=1.4, **style)


def time_axis(ax, run):
    ax.set_xlabel("t [s]")
    t = run.plan["t"]
    t_end = max([t[-1]] + [tr["t"][-1] for tr in run.tracks.values()])
    ax.set_xlim(t[0], t_end)


QUANTITIES = {
    # name: (track column, plan column, axis label, error label, unit scale)
    "x": ("x", "x", "x [m]", r"$e_x = x - x_d$ [m]", 1.0),
    "y": ("y", "y", "y [m]", r"$e_y = y - y_d$ [m]", 1.0),
    "z": ("z", "z", "z [m]", r"$e_z = z - z_d$ [m]", 1.0),
    "vx": ("vx", "vx", r"$\dot x$ [m/s]", r"$\dot x - \dot x_d$ [m/s]", 1.0),
    "vy": ("vy", "vy", r"$\dot y$ [m/s]", r"$\dot y - \dot y_d$ [m/s]", 1.0),
    "vz": ("vz", "vz", r"$\dot z$ [m/s]", r"$\dot z - \dot z_d$ [m/s]", 1.0),
    "theta": ("theta", "theta", r"pitch $\theta$ [deg]", r"$\theta - \theta_d$ [deg]",
              180 / math.pi),
    "phi": ("phi", "phi", r"roll $\phi$ [deg]", r"$\phi - \phi_d$ [deg]", 180 / math.pi),
    "theta_dot": ("theta_dot", "theta_dot", r"pitch rate $\dot\theta$ [deg/s]",
                  r"$\dot\theta - \dot\theta_d$ [deg/s]", 180 / math.pi),
    "phi_dot": ("phi_dot", "phi_dot", r"roll rate $\dot\phi$ [deg/s]",
                r"$\dot\phi - \dot\phi_d$ [deg/s]", 180 / math.pi),
}


def tracking_error(run, c, q):
    """Error of controller c in quantity q at its samples, in the quantity's plot units. Positions
    use the error columns flatquad-track writes; the rest the plan at the same instants."""
    tr = run.tracks[c]
    col, _, _, _, scale = QUANTITIES[q]
    if q in ("x", "y", "z"):
        return tr["e" + q] * scale
    return (tr[col] - reference(run, q, tr["t"])) * scale


def draw_quantity(ax, run, q, legend=True):
    col, plan_col, label, _, scale = QUANTITIES[q]
    p = run.plan
    ax.plot(p["t"], p[plan_col] * scale, **DESIRED_STYLE)
    plot_controllers(ax, run, lambda c, tr: tr[col] * scale)
    ax.set_ylabel(label)
    time_axis(ax, run)
    if legend:
        ax.legend(loc="best")


def draw_error(ax, run, q, legend=False):
    _, _, _, elabel, _ = QUANTITIES[q]
    ax.axhline(0.0, color="black", linewidth=0.8, alpha=0.5)
    plot_controllers(ax, run, lambda c, tr: tracking_error(run, c, q))
    ax.set_ylabel(elabel)
    time_axis(ax, run)
    if legend:
        ax.legend(loc="best")


def draw_error_norm(ax, run, legend=True):
    """3-D position error |e| of each controller."""
    plot_controllers(ax, run, lambda c, tr: np.sqrt(tr["ex"] ** 2 + tr["ey"] ** 2 + tr["ez"] ** 2))
    ax.set_ylabel(r"3-D error $|e|$ [m]")
    time_axis(ax, run)
    if legend and run.tracks:
        ax.legend(loc="best")


def initial_collocation_times(run):
    """The collocation points before refinement added any, eq. (35) (or uniform), when the plan
    summary says how many there were; None otherwise."""
    spec = run.plan_summary.get("collocation") or {}
    n = spec.get("points")
    if not isinstance(n, int) or n < 2:
        return None
    k = np.arange(n)
    if spec.get("nodes") == "uniform":
        tau = -1.0 + 2.0 * k / (n - 1)
    else:
        tau = -np.cos(np.pi * k / (n - 1))
    t0, tf = run.plan["t"][0], run.plan["t"][-1]
    return t0 + 0.5 * (tau + 1.0) * (tf - t0)


def split_collocation(run):
    """(initial points, points added by refinement) among the plan's final collocation times."""
    tc = run.collocation_times()
    initial = initial_collocation_times(run)
    if tc.size == 0 or initial is None:
        return tc, np.zeros(0)
    tol = 1e-9 * max(1.0, run.horizon())
    is_initial = np.array([np.min(np.abs(initial - t)) <= tol for t in tc])
    return tc[is_initial], tc[~is_initial]


def draw_path_xy(ax, run, legend_ax=None, title=True, markersize=4):
    """The path in the x-y plane with the obstacles as the constraints see them (Figure 13)."""
    value, kind = run.margin()
    p = run.plan
    first = dict(footprint=True, nominal=True, constraint=True)
    altitudes, nominal_empty = [], 0
    obstacles = run.obstacles()
    for ob in obstacles:
        altitudes.append(critical_altitude(run, ob))
    spread = (max(altitudes) - min(altitudes)) if altitudes else 0.0
    for k, ob in enumerate(obstacles):
        c, a, e, _ = constraint_surface(ob, 0.0, "level_set")
        footprint = cross_section(ob, 0.0, "level_set", c[2])  # the full-size cut at its centre
        if footprint is not None:
            ax.fill(*footprint, facecolor="none", edgecolor="0.45", linestyle=(0, (4, 3)),
                    linewidth=0.9, label="obstacle footprint (full size)"
                    if first["footprint"] else None)
            first["footprint"] = False
        z = altitudes[k]
        nominal = cross_section(ob, 0.0, "level_set", z)
        constraint = cross_section(ob, value, kind, z)
        if constraint is not None:
            label = ("constraint (20), obstacle + margin, at flight altitude"
                     if first["constraint"] else None)
            ax.fill(*constraint, facecolor="tab:red", alpha=0.18, edgecolor="tab:red",
                    linewidth=1.2, label=label)
            first["constraint"] = False
        if nominal is not None:
            label = "obstacle (19) at flight altitude" if first["nominal"] else None
            ax.fill(*nominal, facecolor="0.35", alpha=0.75, edgecolor="0.2", linewidth=0.8,
                    label=label)
            first["nominal"] = False
        else:
            nominal_empty += 1
        if len(obstacles) <= 12:
            text = obstacle_name(ob, k) + (f"\ncut at z = {z:.2f} m" if spread >= 0.005 else "")
            ax.annotate(text, (c[0], c[1]), fontsize=7, ha="center", va="top", color="0.15",
                        xytext=(0, -6), textcoords="offset points")
    ax.plot(p["x"], p["y"], zorder=3, **DESIRED_STYLE)
    for c in CONTROLLER_ORDER:
        if c in run.tracks:
            style = dict(CONTROLLER_STYLE[c])
            style["label"] = run.label(c)
            ax.plot(run.tracks[c]["x"], run.tracks[c]["y"], linewidth=1.2, zorder=4, **style)
    # each flown path's closest approach to a nominal obstacle (summary.json "clearance")
    for c in CONTROLLER_ORDER:
        approach = run.clearance(c)
        if c not in run.tracks or approach is None:
            continue
        d, t = approach
        tr = run.tracks[c]
        collided = d < 0.0
        ax.plot(np.interp(t, tr["t"], tr["x"]), np.interp(t, tr["t"], tr["y"]),
                "X" if collided else "D", color=CONTROLLER_STYLE[c]["color"],
                markersize=markersize + (3 if collided else 1), markeredgecolor="black",
                markeredgewidth=0.6, linestyle="none", zorder=7,
                label=f"{CONTROLLER_STYLE[c]['label']} flown: {d:+.3f} m"
                      + (" (collided)" if collided else ""))
    initial, added = split_collocation(run)
    if added.size:
        ax.plot(np.interp(added, p["t"], p["x"]), np.interp(added, p["t"], p["y"]), ".",
                color="tab:purple", markersize=max(1.5, markersize * 0.55), linestyle="none",
                label=f"points added by refinement ({added.size})", zorder=5)
    if initial.size:
        ax.plot(np.interp(initial, p["t"], p["x"]), np.interp(initial, p["t"], p["y"]), "o",
                markersize=markersize, markerfacecolor="white", markeredgecolor="black",
                markeredgewidth=1.0, linestyle="none",
                label=f"collocation points ({initial.size})", zorder=6)
    verification = run.plan_summary.get("verification") or {}
    t_close = verification.get("closest_obstacle_time")
    clearance = verification.get("min_obstacle_clearance")
    if isinstance(t_close, (int, float)) and isinstance(clearance, (int, float)):
        ax.plot(np.interp(t_close, p["t"], p["x"]), np.interp(t_close, p["t"], p["y"]), "x",
                color="tab:red", markersize=markersize + 4, markeredgewidth=2, zorder=7,
                label=f"closest: {clearance:.3f} m (3-D) to the\nnominal "
                      f"{verification.get('closest_obstacle', 'obstacle')}")
    ax.plot(p["x"][0], p["y"][0], "s", color="tab:green", markersize=7, label="start", zorder=8)
    ax.plot(p["x"][-1], p["y"][-1], "*", color="tab:purple", markersize=11, label="goal",
            zorder=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    b = run.bounds().get("position") or {}
    lo, hi = b.get("min") or [None] * 3, b.get("max") or [None] * 3
    xs = np.concatenate([p["x"]] + [tr["x"] for tr in run.tracks.values()])
    ys = np.concatenate([p["y"]] + [tr["y"] for tr in run.tracks.values()])
    finite = lambda v: isinstance(v, (int, float)) and math.isfinite(v)  # noqa: E731
    x0 = min(lo[0], np.nanmin(xs)) if finite(lo[0]) else float(np.nanmin(xs)) - 1
    x1 = max(hi[0], np.nanmax(xs)) if finite(hi[0]) else float(np.nanmax(xs)) + 1
    y0 = min(lo[1], np.nanmin(ys)) if finite(lo[1]) else float(np.nanmin(ys)) - 1
    y1 = max(hi[1], np.nanmax(ys)) if finite(hi[1]) else float(np.nanmax(ys)) + 1
    pad = 0.02 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    if title:
        margin_text = (f"level-set margin $R_s$ = {value:g} in (20)" if kind == "level_set"
                       else f"distance margin {value:g} m")
        if altitudes:
            zlo, zhi = min(altitudes), max(altitudes)
            alt = (f"z = {zlo:.2f} m" if zhi - zlo < 0.005
                   else f"z = {zlo:.2f} to {zhi:.2f} m")
            text = f"obstacles cut at the flight altitude {alt}\n{margin_text}"
            if nominal_empty == len(obstacles):
                text += "; there the obstacles (19)\nthemselves have no cross-section"
            ax.set_title(text, fontsize=9)
    if legend_ax is not None:
        legend_panel(legend_ax, ax, plan_notes(run))


def legend_panel(legend_ax, ax, notes=None):
    """The legend of ax in its own (empty) axes, so that the layout keeps room for it, with notes
    below it."""
    handles, labels = ax.get_legend_handles_labels()
    legend_ax.set_axis_off()
    legend_ax.legend(handles, labels, loc="upper left", fontsize=8, frameon=False,
                     borderaxespad=0)
    if notes:
        legend_ax.text(0.0, 0.0, notes, fontsize=8, va="bottom", ha="left",
                       transform=legend_ax.transAxes, family="monospace")


def plan_notes(run):
    """A few facts of the plan summary, for the legend panel."""
    s = run.plan_summary
    lines = []
    if s.get("cost"):
        lines.append(f"cost        {s['cost']}")
    if isinstance(s.get("objective"), (int, float)):
        lines.append(f"objective   {s['objective']:.6g}")
    lines.append(f"horizon     {run.horizon():.4g} s")
    if isinstance(s.get("num_variables"), int):
        lines.append(f"NLP         {s['num_variables']} variables, "
                     f"{s.get('num_constraints', '?')} rows")
    ver = s.get("verification") or {}
    if ver:
        lines.append(f"dense check {'passed' if ver.get('passed') else 'FAILED'} on "
                     f"{ver.get('grid_points', '?')} points")
    if s.get("status"):
        lines.append(f"status      {s['status']}")
    return "\n".join(lines)


def draw_bounded(ax, run, columns, labels, bound_key, scale=1.0, unit=""):
    """Planned inputs or rates against their bounds (grey dashed) when the plan has bounds."""
    p = run.plan
    colors = ["tab:blue", "tab:orange"]
    for k, (col, label) in enumerate(zip(columns, labels)):
        ax.plot(p["t"], p[col] * scale, color=colors[k % 2], linewidth=1.5, label=label)
    b = run.bounds().get(bound_key) or {}
    values = []
    for side in ("min", "max"):
        v = b.get(side)
        for x in (v if isinstance(v, list) else [v]):
            if isinstance(x, (int, float)) and math.isfinite(x) and x not in values:
                values.append(x)
    for k, v in enumerate(values):
        ax.axhline(v * scale, color="0.3", linestyle=(0, (4, 2)), linewidth=1.0,
                   label="bound" if k == 0 else None)
    ax.set_ylabel(unit)
    time_axis(ax, run)
    ax.legend(loc="best", fontsize=8, ncol=3)


# ---- The figures --------------------------------------------------------------------------------

def new_figure(name, **kw):
    return plt.figure(figsize=FIGURE_SIZES[name], layout="constrained", **kw)


def figure_tracking(run, q, number, what):
    name = f"fig{number:02d}_{what}"
    fig = new_figure(name)
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw=dict(height_ratios=[2, 1]))
    draw_quantity(top, run, q)
    draw_error(bottom, run, q)
    top.set_xlabel("")
    fig.suptitle(f"Figure {number}: tracking of {QUANTITIES[q][2].split(' [')[0]}, "
                 f"desired vs controllers ({run.name})")
    return name, fig


def figure_pair(run, quantities, number, what, title):
    name = f"fig{number:02d}_{what}"
    fig = new_figure(name)
    axes = fig.subplots(2, 2, sharex=True, gridspec_kw=dict(height_ratios=[2, 1]))
    for k, q in enumerate(quantities):
        draw_quantity(axes[0, k], run, q, legend=(k == 0))
        draw_error(axes[1, k], run, q)
        axes[0, k].set_xlabel("")
    fig.suptitle(f"Figure {number}: {title}, desired vs controllers ({run.name})")
    return name, fig


def figure_path(run):
    name = "fig13_path_xy"
    fig = new_figure(name)
    ax, legend_ax = fig.subplots(1, 2, gridspec_kw=dict(width_ratios=[1.5, 1]))
    draw_path_xy(ax, run, legend_ax=legend_ax)
    fig.suptitle(f"Figure 13: the path in the x-y plane ({run.name})")
    return name, fig


def figure_sim2(run, number, what, title):
    name = f"fig{number:02d}_{what}"
    fig = new_figure(name)
    grid = fig.add_gridspec(4, 3, width_ratios=[1.0, 0.5, 1.15])
    ax_path = fig.add_subplot(grid[:, 0])
    draw_path_xy(ax_path, run, legend_ax=fig.add_subplot(grid[:, 1]), markersize=3)
    ax_err = fig.add_subplot(grid[0, 2])
    draw_error_norm(ax_err, run)
    ax_u1 = fig.add_subplot(grid[1, 2], sharex=ax_err)
    draw_bounded(ax_u1, run, ["u1"], [r"planned thrust $u_1$"], "thrust", unit="[N]")
    ax_u23 = fig.add_subplot(grid[2, 2], sharex=ax_err)
    draw_bounded(ax_u23, run, ["u2", "u3"], [r"planned $u_2$", r"planned $u_3$"], "torques",
                 unit="[N m]")
    ax_rates = fig.add_subplot(grid[3, 2], sharex=ax_err)
    draw_bounded(ax_rates, run, ["theta_dot", "phi_dot"],
                 [r"planned $\dot\theta$", r"planned $\dot\phi$"], "rates",
                 scale=180 / math.pi, unit="[deg/s]")
    for ax in (ax_err, ax_u1, ax_u23):
        ax.set_xlabel("")
    horizon = run.horizon()
    objective = run.plan_summary.get("objective")
    obj = f", J = {objective:.4g}" if isinstance(objective, (int, float)) else ""
    fig.suptitle(f"Figure {number}: {title} ({run.name}), $t_f - t_0$ = {horizon:.3f} s{obj}")
    return name, fig


def superellipsoid_surface(ob, nu=48, nv=24):
    """The nominal surface (19) as a parametric mesh: p_i = c_i + a_i sgn(s_i)|s_i|^(2/e_i) with s
    on the unit sphere, so that sum |(p_i - c_i)/a_i|^e_i = sum s_i^2 = 1."""
    c, a, e, _ = constraint_surface(ob, 0.0, "level_set")
    u, v = np.meshgrid(np.linspace(-np.pi, np.pi, nu), np.linspace(-np.pi / 2, np.pi / 2, nv))
    s = [np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)]
    return [c[i] + a[i] * np.sign(s[i]) * np.abs(s[i]) ** (2.0 / e[i]) for i in range(3)]


def figure_3d(run):
    name = "fig16_path_3d"
    fig = plt.figure(figsize=FIGURE_SIZES[name])
    ax = fig.add_subplot(projection="3d", computed_zorder=False)  # paths drawn over obstacles
    b = run.bounds().get("position") or {}
    lo, hi = b.get("min") or [None] * 3, b.get("max") or [None] * 3
    for ob in run.obstacles():
        X, Y, Z = superellipsoid_surface(ob)
        # Clip to the room so the picture keeps its scale.
        for k, arr in enumerate((X, Y, Z)):
            if isinstance(lo[k], (int, float)) and isinstance(hi[k], (int, float)):
                np.clip(arr, lo[k], hi[k], out=arr)
        ax.plot_surface(X, Y, Z, color="0.55", alpha=0.25, linewidth=0, antialiased=True,
                        zorder=1)
    p = run.plan
    ax.plot(p["x"], p["y"], p["z"], color="black", linewidth=2.2, alpha=0.6,
            label="desired (plan)", zorder=3)
    for c in CONTROLLER_ORDER:
        if c in run.tracks:
            tr = run.tracks[c]
            style = dict(CONTROLLER_STYLE[c])
            style["label"] = run.label(c)
            ax.plot(tr["x"], tr["y"], tr["z"], linewidth=1.2, zorder=4, **style)
    initial, _ = split_collocation(run)
    if initial.size:
        ax.scatter(np.interp(initial, p["t"], p["x"]), np.interp(initial, p["t"], p["y"]),
                   np.interp(initial, p["t"], p["z"]), s=14, facecolors="white",
                   edgecolors="black", label=f"collocation points ({initial.size})",
                   depthshade=False, zorder=5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    spans = []
    for k, col in enumerate("xyz"):
        data = np.concatenate([p[col]] + [tr[col] for tr in run.tracks.values()])
        a0 = lo[k] if isinstance(lo[k], (int, float)) else float(np.nanmin(data)) - 1
        a1 = hi[k] if isinstance(hi[k], (int, float)) else float(np.nanmax(data)) + 1
        [ax.set_xlim, ax.set_ylim, ax.set_zlim][k](a0, a1)
        spans.append(max(a1 - a0, 1e-6))
    ax.set_box_aspect(spans)
    ax.view_init(elev=28, azim=-62)
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"3-D view: plan, tracked paths and the obstacles (19) ({run.name})")
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.94)
    return name, fig


def metrics_rows(run):
    rows = []
    if not run.track_summary:
        return rows
    for entry in run.track_summary.get("controllers", []):
        m = entry.get("metrics") or {}
        rms = m.get("rms_error") or [float("nan")] * 3
        peak = m.get("max_abs_input") or [float("nan")] * 3
        clearance = (entry.get("clearance") or {}).get("min_distance")
        clearance = clearance if isinstance(clearance, (int, float)) else float("nan")
        rows.append([entry.get("name", "?").upper(), *(f"{v:.3g}" for v in rms),
                     f"{m.get('rms_error_3d', float('nan')):.3g}",
                     f"{m.get('max_error_3d', float('nan')):.3g}",
                     f"{m.get('rms_velocity_error', float('nan')):.3g}",
                     *(f"{v:.3g}" for v in peak), f"{clearance:.3g}",
                     entry.get("status", "?")])
    return rows


METRIC_HEADER = ["ctrl", "rms ex", "rms ey", "rms ez", "rms 3-D", "max 3-D", "rms ev",
                 "max u1", "max u2", "max u3", "clear", "status"]


def figure_overview(sim1, min_time, min_effort):
    name = "overview"
    fig = new_figure(name)
    grid = fig.add_gridspec(3, 4)
    for k, q in enumerate(["x", "y", "z"]):
        draw_quantity(fig.add_subplot(grid[0, k]), sim1, q, legend=(k == 0))
    draw_error_norm(fig.add_subplot(grid[0, 3]), sim1, legend=False)
    for k, q in enumerate(["vx", "vy", "theta", "phi"]):
        draw_quantity(fig.add_subplot(grid[1, k]), sim1, q, legend=False)
    ax = fig.add_subplot(grid[2, 0])
    draw_path_xy(ax, sim1, title=False, markersize=2.5)
    ax.set_title("Simulation 1: minimum jerk", fontsize=9)
    for col, run, what in ((1, min_time, "minimum time"), (2, min_effort, "minimum effort")):
        ax = fig.add_subplot(grid[2, col])
        if run is None:
            ax.set_axis_off()
            ax.text(0.5, 0.5, f"no {what} run given", ha="center", va="center")
            continue
        draw_path_xy(ax, run, title=False, markersize=2.5)
        ax.set_title(f"Simulation 2: {what}, $t_f - t_0$ = {run.horizon():.3f} s", fontsize=9)
    ax = fig.add_subplot(grid[2, 3])
    ax.set_axis_off()
    lines = []
    for label, run in (("Sim 1", sim1), ("min time", min_time), ("min effort", min_effort)):
        if run is None:
            continue
        rows = metrics_rows(run)
        if rows:
            lines.append(f"{label} ({run.name}), position error and clearance [m]")
            keep = [0, 1, 2, 3, 4, 5, 10]  # ctrl, rms per axis and 3-D, max 3-D, clearance
            lines.append(" ".join(f"{METRIC_HEADER[i]:>7}" for i in keep))
            lines.extend(" ".join(f"{r[i]:>7}" for i in keep) for r in rows)
            lines.append("")
    ax.text(0.0, 1.0, "\n".join(lines) or "no tracking summary", family="monospace",
            fontsize=7.5, va="top", ha="left", transform=ax.transAxes)
    fig.suptitle("flatquad: the paper's Simulation 1 tracking (rows 1-2), the paths of "
                 "Simulations 1 and 2 (row 3) and the tracking metrics")
    return name, fig


# ---- Saving -------------------------------------------------------------------------------------

def save(fig, directory, name, formats, dpi):
    written = []
    for fmt in formats:
        path = os.path.join(directory, f"{name}.{fmt}")
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=f".{fmt}", dir=directory)
        os.close(fd)
        try:
            fig.savefig(tmp, format=fmt, dpi=dpi)  # no tight bbox: size is exactly inches x dpi
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
        written.append(path)
    plt.close(fig)
    return written


def render(args):
    controllers = None
    if args.controllers:
        controllers = [c.strip().lower() for c in args.controllers.split(",") if c.strip()]
        unknown = [c for c in controllers if c not in CONTROLLER_ORDER]
        if unknown:
            raise FigureError(f"--controllers: expected some of {','.join(CONTROLLER_ORDER)}, "
                              f"got {unknown}")
    sim1 = Run(args.sim1, controllers)
    min_time = Run(args.min_time, controllers) if args.min_time else None
    min_effort = Run(args.min_effort, controllers) if args.min_effort else None
    formats = [f.strip().lower() for f in args.formats.split(",") if f.strip()]
    if not formats or any(f not in ("png", "svg", "pdf") for f in formats):
        raise FigureError(f"--formats: expected png, svg or pdf, got {args.formats!r}")
    os.makedirs(args.output, exist_ok=True)
    for run in (sim1, min_time, min_effort):
        if run is not None and not run.obstacles() and "obstacles" not in run.plan_summary:
            print(f"plot_figures: warning: {run.directory}: no obstacles in the plan summary "
                  "(plan.json); none drawn", file=sys.stderr)
    figures = [
        figure_tracking(sim1, "x", 5, "position_x"),
        figure_tracking(sim1, "y", 6, "position_y"),
        figure_tracking(sim1, "z", 7, "position_z"),
        figure_tracking(sim1, "vx", 8, "velocity_x"),
        figure_tracking(sim1, "vy", 9, "velocity_y"),
        figure_tracking(sim1, "vz", 10, "velocity_z"),
    ]
    written = []
    for name, fig in figures:
        written += save(fig, args.output, name, formats, args.dpi)
    for make in (lambda: figure_pair(sim1, ["theta", "phi"], 11, "attitude", "attitude"),
                 lambda: figure_pair(sim1, ["theta_dot", "phi_dot"], 12, "angular_rates",
                                     "angular rates"),
                 lambda: figure_path(sim1),
                 lambda: figure_sim2(min_time, 14, "min_time", "minimum-time trajectory (117)")
                 if min_time else None,
                 lambda: figure_sim2(min_effort, 15, "min_effort",
                                     "minimum control effort trajectory (118)")
                 if min_effort else None,
                 lambda: figure_3d(sim1),
                 lambda: figure_overview(sim1, min_time, min_effort)):
        made = make()
        if made is not None:
            written += save(made[1], args.output, made[0], formats, args.dpi)
    if not args.quiet:
        print(f"plot_figures: {len(written)} files in {args.output}")
        for path in written:
            print(f"  {path}")
    return 0


def print_table(directories):
    for d in directories:
        run = Run(d)
        rows = metrics_rows(run)
        horizon = run.horizon()
        print(f"{run.name} ({d}), horizon {horizon:.3f} s: position errors [m], velocity [m/s], "
              f"peak inputs [N, N m, N m], clear = the flown path's smallest distance to a "
              f"nominal obstacle [m]")
        if not rows:
            print("  (no summary.json)")
            continue
        widths = [max(len(str(r[i])) for r in rows + [METRIC_HEADER])
                  for i in range(len(METRIC_HEADER))]
        print("  " + "  ".join(h.rjust(w) for h, w in zip(METRIC_HEADER, widths)))
        for r in rows:
            print("  " + "  ".join(str(v).rjust(w) for v, w in zip(r, widths)))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Draw the paper's Figures 5-15, a 3-D view and an overview sheet from "
                    "flatquad-plan and flatquad-track outputs.")
    parser.add_argument("--sim1", help="run directory of Simulation 1 (Figures 5-13, 3-D view)")
    parser.add_argument("--min-time", help="run directory of the minimum-time case (Figure 14)")
    parser.add_argument("--min-effort", help="run directory of the minimum-effort case (Fig. 15)")
    parser.add_argument("-o", "--output", help="directory for the figures (created if missing)")
    parser.add_argument("--formats", default="png,svg", help="comma-separated: png, svg, pdf")
    parser.add_argument("--dpi", type=float, default=150.0, help="PNG resolution (default 150)")
    parser.add_argument("--controllers", help="comma-separated subset of fb,ff,rfb,rff")
    parser.add_argument("--table", nargs="+", metavar="DIR",
                        help="print the tracking metrics of these run directories and exit")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    args = parser.parse_args(argv)
    try:
        if args.table:
            return print_table(args.table)
        if not args.sim1 or not args.output:
            parser.error("--sim1 and -o are required (or --table)")
        if not (args.dpi > 0 and math.isfinite(args.dpi)):
            raise FigureError(f"--dpi: expected a positive number, got {args.dpi}")
        return render(args)
    except FigureError as e:
        print(f"plot_figures: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
