#!/usr/bin/env python3
"""Gain, phase and delay margins of the laws' linearized loops at hover (docs/controllers.md,
"Margins").

At hover (u1 = M g, level) the paper's model (7)-(11) splits into three decoupled loops:

  horizontal (x with pitch theta; y with roll phi is the same with the other sign):
      x'' = g theta + w_x,   theta'' = (l / Iy) u2
  vertical:
      z'' = u1 / M - g + w_z

FB and FF are the same law there (the reference is at rest): the exact linearization makes
x'''' = v1 = -K1 (x, x', x'', x''') with x'' = g theta, x''' = g theta' reconstructed from the
attitude, and z'' = v3 = -K3 (z, z'). fb_dob and ff_dob add the extended-state observers of
control/disturbance_observer.hpp: (x', w_x, w_x', ...) driven by b_x = g theta, (theta', w_th, ...)
driven by b_th = (l / Iy) u2 with the law's own command, and (z', w_z, ...) driven by the thrust,
and the law inverts on x'' - w (D1)-(D8): u2 = (Iy / l)((v1 - w_x'') / g - w_th),
v1 = -K1 (x, x', g theta + w_x, g theta' + w_x'); u1 = M (g + v3 - w_z).

Each loop is broken at the plant's input (u2 or u1): L(s) = -C(s) P(s), the controller's
transfer (its observers included, closed on its own command) times the plant's. The margins are
read from L(j w) on a dense logarithmic grid: the gain margin at the phase crossings of -180 deg
(the smallest factor in both directions), the phase margin at the gain crossing, and the delay
margin PM / w_c (the smallest over all gain crossings).

Usage: scripts/linear_margins.py [--scenario FILE ...] [--json OUT]
  with no scenario: the shipped scenarios' gains and observer options.
Only numpy is needed (Debian: python3-numpy).
"""
import argparse
import json
import math
import pathlib
import sys

import numpy as np

try:
    import yaml
except ImportError:  # pragma: no cover - Debian: python3-yaml
    yaml = None


def eso_gains(order, bandwidth):
    """L_k of the extended-state observer with all order + 1 poles at -bandwidth: the
    coefficients of (s + b)^(order + 1) after the leading one."""
    n = order + 1
    return [math.comb(n, k + 1) * bandwidth ** (k + 1) for k in range(n)]


def frequency_response(A, B, C, D, w):
    n = A.shape[0]
    out = np.empty(len(w), dtype=complex)
    for i, wi in enumerate(w):
        out[i] = (C @ np.linalg.solve(1j * wi * np.eye(n) - A, B) + D).item()
    return out


def margins(L, w):
    """Margins of the loop L(jw) on the grid w: (upper gain margin [dB], lower gain margin [dB],
    phase margin [deg], its crossover [rad/s], delay margin [s]).

    The gain margins are read where the phase crosses -180 deg (mod 360): the factor that brings
    |L| to 1 there; upper is the smallest factor above 1 (+dB, inf when none), lower the largest
    below 1 (-dB, -inf when none: no gain reduction destabilizes). The phase margin is the
    smallest distance to -180 deg at a gain crossing, the delay margin min PM_i / w_i over the
    gain crossings (0 when a crossing is already past -180 deg)."""
    mag = np.abs(L)
    phase = np.angle(L)  # in (-pi, pi]: -180 deg is where the phase passes +-pi
    pm, wc, dm = math.inf, float("nan"), math.inf
    for i in range(len(w) - 1):
        if (mag[i] - 1.0) * (mag[i + 1] - 1.0) <= 0.0 and mag[i] != mag[i + 1]:
            a = (1.0 - mag[i]) / (mag[i + 1] - mag[i])
            z = L[i] + a * (L[i + 1] - L[i])
            wx = w[i] + a * (w[i + 1] - w[i])
            m = 180.0 - abs(math.degrees(np.angle(z)))  # distance of the phase to +-180 deg
            if m < pm:
                pm, wc = m, wx
            dm = min(dm, math.radians(m) / wx)
    up, down = math.inf, -math.inf
    for i in range(len(w) - 1):
        # the imaginary part changes sign with a negative real part: the phase passes +-180 deg
        if L[i].imag * L[i + 1].imag <= 0.0 and L[i].real < 0.0 and L[i + 1].real < 0.0:
            a = abs(L[i].imag) / (abs(L[i].imag) + abs(L[i + 1].imag) + 1e-300)
            m = mag[i] + a * (mag[i + 1] - mag[i])
            g = -20.0 * math.log10(m)
            if g > 0:
                up = min(up, g)
            else:
                down = max(down, g)
    return up, down, pm, wc, dm


