# Planning core (issue 3): the flat NLP, verification, initial guesses, the Ipopt adapter and plan().
flatquad_add_test(test_flat_nlp LABEL fast SOURCES test_flat_nlp.cpp allocation_counter.cpp)
if(TARGET flatquad::ipopt)
  flatquad_add_test(test_ipopt_adapter LABEL fast SOURCES test_ipopt_adapter.cpp LIBS flatquad::ipopt)
  flatquad_add_test(test_dense_kkt LABEL fast SOURCES test_dense_kkt.cpp allocation_counter.cpp
    LIBS flatquad_compiled)
  flatquad_add_test(test_planner LABEL fast SOURCES test_planner.cpp LIBS flatquad_compiled)
  flatquad_add_test(test_planner_costs LABEL slow SOURCES test_planner_costs.cpp
    LIBS flatquad_compiled)
  flatquad_add_test(test_planner_performance LABEL fast SOURCES test_planner_performance.cpp
    LIBS flatquad_compiled)
endif()
