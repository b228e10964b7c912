// A Python mapping as YAML text, so that load_scenario(dict) runs the scenario loader of the
// command-line tools on exactly what the dict says: strings are always quoted (a Python "0.5"
// stays a string, as a quoted YAML scalar does), floats keep every bit (17 significant digits),
// NaN and infinities become .nan and .inf (which the loader rejects with its usual message).
#include <Python.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "bindings.hpp"

namespace flatquad::python {

namespace {

[[noreturn]] void cannot_express(const std::string& file, const std::string& path,
                                 py::handle value) {
  const std::string type = py::str(py::type::handle_of(value).attr("__name__"));
  throw cli::InputError({file, 0, 0},
                        (path.empty() ? std::string("(top level)") : path) +
                            ": expected a mapping, a list, a string, a number, a boolean or "
                            "None, got a value of type " +
                            type);
}

void emit(YAML::Emitter& out, py::handle value, const std::string& path, const std::string& file) {
  if (value.is_none()) {
    out << YAML::Null;
  } else if (py::hasattr(value, "dtype") && py::hasattr(value, "ndim") &&
             value.attr("ndim").cast<int>() == 0) {
    emit(out, value.attr("item")(), path, file);  // NumPy scalars as the Python scalars they hold
  } else if (py::hasattr(value, "ndim") && py::hasattr(value, "tolist")) {
    emit(out, value.attr("tolist")(), path, file);  // NumPy arrays as nested lists
  } else if (PyBool_Check(value.ptr())) {
    out << (value.ptr() == Py_True);
  } else if (py::isinstance<py::str>(value)) {
    out << YAML::DoubleQuoted << value.cast<std::string>();
  } else if (PyIndex_Check(value.ptr()) && !PyFloat_Check(value.ptr())) {
    // int and NumPy integers: written as they are (arbitrary size; the loader checks range).
    out << std::string(py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()))));
  } else if (PyFloat_Check(value.ptr())) {
    out << PyFloat_AS_DOUBLE(value.ptr());
  } else if (PyMapping_Check(value.ptr()) && py::hasattr(value, "items")) {
    out << YAML::BeginMap;
    for (py::handle item : value.attr("items")()) {
      const py::tuple kv = py::reinterpret_borrow<py::tuple>(item);
      if (!py::isinstance<py::str>(kv[0])) {
        throw cli::InputError({file, 0, 0}, (path.empty() ? std::string("(top level)") : path) +
                                                ": expected string keys, got the key " +
                                                std::string(py::repr(kv[0])));
      }
      const std::string key = kv[0].cast<std::string>();
      out << YAML::Key << YAML::DoubleQuoted << key << YAML::Value;
      emit(out, kv[1], path.empty() ? key : path + "." + key, file);
    }
    out << YAML::EndMap;
  } else if (py::isinstance<py::sequence>(value)) {
    out << YAML::BeginSeq;
    std::size_t i = 0;
    for (py::handle item : value) {
      emit(out, item, path + "[" + std::to_string(i) + "]", file);
      ++i;
    }
    out << YAML::EndSeq;
  } else if (py::hasattr(value, "__float__")) {
    out << static_cast<double>(py::float_(py::reinterpret_borrow<py::object>(value)));
  } else {
    cannot_express(file, path, value);
  }
}

}  // namespace

std::string mapping_to_yaml(py::handle mapping, const std::string& file) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  emit(out, mapping, "", file);
  if (!out.good()) {
    throw cli::InputError({file, 0, 0}, "(top level): cannot write the mapping as YAML: " +
                                            std::string(out.GetLastError()));
  }
  return std::string(out.c_str()) + "\n";
}

}  // namespace flatquad::python
