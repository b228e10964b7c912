// flatquad.track and flatquad.Track: the tracking bridge of the CLI (src/cli/backends.hpp,
// run_tracking) for each controller with the GIL released, with the flown path's clearance, the
// CSV rows and the summary.json entry written by the CLI's own code (src/cli/track_report.hpp).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <vector>

#include "atomic_file.hpp"
#include "backends.hpp"
#include "bindings.hpp"
#include "number_format.hpp"
#include "plan_io.hpp"
#include "track_report.hpp"
#include "yaml_view.hpp"

namespace flatquad::python {

namespace {

struct TrackHandle {
  cli::TrackOutcome outcome;
  VehicleParameters vehicle;
};

std::vector<ControllerKind> controller_list(const py::handle& controllers) {
  std::vector<std::string> names;
  for (const ControllerKind k : kControllerKinds) names.emplace_back(to_string(k));
  std::vector<ControllerKind> out;
  const bool single = py::isinstance<py::str>(controllers);
  py::list items;
  if (single) {
    items.append(controllers);
  } else {
    items = py::list(py::reinterpret_borrow<py::object>(controllers));
  }
  for (py::handle item : items) {
    const std::string name = py::str(item);
    ControllerKind kind = ControllerKind::kFeedback;
    if (!controller_kind_from_string(name, &kind)) {
      const std::string hint = cli::closest_match(name, names);
      throw cli::InputError({"track()", 0, 0},
                            "controllers: expected " + cli::join_alternatives(names) + ", got '" +
                                name + "'" +
                                (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    if (std::find(out.begin(), out.end(), kind) == out.end()) out.push_back(kind);
  }
  if (out.empty()) {
    throw cli::InputError({"track()", 0, 0}, "controllers: expected at least one controller");
  }
  return out;
}

/// The reference a Plan or a Trajectory holds: the B-spline of a flat plan.
FlatTrajectory reference_of(const py::handle& plan) {
  std::shared_ptr<PlanHandle> p;
  try {
    p = plan.cast<std::shared_ptr<PlanHandle>>();
  } catch (const py::cast_error&) {
    throw Error("track: expected a Plan (from flatquad.plan()), got " +
                std::string(py::str(py::type::handle_of(plan).attr("__name__"))));
  }
  const PlanResult& r = p->result;
  const bool usable = r.status == PlanStatus::kVerified || r.status == PlanStatus::kUnverified;
  if (!usable || !r.has_trajectory()) {
    throw Error(p->scenario->scenario.file + ": planning failed: " +
                cli::status_with_message(to_string(r.status), r.message) + "; nothing to track");
  }
  if (!r.trajectory.is_bspline()) {
    throw Error(p->scenario->scenario.file +
                ": track: expected a flat (B-spline) plan, got a full-collocation one "
                "(plan.method: flat)");
  }
  return r.trajectory.bspline();
}

std::vector<TrackHandle> run_track(const ScenarioHandle& scenario, const py::handle& plan,
                                   const py::handle& controllers) {
  cli::Scenario s = scenario.scenario;
  if (!s.has_track) {
    cli::LoadOptions o;
    o.require_plan = false;
    o.require_track = true;
    s = reload(scenario, o);  // throws the CLI's "missing required key 'track'"
  }
  if (s.track.replan.enabled) {
    // never silently the single plan for a scenario that asks for replanning
    throw Error(s.file +
                ": track.replan (replanning in the loop) is not available from flatquad.track; "
                "run flatquad-track on the scenario, or remove track.replan to track the plan");
  }
  const std::vector<ControllerKind> kinds =
      controllers.is_none() ? s.track.controllers : controller_list(controllers);
  const FlatTrajectory reference = reference_of(plan);
  std::vector<TrackHandle> out;
  {
    py::gil_scoped_release release;
    for (const ControllerKind kind : kinds) {
      TrackHandle h;
      h.vehicle = s.problem.vehicle;
      cli::TrackOutcome& o = h.outcome;
      o.controller = kind;
      try {
        o.result = cli::run_tracking(s.track, kind, s.problem.vehicle, reference);
      } catch (const Error& e) {
        o.error = e.what();
      }
      const auto& bounds = s.problem.bounds;
      o.clearance =
          flown_path_clearance(o.result.samples, s.problem.obstacles, s.problem.safety_margin,
                               bounds.position_min, bounds.position_max);
      o.fail_on_collision = s.track.fail_on_collision;
      out.push_back(std::move(h));
    }
  }
  return out;
}

py::dict entry_dict(const TrackHandle& h) {
  return py::module_::import("json").attr("loads")(cli::json_text(cli::outcome_json(h.outcome)));
}

py::dict columns_dict(const TrackHandle& h) {
  const std::vector<std::string> names = cli::track_csv_columns(h.outcome.controller);
  const auto& samples = h.outcome.result.samples;
  std::vector<py::array_t<double>> columns;
  std::vector<double*> data;
  for (std::size_t c = 0; c < names.size(); ++c) {
    columns.emplace_back(static_cast<py::ssize_t>(samples.size()));
    data.push_back(columns.back().mutable_data());
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::vector<double> row = cli::track_csv_row(samples[i], h.outcome.controller, h.vehicle);
    for (std::size_t c = 0; c < names.size(); ++c) data[c][i] = row[c];
  }
  py::dict out;
  for (std::size_t c = 0; c < names.size(); ++c) out[py::str(names[c])] = columns[c];
  return out;
}

}  // namespace

void bind_track(py::module_& m) {
  py::class_<TrackHandle>(m, "Track",
                          "One controller's closed-loop run (track()): the columns of "
                          "track_<name>.csv as arrays and the entry of summary.json.")
      .def_property_readonly(
          "name", [](const TrackHandle& h) { return to_string(h.outcome.controller); },
          "The controller: 'fb', 'ff', 'rfb', 'rff', 'fb_dob' or 'ff_dob'.")
      .def_property_readonly(
          "status", [](const TrackHandle& h) { return h.outcome.status(); },
          "'ok', 'collided', 'diverged', 'controller domain guard', ... or 'not started'.")
      .def_property_readonly(
          "ok", [](const TrackHandle& h) { return h.outcome.ok(); },
          "The run completed (and did not collide when track.fail_on_collision is set).")
      .def_property_readonly(
          "message",
          [](const TrackHandle& h) {
            return h.outcome.error.empty() ? h.outcome.result.message : h.outcome.error;
          },
          "Why the run stopped or could not start ('' when ok).")
      .def_property_readonly(
          "columns",
          [](const TrackHandle& h) { return cli::track_csv_columns(h.outcome.controller); },
          "The column names, in the CSV's order.")
      .def_property_readonly("data", &columns_dict,
                             "Every column of track_<name>.csv as a dict of arrays: t [s], "
                             "x_ref .. z_ref, x .. phi_dot (the true plant state), u1 [N], u2, "
                             "u3 [N m], ex .. ez [m], and for fb_dob, ff_dob dx_hat .. dphi_hat "
                             "[N]. Bit for bit what flatquad-track writes.")
      .def(
          "__getitem__",
          [](const TrackHandle& h, const std::string& column) {
            const py::dict d = columns_dict(h);
            if (!d.contains(column)) {
              throw py::key_error(
                  "no column '" + column + "' (columns: " +
                  cli::join_alternatives(cli::track_csv_columns(h.outcome.controller)) + ")");
            }
            return py::object(d[py::str(column)]);
          },
          py::arg("column"), "One column of data.")
      .def_property_readonly(
          "summary", &entry_dict,
          "This controller's entry of flatquad-track's summary.json, as a dict (status, "
          "metrics, clearance, integrator, ...; csv is '').")
      .def_property_readonly(
          "metrics",
          [](const TrackHandle& h) {
            const py::dict entry = entry_dict(h);
            return py::object(entry["metrics"]);
          },
          "summary['metrics']: rms_error, max_abs_error [m], rms_error_3d, max_error_3d [m], "
          "rms_velocity_error [m/s], max_abs_input, control_effort, control_effort_total.")
      .def(
          "to_csv",
          [](const TrackHandle& h, const std::string& path) {
            cli::write_file_atomically(
                path, cli::track_csv(h.outcome.result, h.outcome.controller, h.vehicle));
          },
          py::arg("path"), "Writes track_<name>.csv as flatquad-track does (atomically).")
      .def("__repr__", [](const TrackHandle& h) {
        return "<flatquad.Track " + std::string(to_string(h.outcome.controller)) + " " +
               h.outcome.status() + ", " + std::to_string(h.outcome.result.samples.size()) +
               " samples>";
      });

  m.def(
      "track",
      [](const std::shared_ptr<ScenarioHandle>& scenario, py::handle plan, py::handle controllers) {
        std::vector<TrackHandle> runs = run_track(*scenario, plan, controllers);
        py::dict out;
        for (TrackHandle& h : runs) {
          const std::string name = to_string(h.outcome.controller);
          out[py::str(name)] = py::cast(std::move(h));
        }
        return out;
      },
      py::arg("scenario"), py::arg("plan"), py::arg("controllers") = py::none(),
      R"doc(Tracks the plan with the scenario's controllers on its plant (its track section),
as flatquad-track does: a dict from controller name to Track, in run order.

controllers: a name or a list of names ('fb', 'ff', 'rfb', 'rff', 'fb_dob', 'ff_dob') to
override track.controllers. The GIL is released while the simulations run. A failed run is a
Track whose status says why; a scenario without a track section raises ScenarioError, a plan
without a B-spline trajectory flatquad.Error.)doc");
}

}  // namespace flatquad::python
