// The pieces of the extension module flatquad._flatquad (docs/python.md) that its translation
// units share: the objects Python holds and the helpers that turn C++ errors into Python ones.
// Everything numeric goes through the command-line tools' own code (src/cli): the scenario
// loader, run_planner, run_tracking and the CSV and JSON writers, so Python and the CLI agree
// bit for bit.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>

// pybind11 2.12 is the first that reads the dtypes of NumPy 2 (and still NumPy 1's): 2.10 reads
// a float64's item size as 0 there, and every array made by array_t(n) as its first element
// (docs/python.md). python/CMakeLists.txt requires the version; this is for any other build.
#if PYBIND11_VERSION_HEX < 0x020C0000
#error "the flatquad Python package needs pybind11 >= 2.12 (NumPy 2 support)"
#endif

#include "flatquad/planning/plan_result.hpp"
#include "input_error.hpp"
#include "scenario.hpp"

namespace flatquad::python {

namespace py = pybind11;

/// A loaded scenario with the text it came from (to re-run the loader with the requirements of
/// plan() or track(), which then reports exactly what the CLI would).
struct ScenarioHandle {
  cli::Scenario scenario;
  std::string text;
};

/// A plan: the planner's result for a scenario, and the solver it ran.
struct PlanHandle {
  std::shared_ptr<const ScenarioHandle> scenario;
  PlanResult result;
};

/// "<key path>" of an InputError's message ("plan.spline.order: expected ..." ->
/// "plan.spline.order").
std::string key_of(const cli::InputError& e);

/// Raises flatquad.ScenarioError for `e` (sets the Python error and throws error_already_set).
[[noreturn]] void raise_scenario_error(const cli::InputError& e);

/// Checks at import (arrays.cpp; array arguments go through arrays.hpp) that NumPy's arrays are
/// what this build of pybind11 reads (an array written through the C++ side reads back the same
/// from Python): raises ImportError otherwise, so that a module built against a pybind11 without
/// support for the running NumPy fails loudly instead of returning wrong numbers.
void check_numpy_abi();

/// YAML text of a Python mapping (dict, list, str, bool, int, float, None and NumPy scalars and
/// arrays), for the scenario loader. Throws InputError (file `file`) naming the key path of a
/// value it cannot express.
std::string mapping_to_yaml(py::handle mapping, const std::string& file);

/// The scenario again with the requirements of a command (LoadOptions): throws InputError with
/// the CLI's message when a required section is missing.
cli::Scenario reload(const ScenarioHandle& s, const cli::LoadOptions& options);

void bind_errors(py::module_& m);
void bind_scenario(py::module_& m);
void bind_plan(py::module_& m);
void bind_track(py::module_& m);
void bind_controller(py::module_& m);

}  // namespace flatquad::python
