// FlatTrajectory::jet evaluates the B-spline basis once for the three axes (issue 6). Its result
// must equal, bit for bit, the per-axis BSpline::evaluate it replaced (the reference here, with
// the hold-outside-[t0, tf] rule applied independently), for every spline shape the planner can
// produce, inside and outside the interval, at knots, and for any derivative order.
#include <algorithm>
#include <array>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace {

using namespace flatquad;

/// A trajectory with random control points on (N, r, s) over [t0, t0 + T].
FlatTrajectory random_trajectory(std::mt19937& rng, int intervals, int order, int smoothness,
                                 double t0, double duration) {
  const KnotVector knots = KnotVector::clamped_uniform(intervals, order, smoothness);
  std::uniform_real_distribution<double> value(-10.0, 10.0);
  std::array<Eigen::VectorXd, 3> cp;
  for (Eigen::VectorXd& c : cp) {
    c.resize(knots.num_control_points());
    for (int i = 0; i < c.size(); ++i) c[i] = value(rng);
  }
  return FlatTrajectory(knots, cp, t0, t0 + duration);
}

/// The reference: each axis on its own through BSpline::evaluate at the clamped time, derivatives
/// zeroed outside [t0, tf].
std::vector<double> per_axis_jet(const FlatTrajectory& trajectory, double t, int max_derivative) {
  std::vector<double> out(static_cast<std::size_t>(3 * (max_derivative + 1)), -1.0);
  const bool outside = t < trajectory.t0() || t > trajectory.tf();
  const double tc = std::min(std::max(t, trajectory.t0()), trajectory.tf());
  std::vector<double> d(static_cast<std::size_t>(max_derivative + 1));
  for (int a = 0; a < 3; ++a) {
    trajectory.axis(a).evaluate(tc, max_derivative, d.data());
    for (int k = 0; k <= max_derivative; ++k) {
      out[static_cast<std::size_t>(3 * k + a)] =
          (outside && k > 0) ? 0.0 : d[static_cast<std::size_t>(k)];
    }
  }
  return out;
}

/// Times to test: random ones inside, every breakpoint and its neighbours, both ends, outside.
std::vector<double> test_times(std::mt19937& rng, const FlatTrajectory& trajectory) {
  const BSpline& x = trajectory.axis(0);
  std::vector<double> times;
  std::uniform_real_distribution<double> inside(x.t0(), x.tf());
  for (int i = 0; i < 40; ++i) times.push_back(inside(rng));
  for (double tau : x.knots().breakpoints()) {
    const double t = x.to_time(tau);
    times.push_back(t);
    times.push_back(std::nextafter(t, -1e300));
    times.push_back(std::nextafter(t, 1e300));
  }
  const double T = x.duration();
  for (double t : {x.t0() - 0.5 * T, x.t0() - 1e-9, x.tf() + 1e-9, x.tf() + 2.0 * T}) {
    times.push_back(t);
  }
  return times;
}

TEST(FlatTrajectoryJet, EqualsPerAxisBSplineEvaluationBitForBit) {
  std::mt19937 rng(7);
  int cases = 0;
  for (int order = 2; order <= kMaxSplineOrder; ++order) {
    for (int intervals : {1, 2, 5}) {
      for (int smoothness : {0, order / 2, order - 1}) {
        const FlatTrajectory trajectory =
            random_trajectory(rng, intervals, order, smoothness, -1.5, 3.7);
        for (double t : test_times(rng, trajectory)) {
          for (int max_derivative : {0, 1, 4, 6, order - 1, order + 1}) {
            const std::vector<double> expected = per_axis_jet(trajectory, t, max_derivative);
            std::vector<double> actual(expected.size(), -2.0);
            trajectory.jet(t, max_derivative, actual.data(), 3);
            ASSERT_EQ(actual, expected)
                << "r = " << order << ", N = " << intervals << ", s = " << smoothness
                << ", t = " << t << ", k <= " << max_derivative;
            ++cases;
          }
        }
      }
    }
  }
  EXPECT_GT(cases, 10000);
}

TEST(FlatTrajectoryJet, FixedSizeJetsAndLeadingDimension) {
  std::mt19937 rng(11);
  const FlatTrajectory trajectory = random_trajectory(rng, 1, 12, 11, 0.0, 5.0);  // Sim 1 shape
  for (double t : test_times(rng, trajectory)) {
    const std::vector<double> e4 = per_axis_jet(trajectory, t, 4);
    const std::vector<double> e6 = per_axis_jet(trajectory, t, 6);
    const FlatJetN<4> j4 = trajectory.jet<4>(t);
    const FlatJetN<6> j6 = trajectory.jet<6>(t);
    for (int k = 0; k <= 6; ++k) {
      for (int a = 0; a < 3; ++a) {
        const std::size_t i = static_cast<std::size_t>(3 * k + a);
        if (k <= 4) {
          ASSERT_EQ(j4(a, k), e4[i]) << t;
        }
        ASSERT_EQ(j6(a, k), e6[i]) << t;
      }
    }
    // the tracker's jet: derivatives above the requested order are zero
    const ReferenceJet r4 = flat_trajectory_jet(trajectory, t, 4);
    ASSERT_EQ(r4.leftCols<5>(), j4) << t;
    ASSERT_TRUE(r4.rightCols<2>().isZero()) << t;
    ASSERT_EQ(flat_trajectory_jet(trajectory, t, 6), j6) << t;
    // a leading dimension above 3 leaves the padding rows untouched
    std::array<double, 5 * 7> padded;
    padded.fill(42.0);
    trajectory.jet(t, 6, padded.data(), 5);
    for (int k = 0; k <= 6; ++k) {
      for (int a = 0; a < 5; ++a) {
        const double v = padded[static_cast<std::size_t>(5 * k + a)];
        if (a < 3) {
          ASSERT_EQ(v, j6(a, k));
        } else {
          ASSERT_EQ(v, 42.0);
        }
      }
    }
  }
}

}  // namespace
