# Command-line front end: flatquad-plan, flatquad-track (see docs/cli.md).
#
# Two static libraries hold what the executables share:
# - flatquad_cli_io: the scenario loader and its validation, the CSV and JSON writers and readers,
#   the tracking report and atomic output files. No solver: the fuzzers link only this.
# - flatquad_cli_core: flatquad_cli_io plus the bridges to the planner (backend_plan.cpp) and to
#   the closed-loop simulation (backend_track.cpp), one translation unit each so that the
#   heaviest code compiles in parallel. Tests link one or the other.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_library(flatquad_cli_io STATIC
  atomic_file.cpp
  json_output.cpp
  number_format.cpp
  obstacle_path.cpp
  plan_io.cpp
  scenario_loader.cpp
  track_report.cpp
  yaml_view.cpp)
target_include_directories(flatquad_cli_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The loader parses disturbance expressions (muParser); the report and the scenario types use
# the closed-loop and CVODE headers.
foreach(component cvode muparser ipopt nlopt)
  if(NOT TARGET flatquad::${component})
    message(FATAL_ERROR "flatquad CLI: the ${component} component is required "
      "(scripts/install-deps.sh installs it), or configure with -DFLATQUAD_BUILD_CLI=OFF")
  endif()
endforeach()
target_link_libraries(flatquad_cli_io
  PUBLIC flatquad::flatquad flatquad::muparser flatquad::cvode yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE flatquad_warnings)
set_target_properties(flatquad_cli_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(flatquad_cli_core STATIC backend_plan.cpp backend_track.cpp track_replan.cpp)
target_link_libraries(flatquad_cli_core
  PUBLIC flatquad_cli_io flatquad_compiled flatquad::ipopt flatquad::nlopt flatquad::cvode
  PRIVATE flatquad_warnings)
set_target_properties(flatquad_cli_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(flatquad-plan plan_main.cpp)
target_link_libraries(flatquad-plan PRIVATE flatquad_cli_core CLI11::CLI11 flatquad_warnings)

add_executable(flatquad-track track_main.cpp)
target_link_libraries(flatquad-track PRIVATE flatquad_cli_core CLI11::CLI11 flatquad_warnings)

if(FLATQUAD_INSTALL)
  install(TARGETS flatquad-plan flatquad-track RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# flatquad-campaign (docs/campaign.md): Monte Carlo campaigns over the two bridges above. Its
# units are a library of their own so that the tests link them directly.
add_library(flatquad_campaign STATIC
  campaign_merge.cpp
  campaign_output.cpp
  campaign_pool.cpp
  campaign_random.cpp
  campaign_results.cpp
  campaign_runner.cpp
  campaign_scenario.cpp
  campaign_scene.cpp
  campaign_spec.cpp
  campaign_stats.cpp
  campaign_summary.cpp
  campaign_tree.cpp)
target_link_libraries(flatquad_campaign PUBLIC flatquad_cli_core PRIVATE flatquad_warnings)
find_package(Threads REQUIRED)
target_link_libraries(flatquad_campaign PUBLIC Threads::Threads)
target_compile_definitions(flatquad_campaign PRIVATE
  FLATQUAD_VERSION="${PROJECT_VERSION}"
  FLATQUAD_PLOT_CAMPAIGN_SOURCE="${PROJECT_SOURCE_DIR}/scripts/plot_campaign.py")
set_target_properties(flatquad_campaign PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(flatquad-campaign campaign_main.cpp)
target_link_libraries(flatquad-campaign PRIVATE flatquad_campaign CLI11::CLI11 flatquad_warnings)

if(FLATQUAD_INSTALL)
  install(TARGETS flatquad-campaign RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_campaign.py
    DESTINATION ${CMAKE_INSTALL_DATADIR}/flatquad)
endif()
