// CvodeIntegrator: a small RAII wrapper around SUNDIALS CVODE (6.x) for dense ODE systems.
//
// BDF with Newton iteration and a dense direct linear solver (finite-difference Jacobian), the
// right choice for the stiff closed loops that high feedback gains produce. The wrapper owns the
// SUNContext, N_Vector, SUNMatrix, SUNLinearSolver and CVODE memory; it never lets a C++
// exception cross CVODE's C frames (the right-hand side is called through a trampoline that
// catches everything and reports failure), and it turns CVODE's error handler output into a
// message instead of printing to stderr.
//
// Needs the flatquad::cvode target (SUNDIALS cvode, nvecserial, sunmatrixdense, sunlinsoldense).
#pragma once

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <Eigen/Core>

#include "flatquad/core/error.hpp"

namespace flatquad {

struct IntegratorOptions {
  double relative_tolerance = 1e-8;   ///< CVODE rtol
  double absolute_tolerance = 1e-10;  ///< CVODE atol (scalar, in the units of each state)
  long max_steps = 1000000;           ///< CVodeSetMaxNumSteps per call to advance_to
  double max_step = 0.0;              ///< largest step [s]; 0 means no limit
  bool use_bdf = true;                ///< BDF + Newton (stiff); false selects Adams
};

enum class IntegratorStatus {
  kOk = 0,
  kTooMuchWork,         ///< CV_TOO_MUCH_WORK: max_steps reached before t_out
  kTooMuchAccuracy,     ///< CV_TOO_MUCH_ACC
  kErrorTestFailure,    ///< CV_ERR_FAILURE: repeated error-test failures (or |h| = hmin)
  kConvergenceFailure,  ///< CV_CONV_FAILURE: Newton iteration did not converge
  kRhsFailure,          ///< the right-hand side failed (returned < 0, threw, or kept failing)
  kOther,               ///< any other CVODE failure; see message()
};

inline const char* to_string(IntegratorStatus s) {
  switch (s) {
    case IntegratorStatus::kOk:
      return "ok";
    case IntegratorStatus::kTooMuchWork:
      return "too much work (step limit reached)";
    case IntegratorStatus::kTooMuchAccuracy:
      return "too much accuracy requested";
    case IntegratorStatus::kErrorTestFailure:
      return "repeated error test failures";
    case IntegratorStatus::kConvergenceFailure:
      return "nonlinear convergence failure";
    case IntegratorStatus::kRhsFailure:
      return "right-hand side failure";
    case IntegratorStatus::kOther:
      return "integrator failure";
  }
  return "unknown";
}

/// Counters accumulated over the integrator's life (across resets).
struct IntegratorStatistics {
  long steps = 0;
  long rhs_evaluations = 0;
  long linear_solver_setups = 0;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
  long resets = 0;
};

class CvodeIntegrator {
 public:
  /// `rhs` is called as `int rhs(double t, const double* y, double* ydot)` and returns 0 on
  /// success, > 0 for a recoverable failure (CVODE retries with a smaller step) and < 0 to stop.
  /// It must outlive the integrator. Throws Error if CVODE cannot be set up.
  template <class Rhs>
  CvodeIntegrator(int dimension, Rhs& rhs, const IntegratorOptions& options = {})
      : dimension_(dimension), options_(options), rhs_context_(&rhs), rhs_call_(&call_rhs<Rhs>) {
    require(dimension >= 1, "CvodeIntegrator: dimension must be >= 1");
    require(options.relative_tolerance > 0.0 && options.absolute_tolerance > 0.0,
            "CvodeIntegrator: tolerances must be positive");
    require(SUNContext_Create(nullptr, &context_) == 0, "CVODE: SUNContext_Create failed");
    y_ = N_VNew_Serial(dimension, context_);
    matrix_ = SUNDenseMatrix(dimension, dimension, context_);
    solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    memory_ = CVodeCreate(options.use_bdf ? CV_BDF : CV_ADAMS, context_);
    if (!y_ || !matrix_ || !solver_ || !memory_) {
      release();
      throw Error("CVODE: allocation failed");
    }
    N_VConst(0.0, y_);
    CVodeSetErrHandlerFn(memory_, &CvodeIntegrator::on_error, this);
  }

  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  ~CvodeIntegrator() { release(); }

  int dimension() const { return dimension_; }

  /// (Re)starts the integration at (t0, y0). The first call runs CVodeInit and attaches the
  /// linear solver, later ones CVodeReInit (as at every sample of a zero-order-hold loop).
  void reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& y0) {
    require(y0.size() == dimension_, "CvodeIntegrator::reset: expected a state of size " +
                                         std::to_string(dimension_) + ", got " +
                                         std::to_string(y0.size()));
    require(y0.allFinite() && std::isfinite(t0), "CvodeIntegrator::reset: non-finite state");
    accumulate_statistics();
    for (int i = 0; i < dimension_; ++i) NV_Ith_S(y_, i) = y0[i];
    int flag = 0;
    if (!initialized_) {
      flag = CVodeInit(memory_, &CvodeIntegrator::rhs_trampoline, t0, y_);
      if (flag == CV_SUCCESS) flag = CVodeSetUserData(memory_, this);
      if (flag == CV_SUCCESS) {
        flag = CVodeSStolerances(memory_, options_.relative_tolerance, options_.absolute_tolerance);
      }
      if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(memory_, solver_, matrix_);
      if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(memory_, options_.max_steps);
      if (flag == CV_SUCCESS && options_.max_step > 0.0) {
        flag = CVodeSetMaxStep(memory_, options_.max_step);
      }
      initialized_ = flag == CV_SUCCESS;
    } else {
      flag = CVodeReInit(memory_, t0, y_);
      ++totals_.resets;
    }
    if (flag != CV_SUCCESS) {
      // CVodeGetReturnFlagName returns a malloc'ed string the caller frees.
      char* name = CVodeGetReturnFlagName(flag);
      const std::string text = name ? name : "unknown flag";
      std::free(name);
      throw Error("CVODE set-up failed: " + text + (message_.empty() ? "" : " (" + message_ + ")"));
    }
    time_ = t0;
  }

