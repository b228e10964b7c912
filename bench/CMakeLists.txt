# Benchmarks (Google Benchmark, issue 6). Configure with -DFLATQUAD_BUILD_BENCH=ON and a Release build;
# run a benchmark binary directly for figures (see docs/performance.md). CTest only smoke-runs them.
find_package(benchmark REQUIRED)
enable_testing()

# flatquad_add_benchmark(<name> SOURCES ... [LIBS ...])
# Builds <name> against Google Benchmark's main with warnings on, and registers a CTest smoke run
# (label `bench`, never `fast`: it proves the binary runs, it measures nothing).
function(flatquad_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE flatquad::flatquad ${ARG_LIBS} flatquad_warnings
    benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.001)
  # FLATQUAD_BENCH_SMOKE=1 lets a benchmark shorten loops it sizes itself.
  set_tests_properties(${name}_smoke PROPERTIES LABELS bench TIMEOUT 600
    ENVIRONMENT FLATQUAD_BENCH_SMOKE=1)
endfunction()

# One line per benchmark binary.
if(TARGET flatquad::cvode AND TARGET flatquad_compiled)
  # plans its references once: the compiled planner (bench_planner uses the headers alone)
  flatquad_add_benchmark(bench_control SOURCES bench_control.cpp LIBS flatquad::cvode flatquad_compiled)
endif()
if(TARGET flatquad_compiled)
  # replanning latency (planning/replanner.hpp)
  flatquad_add_benchmark(bench_replanner SOURCES bench_replanner.cpp LIBS flatquad_compiled)
endif()
if(TARGET flatquad::ipopt AND TARGET flatquad::nlopt)
  flatquad_add_benchmark(bench_planner SOURCES bench_planner.cpp LIBS flatquad::ipopt flatquad::nlopt)
endif()
if(TARGET flatquad_campaign)
  # flatquad-campaign's units (src/cli): the campaign's throughput and overhead
  flatquad_add_benchmark(bench_campaign SOURCES bench_campaign.cpp LIBS flatquad_campaign)
  target_compile_definitions(bench_campaign PRIVATE FLATQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET flatquad_cli_core)
  # the baseline of bench/python_overhead.py: the calls the Python package wraps
  flatquad_add_benchmark(bench_python_baseline SOURCES bench_python_baseline.cpp
    LIBS flatquad_cli_core)
  target_compile_definitions(bench_python_baseline PRIVATE FLATQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
