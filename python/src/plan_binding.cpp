// flatquad.plan, flatquad.Plan and flatquad.Trajectory: the planner bridge of the CLI
// (src/cli/backends.hpp, run_planner) with the GIL released, and plan.csv's rows and the plan
// summary computed by the CLI's own writers (src/cli/plan_io.hpp).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <vector>

#include "arrays.hpp"
#include "atomic_file.hpp"
#include "backends.hpp"
#include "bindings.hpp"
#include "flatquad/solvers/blas_threads.hpp"
#include "plan_io.hpp"

namespace flatquad::python {

namespace {

/// A plan's trajectory, shared with the Plan it came from.
struct TrajectoryHandle {
  std::shared_ptr<const PlanHandle> plan;
  const PlannedTrajectory& trajectory() const { return plan->result.trajectory; }
};

bool usable(const PlanResult& r) {
  return (r.status == PlanStatus::kVerified || r.status == PlanStatus::kUnverified) &&
         r.has_trajectory();
}

void require_trajectory(const PlanHandle& p) {
  if (!usable(p.result)) {
    throw Error("the plan has no trajectory: " + cli::plan_failure_reason(p.result));
  }
}

cli::PlanRunInfo run_info(const PlanHandle& p) {
  cli::PlanRunInfo info;
  info.cost = cli::cost_name(p.scenario->scenario.problem.cost);
  info.solver = p.scenario->scenario.problem.solver.name;
  return info;
}

py::dict violation_dict(const ConstraintViolation& v) {
  py::dict d;
  d["constraint"] = v.constraint;
  d["time"] = v.time;
  d["violation"] = v.violation;
  d["depth"] = v.depth;
  return d;
}

py::dict report_dict(const VerificationReport& r) {
  py::dict d;
  d["passed"] = r.passed;
  d["grid_points"] = r.grid_points;
  d["tolerance"] = r.tolerance;
  d["worst"] = violation_dict(r.worst);
  py::list per;
  for (const ConstraintViolation& v : r.per_constraint) per.append(violation_dict(v));
  d["per_constraint"] = per;
  d["min_obstacle_clearance"] = r.min_obstacle_clearance;
  d["closest_obstacle"] = r.closest_obstacle;
  d["closest_obstacle_time"] = r.closest_obstacle_time;
  return d;
}

/// t of jet() and sample(): a time (an array of dimension 0) or a 1-D array of times.
DoubleArray times_of(py::handle t, const char* what) {
  static const std::string expected = "a time or a 1-D array of times [s]";
  DoubleArray times = real_array(t, what, expected);
  if (times.ndim() > 1) wrong_shape(t, times, what, expected);
  return times;
}

/// Column-major 3 x (order + 1) jet of the trajectory at t (orders above 4 need a B-spline).
void jet_at(const PlannedTrajectory& trajectory, double t, int order, double* out) {
  if (trajectory.is_bspline()) {
    trajectory.bspline().jet(t, order, out, 3);
    return;
  }
  const FlatJet J = trajectory.jet(t);
  for (int k = 0; k <= order; ++k) {
    for (int a = 0; a < 3; ++a) out[3 * k + a] = J(a, k);
  }
}

/// jet(t, order): (3, order + 1) for a scalar t, (n, 3, order + 1) for n times.
py::array jet_array(const PlannedTrajectory& trajectory, py::handle t, int order) {
  const int max_order = trajectory.is_bspline() ? 6 : 4;
  if (order < 0 || order > max_order) {
    throw Error("jet: expected an order in [0, " + std::to_string(max_order) + "] for a " +
                (trajectory.is_bspline() ? "B-spline" : "full-collocation") + " trajectory, got " +
                std::to_string(order));
  }
  const py::ssize_t cols = order + 1;
  std::array<double, 21> buffer{};
  const DoubleArray times = times_of(t, "jet: t");
  if (times.ndim() == 0) {
    py::array_t<double> out({py::ssize_t{3}, cols});
    jet_at(trajectory, *times.data(), order, buffer.data());
    auto o = out.mutable_unchecked<2>();
    for (py::ssize_t k = 0; k < cols; ++k) {
      for (py::ssize_t a = 0; a < 3; ++a) o(a, k) = buffer[static_cast<std::size_t>(3 * k + a)];
    }
    return std::move(out);
  }
  const py::ssize_t n = times.size();
  py::array_t<double> out({n, py::ssize_t{3}, cols});
  auto o = out.mutable_unchecked<3>();
  const double* tp = times.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    jet_at(trajectory, tp[i], order, buffer.data());
    for (py::ssize_t k = 0; k < cols; ++k) {
      for (py::ssize_t a = 0; a < 3; ++a) o(i, a, k) = buffer[static_cast<std::size_t>(3 * k + a)];
    }
  }
  return std::move(out);
}

/// Every plan.csv column at the times `t` (default: the CLI's sample times at `rate` Hz).
py::dict sample(const PlanHandle& p, py::object t, double rate) {
  require_trajectory(p);
  const PlannedTrajectory& trajectory = p.result.trajectory;
  std::vector<double> times;
  if (t.is_none()) {
    if (!(std::isfinite(rate) && rate > 0.0)) {
      throw Error("sample: expected a rate > 0 [Hz], got " + std::to_string(rate));
    }
    const double t0 = p.scenario->scenario.problem.t0;
    times = cli::sample_times(t0, t0 + p.result.horizon, rate);
  } else {
    const DoubleArray a = times_of(t, "sample: t");
    times.assign(a.data(), a.data() + a.size());
  }
  const FlatnessMap map(p.scenario->scenario.problem.vehicle);
  const std::size_t n = times.size(), m = cli::kPlanCsvColumns.size();
  std::vector<py::array_t<double>> columns;
  std::vector<double*> data;
  for (std::size_t c = 0; c < m; ++c) {
    columns.emplace_back(static_cast<py::ssize_t>(n));
    data.push_back(columns.back().mutable_data());
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<double, 23> row = cli::plan_csv_row(times[i], trajectory.jet(times[i]), map);
    for (std::size_t c = 0; c < m; ++c) data[c][i] = row[c];
  }
  py::dict out;
  for (std::size_t c = 0; c < m; ++c) out[py::str(cli::kPlanCsvColumns[c])] = columns[c];
  return out;
}

std::shared_ptr<PlanHandle> run_plan(const std::shared_ptr<ScenarioHandle>& scenario,
                                     const py::object& solver) {
  auto handle = std::make_shared<ScenarioHandle>(*scenario);
  cli::Scenario& s = handle->scenario;
  if (!s.has_plan) {
    cli::LoadOptions o;
    o.require_plan = true;
    s = reload(*scenario, o);  // throws the CLI's "missing required key 'plan'"
  }
  if (!solver.is_none()) {
    const std::string name = py::str(solver);
    if (name != "ipopt" && name != "nlopt") {
      throw cli::InputError({"plan()", 0, 0},
                            "solver: expected 'ipopt' or 'nlopt', got '" + name + "'");
    }
    s.problem.solver.name = name;
  }
  // As the command-line tools do before any solve: one BLAS thread, deterministic iterations.
  set_blas_threads(1);
  auto plan = std::make_shared<PlanHandle>();
  plan->scenario = handle;
  try {
    py::gil_scoped_release release;
    plan->result = cli::run_planner(s.problem, s.planner);
  } catch (const Error& e) {
    throw Error(s.file + ": the planner rejected the problem: " + e.what());
  }
  return plan;
}

}  // namespace

