# Baseline and second backend (issue 3): Chebyshev pseudospectral tools, the NLopt adapter, the
# full-state collocation NLP and its comparison with the flat formulation.
flatquad_add_test(test_chebyshev LABEL fast SOURCES test_chebyshev.cpp)
if(TARGET flatquad::nlopt)
  flatquad_add_test(test_nlopt_solver LABEL fast SOURCES test_nlopt_solver.cpp allocation_counter.cpp
    LIBS flatquad::nlopt)
endif()
flatquad_add_test(test_full_collocation_nlp LABEL fast SOURCES test_full_collocation_nlp.cpp
  allocation_counter.cpp)
if(TARGET flatquad_compiled AND TARGET flatquad::cvode)
  flatquad_add_test(test_full_collocation_solve LABEL slow SOURCES test_full_collocation_solve.cpp
    LIBS flatquad_compiled flatquad::cvode)
endif()
if(TARGET flatquad::ipopt AND TARGET flatquad::nlopt)
  flatquad_add_test(test_backends_agree LABEL fast SOURCES test_backends_agree.cpp
    LIBS flatquad::ipopt flatquad::nlopt)
  # Not a test: prints the measured comparison of docs/full-collocation.md.
  add_executable(compare_formulations compare_formulations.cpp)
  target_link_libraries(compare_formulations PRIVATE flatquad_compiled flatquad_warnings)
  target_include_directories(compare_formulations PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
