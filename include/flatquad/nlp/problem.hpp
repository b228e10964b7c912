// The solver-neutral description of a smooth nonlinear program, and what a solve returns.
//
//   minimize f(x)   subject to   g_l <= g(x) <= g_u,   x_l <= x <= x_u
//
// Equality constraints have g_l == g_u; a missing bound is +-infinity (kInfinity). Solver adapters
// (solvers/ipopt_solver.hpp, solvers/nlopt_solver.hpp) translate this to their own interface and
// nothing else: every model-specific computation lives in the Problem.
//
// Contract for implementations:
// - Sparsity patterns are fixed at construction (coordinate form, 0-based). The Hessian pattern
//   holds the lower triangle only (row >= col) of the Hessian of the Lagrangian.
// - Evaluations never throw and never allocate; they return false when the point cannot be
//   evaluated (non-finite value, a flatness map outside its domain). Solvers then backtrack.
// - `new_x == false` promises that x is the point of the previous call, so cached intermediate
//   results (e.g. flat-output jets at the collocation points) may be reused.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flatquad::nlp {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Coordinate-form sparsity pattern.
struct Sparsity {
  std::vector<int> rows;
  std::vector<int> cols;
  int nonzeros() const { return static_cast<int>(rows.size()); }
};

class Problem {
 public:
  virtual ~Problem() = default;

  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  /// Writes x_l, x_u (size n) and g_l, g_u (size m).
  virtual void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const = 0;
  /// Writes the starting point (size n).
  virtual void initial_point(double* x) const = 0;
  virtual const Sparsity& jacobian_sparsity() const = 0;
  /// Lower triangle of the Hessian of the Lagrangian.
  virtual const Sparsity& hessian_sparsity() const = 0;

  virtual bool objective(const double* x, bool new_x, double* f) = 0;
  virtual bool gradient(const double* x, bool new_x, double* grad) = 0;
  virtual bool constraints(const double* x, bool new_x, double* g) = 0;
  /// Jacobian values in the order of jacobian_sparsity().
  virtual bool jacobian(const double* x, bool new_x, double* values) = 0;
  /// Values of sigma * Hess f + sum_i lambda_i Hess g_i in the order of hessian_sparsity().
  virtual bool hessian(const double* x, bool new_x, double sigma, const double* lambda,
                       double* values) = 0;

  /// True when every equality constraint is linear in x (Ipopt's jac_c_constant).
  virtual bool equality_constraints_are_linear() const { return false; }
  /// True when every inequality constraint is linear in x (Ipopt's jac_d_constant).
  virtual bool inequality_constraints_are_linear() const { return false; }
  /// Human-readable names, for reports and error messages.
  virtual std::string variable_name(int j) const { return "x[" + std::to_string(j) + "]"; }
  virtual std::string constraint_name(int i) const { return "g[" + std::to_string(i) + "]"; }
};

/// How a solve ended, in solver-neutral terms.
enum class SolveStatus {
  kSuccess = 0,        ///< converged to the requested tolerance
  kAcceptable,         ///< converged to the solver's "acceptable" (looser) level
  kLocallyInfeasible,  ///< the solver converged to a point of locally minimal infeasibility
  kMaxIterations,      ///< iteration limit reached
  kMaxTime,            ///< time limit reached
  kRestorationFailed,  ///< Ipopt's feasibility restoration failed
  kEvaluationError,    ///< the problem could not be evaluated (non-finite values, domain)
  kNumericalError,     ///< numerical trouble inside the solver (too few degrees of freedom, ...)
  kInvalidProblem,     ///< the problem definition was rejected (bounds, sizes, options)
  kInternalError,      ///< anything else
};

inline const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSuccess:
      return "success";
    case SolveStatus::kAcceptable:
      return "acceptable";
    case SolveStatus::kLocallyInfeasible:
      return "locally infeasible";
    case SolveStatus::kMaxIterations:
      return "iteration limit reached";
    case SolveStatus::kMaxTime:
      return "time limit reached";
    case SolveStatus::kRestorationFailed:
      return "restoration failed";
    case SolveStatus::kEvaluationError:
      return "evaluation error";
    case SolveStatus::kNumericalError:
      return "numerical error";
    case SolveStatus::kInvalidProblem:
      return "invalid problem";
    case SolveStatus::kInternalError:
      return "internal error";
  }
  return "unknown";
}

inline bool succeeded(SolveStatus s) {
  return s == SolveStatus::kSuccess || s == SolveStatus::kAcceptable;
}

