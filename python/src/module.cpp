// flatquad._flatquad: the extension module behind the Python package `flatquad`
// (python/flatquad/__init__.py re-exports it; docs/python.md).
#include "bindings.hpp"

PYBIND11_MODULE(_flatquad, m) {
  m.doc() =
      "Flatness-based quadrotor trajectory planning and robust tracking control (the C++ "
      "library flatquad, with the command-line tools' scenario loader). See docs/python.md.";
  namespace python = flatquad::python;
  python::check_numpy_abi();
  python::bind_errors(m);
  python::bind_scenario(m);
  python::bind_plan(m);
  python::bind_track(m);
  python::bind_controller(m);
}