def horizontal_loop(vehicle, gains, observer=None):
    """State space of L(s) = -C(s) P(s) broken at u2 for the x / pitch loop."""
    g, l, Iy = vehicle["gravity"], vehicle["arm_length"], vehicle["inertia"][1]
    k = l / Iy
    K = gains  # (K11, K12, K13, K14)
    # plant states: x, x', theta, theta'
    Ap = np.zeros((4, 4))
    Ap[0, 1] = 1.0
    Ap[1, 2] = g
    Ap[2, 3] = 1.0
    Bp = np.array([[0.0], [0.0], [0.0], [k]])
    if observer is None:
        # u2 = (Iy / l) v1 / g with v1 = -(K11 x + K12 x' + K13 g th + K14 g th')
        law = -np.array([[K[0], K[1], K[2] * g, K[3] * g]]) / (g * k)
        return Ap, Bp, law, np.zeros((1, 1))
    to, tb, ro, rb = observer
    Lt, Lr = eso_gains(to, tb), eso_gains(ro, rb)
    nt, nr = to + 1, ro + 1
    # controller states: translational ESO (x'hat, w, w', ...), rotational ESO (th'hat, w, ...)
    n = 4 + nt + nr
    A = np.zeros((n, n))
    A[:4, :4] = Ap
    it, ir = 4, 4 + nt
    # the law's output u_c as a row over the state (it depends on the observer states)
    wx = [it + 1 + j for j in range(to)]  # w_x, w_x', w_x''
    wr = ir + 1  # w_th
    u = np.zeros(n)
    # v1 = -(K11 x + K12 x' + K13 (g th + w_x) + K14 (g th' + w_x'))
    v1 = np.zeros(n)
    v1[0], v1[1], v1[2], v1[3] = -K[0], -K[1], -K[2] * g, -K[3] * g
    v1[wx[0]] += -K[2]
    if to >= 2:
        v1[wx[1]] += -K[3]
    th_c = v1.copy()
    if to >= 3:
        th_c[wx[2]] -= 1.0
    th_c /= g
    u[:] = th_c / k
    u[wr] -= 1.0 / k
    # translational ESO on y = x' with b = g theta
    A[it, 2] += g
    for j in range(nt):
        row = it + j
        if j + 1 < nt:
            A[row, row + 1] += 1.0
        A[row, 1] += Lt[j]
        A[row, it] -= Lt[j]
    # rotational ESO on y = theta' with b = k u_c (the law's own command)
    A[ir, :] += k * u
    for j in range(nr):
        row = ir + j
        if j + 1 < nr:
            A[row, row + 1] += 1.0
        A[row, 3] += Lr[j]
        A[row, ir] -= Lr[j]
    # the plant is driven by the loop's input (broken at u2), not by u_c
    B = np.zeros((n, 1))
    B[:4] = Bp
    return A, B, u.reshape(1, n), np.zeros((1, 1))