/// The names SolverOptions accepts (the scenario loader offers exactly these; docs/scenario.md).
inline constexpr std::array<const char*, 2> kSolverNames{"ipopt", "nlopt"};
/// NLopt algorithms (solvers/nlopt_solver.hpp says what each is).
inline constexpr std::array<const char*, 5> kNloptAlgorithms{"slsqp", "auglag_lbfgs",
                                                             "auglag_slsqp", "mma", "ccsaq"};
inline constexpr std::array<const char*, 2> kIpoptMuStrategies{"adaptive", "monotone"};
inline constexpr std::array<const char*, 3> kIpoptMuOracles{"quality-function", "probing", "loqo"};
/// Ipopt's linear solvers: "auto" and "dense" are flatquad's (solvers/ipopt_solver.hpp), the HSL
/// ones and Pardiso work only where Ipopt can load them.
inline constexpr std::array<const char*, 9> kIpoptLinearSolvers{
    "auto", "dense", "mumps", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso"};

/// "a, b or c" for a list of names (for messages).
template <std::size_t N>
std::string list_in_words(const std::array<const char*, N>& names) {
  std::string s;
  for (std::size_t i = 0; i < N; ++i) {
    s += (i == 0 ? "" : (i + 1 == N ? " or " : ", ")) + std::string(names[i]);
  }
  return s;
}

/// Options common to every backend. Backend-specific knobs go in `ipopt_*`/`nlopt_*` fields.
struct SolverOptions {
  std::string name = "ipopt";          ///< one of kSolverNames
  double tolerance = 1e-8;             ///< convergence tolerance (Ipopt tol; NLopt ftol_rel/xtol)
  double constraint_tolerance = 1e-8;  ///< feasibility tolerance on g
  int max_iterations = 500;
  double max_seconds = 60.0;                   ///< wall-clock limit for one solve
  int print_level = 0;                         ///< 0 silent; Ipopt print_level when > 0
  std::string nlopt_algorithm = "slsqp";       ///< one of kNloptAlgorithms
  bool derivative_test = false;                ///< run Ipopt's second-order derivative checker
  std::string ipopt_mu_strategy = "adaptive";  ///< one of kIpoptMuStrategies
  std::string ipopt_mu_oracle = "quality-function";  ///< adaptive mu: one of kIpoptMuOracles
  /// One of kIpoptLinearSolvers: "auto" (dense for small KKT systems, else MUMPS), "dense"
  /// (solvers/detail/ipopt_dense_kkt.hpp), "mumps", an HSL solver when Ipopt can load one
  std::string ipopt_linear_solver = "auto";
};

/// What a solve returns. x is the final iterate even when the solve failed (callers must check
/// status before using it as a solution).
struct SolveResult {
  SolveStatus status = SolveStatus::kInternalError;
  std::string solver;           ///< "ipopt" / "nlopt:slsqp" ...
  std::string linear_solver;    ///< Ipopt: the KKT solver used ("dense", "mumps", ...)
  std::string message;          ///< the solver's own words for its status
  Eigen::VectorXd x;            ///< final iterate
  Eigen::VectorXd multipliers;  ///< constraint multipliers lambda (size m; may be empty)
  Eigen::VectorXd lower_bound_multipliers;  ///< z_L (size n; may be empty)
  Eigen::VectorXd upper_bound_multipliers;  ///< z_U (size n; may be empty)
  double objective = 0.0;
  double max_constraint_violation = 0.0;  ///< at x, against the bounds of g and x
  int iterations = 0;
  double seconds = 0.0;                ///< wall-clock time inside the solver
  std::string derivative_test_report;  ///< Ipopt derivative checker output when requested
};

/// A starting point for a re-solve (refinement, multi-start, replanning). Empty multiplier
/// vectors mean "not available"; x must have the problem's size.
struct WarmStart {
  Eigen::VectorXd x;
  Eigen::VectorXd constraint_multipliers;   ///< lambda, size m
  Eigen::VectorXd lower_bound_multipliers;  ///< z_L, size n
  Eigen::VectorXd upper_bound_multipliers;  ///< z_U, size n
};

/// Largest violation of g_l <= g(x) <= g_u and x_l <= x <= x_u at x, or +infinity if the problem
/// cannot be evaluated there.
inline double max_violation(Problem& problem, const Eigen::VectorXd& x) {
  const int n = problem.num_variables(), m = problem.num_constraints();
  Eigen::VectorXd xl(n), xu(n), gl(m), gu(m), g(m);
  problem.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  if (!problem.constraints(x.data(), true, g.data()) || !g.allFinite()) return kInfinity;
  double worst = 0.0;
  for (int i = 0; i < m; ++i) worst = std::max({worst, gl[i] - g[i], g[i] - gu[i]});
  for (int j = 0; j < n; ++j) worst = std::max({worst, xl[j] - x[j], x[j] - xu[j]});
  return worst;
}

}  // namespace flatquad::nlp
