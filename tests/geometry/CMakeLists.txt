# geometry/: the superellipsoid kernel, level set and distance.
flatquad_add_test(test_superellipsoid LABEL fast SOURCES test_superellipsoid.cpp)
