// The robust term on its own: TimeJet arithmetic against finite differences, v_r's derivatives
// along the error model against central differences of v_r(e(t), t) on the model's own
// trajectory, and the properties the Lyapunov argument uses (|v_r| <= sigma, the boundary layer,
// sigma_3 = beta, the per-axis z term depending on z only).
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "flatquad/control/feedback_law.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/robust_term.hpp"
#include "flatquad/control/time_jet.hpp"

namespace {

using namespace flatquad;

TEST(TimeJet, LeibnizQuotientAndSqrtMatchFiniteDifferences) {
  // a(t) = 2 + sin t, b(t) = 3 + t^2 at t = 0.7
  auto a = [](double t) { return 2.0 + std::sin(t); };
  auto b = [](double t) { return 3.0 + t * t; };
  auto jet = [](double v, double d1, double d2) {
    TimeJet<2> j;
    j[0] = v;
    j[1] = d1;
    j[2] = d2;
    return j;
  };
  const double t = 0.7;
  const TimeJet<2> A = jet(a(t), std::cos(t), -std::sin(t));
  const TimeJet<2> B = jet(b(t), 2 * t, 2.0);
  auto check = [&](const TimeJet<2>& J, auto f) {
    const double h = 1e-4;
    EXPECT_NEAR(J[0], f(t), 1e-14);
    EXPECT_NEAR(J[1], (f(t + h) - f(t - h)) / (2 * h), 1e-7);
    EXPECT_NEAR(J[2], (f(t + h) - 2 * f(t) + f(t - h)) / (h * h), 1e-5);
  };
  check(A * B, [&](double s) { return a(s) * b(s); });
  check(A / B, [&](double s) { return a(s) / b(s); });
  check(sqrt(A * B), [&](double s) { return std::sqrt(a(s) * b(s)); });
  check(abs(A - B), [&](double s) { return std::abs(a(s) - b(s)); });
  check(2.0 * A - B + 1.0, [&](double s) { return 2 * a(s) - b(s) + 1.0; });
}

struct Case {
  RobustForm form;
  RobustSaturation saturation;
};

/// e(t) along the model e' = H e + J v_r(e, t) from e(t0) by RK4 with a small step, and
/// f(t) = (F1d'''', F2d'''', F3d'') of an analytic reference.
struct ModelTrajectory {
  const RobustTerm& term;
  Eigen::Vector3d f(double t) const {
    return {std::sin(1.3 * t) * 4.0, std::cos(0.7 * t) * 3.0, 0.5 * std::sin(2.0 * t)};
  }
  Eigen::Vector3d f_dot(double t) const {
    return {1.3 * 4.0 * std::cos(1.3 * t), -0.7 * 3.0 * std::sin(0.7 * t), std::cos(2.0 * t)};
  }
  Eigen::Vector3d f_ddot(double t) const {
    return {-1.69 * 4.0 * std::sin(1.3 * t), -0.49 * 3.0 * std::cos(0.7 * t),
            -2.0 * std::sin(2.0 * t)};
  }
  TrackingError rate(double t, const TrackingError& e) const {
    const RobustTermValue r = term.along_error_model(e, f(t), f_dot(t), f_ddot(t), 0);
    return error_matrix(term.gains()) * e + robust_input_matrix() * r.v_r;
  }
  TrackingError advance(double t, TrackingError e, double dt, int steps) const {
    const double h = dt / steps;
    for (int i = 0; i < steps; ++i) {
      const TrackingError k1 = rate(t, e);
      const TrackingError k2 = rate(t + h / 2, e + h / 2 * k1);
      const TrackingError k3 = rate(t + h / 2, e + h / 2 * k2);
      const TrackingError k4 = rate(t + h, e + h * k3);
      e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
    return e;
  }
};

TEST(RobustTerm, DerivativesAlongTheErrorModelMatchCentralDifferences) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const Case cases[] = {{RobustForm::kPerAxis, RobustSaturation::kSmooth},
                        {RobustForm::kVector, RobustSaturation::kSmooth},
                        {RobustForm::kPerAxis, RobustSaturation::kBoundaryLayer},
                        {RobustForm::kVector, RobustSaturation::kBoundaryLayer}};
  for (const Case& c : cases) {
    RobustOptions o;
    o.form = c.form;
    o.saturation = c.saturation;
    o.beta = 1.5;
    o.epsilon = c.saturation == RobustSaturation::kSmooth ? 0.05 : 2.0;  // stay in one branch
    const RobustTerm term(FeedbackGains{}, o);
    const ModelTrajectory model{term};
    int checked = 0;
    for (int trial = 0; trial < 30; ++trial) {
      TrackingError e;
      for (int i = 0; i < 10; ++i) e[i] = 0.05 * n(rng);
      const double t = 1.0 + trial * 0.1;
      const RobustTermValue r =
          term.along_error_model(e, model.f(t), model.f_dot(t), model.f_ddot(t), 2);
      const double h = 1e-4;  // v_r varies fast near xi = 0 when epsilon is small
      const TrackingError ep = model.advance(t, e, h, 10), em = model.advance(t, e, -h, 10);
      const Eigen::Vector3d vp =
          term.along_error_model(ep, model.f(t + h), model.f_dot(t + h), model.f_ddot(t + h), 0)
              .v_r;
      const Eigen::Vector3d vm =
          term.along_error_model(em, model.f(t - h), model.f_dot(t - h), model.f_ddot(t - h), 0)
              .v_r;
      const Eigen::Vector3d d1 = (vp - vm) / (2 * h);
      const Eigen::Vector3d d2 = (vp - 2 * r.v_r + vm) / (h * h);
      const double s1 = 1.0 + r.v_r_dot.cwiseAbs().maxCoeff();
      const double s2 = 1.0 + r.v_r_ddot.cwiseAbs().maxCoeff();
      EXPECT_LT((d1 - r.v_r_dot).cwiseAbs().maxCoeff(), 5e-5 * s1) << trial;
      EXPECT_LT((d2 - r.v_r_ddot).cwiseAbs().maxCoeff(), 1e-3 * s2) << trial;
      ++checked;
    }
    EXPECT_EQ(checked, 30);
  }
}

TEST(RobustTerm, MagnitudeBoundBoundaryLayerAndAxisStructure) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (RobustForm form : {RobustForm::kPerAxis, RobustForm::kVector}) {
    RobustOptions o;
    o.form = form;
    o.alpha = 0.4;
    o.beta = 2.0;
    o.epsilon = 0.1;
    const RobustTerm term(FeedbackGains{}, o);
    for (int trial = 0; trial < 500; ++trial) {
      TrackingError e;
      const double scale = std::pow(10.0, -3.0 + 3.0 * (trial % 4) / 3.0);
      for (int i = 0; i < 10; ++i) e[i] = scale * n(rng);
      const Eigen::Vector3d f(n(rng), n(rng), n(rng));
      const RobustTermValue r =
          term.along_error_model(e, f, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0);
      // xi = J^T P e, v = f - K e
      const Eigen::Matrix<double, 10, 3> J = robust_input_matrix();
      const Eigen::Vector3d xi = J.transpose() * term.P() * e;
      EXPECT_LT((r.xi - xi).cwiseAbs().maxCoeff(), 1e-14 * (1 + xi.cwiseAbs().maxCoeff()));
      const FeedbackGains K;
      const Eigen::Vector3d v(
          f[0] - (K.x[0] * e[0] + K.x[1] * e[1] + K.x[2] * e[2] + K.x[3] * e[3]),
          f[1] - (K.y[0] * e[4] + K.y[1] * e[5] + K.y[2] * e[6] + K.y[3] * e[7]),
          f[2] - (K.z[0] * e[8] + K.z[1] * e[9]));
      EXPECT_LT((r.v - v).cwiseAbs().maxCoeff(), 1e-12 * (1 + v.cwiseAbs().maxCoeff()));
      if (form == RobustForm::kPerAxis) {
        for (int i = 0; i < 3; ++i) {
          const double sigma = i < 2 ? (o.alpha * std::abs(v[i]) + o.beta) / (1 - o.alpha) : o.beta;
          EXPECT_LE(std::abs(r.v_r[i]), sigma * (1 + 1e-14));
          const double expected = std::abs(xi[i]) >= o.epsilon ? -sigma * (xi[i] > 0 ? 1 : -1)
                                                               : -sigma * xi[i] / o.epsilon;
          EXPECT_NEAR(r.v_r[i], expected, 1e-12 * sigma);
        }
      } else {
        const double sigma = (o.alpha * v.norm() + o.beta) / (1 - o.alpha);
        EXPECT_LE(r.v_r.norm(), sigma * (1 + 1e-14));
        const Eigen::Vector3d expected = -sigma * xi / std::max(xi.norm(), o.epsilon);
        EXPECT_LT((r.v_r - expected).cwiseAbs().maxCoeff(), 1e-12 * sigma);
      }
    }
  }
  // per-axis: v_r3 and its derivatives depend on the z errors only
  RobustOptions o;
  o.saturation = RobustSaturation::kSmooth;
  const RobustTerm term(FeedbackGains{}, o);
  TrackingError e = TrackingError::Zero();
  e[8] = 0.02;
  e[9] = -0.03;
  const Eigen::Vector3d f(1.0, -2.0, 0.3), fd(0.5, 0.1, -0.2), fdd(0.2, 0.3, 0.4);
  const RobustTermValue a = term.along_error_model(e, f, fd, fdd, 2);
  e.head<8>().setConstant(0.7);
  const RobustTermValue b = term.along_error_model(e, 3 * f, -fd, fdd, 2);
  EXPECT_DOUBLE_EQ(a.v_r[2], b.v_r[2]);
  EXPECT_NEAR(a.v_r_dot[2], b.v_r_dot[2], 1e-12);
  EXPECT_NEAR(a.v_r_ddot[2], b.v_r_ddot[2], 1e-12);
  EXPECT_NE(a.v_r_ddot[2], 0.0);
}

}  // namespace
