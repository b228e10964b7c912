// Umbrella header: everything in flatquad that needs only Eigen.
//
// B-splines and collocation, the flatness maps, the vehicle model, the planning problem and its
// result types, and the four tracking controllers (what an autopilot calls every tick).
//
// Solver- and integrator-facing headers are included separately, with their CMake targets:
//   flatquad/planning/planner.hpp            flatquad::ipopt and flatquad::nlopt (plan())
//   flatquad/solvers/ipopt_solver.hpp        flatquad::ipopt
//   flatquad/solvers/nlopt_solver.hpp        flatquad::nlopt
//   flatquad/simulation/closed_loop.hpp      flatquad::cvode (simulate_closed_loop())
//   flatquad/simulation/cvode_integrator.hpp flatquad::cvode
//   flatquad/simulation/disturbance_expression.hpp  flatquad::muparser
#pragma once

#include "flatquad/control/controller_options.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/flatness/brunovsky_map.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/collocation.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
