# control/: gains and Lyapunov redesign, the robust term, the six controllers, the disturbance
# observer, allocation-free steps.
flatquad_add_test(test_gains_lyapunov LABEL fast SOURCES test_gains_lyapunov.cpp)
flatquad_add_test(test_robust_term LABEL fast SOURCES test_robust_term.cpp)
flatquad_add_test(test_disturbance_observer LABEL fast SOURCES test_disturbance_observer.cpp)
if(TARGET flatquad::cvode)
  flatquad_add_test(test_controllers LABEL fast SOURCES test_controllers.cpp
    ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp LIBS flatquad::cvode)
endif()
flatquad_add_test(test_step_allocations LABEL fast SOURCES test_step_allocations.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
flatquad_add_test(test_compensated_controller LABEL fast SOURCES test_compensated_controller.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
