# libFuzzer targets over the input parsers (issue 7): the scenario loader, the plan-CSV reader
# and the plan-summary (JSON) reader. Needs clang; scripts/fuzz.sh SECONDS builds them into
# build/fuzz and runs each with the seed corpora below. Inputs that once failed are replayed by
# tests/hardening/test_fuzz_regressions.cpp in every test build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLATQUAD_BUILD_FUZZ needs clang (libFuzzer): configure with "
    "-DCMAKE_CXX_COMPILER=clang++, as scripts/fuzz.sh does")
endif()
if(NOT TARGET flatquad_cli_io)
  message(FATAL_ERROR "FLATQUAD_BUILD_FUZZ needs the CLI input/output library (FLATQUAD_BUILD_CLI=ON)")
endif()

set(flatquad_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
# The parsers themselves are instrumented for coverage (libFuzzer's main is linked only into the
# fuzzers).
target_compile_options(flatquad_cli_io PRIVATE -fsanitize=fuzzer-no-link ${flatquad_fuzz_sanitizers})

foreach(target fuzz_scenario fuzz_plan_csv fuzz_plan_json)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${flatquad_fuzz_sanitizers})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer ${flatquad_fuzz_sanitizers})
  target_link_libraries(${target} PRIVATE flatquad_cli_io flatquad_warnings)
endforeach()
