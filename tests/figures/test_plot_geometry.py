#!/usr/bin/env python3
"""Unit tests of the geometry and interpolation in scripts/plot_figures.py, against analytic
values: the obstacles are drawn as the constraints (19)-(20) see them, the collocation points are
those of eq. (35), and the reference between plan samples is fourth-order accurate.

Run: python3 tests/figures/test_plot_geometry.py (CTest: figures_geometry)."""

import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import plot_figures as pf  # noqa: E402

CYLINDER_108 = {"name": "cylinder 1 (108)", "center": [2, 3, 5], "semi_axes": [0.9, 0.9, 5],
                "exponents": [2, 2, 10]}
BLOCK_105 = {"name": "block 1 (105)", "center": [2, 7, 5], "semi_axes": [2, 1, 5],
             "exponents": [10, 10, 10]}


class CrossSection(unittest.TestCase):
    def radius(self, ob, value, kind, z):
        x, y = pf.cross_section(ob, value, kind, z)
        return np.hypot(x - ob["center"][0], y - ob["center"][1])

    def test_paper_cylinder_at_z0_has_radius_0285(self):
        # ((x-2)/0.9)^2 + ((y-3)/0.9)^2 + 1 - 1 >= 0.1 at z = 0: a circle of radius 0.9 sqrt(0.1)
        r = self.radius(CYLINDER_108, 0.1, "level_set", 0.0)
        self.assertLess(np.max(np.abs(r - 0.9 * math.sqrt(0.1))), 1e-12)
        self.assertAlmostEqual(0.9 * math.sqrt(0.1), 0.2846, places=4)

    def test_paper_cylinder_full_size_at_its_centre_height(self):
        self.assertLess(np.max(np.abs(self.radius(CYLINDER_108, 0.0, "level_set", 5.0) - 0.9)),
                        1e-12)
        # a distance margin inflates the semi-axes: radius 0.9 + 0.3
        self.assertLess(np.max(np.abs(self.radius(CYLINDER_108, 0.3, "distance", 5.0) - 1.2)),
                        1e-12)

    def test_paper_block_at_z0_shrinks_by_a_tenth_root(self):
        x, y = pf.cross_section(BLOCK_105, 0.1, "level_set", 0.0)
        self.assertAlmostEqual(np.max(x) - 2.0, 2.0 * 0.1 ** 0.1, places=9)  # 1.589 m, not 2 m
        self.assertAlmostEqual(2.0 - np.min(x), 2.0 * 0.1 ** 0.1, places=9)
        self.assertAlmostEqual(np.max(y) - 7.0, 1.0 * 0.1 ** 0.1, places=9)

    def test_nominal_obstacle_is_empty_at_z0_and_above_the_top(self):
        # at z = 0 the z-term of (105)-(110) is exactly 1: the surface L = 0 does not reach z = 0
        self.assertIsNone(pf.cross_section(CYLINDER_108, 0.0, "level_set", 0.0))
        self.assertIsNone(pf.cross_section(BLOCK_105, 0.1, "level_set", 10.5))

    def test_points_lie_on_the_constraint_surface(self):
        rng = np.random.default_rng(7)
        for _ in range(200):
            ob = {"center": list(rng.uniform(-5, 5, 3)), "semi_axes": list(rng.uniform(0.2, 3, 3)),
                  "exponents": list(rng.choice([2, 3, 4, 6, 10, 20], 3))}
            kind = "level_set" if rng.random() < 0.5 else "distance"
            value = float(rng.uniform(0, 0.5))
            z = ob["center"][2] + rng.uniform(-0.95, 0.95) * ob["semi_axes"][2]
            cut = pf.cross_section(ob, value, kind, z, n=501)
            if cut is None:
                continue
            x, y = cut
            h = pf.constraint_value(ob, value, kind, x, y, np.full_like(x, z))
            self.assertLess(np.max(np.abs(h)), 1e-9)


class Interpolation(unittest.TestCase):
    def test_hermite_is_exact_for_cubics(self):
        ts = np.linspace(0.0, 2.0, 9)
        f = lambda t: 0.3 * t ** 3 - t ** 2 + 2 * t - 1  # noqa: E731
        df = lambda t: 0.9 * t ** 2 - 2 * t + 2  # noqa: E731
        tq = np.linspace(0.0, 2.0, 101)
        self.assertLess(np.max(np.abs(pf.hermite(ts, f(ts), df(ts), tq) - f(tq))), 1e-13)

    def test_hermite_holds_outside(self):
        ts = np.array([0.0, 1.0])
        y = np.array([1.0, 3.0])
        out = pf.hermite(ts, y, np.zeros(2), np.array([-1.0, 2.0]))
        self.assertEqual(list(out), [1.0, 3.0])


class CollocationPoints(unittest.TestCase):
    class FakeRun:
        def __init__(self, n, nodes, t0=1.0, tf=3.0):
            self.plan_summary = {"collocation": {"points": n, "nodes": nodes}}
            self.plan = {"t": np.array([t0, tf])}

    def test_chebyshev_gauss_lobatto_points(self):
        # eq. (35): tau_k = cos(pi k / N), here 5 points in increasing order, mapped by (34)
        t = pf.initial_collocation_times(self.FakeRun(5, "chebyshev_gauss_lobatto"))
        tau = np.array([-1.0, -math.sqrt(0.5), 0.0, math.sqrt(0.5), 1.0])
        self.assertLess(np.max(np.abs(t - (2.0 + tau))), 1e-15)

    def test_uniform_points(self):
        t = pf.initial_collocation_times(self.FakeRun(3, "uniform", 0.0, 5.0))
        self.assertLess(np.max(np.abs(t - np.array([0.0, 2.5, 5.0]))), 1e-15)


if __name__ == "__main__":
    unittest.main(verbosity=2)
