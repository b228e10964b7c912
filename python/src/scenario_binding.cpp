// flatquad.load_scenario and flatquad.Scenario: the CLI's scenario loader (src/cli/scenario.hpp)
// on a file or on a Python mapping written as YAML (mapping_yaml.cpp).
#include <fstream>
#include <sstream>

#include "bindings.hpp"

namespace flatquad::python {

namespace {

constexpr const char* kMappingFile = "<mapping>";

/// What load_scenario() asks: every section that is present is validated, none is required
/// (plan() and track() require theirs, with the CLI's message, through reload()).
cli::LoadOptions no_requirements() {
  cli::LoadOptions o;
  o.require_plan = false;
  o.require_track = false;
  return o;
}

std::shared_ptr<ScenarioHandle> load(py::handle source) {
  auto handle = std::make_shared<ScenarioHandle>();
  if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(source));
    handle->scenario = cli::load_scenario_file(path, no_requirements());
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    handle->text = text.str();
  } else {
    handle->text = mapping_to_yaml(source, kMappingFile);
    handle->scenario = cli::load_scenario_text(handle->text, kMappingFile, no_requirements());
  }
  return handle;
}

py::dict vehicle_dict(const VehicleParameters& v) {
  py::dict d;
  d["mass"] = v.mass;
  d["inertia"] = py::make_tuple(v.inertia_x, v.inertia_y, v.inertia_z);
  d["arm_length"] = v.arm_length;
  d["gravity"] = v.gravity;
  return d;
}

}  // namespace

cli::Scenario reload(const ScenarioHandle& s, const cli::LoadOptions& options) {
  return cli::load_scenario_text(s.text, s.scenario.file, options);
}

void bind_scenario(py::module_& m) {
  py::class_<ScenarioHandle, std::shared_ptr<ScenarioHandle>>(
      m, "Scenario",
      "A scenario (docs/scenario.md), validated by the command-line tools' loader. Immutable; "
      "made by load_scenario().")
      .def_property_readonly(
          "name", [](const ScenarioHandle& s) { return s.scenario.name; }, "The scenario's name.")
      .def_property_readonly(
          "file", [](const ScenarioHandle& s) { return s.scenario.file; },
          "The path it was loaded from, or '<mapping>'.")
      .def_property_readonly(
          "has_plan", [](const ScenarioHandle& s) { return s.scenario.has_plan; },
          "Whether it has a plan section (plan() needs one).")
      .def_property_readonly(
          "has_track", [](const ScenarioHandle& s) { return s.scenario.has_track; },
          "Whether it has a track section (track() needs one).")
      .def_property_readonly(
          "controllers",
          [](const ScenarioHandle& s) {
            py::list names;
            for (const ControllerKind k : s.scenario.track.controllers) names.append(to_string(k));
            return names;
          },
          "track.controllers: the controllers track() runs by default.")
      .def_property_readonly(
          "vehicle",
          [](const ScenarioHandle& s) { return vehicle_dict(s.scenario.problem.vehicle); },
          "The vehicle: mass [kg], inertia (Ix, Iy, Iz) [kg m^2], arm_length [m], gravity "
          "[m/s^2].")
      .def_property_readonly(
          "t0", [](const ScenarioHandle& s) { return s.scenario.problem.t0; },
          "The plan's start time [s].")
      .def_property_readonly(
          "text", [](const ScenarioHandle& s) { return s.text; },
          "The YAML text the loader read (for a mapping: the mapping written as YAML).")
      .def("__repr__", [](const ScenarioHandle& s) {
        return "<flatquad.Scenario '" + s.scenario.name + "' from " + s.scenario.file + ">";
      });

  m.def(
      "load_scenario", [](py::handle source) { return load(source); }, py::arg("source"),
      R"doc(Loads a scenario: a path (str or os.PathLike) to a YAML file, or a mapping with
the same structure as the YAML (a dict, as yaml.safe_load would give).

The loader is the command-line tools' own: the same validation and the same messages. Every
section present is validated; plan() and track() require theirs.

Raises ScenarioError (a ValueError) naming the file, line, column and key path, e.g.
"s.yaml:6:33: plan.spline.order: expected an integer in [5, 16], got 3". For a mapping the
file is '<mapping>' and the line and column are those of the mapping written as YAML
(Scenario.text).)doc");
}

}  // namespace flatquad::python
