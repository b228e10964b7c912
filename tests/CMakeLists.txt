find_package(GTest REQUIRED)
include(GoogleTest)

# flatquad_add_test(<name> LABEL fast|slow SOURCES ... LIBS ...)
# Every test executable compiles with warnings on (and sanitizers when FLATQUAD_SANITIZE is set).
function(flatquad_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE flatquad::flatquad ${ARG_LIBS} flatquad_warnings GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
  if(ARG_LABEL STREQUAL "fast")
    set_property(GLOBAL APPEND PROPERTY FLATQUAD_FAST_TEST_TARGETS ${name})
  endif()
endfunction()

# One folder per area, each with its own CMakeLists.txt calling flatquad_add_test().
foreach(area autodiff spline flatness model trajectory geometry solvers planning control simulation cli
        hardening figures campaign repository python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# `cmake --build <dir> --target flatquad_fast_tests` builds just what `ctest -L fast` runs (the
# sanitizer pass of scripts/test.sh); tests of executables not built are not run.
get_property(flatquad_fast_test_targets GLOBAL PROPERTY FLATQUAD_FAST_TEST_TARGETS)
add_custom_target(flatquad_fast_tests DEPENDS ${flatquad_fast_test_targets})
if(TARGET flatquad-plan AND TARGET flatquad-track)
  add_dependencies(flatquad_fast_tests flatquad-plan flatquad-track)
endif()
if(TARGET flatquad-campaign)
  add_dependencies(flatquad_fast_tests flatquad-campaign)
endif()

# The installed package works for a consumer project (find_package(flatquad CONFIG)).
if(FLATQUAD_INSTALL)
  add_test(NAME install_and_consume_package
    COMMAND ${CMAKE_COMMAND}
      -DFLATQUAD_BUILD_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_test
      -DGENERATOR=${CMAKE_GENERATOR}
      -P ${PROJECT_SOURCE_DIR}/cmake/ConsumerTest.cmake)
  set_tests_properties(install_and_consume_package PROPERTIES LABELS "slow;package" TIMEOUT 600)
endif()
