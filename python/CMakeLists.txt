# The Python package `flatquad` (docs/python.md): one extension module, flatquad._flatquad, over
# the command-line tools' scenario loader and their planner and tracking bridges
# (flatquad_cli_core), so that Python sees the same validation, messages and numbers as the CLI.
# pip builds it through scikit-build-core (pyproject.toml); a plain CMake build builds it too.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "flatquad Python package: pybind11 not found (Debian: pybind11-dev, which "
    "scripts/install-deps.sh installs), or configure with -DFLATQUAD_BUILD_PYTHON=OFF")
endif()

# NO_EXTRAS: no link-time optimization (a serial LTO link costs more build time than the thin
# binding layer could gain).
pybind11_add_module(flatquad_python MODULE NO_EXTRAS
  src/module.cpp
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
