# planning/: the flat NLP, verification, initial guesses, the full-collocation baseline and plan()
# with both methods.
flatquad_add_test(test_flat_nlp LABEL fast SOURCES test_flat_nlp.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
flatquad_add_test(test_full_collocation_nlp LABEL fast SOURCES test_full_collocation_nlp.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
if(TARGET flatquad_compiled)
  flatquad_add_test(test_planner LABEL fast SOURCES test_planner.cpp LIBS flatquad_compiled)
  flatquad_add_test(test_planner_costs LABEL slow SOURCES test_planner_costs.cpp
    LIBS flatquad_compiled)
  flatquad_add_test(test_planner_performance LABEL fast SOURCES test_planner_performance.cpp
    LIBS flatquad_compiled)
  if(TARGET flatquad::cvode)
    flatquad_add_test(test_full_collocation_solve LABEL slow SOURCES test_full_collocation_solve.cpp
      LIBS flatquad_compiled flatquad::cvode)
  endif()
  # Not a test: prints the measured comparison of docs/full-collocation.md.
  add_executable(compare_formulations compare_formulations.cpp)
  target_link_libraries(compare_formulations PRIVATE flatquad_compiled flatquad_warnings)
  target_include_directories(compare_formulations PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
if(TARGET flatquad_compiled)
  flatquad_add_test(test_moving_obstacles LABEL fast SOURCES test_moving_obstacles.cpp
    LIBS flatquad_compiled)
  flatquad_add_test(test_guess_through_centre LABEL fast SOURCES test_guess_through_centre.cpp
    LIBS flatquad_compiled)
endif()
if(TARGET flatquad_compiled)
  # ~100 plans (seconds; minutes under the sanitizers): slow
  flatquad_add_test(test_replanner LABEL slow SOURCES test_replanner.cpp LIBS flatquad_compiled)
  flatquad_add_test(test_replanner_rows LABEL slow SOURCES test_replanner_rows.cpp LIBS flatquad_compiled)
endif()
if(TARGET flatquad_compiled)
  flatquad_add_test(test_plan_speed LABEL fast SOURCES test_plan_speed.cpp LIBS flatquad_compiled)
  flatquad_add_test(test_obstacle_window LABEL fast SOURCES test_obstacle_window.cpp
    LIBS flatquad_compiled)
endif()
if(TARGET flatquad_compiled)
  # two multi-start plans of a 6-interval problem (seconds): slow
  flatquad_add_test(test_abandoned_starts LABEL slow SOURCES test_abandoned_starts.cpp
    LIBS flatquad_compiled)
endif()
