// The robust controllers under the paper's Simulation 1 uncertainty (alpha = 0.4, Delta_l = 0.4 l,
// d_x = d_y = d_z = cos(2t) + 1, epsilon = 0.1, the printed gains, Q = I).
//
// What the Lyapunov redesign guarantees, asserted under its own assumptions:
//  * z axis of RFB: z'' = vbar3 + d_z / M exactly (the thrust cancels the attitude), so the z
//    error obeys e_z' = H_3 e_z + J (rho_3 + v_r3) with rho_3 = d_z / M, |rho_3| <= 4 m/s^2 = beta.
//    Then V_3 = e_z^T P_3 e_z has V_3' <= -|e_z|^2 + beta epsilon / 2 (boundary layer), so from
//    e_z(0) = 0, V_3(t) <= lambda_max(P_3) beta epsilon / 2 for all t.
//  * x, y axes of RFB with the arm-length error alone (matched, ERRATA item 16): rho_i = delta
//    (vbar_i - a_i), |E| = delta <= alpha, and with beta >= sup delta |a_i| the per-axis bound
//    V_i(t) <= lambda_max(P_i) sigma_i,max epsilon / 2 holds. The test checks the assumption
//    |rho_i| <= sigma_i along the run (rho_i computed here from the plant's (66)-(67)) before it
//    asserts the bound.
// The FB vs RFB and FF vs RFF numbers of the full Simulation 1 setting are measured and printed
// (recorded as test properties too); no ordering between them is asserted.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#include <cmath>
#include <cstdio>
#include <iostream>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace {

using namespace flatquad;
namespace si = state_index;

constexpr double kAlpha = 0.4;

FlatTrajectory simulation_one_reference() {
  // X(0) = 0, X(5) = (x, y, z) = (5, 11, 0) at rest (Sec. 7.1), straight line, smooth timing.
  return flatquad::testing::rest_to_rest_trajectory({0, 0, 0}, {5, 11, 0}, 5.0);
}

PlantOptions simulation_one_plant(bool forces = true) {
  PlantOptions p;
  p.arm_length_error = kAlpha;
  if (forces) {
    p.disturbance = [](double t) {
      Disturbance d = Disturbance::Zero();
      d[0] = d[1] = d[2] = std::cos(2 * t) + 1;  // N
      return d;
    };
  }
  return p;
}

ControllerOptions robust_options(double beta, RobustForm form = RobustForm::kPerAxis) {
  ControllerOptions o;
  o.robust.alpha = kAlpha;
  o.robust.beta = beta;
  o.robust.epsilon = 0.1;
  o.robust.form = form;
  return o;
}

SimulationOptions fine_output() {
  SimulationOptions s;
  s.output_rate = 1000.0;
  return s;
}

