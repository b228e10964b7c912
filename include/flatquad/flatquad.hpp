// Umbrella header: everything in flatquad that needs only Eigen.
//
// Solver- and integrator-facing headers are included separately, with their CMake targets:
//   flatquad/solvers/ipopt_solver.hpp        flatquad::ipopt
//   flatquad/solvers/nlopt_solver.hpp        flatquad::nlopt
//   flatquad/simulation/cvode_integrator.hpp flatquad::cvode
#pragma once

#include "flatquad/autodiff/dual2.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/flatness/brunovsky_map.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/collocation.hpp"
#include "flatquad/spline/knot_vector.hpp"