void bind_plan(py::module_& m) {
  py::class_<TrajectoryHandle>(
      m, "Trajectory",
      "A planned trajectory of the flat outputs (x, y, z) [m]: Plan.trajectory. B-splines "
      "hold their end values outside [t0, tf].")
      .def_property_readonly(
          "t0", [](const TrajectoryHandle& h) { return h.trajectory().t0(); }, "Start time [s].")
      .def_property_readonly(
          "tf", [](const TrajectoryHandle& h) { return h.trajectory().tf(); }, "End time [s].")
      .def_property_readonly(
          "duration", [](const TrajectoryHandle& h) { return h.trajectory().duration(); },
          "tf - t0 [s].")
      .def_property_readonly(
          "kind",
          [](const TrajectoryHandle& h) {
            return h.trajectory().is_bspline() ? "bspline" : "full_collocation";
          },
          "'bspline' (plan.method flat: what the controllers track) or 'full_collocation'.")
      .def(
          "jet",
          [](const TrajectoryHandle& h, py::handle t, int order) {
            return jet_array(h.trajectory(), t, order);
          },
          py::arg("t"), py::arg("order") = 4,
          "The flat outputs and their derivatives at t [s]: an array (3, order + 1), row = "
          "axis x, y, z, column k = k-th derivative [m/s^k]; for an array of n times, (n, 3, "
          "order + 1). order <= 6 for a B-spline (Controller.step reads up to 6), <= 4 for a "
          "full-collocation trajectory.")
      .def("__repr__", [](const TrajectoryHandle& h) {
        return "<flatquad.Trajectory " +
               std::string(h.trajectory().is_bspline() ? "bspline" : "full_collocation") + " on [" +
               std::to_string(h.trajectory().t0()) + ", " + std::to_string(h.trajectory().tf()) +
               "] s>";
      });

  py::class_<PlanHandle, std::shared_ptr<PlanHandle>>(
      m, "Plan",
      "The planner's result for a scenario (plan()). Failures are statuses, not exceptions: "
      "check ok or status.")
      .def_property_readonly(
          "status", [](const PlanHandle& p) { return to_string(p.result.status); },
          "'verified', 'unverified', 'verification failed', 'solver failed' or 'invalid "
          "problem'.")
      .def_property_readonly(
          "verified", [](const PlanHandle& p) { return p.result.status == PlanStatus::kVerified; },
          "The solver converged and the dense check holds every constraint.")
      .def_property_readonly(
          "ok", [](const PlanHandle& p) { return usable(p.result); },
          "There is a trajectory: verified, or unverified with verify.on_violation: warn.")
      .def_property_readonly(
          "message", [](const PlanHandle& p) { return p.result.message; },
          "The planner's one-line message.")
      .def_property_readonly(
          "failure_reason",
          [](const PlanHandle& p) {
            return usable(p.result) ? std::string() : cli::plan_failure_reason(p.result);
          },
          "Why the plan is not usable, as flatquad-plan prints it ('' when ok).")
      .def_property_readonly(
          "method", [](const PlanHandle& p) { return to_string(p.result.method); },
          "'flat' or 'full_collocation'.")
      .def_property_readonly(
          "solver", [](const PlanHandle& p) { return p.scenario->scenario.problem.solver.name; },
          "The NLP backend that ran: 'ipopt' or 'nlopt'.")
      .def_property_readonly(
          "objective", [](const PlanHandle& p) { return p.result.objective; },
          "The cost's value at the solution.")
      .def_property_readonly(
          "horizon", [](const PlanHandle& p) { return p.result.horizon; }, "tf - t0 [s].")
      .def_property_readonly(
          "t0", [](const PlanHandle& p) { return p.scenario->scenario.problem.t0; },
          "Start time [s].")
      .def_property_readonly(
          "tf",
          [](const PlanHandle& p) { return p.scenario->scenario.problem.t0 + p.result.horizon; },
          "End time [s].")
      .def_property_readonly(
          "iterations", [](const PlanHandle& p) { return p.result.total_iterations; },
          "Solver iterations over all solves.")
      .def_property_readonly(
          "solves", [](const PlanHandle& p) { return p.result.solves; },
          "1 + refinement re-solves (+ multi-starts).")
      .def_property_readonly(
          "setup_seconds", [](const PlanHandle& p) { return p.result.setup_seconds; },
          "Time spent building the NLPs [s].")
      .def_property_readonly(
          "solve_seconds", [](const PlanHandle& p) { return p.result.solve_seconds; },
          "Time spent inside the solver [s].")
      .def_property_readonly(
          "report", [](const PlanHandle& p) { return report_dict(p.result.verification); },
          "The dense check between collocation points: passed, grid_points, tolerance, worst "
          "and per_constraint (dicts of constraint, time [s], violation in the constraint's "
          "units (<= 0: satisfied), depth [m]), min_obstacle_clearance [m], closest_obstacle, "
          "closest_obstacle_time [s].")
      .def_property_readonly(
          "trajectory",
          [](const std::shared_ptr<PlanHandle>& p) -> py::object {
            if (!usable(p->result)) return py::none();
            return py::cast(TrajectoryHandle{p});
          },
          "The planned Trajectory, or None when the plan is not ok.")
      .def(
          "summary",
          [](const PlanHandle& p) {
            return py::module_::import("json").attr("loads")(
                cli::plan_summary_json(p.scenario->scenario, p.result, run_info(p)));
          },
          "The JSON plan summary of flatquad-plan --summary, as a dict.")
      .def(
          "sample",
          [](const PlanHandle& p, py::object t, double rate) { return sample(p, t, rate); },
          py::arg("t") = py::none(), py::arg("rate") = 100.0,
          "Every column of plan.csv (t, x, y, z, vx .. sz, theta, phi, theta_dot, phi_dot, u1, "
          "u2, u3) as a dict of arrays, at the times t [s], or by default at the CLI's sample "
          "times on [t0, tf] at `rate` Hz. Bit for bit what flatquad-plan writes.")
      .def(
          "jet",
          [](const PlanHandle& p, py::handle t, int order) {
            require_trajectory(p);
            return jet_array(p.result.trajectory, t, order);
          },
          py::arg("t"), py::arg("order") = 4, "Trajectory.jet of the planned trajectory.")
      .def(
          "to_csv",
          [](const PlanHandle& p, const std::string& path, double rate) {
            require_trajectory(p);
            if (!(std::isfinite(rate) && rate > 0.0)) {
              throw Error("to_csv: expected a rate > 0 [Hz], got " + std::to_string(rate));
            }
            const PlannedTrajectory& planned = p.result.trajectory;
            const double t0 = p.scenario->scenario.problem.t0;
            cli::write_file_atomically(
                path,
                cli::plan_csv([&planned](double t) { return planned.jet(t); }, t0,
                              t0 + p.result.horizon, p.scenario->scenario.problem.vehicle, rate));
          },
          py::arg("path"), py::arg("rate") = 100.0,
          "Writes plan.csv as flatquad-plan -o does (atomically).")
      .def(
          "to_json",
          [](const PlanHandle& p, const std::string& path) {
            cli::write_file_atomically(
                path, cli::plan_summary_json(p.scenario->scenario, p.result, run_info(p)));
          },
          py::arg("path"),
          "Writes the plan summary as flatquad-plan --summary does (atomically); "
          "flatquad-track --plan reloads it.")
      .def("__repr__", [](const PlanHandle& p) {
        return "<flatquad.Plan '" + p.scenario->scenario.name + "' " + to_string(p.result.status) +
               ", objective " + std::to_string(p.result.objective) + ", horizon " +
               std::to_string(p.result.horizon) + " s>";
      });

  m.def("plan", &run_plan, py::arg("scenario"), py::arg("solver") = py::none(),
        R"doc(Plans the scenario's trajectory (its plan section), as flatquad-plan does.

solver: 'ipopt' or 'nlopt' to override plan.solver.name. The GIL is released while the
planner runs. Solver and verification failures are statuses of the returned Plan; a scenario
without a plan section raises ScenarioError, a problem the planner cannot build
flatquad.Error.)doc");
}

}  // namespace flatquad::python
