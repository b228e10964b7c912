// Consumer of an installed flatquad: evaluates a spline and a flatness map, integrates one step.
#include <cmath>
#include <cstdio>

#include <flatquad/flatquad.hpp>
#include <flatquad/simulation/cvode_integrator.hpp>

int main() {
  using namespace flatquad;
  const KnotVector knots = KnotVector::clamped_uniform(2, 6, 4);
  BSpline spline(knots, Eigen::VectorXd::LinSpaced(knots.num_control_points(), 0.0, 1.0), 0.0, 1.0);
  FlatJet jet = FlatJet::Zero();
  jet(0, 2) = 1.0;
  const FlatStateInput xu = FlatnessMap(VehicleParameters{})(jet);
  auto rhs = [](double, const double* y, double* ydot) {
    ydot[0] = -y[0];
    return 0;
  };
  CvodeIntegrator integrator(1, rhs);
  integrator.reset(0.0, Eigen::VectorXd::Ones(1));
  const bool ok = integrator.advance_to(1.0) == IntegratorStatus::kOk &&
                  std::abs(integrator.state()[0] - std::exp(-1.0)) < 1e-6 &&
                  xu.status == FlatnessStatus::kOk && std::abs(spline.evaluate(1.0) - 1.0) < 1e-12;
  std::printf("flatquad consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
