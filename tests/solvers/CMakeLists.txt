# nlp/ and solvers/: the NLP helpers, the Ipopt and NLopt adapters, the dense KKT solver, and the
# two backends against each other.
flatquad_add_test(test_nlp_helpers LABEL fast SOURCES test_nlp_helpers.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
if(TARGET flatquad::ipopt)
  flatquad_add_test(test_ipopt_adapter LABEL fast SOURCES test_ipopt_adapter.cpp LIBS flatquad::ipopt)
endif()
if(TARGET flatquad::nlopt)
  flatquad_add_test(test_nlopt_solver LABEL fast SOURCES test_nlopt_solver.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
    LIBS flatquad::nlopt)
endif()
if(TARGET flatquad_compiled)
  flatquad_add_test(test_dense_kkt LABEL fast SOURCES test_dense_kkt.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
    LIBS flatquad_compiled)
endif()
if(TARGET flatquad::ipopt AND TARGET flatquad::nlopt)
  flatquad_add_test(test_backends_agree LABEL fast SOURCES test_backends_agree.cpp
    LIBS flatquad::ipopt flatquad::nlopt)
endif()
