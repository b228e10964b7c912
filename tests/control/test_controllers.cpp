// The four controllers on the nominal plant: exact tracking from zero error, FB's exact
// linearization against the matrix exponential of its error dynamics, the robust loops against
// the robust linear error model e' = H e + J v_r, the corrected inversion against ERRATA's
// explicit formulas, domain guards, and allocation-free noexcept steps.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "allocation_counter.hpp"
#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/flatness/brunovsky_map.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialReference;
using flatquad::testing::random_reference;
using state_index::kPhi;
using state_index::kTheta;
using state_index::kVz;
using state_index::kZ;

std::string sci(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", x);
  return buffer;
}

ControllerOptions options_for(RobustForm form = RobustForm::kPerAxis,
                              RobustSaturation saturation = RobustSaturation::kBoundaryLayer) {
  ControllerOptions o;
  o.robust.form = form;
  o.robust.saturation = saturation;
  return o;
}

SimulationOptions tight(double output_rate = 100.0) {
  SimulationOptions s;
  s.integrator.relative_tolerance = 1e-10;
  s.integrator.absolute_tolerance = 1e-12;
  s.output_rate = output_rate;
  return s;
}

struct Variant {
  const char* name;
  ControllerKind kind;
  ControllerOptions options;
};

std::vector<Variant> all_variants() {
  std::vector<Variant> v;
  v.push_back({"fb", ControllerKind::kFeedback, {}});
  v.push_back({"ff", ControllerKind::kFeedforward, {}});
  ControllerOptions thrust;
  thrust.feedforward_reconstruction = FeedforwardReconstruction::kAppliedThrust;
  v.push_back({"ff/applied-thrust", ControllerKind::kFeedforward, thrust});
  v.push_back({"rfb", ControllerKind::kRobustFeedback, {}});
  v.push_back({"rff", ControllerKind::kRobustFeedforward, {}});
  v.push_back({"rfb/vector", ControllerKind::kRobustFeedback, options_for(RobustForm::kVector)});
  v.push_back({"rff/vector/smooth", ControllerKind::kRobustFeedforward,
               options_for(RobustForm::kVector, RobustSaturation::kSmooth)});
  ControllerOptions zero = options_for(RobustForm::kPerAxis, RobustSaturation::kSmooth);
  zero.robust.derivatives = RobustDerivatives::kZero;
  v.push_back({"rfb/smooth/zero-derivatives", ControllerKind::kRobustFeedback, zero});
  return v;
}

TEST(Controllers, AllFourTrackFromZeroErrorToIntegratorTolerance) {
  const VehicleParameters vehicle;
  for (const Variant& variant : all_variants()) {
    for (unsigned seed : {1u, 2u}) {
      const TrajectoryTracker<PolynomialReference> tracker(
          random_reference(seed), FlatnessController(variant.kind, vehicle, variant.options));
      const SimulationResult r = simulate_closed_loop(tracker, PlantOptions{}, tight());
      ASSERT_TRUE(r.ok()) << variant.name << ": " << r.message;
      EXPECT_LT(r.metrics.max_error_3d, 1e-6) << variant.name << " seed " << seed;
      EXPECT_NEAR(r.end_time, 5.0, 1e-12);
    }
    // and on a planner-shaped B-spline reference (FlatTrajectory, the tracker's default)
    const TrajectoryTracker<> tracker(flatquad::testing::curved_trajectory(5.0),
                                      FlatnessController(variant.kind, vehicle, variant.options));
    const SimulationResult r = simulate_closed_loop(tracker, PlantOptions{}, tight());
    ASSERT_TRUE(r.ok()) << variant.name << ": " << r.message;
    EXPECT_LT(r.metrics.max_error_3d, 1e-6) << variant.name << " (FlatTrajectory)";
  }
}

