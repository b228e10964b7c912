# The Python package's pytest suite (run by scripts/test.sh after `pip install .`) and the C++
# reference it compares Controller.step against.
if(TARGET flatquad_cli_io)
  add_executable(flatquad_controller_reference controller_reference.cpp)
  target_link_libraries(flatquad_controller_reference PRIVATE flatquad_cli_io flatquad_warnings)
endif()
