# Baseline and second backend (issue 3): Chebyshev pseudospectral tools, the NLopt adapter, the
# full-state collocation NLP and its comparison with the flat formulation.
flatquad_add_test(test_chebyshev LABEL fast SOURCES test_chebyshev.cpp)
