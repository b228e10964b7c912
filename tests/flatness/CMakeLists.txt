# flatness/: the exact flatness maps, checked against the model, finite differences and an
# open-loop integration of the model under the flat inputs.
flatquad_add_test(test_flatness LABEL fast SOURCES test_flatness.cpp)
if(TARGET flatquad::cvode)
  flatquad_add_test(test_open_loop LABEL fast SOURCES test_open_loop.cpp LIBS flatquad::cvode)
endif()
