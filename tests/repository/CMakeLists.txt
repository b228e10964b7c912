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
