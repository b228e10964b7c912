# The figures of scripts/plot_figures.py (Python 3 with Debian's python3-matplotlib, installed by
# scripts/install-deps.sh): rendered from a short scenario planned and tracked by the real tools,
# checked without a display; and the script's geometry against analytic values.
find_program(FLATQUAD_PYTHON3 python3 HINTS /usr/bin)
if(NOT FLATQUAD_PYTHON3)
  message(WARNING "flatquad: python3 not found; the figure tests are not registered "
                  "(scripts/install-deps.sh installs it)")
  return()
endif()

add_test(NAME figures_geometry
  COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_geometry.py)
set_tests_properties(figures_geometry PROPERTIES LABELS fast TIMEOUT 120)

if(TARGET flatquad-plan AND TARGET flatquad-track)
  add_test(NAME figures_render
    COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py
      --plan $<TARGET_FILE:flatquad-plan> --track $<TARGET_FILE:flatquad-track>
      --scenario ${CMAKE_CURRENT_SOURCE_DIR}/short-scenario.yaml
      --work ${CMAKE_CURRENT_BINARY_DIR}/figures_render)
  # About 15 s, most of it matplotlib drawing every figure twice (PNG and SVG).
  set_tests_properties(figures_render PROPERTIES LABELS slow TIMEOUT 600)
endif()

if(TARGET flatquad-track)
  # scripts/plot_replanning.py and the animated GIF on a real replanning run (about 20 s)
  add_test(NAME figures_replanning
    COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_replanning_figures.py
      --track $<TARGET_FILE:flatquad-track>
      --scenario ${PROJECT_SOURCE_DIR}/scenarios/moving-obstacle.yaml
      --script ${PROJECT_SOURCE_DIR}/scripts/plot_replanning.py
      --work ${CMAKE_CURRENT_BINARY_DIR}/figures_replanning)
  set_tests_properties(figures_replanning PROPERTIES LABELS slow TIMEOUT 600)
endif()