  /// Integrates to exactly t_out (a stop time is set, so the solution is never extrapolated past
  /// a discontinuity at t_out). On failure the state holds the last successful point and time()
  /// says where the integration stopped.
  IntegratorStatus advance_to(double t_out) {
    if (!initialized_) {
      message_ = "advance_to called before reset";
      return IntegratorStatus::kOther;
    }
    rhs_error_.clear();
    CVodeSetStopTime(memory_, t_out);
    double t_reached = time_;
    const int flag = CVode(memory_, t_out, y_, &t_reached, CV_NORMAL);
    time_ = t_reached;
    if (flag >= 0) return IntegratorStatus::kOk;
    if (!rhs_error_.empty()) message_ = rhs_error_;
    switch (flag) {
      case CV_TOO_MUCH_WORK:
        return IntegratorStatus::kTooMuchWork;
      case CV_TOO_MUCH_ACC:
        return IntegratorStatus::kTooMuchAccuracy;
      case CV_ERR_FAILURE:
        return IntegratorStatus::kErrorTestFailure;
      case CV_CONV_FAILURE:
        return IntegratorStatus::kConvergenceFailure;
      case CV_RHSFUNC_FAIL:
      case CV_FIRST_RHSFUNC_ERR:
      case CV_REPTD_RHSFUNC_ERR:
      case CV_UNREC_RHSFUNC_ERR:
        return IntegratorStatus::kRhsFailure;
      default:
        return IntegratorStatus::kOther;
    }
  }

  double time() const { return time_; }
  Eigen::Map<const Eigen::VectorXd> state() const {
    return Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_), dimension_);
  }
  /// CVODE's (or the right-hand side's) last error message; empty when none.
  const std::string& message() const { return message_; }

  IntegratorStatistics statistics() const {
    IntegratorStatistics s = totals_;
    if (initialized_) {
      const IntegratorStatistics c = current();
      s.steps += c.steps;
      s.rhs_evaluations += c.rhs_evaluations;
      s.linear_solver_setups += c.linear_solver_setups;
      s.error_test_failures += c.error_test_failures;
      s.nonlinear_convergence_failures += c.nonlinear_convergence_failures;
    }
    return s;
  }

 private:
  template <class Rhs>
  static int call_rhs(void* context, double t, const double* y, double* ydot) {
    return (*static_cast<Rhs*>(context))(t, y, ydot);
  }

  static int rhs_trampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<CvodeIntegrator*>(user_data);
    try {
      const int flag =
          self->rhs_call_(self->rhs_context_, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      if (flag < 0 && self->rhs_error_.empty()) self->rhs_error_ = "right-hand side stopped";
      return flag;
    } catch (const std::exception& e) {
      self->rhs_error_ = std::string("right-hand side threw: ") + e.what();
    } catch (...) {
      self->rhs_error_ = "right-hand side threw an unknown exception";
    }
    return -1;
  }

  static void on_error(int /*code*/, const char* module, const char* function, char* msg,
                       void* user_data) {
    auto* self = static_cast<CvodeIntegrator*>(user_data);
    self->message_ = std::string(module ? module : "CVODE") + "::" + (function ? function : "") +
                     ": " + (msg ? msg : "");
  }

  IntegratorStatistics current() const {
    IntegratorStatistics s;
    CVodeGetNumSteps(memory_, &s.steps);
    CVodeGetNumRhsEvals(memory_, &s.rhs_evaluations);
    CVodeGetNumLinSolvSetups(memory_, &s.linear_solver_setups);
    CVodeGetNumErrTestFails(memory_, &s.error_test_failures);
    CVodeGetNumNonlinSolvConvFails(memory_, &s.nonlinear_convergence_failures);
    return s;
  }

  void accumulate_statistics() {
    if (!initialized_) return;
    const IntegratorStatistics c = current();
    totals_.steps += c.steps;
    totals_.rhs_evaluations += c.rhs_evaluations;
    totals_.linear_solver_setups += c.linear_solver_setups;
    totals_.error_test_failures += c.error_test_failures;
    totals_.nonlinear_convergence_failures += c.nonlinear_convergence_failures;
  }

  void release() {
    if (memory_) CVodeFree(&memory_);
    if (solver_) SUNLinSolFree(solver_);
    if (matrix_) SUNMatDestroy(matrix_);
    if (y_) N_VDestroy(y_);
    if (context_) SUNContext_Free(&context_);
    memory_ = nullptr;
    solver_ = nullptr;
    matrix_ = nullptr;
    y_ = nullptr;
    context_ = nullptr;
  }

  int dimension_;
  IntegratorOptions options_;
  void* rhs_context_;
  int (*rhs_call_)(void*, double, const double*, double*);
  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
  void* memory_ = nullptr;
  bool initialized_ = false;
  double time_ = 0.0;
  std::string message_;
  std::string rhs_error_;
  IntegratorStatistics totals_;
};

}  // namespace flatquad
