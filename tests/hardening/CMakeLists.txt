# Hardening (issue 7): failure paths of the solvers, the integrator and the controllers, the
# command-line tools under failures and signals, determinism and reentrancy, and the fuzzers'
# regression inputs. The bad-scenario table itself lives in tests/cli.
if(TARGET flatquad::cvode)
  flatquad_add_test(test_hardening_closed_loop LABEL fast SOURCES test_closed_loop_failures.cpp
    LIBS flatquad::cvode)
endif()
if(TARGET flatquad::ipopt AND TARGET flatquad::nlopt)
  flatquad_add_test(test_hardening_solvers LABEL fast SOURCES test_solver_failures.cpp
    LIBS flatquad::ipopt flatquad::nlopt)
endif()
if(TARGET flatquad-plan AND TARGET flatquad-track)
  set(hardening_cli_exes
    FLATQUAD_PLAN_EXE="$<TARGET_FILE:flatquad-plan>"
    FLATQUAD_TRACK_EXE="$<TARGET_FILE:flatquad-track>"
    FLATQUAD_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  # The real executables on failing computations (a few seconds).
  flatquad_add_test(test_hardening_cli_failures LABEL fast SOURCES test_cli_failures.cpp
    LIBS yaml-cpp)
  target_compile_definitions(test_hardening_cli_failures PRIVATE ${hardening_cli_exes})
  target_include_directories(test_hardening_cli_failures PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
  add_dependencies(test_hardening_cli_failures flatquad-plan flatquad-track)

  # Byte-identical reruns of the commands; planners and simulations in threads (seconds).
  flatquad_add_test(test_hardening_determinism LABEL fast SOURCES test_determinism.cpp
    LIBS flatquad_cli_core)
  target_compile_definitions(test_hardening_determinism PRIVATE ${hardening_cli_exes})
  target_include_directories(test_hardening_determinism PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
  add_dependencies(test_hardening_determinism flatquad-plan flatquad-track)

  # The fuzzers' stored inputs, replayed under this build's compiler and sanitizers.
  flatquad_add_test(test_hardening_fuzz_regressions LABEL fast SOURCES test_fuzz_regressions.cpp
    LIBS flatquad_cli_io)
  target_compile_definitions(test_hardening_fuzz_regressions PRIVATE
    FLATQUAD_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    FLATQUAD_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz"
    FLATQUAD_FUZZ_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions")
  target_include_directories(test_hardening_fuzz_regressions PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/cli ${PROJECT_SOURCE_DIR}/fuzz)

  # SIGINT and SIGTERM at many moments of long runs (half a minute): slow.
  flatquad_add_test(test_hardening_interrupts LABEL slow SOURCES test_interrupts.cpp)
  target_compile_definitions(test_hardening_interrupts PRIVATE ${hardening_cli_exes})
  target_include_directories(test_hardening_interrupts PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
  add_dependencies(test_hardening_interrupts flatquad-plan flatquad-track)
endif()
