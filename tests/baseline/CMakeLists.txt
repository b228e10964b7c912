# Baseline and second backend (issue 3): Chebyshev pseudospectral tools, the NLopt adapter, the
# full-state collocation NLP and its comparison with the flat formulation.
flatquad_add_test(test_chebyshev LABEL fast SOURCES test_chebyshev.cpp)
if(TARGET flatquad::nlopt)
  flatquad_add_test(test_nlopt_solver LABEL fast SOURCES test_nlopt_solver.cpp LIBS flatquad::nlopt)
endif()
flatquad_add_test(test_full_collocation_nlp LABEL fast SOURCES test_full_collocation_nlp.cpp)
