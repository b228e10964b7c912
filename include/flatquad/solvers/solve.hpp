// solve(): one entry point for every NLP backend, dispatching on SolverOptions::name.
//
// Backends are compiled in when their CMake component is linked (flatquad::ipopt defines
// FLATQUAD_HAVE_IPOPT through the include of ipopt_solver.hpp; see below). An unknown or
// unavailable name is reported as SolveStatus::kInvalidProblem with a message, never thrown from
// inside a solve.
#pragma once

#include <string>

#include "flatquad/nlp/problem.hpp"

#if __has_include(<IpIpoptApplication.hpp>)
#include "flatquad/solvers/ipopt_solver.hpp"
#define FLATQUAD_HAVE_IPOPT 1
#endif

// NLopt: the flatquad::nlopt target defines FLATQUAD_HAVE_NLOPT (nlopt.h lives on the default
// include path, so its presence does not mean the target links it).
#ifdef FLATQUAD_HAVE_NLOPT
#include "flatquad/solvers/nlopt_solver.hpp"
#endif

namespace flatquad {

/// Solves with the backend named by options.name ("ipopt", "nlopt").
inline nlp::SolveResult solve(nlp::Problem& problem, const nlp::SolverOptions& options,
                              const nlp::WarmStart* warm = nullptr) {
  if (options.name == "ipopt") {
#ifdef FLATQUAD_HAVE_IPOPT
    return solve_with_ipopt(problem, options, warm);
#endif
  }
  if (options.name == "nlopt") {
#ifdef FLATQUAD_HAVE_NLOPT
    return solve_with_nlopt(problem, options, warm);
#endif
  }
  nlp::SolveResult result;
  result.solver = options.name;
  result.status = nlp::SolveStatus::kInvalidProblem;
  if (options.name == "ipopt" || options.name == "nlopt") {
    result.message = "solver '" + options.name +
                     "' is not available in this build (link flatquad::" + options.name + ")";
  } else {
    result.message = "solver: expected 'ipopt' or 'nlopt', got '" + options.name + "'";
  }
  return result;
}

}  // namespace flatquad
