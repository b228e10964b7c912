#!/usr/bin/env python3
"""The paper's Simulation 1 as printed (one solve, no dense check): the whole flatquad-plan
process against CasADi + Ipopt's solve alone of the same formulation, in one run.

The formulation is flatquad's flat NLP for scenarios/paper-sim1.yaml (docs/planner.md): one
B-spline interval of order 12 (the Bernstein basis of degree 11 on [0, T], T = 5 s), 3 x 12
control points bounded by the position box (100)-(102), the boundary conditions (B1)-(B6) at rest
and level (position, velocity, x'' = y'' = 0, x''' = y''' = 0 at both ends) eliminated as flatquad
does (16 free control points, the eliminated ones unbounded; --keep-boundary-rows keeps all 36
and the conditions as 20 equality rows instead), the six obstacle rows (105)-(110) with the
level-set margin R = 0.1 and the lift row g + z'' >= 0.5 at the 25 Chebyshev-Gauss-Lobatto points,
and the minimum-jerk cost (21), the integral of |F'''|^2 over [0, T] (exact Gauss-Legendre). Both
start from the straight line with the rest-to-rest minimum-jerk profile. Ipopt's options are
flatquad's (tol 1e-8, adaptive mu with the quality function, exact Hessian); CasADi's Ipopt
(3.14, MUMPS) has its timing statistics off by default, Debian's 3.11.9 cannot turn them off.

flatquad-plan runs on a copy of scenarios/paper-sim1.yaml with `verify: {refine: false,
on_violation: warn}` (the paper's literal problem: one solve; the plan is flagged unverified),
writing its CSV and summary as a user would run it. Times are wall-clock medians over --runs.

CasADi is not a dependency of flatquad: install it into a virtual environment outside the
repository and run this script with that environment's python:

    VENV=$HOME/casadi-venv   # any directory outside the repository
    python3 -m venv "$VENV" && "$VENV"/bin/pip install casadi
    "$VENV"/bin/python bench/casadi_sim1.py --plan build/release/src/cli/flatquad-plan

Pass extra `--scenario-key` lines to change the scenario flatquad-plan runs, e.g.
`--guess obstacle_free` for `plan.initial_guess.kind: obstacle_free`.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import casadi as ca
except ImportError:
    sys.exit("casadi_sim1: CasADi is not installed in this Python (see the header of this file)")

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

T = 5.0
DEG = 11  # order 12
G = 9.81
START, GOAL = np.array([0.0, 0.0, 0.0]), np.array([5.0, 11.0, 0.0])
BOX_MIN, BOX_MAX = np.array([0.0, 0.0, 0.0]), np.array([10.0, 15.0, 10.0])
R = 0.1
MIN_LIFT = 0.5
OBSTACLES = [  # center, semi-axes, exponents: (105)-(110)
    ([2, 7, 5], [2, 1, 5], [10, 10, 10]),
    ([8, 7, 5], [2, 1, 5], [10, 10, 10]),
    ([7, 3, 5], [2, 1, 5], [10, 10, 10]),
    ([2, 3, 5], [0.9, 0.9, 5], [2, 2, 10]),
    ([5, 9, 5], [0.9, 0.9, 5], [2, 2, 10]),
    ([3, 10, 5], [0.9, 0.9, 5], [2, 2, 10]),
]
POINTS = 25


def bernstein(u, k):
    """Row of the k-th u-derivative of the degree-DEG Bernstein basis at u in [0, 1]."""
    n = DEG
    # derivative of B_{i,n}: n!/(n-k)! sum_j (-1)^(k-j) C(k,j) B_{i-j,n-k}
    row = np.zeros(n + 1)
    m = n - k
    if m < 0:
        return row
    lower = np.array([math.comb(m, i) * u**i * (1 - u) ** (m - i) for i in range(m + 1)])
    factor = math.factorial(n) / math.factorial(m)
    for j in range(k + 1):
        coef = factor * (-1) ** (k - j) * math.comb(k, j)
        for i in range(m + 1):
            row[i + j] += coef * lower[i]
    return row


def jet_rows(t, k):
    """Row giving d^k F / dt^k at time t from the control points of one axis."""
    return bernstein(t / T, k) / T**k


def boundary_rows():
    """(axis, t, derivative order, value) of every boundary condition, at rest and level."""
    rows = []
    for t, p in ((0.0, START), (T, GOAL)):
        for a in range(3):
            rows += [(a, t, 0, p[a]), (a, t, 1, 0.0)]
        for a in range(2):
            rows += [(a, t, 2, 0.0), (a, t, 3, 0.0)]
    return rows


def build(keep_boundary_rows):
    nc = DEG + 1
    if keep_boundary_rows:
        x = ca.SX.sym("x", 3 * nc)
        ax = [x[a * nc : (a + 1) * nc] for a in range(3)]
        free = [list(range(nc)) for _ in range(3)]
    else:
        # flatquad's elimination (planning/flat/detail/control_point_map.hpp): each condition at
        # an end solved for the control point its derivative order reaches first from that end
        # (x, y: the first and last 4; z: the first and last 2), the others free
        rows = boundary_rows()
        eliminated = [set() for _ in range(3)]
        for a, t, k, _ in rows:
            eliminated[a].add(k if t == 0.0 else nc - 1 - k)
        free = [[i for i in range(nc) if i not in eliminated[a]] for a in range(3)]
        x = ca.SX.sym("x", sum(len(f) for f in free))
        ax, at = [], 0
        for a in range(3):
            axis_rows = [(t, k, v) for b, t, k, v in rows if b == a]
            elim = sorted(eliminated[a])
            C = np.array([jet_rows(t, k) for t, k, _ in axis_rows])
            d = np.array([v for _, _, v in axis_rows])
            y = x[at : at + len(free[a])]
            at += len(free[a])
            # C_e alpha_e + C_f alpha_f = d
            Ce_inv = np.linalg.inv(C[:, elim])
            alpha_e = ca.mtimes(ca.DM(Ce_inv), ca.DM(d) - ca.mtimes(ca.DM(C[:, free[a]]), y))
            parts = [None] * nc
            for j, i in enumerate(elim):
                parts[i] = alpha_e[j]
            for j, i in enumerate(free[a]):
                parts[i] = y[j]
            ax.append(ca.vertcat(*parts))

    def value(a, t, k):
        return ca.dot(ca.DM(jet_rows(t, k)), ax[a])

    # cost: int_0^T |F'''|^2 dt, exact (degree 16) with 9 Gauss-Legendre points
    nodes, weights = np.polynomial.legendre.leggauss(9)
    J = 0
    for s, w in zip(nodes, weights):
        t = 0.5 * T * (s + 1)
        for a in range(3):
            J += 0.5 * T * w * value(a, t, 3) ** 2
    g, lbg, ubg = [], [], []
    if keep_boundary_rows:  # (B1)-(B6) as equality rows
        for a, t, k, v in boundary_rows():
            g.append(value(a, t, k))
            lbg.append(v)
            ubg.append(v)
    # rows at the CGL points
    for k in range(POINTS):
        tau = -math.cos(math.pi * k / (POINTS - 1))
        t = 0.5 * T * (tau + 1)
        p = [value(a, t, 0) for a in range(3)]
        for c, s, e in OBSTACLES:
            h = sum(((p[a] - c[a]) / s[a]) ** e[a] for a in range(3)) - (1.0 + R)
            g.append(h)
            lbg.append(0.0)
            ubg.append(ca.inf)
        g.append(G + value(2, t, 2))
        lbg.append(MIN_LIFT)
        ubg.append(ca.inf)
    nlp = {"x": x, "f": J, "g": ca.vertcat(*g)}
    opts = {
        "ipopt.tol": 1e-8,
        "ipopt.max_iter": 500,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.mu_strategy": "adaptive",
        "ipopt.mu_oracle": "quality-function",
        "ipopt.hessian_approximation": "exact",
        "print_time": False,
    }
    solver = ca.nlpsol("sim1", "ipopt", nlp, opts)
    # the straight line with the minimum-jerk profile: a quintic, exact in degree 11
    us = np.linspace(0.0, 1.0, 4 * (DEG + 1))
    B = np.array([bernstein(u, 0) for u in us])
    prof = 10 * us**3 - 15 * us**4 + 6 * us**5
    x0, lbx, ubx = [], [], []
    for a in range(3):
        # least squares subject to the boundary conditions exactly, as flatquad fits its guess
        target = START[a] + prof * (GOAL[a] - START[a])
        axis_rows = [(t, k, v) for b, t, k, v in boundary_rows() if b == a]
        C = np.array([jet_rows(t, k) for t, k, _ in axis_rows])
        d = np.array([v for _, _, v in axis_rows])
        K = np.block([[B.T @ B, C.T], [C, np.zeros((len(d), len(d)))]])
        alpha = np.linalg.lstsq(K, np.concatenate([B.T @ target, d]), rcond=None)[0][:nc]
        x0 += [alpha[i] for i in free[a]]
        lbx += [BOX_MIN[a]] * len(free[a])  # flatquad bounds the free control points
        ubx += [BOX_MAX[a]] * len(free[a])
    return solver, dict(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)


def literal_scenario(guess):
    text = open(os.path.join(REPO, "scenarios", "paper-sim1.yaml"), encoding="utf-8").read()
    old = "  verify: {points_per_interval: 100, refine: true, on_violation: fail}"
    if old not in text:
        sys.exit("casadi_sim1: scenarios/paper-sim1.yaml has no line '" + old.strip() + "'")
    new = "  verify: {points_per_interval: 100, refine: false, on_violation: warn}"
    if guess:
        new += "\n  initial_guess: {kind: " + guess + "}"
    return text.replace(old, new)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plan", required=True, help="the flatquad-plan executable")
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--guess", default="", help="plan.initial_guess.kind for flatquad-plan")
    ap.add_argument("--verified", action="store_true",
                    help="also time flatquad-plan on scenarios/paper-sim1.yaml as shipped")
    ap.add_argument("--keep-boundary-rows", action="store_true",
                    help="CasADi: 36 control points and (B1)-(B6) as 20 equality rows instead of "
                    "flatquad's 16 free variables")
    args = ap.parse_args()

    solver, bounds = build(args.keep_boundary_rows)
    times = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        sol = solver(**bounds)
        times.append(time.perf_counter() - t0)
    stats = solver.stats()
    casadi_ms = 1e3 * statistics.median(times)

    def time_plan(scenario_text):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "sim1.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(scenario_text)
            runs, summary = [], None
            for _ in range(args.runs):
                t0 = time.perf_counter()
                p = subprocess.run([args.plan, path, "-o", os.path.join(d, "plan.csv"), "--summary",
                                    os.path.join(d, "plan.json"), "-q"], capture_output=True)
                runs.append(time.perf_counter() - t0)
                if p.returncode != 0:
                    sys.exit("casadi_sim1: flatquad-plan failed: " + p.stderr.decode())
            with open(os.path.join(d, "plan.json"), encoding="utf-8") as f:
                summary = json.load(f)
        return 1e3 * statistics.median(runs), summary

    literal_ms, literal = time_plan(literal_scenario(args.guess))
    print(f"CasADi {ca.__version__} + Ipopt: {casadi_ms:.2f} ms median solve, "
          f"{stats['iter_count']} iterations, objective {float(sol['f']):.8g} "
          f"({stats['return_status']})")
    print(f"flatquad-plan literal (guess {args.guess or 'default'}): {literal_ms:.2f} ms median "
          f"process, {literal['solver']['total_iterations']} iterations, objective "
          f"{literal['objective']:.8g} ({literal['status']})")
    print(f"ratio CasADi solve / flatquad-plan process: {casadi_ms / literal_ms:.2f}x")
    if args.verified:
        text = open(os.path.join(REPO, "scenarios", "paper-sim1.yaml"), encoding="utf-8").read()
        if args.guess:
            text = text.replace("  verify:", "  initial_guess: {kind: " + args.guess + "}\n  verify:")
        verified_ms, verified = time_plan(text)
        print(f"flatquad-plan verified: {verified_ms:.2f} ms median process, "
              f"{verified['solver']['total_iterations']} iterations in "
              f"{verified['solver']['solves']} solves, objective {verified['objective']:.8g} "
              f"({verified['status']}); verified / literal {verified_ms / literal_ms:.2f}x")


if __name__ == "__main__":
    main()