def vertical_loop(vehicle, gains, observer=None):
    M = vehicle["mass"]
    K31, K32 = gains
    Ap = np.array([[0.0, 1.0], [0.0, 0.0]])
    Bp = np.array([[0.0], [1.0 / M]])
    if observer is None:
        return Ap, Bp, np.array([[-M * K31, -M * K32]]), np.zeros((1, 1))
    to, tb = observer[0], observer[1]
    Lt = eso_gains(to, tb)
    nt = to + 1
    n = 2 + nt
    A = np.zeros((n, n))
    A[:2, :2] = Ap
    u = np.zeros(n)
    u[0], u[1] = -M * K31, -M * K32
    u[3] = -M  # w_z
    A[2, :] += u / M  # zhat' driven by b = u_c / M (- g, a constant)
    for j in range(nt):
        row = 2 + j
        if j + 1 < nt:
            A[row, row + 1] += 1.0
        A[row, 1] += Lt[j]
        A[row, 2] -= Lt[j]
    B = np.zeros((n, 1))
    B[:2] = Bp
    return A, B, u.reshape(1, n), np.zeros((1, 1))


def loop_margins(A, B, C, D):
    w = np.logspace(-2, 4, 6000)
    # L = -C(s) P(s): the controller's output for the loop's input, with the sign that makes a
    # stabilizing negative feedback have L = +(...)
    L = -frequency_response(A, B, C, D, w)
    return margins(L, w)


DEFAULT_VEHICLE = {"mass": 0.5, "inertia": [0.002, 0.002, 0.004], "arm_length": 0.2,
                   "gravity": 9.81}


def scenario_settings(path):
    data = yaml.safe_load(pathlib.Path(path).read_text())
    vehicle = dict(DEFAULT_VEHICLE)
    vehicle.update(data.get("vehicle", {}) or {})
    track = data.get("track", {}) or {}
    gains = track.get("gains", {}) or {}
    gx = gains.get("x", [625, 500, 150, 20])
    gz = gains.get("z", [25, 10])
    obs = track.get("observer", {}) or {}
    tr = obs.get("translational", {}) or {}
    ro = obs.get("rotational", {}) or {}
    observer = (tr.get("order", 3), tr.get("bandwidth", 30.0), ro.get("order", 2),
                ro.get("bandwidth", 60.0))
    return vehicle, gx, gz, observer, track.get("controllers", [])


def rows_for(name, vehicle, gx, gz, observer, laws):
    rows = []
    for law in laws:
        obs = observer if law.endswith("_dob") else None
        if law in ("rfb", "rff"):
            continue  # the Lyapunov term is not linear (its saturation); simulation only
        h = loop_margins(*horizontal_loop(vehicle, gx, obs))
        v = loop_margins(*vertical_loop(vehicle, gz, obs))
        rows.append({"scenario": name, "law": law, "horizontal": h, "vertical": v})
    return rows


def fmt(x, unit=""):
    if x is None or (isinstance(x, float) and (math.isinf(x) or math.isnan(x))):
        return "inf" if isinstance(x, float) and math.isinf(x) else "-"
    return f"{x:.3g}{unit}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", action="append", default=[])
    ap.add_argument("--json")
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[1]
    scenarios = args.scenario or [str(root / "scenarios" / f) for f in
                                  ("paper-sim1.yaml", "paper-sim2-min-effort.yaml")]
    rows = []
    for s in scenarios:
        vehicle, gx, gz, observer, laws = scenario_settings(s)
        rows += rows_for(pathlib.Path(s).stem, vehicle, gx, gz, observer,
                         [l for l in laws if l not in ("rfb", "rff")] or ["fb", "fb_dob"])
    print("| scenario | law | loop | gain margin up / down [dB] | phase margin [deg] |"
          " crossover [rad/s] | delay margin [ms] |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        for loop in ("horizontal", "vertical"):
            up, down, pm, wc, dm = r[loop]
            print(f"| {r['scenario']} | {r['law']} | {loop} | {fmt(up)} / {fmt(down)} | "
                  f"{fmt(pm)} | {fmt(wc)} | {fmt(1e3 * dm)} |")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
