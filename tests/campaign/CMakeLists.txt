# Tests of flatquad-campaign (docs/campaign.md): its units linked directly (random streams and
# distributions, key paths, statistics, scenes), the real executable run as a child process
# (bad input, determinism, merge, interruption), the statistics against numpy, the plots, and
# the Slurm array job on a one-node cluster started for the test (label `cluster`).
if(NOT TARGET flatquad-campaign)
  return()
endif()
set(campaign_defs
  FLATQUAD_CAMPAIGN_EXE="$<TARGET_FILE:flatquad-campaign>"
  FLATQUAD_CAMPAIGN_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FLATQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FLATQUAD_PLAN_EXE="$<TARGET_FILE:flatquad-plan>"
  FLATQUAD_TRACK_EXE="$<TARGET_FILE:flatquad-track>")

flatquad_add_test(test_campaign_units LABEL fast
  SOURCES test_campaign_random.cpp test_campaign_tree.cpp test_campaign_stats.cpp
          test_campaign_scene.cpp
  LIBS flatquad_campaign)
target_include_directories(test_campaign_units PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(test_campaign_units PRIVATE ${campaign_defs})

# The executable on small campaigns of a 1.5 s scenario (a few ms per run): fast.
flatquad_add_test(test_campaign_cli LABEL fast SOURCES test_campaign_cli.cpp LIBS flatquad_campaign)
target_include_directories(test_campaign_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(test_campaign_cli PRIVATE ${campaign_defs})
add_dependencies(test_campaign_cli flatquad-campaign)

# One run exported as a scenario file and run by flatquad-plan / flatquad-track gives its row.
flatquad_add_test(test_campaign_scenario LABEL fast SOURCES test_campaign_scenario.cpp
  LIBS flatquad_campaign)
target_include_directories(test_campaign_scenario PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(test_campaign_scenario PRIVATE ${campaign_defs})
add_dependencies(test_campaign_scenario flatquad-campaign flatquad-plan flatquad-track)

# SIGINT and --resume over a campaign long enough to be interrupted (seconds): slow.
flatquad_add_test(test_campaign_interrupt LABEL slow SOURCES test_campaign_interrupt.cpp
  LIBS flatquad_campaign)
target_include_directories(test_campaign_interrupt PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(test_campaign_interrupt PRIVATE ${campaign_defs})
add_dependencies(test_campaign_interrupt flatquad-campaign)

find_program(FLATQUAD_PYTHON3 python3 HINTS /usr/bin)
if(FLATQUAD_PYTHON3)
  add_test(NAME campaign_statistics_numpy
    COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_statistics.py
      --campaign $<TARGET_FILE:flatquad-campaign> --work ${CMAKE_CURRENT_BINARY_DIR}/statistics)
  set_tests_properties(campaign_statistics_numpy PROPERTIES LABELS fast TIMEOUT 300)
  add_test(NAME campaign_progress
    COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_progress.py
      --campaign $<TARGET_FILE:flatquad-campaign> --work ${CMAKE_CURRENT_BINARY_DIR}/progress)
  set_tests_properties(campaign_progress PROPERTIES LABELS fast TIMEOUT 300)
  add_test(NAME campaign_plots
    COMMAND ${FLATQUAD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_campaign.py
      --campaign $<TARGET_FILE:flatquad-campaign> --work ${CMAKE_CURRENT_BINARY_DIR}/plots)
  set_tests_properties(campaign_plots PROPERTIES LABELS slow TIMEOUT 600)
else()
  message(WARNING "flatquad: python3 not found; the campaign statistics and plot tests are not "
                  "registered (scripts/install-deps.sh installs it)")
endif()

# A one-node Slurm cluster on localhost: installs slurmd, slurmctld and munge when missing
# (needs root), submits the 4-shard array job and the dependent merge, and compares the merged
# result with a local run byte for byte. Stops everything it started.
add_test(NAME campaign_slurm_cluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_cluster.sh
    $<TARGET_FILE:flatquad-campaign> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm)
set_tests_properties(campaign_slurm_cluster PROPERTIES LABELS cluster TIMEOUT 300 RUN_SERIAL ON)