/// e(0) of FB from an initial state, computed here from the definitions: measured e, e', and
/// e'', e''' through the quasi-static map with v3, v3' of (V3), (V5).
TrackingError fb_initial_error(const FeedbackGains& K, const State& X, const FlatJet& Fd,
                               double g) {
  const double e3 = X[kZ] - Fd(2, 0), e3d = X[kVz] - Fd(2, 1);
  const double v3 = Fd(2, 2) - K.z[1] * e3d - K.z[0] * e3;
  const double e3dd = v3 - Fd(2, 2);
  const double v3d = Fd(2, 3) - K.z[1] * e3dd - K.z[0] * e3d;
  const QuasiStaticDerivatives q = quasi_static_derivatives(X, v3, v3d, g);
  TrackingError e;
  e << X[0] - Fd(0, 0), X[1] - Fd(0, 1), q.x2 - Fd(0, 2), q.x3 - Fd(0, 3), X[2] - Fd(1, 0),
      X[3] - Fd(1, 1), q.y2 - Fd(1, 2), q.y3 - Fd(1, 3), e3, e3d;
  return e;
}

TEST(Controllers, FeedbackErrorFollowsTheMatrixExponentialOfItsLinearDynamics) {
  const VehicleParameters vehicle;
  for (const FeedbackGains& gains : {FeedbackGains{}, [] {
                                       FeedbackGains g;  // Simulation 2's larger gains
                                       g.x = g.y = {1e4, 4e3, 500.0, 40.0};
                                       g.z = {100.0, 20.0};
                                       return g;
                                     }()}) {
    ControllerOptions o;
    o.gains = gains;
    const PolynomialReference ref = random_reference(4);
    const TrajectoryTracker<PolynomialReference> tracker(ref, FeedbackController(vehicle, o));
    PlantOptions plant;
    plant.initial_offset << 0.3, 0.2, -0.2, -0.1, 0.05, 0.05, 0.05, -0.1, -0.04, 0.2;
    const SimulationResult r = simulate_closed_loop(tracker, plant, tight(50.0));
    ASSERT_TRUE(r.ok()) << r.message;
    const State X0 = FlatnessMap(vehicle)(ref.jet<4>(0.0)).state + plant.initial_offset;
    const TrackingError e0 = fb_initial_error(gains, X0, ref.jet<4>(0.0), vehicle.gravity);
    const Eigen::Matrix<double, 10, 10> H = error_matrix(gains);
    double worst = 0.0, largest = 0.0;
    for (const TrackingSample& s : r.samples) {
      const Eigen::Matrix<double, 10, 10> Ht = H * s.t;
      const TrackingError e = Ht.exp() * e0;
      const Eigen::Vector3d expected(e[0], e[4], e[8]);
      worst = std::max(worst, (s.error - expected).cwiseAbs().maxCoeff());
      largest = std::max(largest, expected.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-5);
    RecordProperty("worst_deviation_from_expm", sci(worst));
    EXPECT_GT(largest, 0.2);  // the error is really there and decays
    EXPECT_LT(r.samples.back().error.norm(), 1e-3);
  }
}

/// The robust linear error model e' = H e + J v_r(e, t) with the smooth saturation, written
/// here independently of the library (per-axis (R1)-(R2), vector (R3), both with (R5)).
struct RobustErrorModel {
  FeedbackGains K;
  RobustOptions o;
  Eigen::Matrix4d Px, Py;
  Eigen::Matrix2d Pz;
  PolynomialReference ref;

  Eigen::Vector3d v_r(double t, const TrackingError& e) const {
    const auto Fd = ref.jet<4>(t);
    const Eigen::Vector3d f(Fd(0, 4), Fd(1, 4), Fd(2, 2));
    const Eigen::Vector4d kx(K.x[0], K.x[1], K.x[2], K.x[3]), ky(K.y[0], K.y[1], K.y[2], K.y[3]);
    const Eigen::Vector2d kz(K.z[0], K.z[1]);
    const Eigen::Vector3d v(f[0] - kx.dot(e.segment<4>(0)), f[1] - ky.dot(e.segment<4>(4)),
                            f[2] - kz.dot(e.segment<2>(8)));
    const Eigen::Vector3d xi(Px.row(3).dot(e.segment<4>(0)), Py.row(3).dot(e.segment<4>(4)),
                             Pz.row(1).dot(e.segment<2>(8)));
    Eigen::Vector3d vr;
    if (o.form == RobustForm::kPerAxis) {
      for (int i = 0; i < 3; ++i) {
        const double sigma = i < 2 ? (o.alpha * std::abs(v[i]) + o.beta) / (1 - o.alpha) : o.beta;
        vr[i] = -sigma * xi[i] / std::sqrt(xi[i] * xi[i] + o.epsilon * o.epsilon);
      }
    } else {
      const double sigma = (o.alpha * v.norm() + o.beta) / (1 - o.alpha);
      vr = -sigma * xi / std::sqrt(xi.squaredNorm() + o.epsilon * o.epsilon);
    }
    return vr;
  }
};

template <int N>
Eigen::Matrix<double, N, N> kronecker_lyapunov_identity(const Eigen::Matrix<double, N, N>& H) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N * N, N * N);
  const Eigen::Matrix<double, N, N> A = H.transpose();
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      if (i == j) L.block(i * N, j * N, N, N) += A;
      L.block(i * N, j * N, N, N) += H(j, i) * Eigen::Matrix<double, N, N>::Identity();
    }
  }
  const Eigen::Matrix<double, N, N> Q = Eigen::Matrix<double, N, N>::Identity();
  const Eigen::VectorXd p =
      L.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), N * N));
  return Eigen::Map<const Eigen::Matrix<double, N, N>>(p.data());
}