template <int N>
double lambda_max(const Eigen::Matrix<double, N, N>& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(P), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

TEST(RobustClosedLoop, RfbVerticalErrorStaysInTheUltimateBoundOfItsMatchedDisturbance) {
  const double beta = 4.0;  // sup |d_z| / M = 2 N / 0.5 kg
  const VehicleParameters vehicle;
  const TrajectoryTracker<> tracker(simulation_one_reference(),
                                    RobustFeedbackController(vehicle, robust_options(beta)));
  const SimulationResult r = simulate_closed_loop(tracker, simulation_one_plant(), fine_output());
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::Matrix2d P = tracker.controller().robust_term()->P_z();
  const double bound = lambda_max<2>(P) * beta * 0.1 / 2.0;
  double worst = 0.0;
  for (const TrackingSample& s : r.samples) {
    const Eigen::Vector2d e(s.error[2], s.state[si::kVz] - tracker.reference().jet<1>(s.t)(2, 1));
    worst = std::max(worst, e.dot(P * e));
  }
  EXPECT_LE(worst, bound);
  ::testing::Test::RecordProperty("max_V3_over_bound", std::to_string(worst / bound));
  std::printf("RFB z axis: max V3 = %.4g, ultimate bound lambda_max(P3) beta eps / 2 = %.4g\n",
              worst, bound);
}

/// rho_i = x''''_true - vbar1 and y''''_true - vbar2 from the plant (66)-(67) under the applied u.
Eigen::Vector2d matched_rho(const VehicleParameters& v, double delta, const State& X,
                            const ControlOutput& c) {
  const double th = X[si::kTheta], thd = X[si::kThetaDot], ph = X[si::kPhi], phd = X[si::kPhiDot];
  const double W = v.gravity + c.v_bar[2], Wd = c.v3_bar_dot, Wdd = c.v3_bar_ddot;
  const double th_dd = (1 + delta) * v.arm_length * c.u[1] / v.inertia_y;
  const double ph_dd = (1 + delta) * v.arm_length * c.u[2] / v.inertia_x;
  const double ct = std::cos(th), tt = std::tan(th), st = std::sin(th), cp = std::cos(ph),
               tp = std::tan(ph);
  const double x4 = Wdd * tt + 2 * Wd * thd / (ct * ct) + 2 * W * thd * thd * tt / (ct * ct) +
                    W * th_dd / (ct * ct);
  const double h = tp / ct, h_ph = 1 / (cp * cp * ct), h_th = tp * st / (ct * ct);
  const double h_phph = 2 * tp / (cp * cp * ct), h_phth = st / (cp * cp * ct * ct);
  const double h_thth = tp * (1 / ct + 2 * st * st / (ct * ct * ct));
  const double hd = h_ph * phd + h_th * thd;
  const double hdd = h_ph * ph_dd + h_th * th_dd + h_phph * phd * phd + 2 * h_phth * phd * thd +
                     h_thth * thd * thd;
  const double y4 = -(Wdd * h + 2 * Wd * hd + W * hdd);
  return {x4 - c.v_bar[0], y4 - c.v_bar[1]};
}

TEST(RobustClosedLoop, RfbHorizontalErrorsStayInTheirBoundsUnderTheMatchedArmLengthError) {
  const VehicleParameters vehicle;
  const FlatTrajectory reference = flatquad::testing::curved_trajectory(5.0);
  // beta from the reference: G_i = -delta a_i with a_i the part of x'''' not proportional to
  // theta''; on the reference (W' = F3d''', W'' = F3d'''') -- twice its supremum as margin.
  const FlatnessMap map(vehicle);
  double sup_g = 0.0;
  for (int k = 0; k <= 5000; ++k) {
    const double t = 5.0 * k / 5000.0;
    const FlatJet F = reference.jet<4>(t);
    const FlatStateInput xu = map(F);
    ControlOutput c;
    c.v_bar << F(0, 4), F(1, 4), F(2, 2);
    c.v3_bar_dot = F(2, 3);
    c.v3_bar_ddot = F(2, 4);
    c.u = xu.input;
    // with delta = 1 the "rho" below is exactly the G part plus v: rho - delta vbar = -delta a
    const Eigen::Vector2d rho = matched_rho(vehicle, 1.0, xu.state, c);
    sup_g = std::max(sup_g, std::max(std::abs(rho[0] - c.v_bar[0]), std::abs(rho[1] - c.v_bar[1])));
  }
  const double beta = 2.0 * kAlpha * sup_g;
  const TrajectoryTracker<> tracker(reference,
                                    RobustFeedbackController(vehicle, robust_options(beta)));
  PlantOptions plant = simulation_one_plant(false);
  plant.initial_offset << 0.05, 0.0, -0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  const SimulationResult r = simulate_closed_loop(tracker, plant, fine_output());
  ASSERT_TRUE(r.ok()) << r.message;
  const RobustTerm& term = *tracker.controller().robust_term();
  double sigma_max[2] = {0, 0}, v_max[2] = {0, 0};
  int violations = 0;
  std::vector<TrackingError> errors;
  for (const TrackingSample& s : r.samples) {
    const ControlOutput c = tracker(s.t, s.state);
    ASSERT_EQ(c.status, ControlStatus::kOk);
    const Eigen::Vector2d rho = matched_rho(vehicle, kAlpha, s.state, c);
    for (int i = 0; i < 2; ++i) {
      const double sigma = (kAlpha * std::abs(c.v[i]) + beta) / (1 - kAlpha);
      sigma_max[i] = std::max(sigma_max[i], sigma);
      v_max[i] = std::max(v_max[i], std::abs(c.v[i]));
      violations += std::abs(rho[i]) > sigma;  // the design condition ||rho|| <= sigma
    }
    errors.push_back(c.error);
  }
  EXPECT_EQ(violations, 0) << "the theory's assumption does not hold: the test is not valid";
  const Eigen::Matrix4d Px = term.P_x(), Py = term.P_y();
  const TrackingError& e0 = errors.front();
  const double Vx0 = e0.segment<4>(0).dot(Px * e0.segment<4>(0));
  const double Vy0 = e0.segment<4>(4).dot(Py * e0.segment<4>(4));
  const double bx = std::max(Vx0, lambda_max<4>(Px) * sigma_max[0] * 0.1 / 2);
  const double by = std::max(Vy0, lambda_max<4>(Py) * sigma_max[1] * 0.1 / 2);
  double worst_x = 0, worst_y = 0;
  for (const TrackingError& e : errors) {
    worst_x = std::max(worst_x, e.segment<4>(0).dot(Px * e.segment<4>(0)));
    worst_y = std::max(worst_y, e.segment<4>(4).dot(Py * e.segment<4>(4)));
  }
  EXPECT_LE(worst_x, bx * (1 + 1e-9));
  EXPECT_LE(worst_y, by * (1 + 1e-9));
  // the error really is driven (not trivially zero) and the ultimate set is reached
  EXPECT_GT(r.metrics.max_abs_error[0], 1e-3);
  std::printf(
      "RFB, arm-length error only: beta = %.4g, max V_x/bound = %.3g, max V_y/bound = %.3g\n", beta,
      worst_x / bx, worst_y / by);
}

struct Row {
  const char* name;
  ControllerKind kind;
  ControllerOptions options;
};

TEST(RobustClosedLoop, SimulationOneMeasurementFbRfbFfRff) {
  const VehicleParameters vehicle;
  const struct {
    const char* name;
    FlatTrajectory reference;
  } references[] = {{"straight (0,0,0)->(5,11,0)", simulation_one_reference()},
                    {"curved", flatquad::testing::curved_trajectory(5.0)}};
  for (const auto& ref : references) {
    for (double beta : {1.0, 4.0, 20.0}) {
      const Row rows[] = {
          {"fb", ControllerKind::kFeedback, robust_options(beta)},
          {"rfb", ControllerKind::kRobustFeedback, robust_options(beta)},
          {"ff", ControllerKind::kFeedforward, robust_options(beta)},
          {"rff", ControllerKind::kRobustFeedforward, robust_options(beta)},
          {"rfb/vector", ControllerKind::kRobustFeedback,
           robust_options(beta, RobustForm::kVector)},
          {"rff/vector", ControllerKind::kRobustFeedforward,
           robust_options(beta, RobustForm::kVector)},
      };
      std::printf("\nSimulation 1, %s reference, beta = %.3g\n", ref.name, beta);
      std::printf("%-11s %-8s %9s %9s %9s %9s %9s %9s\n", "controller", "status", "rms_x", "rms_y",
                  "rms_z", "rms_3d", "max_3d", "rms_vel");
      for (const Row& row : rows) {
        if (beta != 4.0 &&
            (row.kind == ControllerKind::kFeedback || row.kind == ControllerKind::kFeedforward)) {
          continue;  // FB and FF do not depend on beta
        }
        const TrajectoryTracker<> tracker(ref.reference,
                                          FlatnessController(row.kind, vehicle, row.options));
        const SimulationResult r =
            simulate_closed_loop(tracker, simulation_one_plant(), SimulationOptions{});
        const TrackingMetrics& m = r.metrics;
        std::printf("%-11s %-8s %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f%s%s\n", row.name,
                    r.ok() ? "ok" : "FAILED", m.rms_error[0], m.rms_error[1], m.rms_error[2],
                    m.rms_error_3d, m.max_error_3d, m.rms_velocity_error, r.ok() ? "" : "  ",
                    r.message.c_str());
        ::testing::Test::RecordProperty(
            std::string(ref.name) + " beta " + std::to_string(beta) + " " + row.name,
            r.ok() ? std::to_string(m.rms_error_3d) : r.message);
        // per-axis forms and FB/FF must run through; the vector form may fail (reported above)
        if (row.options.robust.form == RobustForm::kPerAxis || !tracker.controller().robust()) {
          EXPECT_TRUE(r.ok()) << row.name << ": " << r.message;
        }
      }
    }
  }
}

}  // namespace
