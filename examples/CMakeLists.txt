# Examples built against the library targets.

# autopilot_loop: a controller in a 500 Hz discrete loop against the uncertain plant (header-only
# library only). Run as a smoke test: exit code 0 means every step was ok and the goal was reached.
add_executable(autopilot_loop autopilot_loop.cpp)
target_link_libraries(autopilot_loop PRIVATE flatquad::flatquad flatquad_warnings)
if(FLATQUAD_BUILD_TESTS)
  foreach(controller fb ff rfb rff fb_dob ff_dob)
    add_test(NAME example_autopilot_loop_${controller} COMMAND autopilot_loop ${controller})
    set_tests_properties(example_autopilot_loop_${controller} PROPERTIES LABELS fast)
  endforeach()
endif()