TEST(Controllers, SmoothRobustLoopReproducesTheRobustLinearErrorModel) {
  const VehicleParameters vehicle;
  for (ControllerKind kind : {ControllerKind::kRobustFeedback}) {
    for (RobustForm form : {RobustForm::kPerAxis, RobustForm::kVector}) {
      ControllerOptions o = options_for(form, RobustSaturation::kSmooth);
      o.robust.beta = 2.0;
      o.robust.epsilon = 0.05;
      const PolynomialReference ref = random_reference(6);
      const TrajectoryTracker<PolynomialReference> tracker(ref,
                                                           FlatnessController(kind, vehicle, o));
      PlantOptions plant;
      plant.initial_offset << 0.06, -0.03, -0.05, 0.06, 0.04, -0.06, 0.02, 0.0, -0.02, 0.0;
      const SimulationResult r = simulate_closed_loop(tracker, plant, tight(50.0));
      ASSERT_TRUE(r.ok()) << (form == RobustForm::kPerAxis ? "per-axis: " : "vector: ")
                          << r.message;

      RobustErrorModel model{o.gains, o.robust, {}, {}, {}, ref};
      model.Px = kronecker_lyapunov_identity<4>(companion_matrix(o.gains.x));
      model.Py = kronecker_lyapunov_identity<4>(companion_matrix(o.gains.y));
      model.Pz = kronecker_lyapunov_identity<2>(companion_matrix(o.gains.z));
      // Initial error: e, e' measured; e'', e''' via the map with the controller's v3bar, v3bar'
      // (checked here against the map), since v_r3 depends on the loop in the vector form.
      const State X0 = FlatnessMap(vehicle)(ref.jet<4>(0.0)).state + plant.initial_offset;
      const ControlOutput c0 = tracker(0.0, X0);
      ASSERT_EQ(c0.status, ControlStatus::kOk);
      const QuasiStaticDerivatives q =
          quasi_static_derivatives(X0, c0.v_bar[2], c0.v3_bar_dot, vehicle.gravity);
      const auto F0 = ref.jet<4>(0.0);
      EXPECT_NEAR(c0.error[2], q.x2 - F0(0, 2), 1e-12);
      EXPECT_NEAR(c0.error[3], q.x3 - F0(0, 3), 1e-12);
      EXPECT_NEAR(c0.error[6], q.y2 - F0(1, 2), 1e-12);
      EXPECT_NEAR(c0.error[7], q.y3 - F0(1, 3), 1e-12);
      // and v3bar' satisfies (V5) with the model v_r3' of the independent model above:
      const Eigen::Matrix<double, 10, 10> H = error_matrix(o.gains);
      const Eigen::Matrix<double, 10, 3> J = robust_input_matrix();
      TrackingError e0 = c0.error;
      EXPECT_NEAR(c0.v_r[2], model.v_r(0.0, e0)[2], 1e-10);
      {
        const double h = 1e-6;
        const TrackingError ep = e0 + h * (H * e0 + J * model.v_r(0.0, e0));
        const TrackingError em = e0 - h * (H * e0 + J * model.v_r(0.0, e0));
        // d/dt along the model includes the explicit time dependence through F_d.
        const double vr3_dot = (model.v_r(h, ep)[2] - model.v_r(-h, em)[2]) / (2 * h);
        const double expected_v3bar_dot =
            F0(2, 3) - o.gains.z[1] * (c0.v_bar[2] - F0(2, 2)) - o.gains.z[0] * e0[9] + vr3_dot;
        EXPECT_NEAR(c0.v3_bar_dot, expected_v3bar_dot, 1e-6);
      }
      auto rhs = [&](double t, const double* y, double* ydot) {
        const Eigen::Map<const TrackingError> e(y);
        Eigen::Map<TrackingError> ed(ydot);
        ed = H * e + J * model.v_r(t, e);
        return 0;
      };
      IntegratorOptions io;
      io.relative_tolerance = 1e-11;
      io.absolute_tolerance = 1e-13;
      CvodeIntegrator integrator(10, rhs, io);
      integrator.reset(0.0, e0);
      double worst = 0.0, largest = 0.0;
      for (std::size_t i = 1; i < r.samples.size(); ++i) {
        const TrackingSample& s = r.samples[i];
        ASSERT_EQ(integrator.advance_to(s.t), IntegratorStatus::kOk);
        const auto e = integrator.state();
        const Eigen::Vector3d expected(e[0], e[4], e[8]);
        worst = std::max(worst, (s.error - expected).cwiseAbs().maxCoeff());
        largest = std::max(largest, expected.cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, 1e-5) << (form == RobustForm::kPerAxis ? "per-axis" : "vector");
      RecordProperty(form == RobustForm::kPerAxis ? "worst_per_axis" : "worst_vector", sci(worst));
      EXPECT_GT(largest, 0.04);
    }
  }
}

TEST(Controllers, FeedbackInversionEqualsTheExplicitCorrectedFormulas) {
  // ERRATA section 1: th''_cmd and ph''_cmd written out, against u2 l/Iy and u3 l/Ix of FB.
  const VehicleParameters vehicle;
  const FeedbackController fb(vehicle);
  const FeedbackGains& K = fb.options().gains;
  const double g = vehicle.gravity;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const PolynomialReference ref = random_reference(3);
  for (int trial = 0; trial < 200; ++trial) {
    const double t = 2.5 + 2.5 * u(rng);
    const FlatJet Fd = ref.jet<4>(t);
    State X = FlatnessMap(vehicle)(Fd).state;
    for (int i = 0; i < 10; ++i) X[i] += (i == kZ || i == kVz ? 0.1 : 0.3) * u(rng);
    const ControlOutput out = fb(Fd, X);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    const double th = X[kTheta], thd = X[state_index::kThetaDot];
    const double ph = X[kPhi], phd = X[state_index::kPhiDot];
    const double v1 = out.v_bar[0], v2 = out.v_bar[1], v3 = out.v_bar[2];
    const double v3d = out.v3_bar_dot, v3dd = out.v3_bar_ddot;
    const double c = std::cos(th), tt = std::tan(th), w = g + v3;
    const double th_dd =
        c * c / w * (v1 - v3dd * tt - 2 * v3d * thd / (c * c)) - 2 * thd * thd * tt;
    EXPECT_NEAR(out.u[1] * vehicle.arm_length / vehicle.inertia_y, th_dd,
                1e-8 * (1 + std::abs(th_dd)));
    const double cp = std::cos(ph), tp = std::tan(ph), st = std::sin(th);
    const double h = tp / c, h_ph = 1 / (cp * cp * c), h_th = tp * st / (c * c);
    const double h_phph = 2 * tp / (cp * cp * c), h_phth = st / (cp * cp * c * c);
    const double h_thth = tp * (1 / c + 2 * st * st / (c * c * c));
    const double hd = h_ph * phd + h_th * thd;
    const double ph_dd = (-(v2 + v3dd * h + 2 * v3d * hd) / w - h_th * th_dd - h_phph * phd * phd -
                          2 * h_phth * phd * thd - h_thth * thd * thd) /
                         h_ph;
    EXPECT_NEAR(out.u[2] * vehicle.arm_length / vehicle.inertia_x, ph_dd,
                1e-8 * (1 + std::abs(ph_dd)));
    EXPECT_NEAR(out.u[0], vehicle.mass * w / (std::cos(th) * std::cos(ph)), 1e-10 * out.u[0]);
    // (V3), (V5), (V6) with the gains
    const double e3 = X[kZ] - Fd(2, 0), e3d = X[kVz] - Fd(2, 1);
    EXPECT_NEAR(v3, Fd(2, 2) - K.z[1] * e3d - K.z[0] * e3, 1e-12);
  }
}

TEST(Controllers, DomainGuardsReturnAStatusAndZeroInputs) {
  const VehicleParameters vehicle;
  const PolynomialReference ref = random_reference(1);
  const FlatJet Fd = ref.jet<4>(1.0);
  const State X = FlatnessMap(vehicle)(Fd).state;
  for (const Variant& variant : all_variants()) {
    const FlatnessController c(variant.kind, vehicle, variant.options);
    EXPECT_EQ(c(Fd, X).status, ControlStatus::kOk) << variant.name;
    State bad = X;
    bad[kTheta] = 1.5707963267948966;
    ControlOutput o = c(Fd, bad);
    EXPECT_EQ(o.status, ControlStatus::kAttitudeSingular) << variant.name;
    EXPECT_TRUE(o.u.isZero());
    bad = X;
    bad[kPhi] = -1.6;
    EXPECT_EQ(c(Fd, bad).status, ControlStatus::kAttitudeSingular) << variant.name;
    bad = X;
    bad[kVz] += 1.5;  // K32 e3' = 15 > g: v3 < -g (ERRATA item 24)
    EXPECT_EQ(c(Fd, bad).status, ControlStatus::kThrustNotUpward) << variant.name;
    bad = X;
    bad[3] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(c(Fd, bad).status, ControlStatus::kNonFinite) << variant.name;
    FlatJet Fbad = Fd;
    Fbad(0, 4) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(c(Fbad, X).status, ControlStatus::kNonFinite) << variant.name;
  }
  ControllerOptions limited;
  limited.attitude_limit = 0.3;
  const FeedbackController fb(vehicle, limited);
  State tilted = X;
  tilted[kTheta] = 0.31;
  EXPECT_EQ(fb(Fd, tilted).status, ControlStatus::kAttitudeSingular);
  limited.attitude_limit = 2.0;
  EXPECT_THROW(FeedbackController(vehicle, limited), Error);
  ControllerOptions unstable;
  unstable.gains.z = {25.0, -10.0};
  EXPECT_THROW(RobustFeedbackController(vehicle, unstable), Error);
}

TEST(Controllers, TrackerEvaluatesFlatTrajectoryJetsBitForBit) {
  const FlatTrajectory traj = flatquad::testing::curved_trajectory(5.0);
  for (int i = -20; i <= 520; ++i) {
    const double t = 0.01 * i + 1e-4;  // inside and outside [t0, tf]
    const ReferenceJet mine = flat_trajectory_jet(traj, t, 6);
    const FlatJetN<6> theirs = traj.jet<6>(t);
    ASSERT_EQ(mine, theirs) << t;
    const ReferenceJet four = flat_trajectory_jet(traj, t, 4);
    ASSERT_EQ(four.leftCols<5>(), theirs.leftCols<5>()) << t;
    ASSERT_TRUE(four.rightCols<2>().isZero());
  }
}

TEST(Controllers, StepsAreNoexceptAndAllocateNothing) {
  const VehicleParameters vehicle;
  const FlatTrajectory traj = flatquad::testing::curved_trajectory(5.0);
  static_assert(noexcept(std::declval<const FlatnessController&>()(
      std::declval<const ReferenceJet&>(), std::declval<const State&>())));
  static_assert(
      noexcept(std::declval<const TrajectoryTracker<>&>()(0.0, std::declval<const State&>())));
  for (const Variant& variant : all_variants()) {
    const TrajectoryTracker<> tracker(traj,
                                      FlatnessController(variant.kind, vehicle, variant.options));
    State X = FlatnessMap(vehicle)(traj.jet<4>(1.0)).state;
    X[0] += 0.1;
    X[4] -= 0.05;
    double sink = 0.0;
    const long before = flatquad::testing::heap_allocations();
    for (int i = 0; i < 1000; ++i) {
      const ControlOutput o = tracker(1.0 + 1e-3 * i, X);
      sink += o.u[0];
    }
    const long after = flatquad::testing::heap_allocations();
    EXPECT_EQ(after - before, 0) << variant.name;
    EXPECT_GT(sink, 0.0);
  }
}

}  // namespace
