# Command-line front end: flatquad-plan, flatquad-track (see docs/cli.md).
#
# flatquad_cli_core is a static library with everything the two executables share: the scenario
# loader and its validation, the CSV and JSON writers and readers, atomic output files and the
# bridges to the planner and the closed-loop simulation. Tests and fuzzers link it directly.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_library(flatquad_cli_core STATIC
  atomic_file.cpp
  backends.cpp
  number_format.cpp
  plan_io.cpp
  scenario_loader.cpp
  track_report.cpp
  yaml_view.cpp)
target_include_directories(flatquad_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flatquad_cli_core
  PUBLIC flatquad::flatquad flatquad::muparser yaml-cpp
  PRIVATE flatquad_warnings)
# The planner needs Ipopt and NLopt, the closed loop CVODE, the disturbances muParser.
foreach(component ipopt nlopt cvode muparser)
  if(NOT TARGET flatquad::${component})
    message(FATAL_ERROR "flatquad CLI: the ${component} component is required "
      "(scripts/install-deps.sh installs it), or configure with -DFLATQUAD_BUILD_CLI=OFF")
  endif()
endforeach()
target_link_libraries(flatquad_cli_core PUBLIC flatquad::ipopt flatquad::nlopt flatquad::cvode)
set_target_properties(flatquad_cli_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(flatquad-plan plan_main.cpp)
target_link_libraries(flatquad-plan PRIVATE flatquad_cli_core CLI11::CLI11 flatquad_warnings)

add_executable(flatquad-track track_main.cpp)
target_link_libraries(flatquad-track PRIVATE flatquad_cli_core CLI11::CLI11 flatquad_warnings)

if(FLATQUAD_INSTALL)
  install(TARGETS flatquad-plan flatquad-track RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
