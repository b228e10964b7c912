# The Python package `flatquad` (docs/python.md): one extension module, flatquad._flatquad, over
# the command-line tools' scenario loader and their planner and tracking bridges
# (flatquad_cli_core), so that Python sees the same validation, messages and numbers as the CLI.
# pip builds it through scikit-build-core (pyproject.toml); a plain CMake build builds it too.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# pybind11 >= 2.12: the first that reads the arrays of NumPy 2 (older ones read them with NumPy
# 1's layout and return wrong numbers without an error; Debian 12's pybind11-dev is 2.10). pip
# installs it from PyPI into its build environment (pyproject.toml), whose site-packages
# scikit-build-core puts on CMAKE_PREFIX_PATH; a plain CMake build takes -Dpybind11_DIR (what
# `python -m pybind11 --cmakedir` prints; scripts/test.sh), or finds the pybind11 that
# Python_EXECUTABLE imports. A configuration file of an older pybind11 is passed over. Without
# one, pip fails; a CMake build leaves the module out with a warning (the C++ tree still builds).
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
  OUTPUT_VARIABLE FLATQUAD_PYBIND11_HINT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 2.12 CONFIG HINTS ${FLATQUAD_PYBIND11_HINT})
if(NOT pybind11_FOUND)
  string(CONCAT FLATQUAD_PYBIND11_MISSING
    "flatquad Python package: needs pybind11 >= 2.12 (NumPy 2 support; Debian 12's "
    "pybind11-dev is 2.10). `pip install .` takes it from PyPI; for a CMake build, pip install "
    "'pybind11>=2.12' (in a virtual environment) and configure with "
    "-Dpybind11_DIR=\"$(python -m pybind11 --cmakedir)\" as scripts/test.sh does")
  if(DEFINED SKBUILD)
    message(FATAL_ERROR "${FLATQUAD_PYBIND11_MISSING}")
  endif()
  message(WARNING "${FLATQUAD_PYBIND11_MISSING}; the module flatquad_python is not built "
    "(-DFLATQUAD_BUILD_PYTHON=OFF silences this)")
  return()
endif()
message(STATUS "flatquad Python package: pybind11 ${pybind11_VERSION} (${pybind11_DIR})")

# NO_EXTRAS: no link-time optimization (a serial LTO link costs more build time than the thin
# binding layer could gain).
pybind11_add_module(flatquad_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/errors.cpp
  src/mapping_yaml.cpp
  src/scenario_binding.cpp
  src/plan_binding.cpp
  src/track_binding.cpp
  src/controller_binding.cpp)
set_target_properties(flatquad_python PROPERTIES OUTPUT_NAME _flatquad)
target_link_libraries(flatquad_python PRIVATE flatquad_cli_core flatquad_warnings)

# The wheel: the extension next to the pure-Python files of python/flatquad (pyproject.toml's
# wheel.packages). Only this component goes into it.
install(TARGETS flatquad_python LIBRARY DESTINATION flatquad COMPONENT python)
