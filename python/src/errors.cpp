// flatquad.Error and flatquad.ScenarioError: the library's boundary exception (flatquad::Error)
// and a bad scenario (cli::InputError), both ValueErrors, the latter with the parts of the
// CLI's message as attributes (file, line, column, key, message).
#include <Python.h>

#include "bindings.hpp"

namespace flatquad::python {

namespace {

PyObject* g_error = nullptr;           // flatquad.Error (ValueError)
PyObject* g_scenario_error = nullptr;  // flatquad.ScenarioError (flatquad.Error)

py::object optional_position(int value) {
  return value > 0 ? py::object(py::int_(value)) : py::object(py::none());
}

void set_scenario_error(const cli::InputError& e) {
  py::object type = py::reinterpret_borrow<py::object>(g_scenario_error);
  py::object exc = type(py::str(e.what()));
  exc.attr("file") = py::str(e.where().file);
  exc.attr("line") = optional_position(e.where().line);
  exc.attr("column") = optional_position(e.where().column);
  exc.attr("key") = py::str(key_of(e));
  exc.attr("message") = py::str(e.message());
  PyErr_SetObject(g_scenario_error, exc.ptr());
}

}  // namespace

std::string key_of(const cli::InputError& e) {
  const std::string& m = e.message();
  const std::size_t colon = m.find(": ");
  return colon == std::string::npos ? m : m.substr(0, colon);
}

void raise_scenario_error(const cli::InputError& e) {
  set_scenario_error(e);
  throw py::error_already_set();
}

void bind_errors(py::module_& m) {
  g_error = PyErr_NewExceptionWithDoc(
      "flatquad.Error",
      "An option or value the library rejects (flatquad::Error in C++). A ValueError.",
      PyExc_ValueError, nullptr);
  g_scenario_error = PyErr_NewExceptionWithDoc(
      "flatquad.ScenarioError",
      "A bad scenario (file or mapping): the message the command-line tools print, "
      "'<file>:<line>:<column>: <key path>: expected <what>, got <what came>'. Attributes: "
      "file, line and column (None when unknown), key (the key path, e.g. "
      "'plan.spline.order') and message (the part after the location). A flatquad.Error, "
      "so a ValueError.",
      g_error, nullptr);
  if (g_error == nullptr || g_scenario_error == nullptr) throw py::error_already_set();
  // The module keeps a reference to each type for the life of the interpreter.
  m.add_object("Error", py::reinterpret_borrow<py::object>(g_error));
  m.add_object("ScenarioError", py::reinterpret_borrow<py::object>(g_scenario_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cli::InputError& e) {
      set_scenario_error(e);
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

}  // namespace flatquad::python
