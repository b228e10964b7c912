# Tests of the command-line tools: the scenario loader and file formats (linked directly), and the
# real executables run as child processes (their paths come from generator expressions).
if(TARGET flatquad-plan AND TARGET flatquad-track)
  set(cli_exes
    FLATQUAD_PLAN_EXE="$<TARGET_FILE:flatquad-plan>"
    FLATQUAD_TRACK_EXE="$<TARGET_FILE:flatquad-track>"
    FLATQUAD_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

  flatquad_add_test(test_cli_bad_scenarios LABEL fast SOURCES test_bad_scenarios.cpp
    LIBS flatquad_cli_io)
  target_compile_definitions(test_cli_bad_scenarios PRIVATE ${cli_exes})
  add_dependencies(test_cli_bad_scenarios flatquad-plan flatquad-track)

  # Plans and simulates for real (several seconds; minutes under the sanitizers): slow.
  flatquad_add_test(test_cli_commands LABEL slow SOURCES test_cli_commands.cpp
    LIBS flatquad_cli_core)
  target_compile_definitions(test_cli_commands PRIVATE ${cli_exes})
  add_dependencies(test_cli_commands flatquad-plan flatquad-track)

  flatquad_add_test(test_cli_io LABEL fast SOURCES test_cli_io.cpp LIBS flatquad_cli_io)

  # replans and simulates for real (seconds; minutes under the sanitizers): slow
  flatquad_add_test(test_replanning_cli LABEL slow SOURCES test_replanning_cli.cpp LIBS yaml-cpp)
  target_compile_definitions(test_replanning_cli PRIVATE ${cli_exes})
  add_dependencies(test_replanning_cli flatquad-plan flatquad-track)
  target_compile_definitions(test_cli_io PRIVATE ${cli_exes})
endif()

# docs/scenario.md against the library's defaults and limits.
if(TARGET flatquad_cli_io)
  flatquad_add_test(test_documented_limits LABEL fast SOURCES test_documented_limits.cpp
    LIBS flatquad_cli_io)
  target_compile_definitions(test_documented_limits PRIVATE
    FLATQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
