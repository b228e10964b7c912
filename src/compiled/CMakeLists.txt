# flatquad_compiled: the planner's entry points compiled once (include/flatquad/core/
# compilation.hpp). The project's own executables, tests and benchmarks link it, so the
# planner is optimized in one translation unit instead of in every test that calls plan().
# It sets FLATQUAD_SEPARATE_COMPILATION for everything that links it. Library users who only
# include the headers are not affected.
add_library(flatquad_compiled STATIC planner.cpp)
target_compile_definitions(flatquad_compiled
  PUBLIC FLATQUAD_SEPARATE_COMPILATION
  PRIVATE FLATQUAD_COMPILING_LIBRARY)
target_link_libraries(flatquad_compiled
  PUBLIC flatquad::flatquad flatquad::ipopt flatquad::nlopt
  PRIVATE flatquad_warnings)
set_target_properties(flatquad_compiled PROPERTIES POSITION_INDEPENDENT_CODE ON)
