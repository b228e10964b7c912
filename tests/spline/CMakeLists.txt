# spline/: B-spline bases and knot vectors, Chebyshev nodes, differentiation and quadrature.
flatquad_add_test(test_bspline LABEL fast SOURCES test_bspline.cpp)
flatquad_add_test(test_chebyshev LABEL fast SOURCES test_chebyshev.cpp)
