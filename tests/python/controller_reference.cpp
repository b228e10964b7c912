// flatquad_controller_reference: the C++ side of tests/python/test_controller.py. Builds the
// controller KIND from a scenario's vehicle and track options with the library's own classes
// (FlatnessController; ObserverController for fb_dob and ff_dob; CompensatedController when the
// track section has a compensation), then reads commands on stdin,
//   reset <t> <X: 10 numbers>
//   step <t> <X: 10 numbers> <reference jet: 21 numbers, axis x derivatives 0..6, then y, z>
// and prints one line per step: u1 u2 u3 and the estimate in disturbance units (5 numbers), in
// the shortest form that reads back to the same double, then "| " and the status in words.
//
//   flatquad_controller_reference SCENARIO.yaml KIND < commands
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/observer_controller.hpp"
#include "number_format.hpp"
#include "scenario.hpp"

namespace cli = flatquad::cli;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: flatquad_controller_reference SCENARIO.yaml KIND < commands\n";
    return 2;
  }
  try {
    cli::LoadOptions load;
    load.require_plan = false;
    load.require_track = true;
    const cli::Scenario s = cli::load_scenario_file(argv[1], load);
    flatquad::ControllerKind kind = flatquad::ControllerKind::kFeedback;
    if (!flatquad::controller_kind_from_string(argv[2], &kind)) {
      std::cerr << "unknown controller " << argv[2] << "\n";
      return 2;
    }
    const flatquad::VehicleParameters& vehicle = s.problem.vehicle;
    const flatquad::FlatnessController controller(kind, vehicle, s.track.controller);
    std::optional<flatquad::ObserverController> observer;
    std::optional<flatquad::CompensatedController> compensated;
    if (s.track.compensation.enabled()) {
      compensated.emplace(controller, flatquad::DisturbanceObserver(vehicle, s.track.observer),
                          s.track.compensation);
    } else if (controller.observer()) {
      observer.emplace(controller, flatquad::DisturbanceObserver(vehicle, s.track.observer));
    }
    std::string line;
    while (std::getline(std::cin, line)) {
      std::istringstream in(line);
      std::string command;
      double t = 0.0;
      flatquad::State X;
      in >> command >> t;
      for (int i = 0; i < 10; ++i) in >> X[i];
      if (command == "reset") {
        if (observer) observer->reset(t, X);
        if (compensated) compensated->reset();
        continue;
      }
      flatquad::ReferenceJet Fd;
      for (int a = 0; a < 3; ++a) {
        for (int k = 0; k < 7; ++k) in >> Fd(a, k);
      }
      if (!in) {
        std::cerr << "bad line: " << line << "\n";
        return 2;
      }
      const flatquad::ControlOutput out = compensated ? compensated->step(t, X, Fd)
                                          : observer  ? observer->step(t, X, Fd)
                                                      : controller(Fd, X);
      Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
      if (observer) d = observer->estimate().in_disturbance_units(vehicle);
      if (compensated && controller.observer()) {
        d = compensated->estimate().in_disturbance_units(vehicle);
      }
      std::string row;
      for (int i = 0; i < 3; ++i) row += cli::format_number(out.u[i]) + " ";
      for (int i = 0; i < 5; ++i) row += cli::format_number(d[i]) + " ";
      std::cout << row << "| " << to_string(out.status) << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
