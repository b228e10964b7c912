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

# scripts/linear_margins.py's delay margins against the closed loop (Debian's python3 with numpy
# and PyYAML, which scripts/install-deps.sh installs).
find_program(FLATQUAD_PYTHON3_SIM python3 HINTS /usr/bin)
if(FLATQUAD_PYTHON3_SIM AND TARGET flatquad-plan AND TARGET flatquad-track)
  add_test(NAME linear_margins_against_simulation
    COMMAND ${FLATQUAD_PYTHON3_SIM} ${CMAKE_CURRENT_SOURCE_DIR}/test_linear_margins.py
      --bin $<TARGET_FILE_DIR:flatquad-track> --work ${CMAKE_CURRENT_BINARY_DIR}/linear-margins)
  set_tests_properties(linear_margins_against_simulation PROPERTIES LABELS slow TIMEOUT 600)
endif()
