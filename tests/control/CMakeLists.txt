# Controllers, robust term, closed loop (issue 4).
flatquad_add_test(test_gains_lyapunov LABEL fast SOURCES test_gains_lyapunov.cpp)
flatquad_add_test(test_robust_term LABEL fast SOURCES test_robust_term.cpp)
if(TARGET flatquad::cvode)
  flatquad_add_test(test_controllers LABEL fast SOURCES test_controllers.cpp LIBS flatquad::cvode)
  flatquad_add_test(test_closed_loop LABEL fast SOURCES test_closed_loop.cpp LIBS flatquad::cvode)
  flatquad_add_test(test_robust_closed_loop LABEL fast SOURCES test_robust_closed_loop.cpp
    LIBS flatquad::cvode)
endif()
if(TARGET flatquad::muparser)
  flatquad_add_test(test_disturbance_expression LABEL fast SOURCES test_disturbance_expression.cpp
    LIBS flatquad::muparser)
endif()
# Performance contracts (issue 6): shared-basis jets bit for bit, allocation-free steps.
flatquad_add_test(test_flat_trajectory_jet LABEL fast SOURCES test_flat_trajectory_jet.cpp)
flatquad_add_test(test_step_allocations LABEL fast SOURCES test_step_allocations.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
if(TARGET flatquad::cvode)
  flatquad_add_test(test_dormand_prince LABEL fast SOURCES test_dormand_prince.cpp
    ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp LIBS flatquad::cvode)
endif()
# The disturbance observer, the fb_dob / ff_dob controllers in closed loop, the flown path's
# clearance.
flatquad_add_test(test_disturbance_observer LABEL fast SOURCES test_disturbance_observer.cpp)
if(TARGET flatquad::cvode)
  foreach(name test_observer_closed_loop test_flown_path_clearance)
    flatquad_add_test(${name} LABEL fast SOURCES ${name}.cpp LIBS flatquad::cvode)
  endforeach()
endif()
