# The repository's structural rules (docs/architecture.md): the include rule between the rooms,
# no header of 600 lines or more, no deprecated forwarding header used inside the tree, every
# ERRATA citation pointing at an entry of docs/errata.md, nothing referring outside the tree.
if(TARGET flatquad::ipopt)
  flatquad_add_test(test_forwarding_headers LABEL fast SOURCES test_forwarding_headers.cpp
    LIBS flatquad::ipopt)
endif()

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME repository_rules COMMAND Python3::Interpreter
    ${PROJECT_SOURCE_DIR}/scripts/check_tree.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(repository_rules PROPERTIES LABELS fast TIMEOUT 120)
else()
  message(WARNING "flatquad: no Python 3; repository_rules is not registered "
                  "(scripts/install-deps.sh installs it)")
endif()

# The docs' generated tables describe HEAD: a fresh main job (plans, tracks, observer sweeps) into
# a scratch directory, then scripts/report_tables.py --check against the committed tables
# (docs/reproduction.md "How to reproduce"; tolerance 2 % relative, words exact).
if(Python3_Interpreter_FOUND AND TARGET flatquad-plan AND TARGET flatquad-track)
  add_test(NAME reproduction_tables
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/regenerate_docs.sh --check
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(reproduction_tables PROPERTIES LABELS slow TIMEOUT 1200
    ENVIRONMENT "FLATQUAD_OUT=${CMAKE_CURRENT_BINARY_DIR}/reproduction-out;FLATQUAD_BIN=$<TARGET_FILE_DIR:flatquad-plan>")
endif()
