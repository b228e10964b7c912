# simulation/: the plant and its disturbances, the closed loop (CVODE and the fixed-step
# Dormand-Prince integrator), the observer in the loop, the flown path's clearance; the rigid
# body, the rotors and the delays (test_rigid_body, test_vehicle_plant).
if(TARGET flatquad::cvode)
  foreach(name test_closed_loop test_robust_closed_loop test_observer_closed_loop
               test_flown_path_clearance test_vehicle_plant test_rigid_body)
    flatquad_add_test(${name} LABEL fast SOURCES ${name}.cpp LIBS flatquad::cvode)
  endforeach()
  flatquad_add_test(test_dormand_prince LABEL fast SOURCES test_dormand_prince.cpp
    ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp LIBS flatquad::cvode)
endif()
if(TARGET flatquad::muparser)
  flatquad_add_test(test_disturbance_expression LABEL fast SOURCES test_disturbance_expression.cpp
    LIBS flatquad::muparser)
endif()
