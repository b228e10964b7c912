#!/usr/bin/env bash
# Fuzzes the input parsers for a bounded time: builds the libFuzzer targets of fuzz/ with clang
# (AddressSanitizer + UndefinedBehaviorSanitizer, warnings as errors) into build/fuzz and runs
# each for SECONDS (default 60), starting from the seed corpora (scenarios/*.yaml, fuzz/corpus/)
# and the stored regression inputs (tests/hardening/fuzz_regressions/).
#
#   scripts/fuzz.sh [SECONDS]
#
# A failing input is saved as build/fuzz/artifacts/<target>-crash-... and the script exits 1;
# copy it to tests/hardening/fuzz_regressions/<target without fuzz_>/ so that every test build
# replays it (test_hardening_fuzz_regressions), then fix the parser.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then
  echo "fuzz.sh: expected a number of seconds, got '$seconds'" >&2
  exit 2
fi
if ! command -v clang++ > /dev/null; then
  echo "fuzz.sh: clang++ is required (apt-get install clang)" >&2
  exit 2
fi

cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DFLATQUAD_BUILD_FUZZ=ON \
  -DFLATQUAD_WERROR=ON -DFLATQUAD_BUILD_TESTS=OFF -DFLATQUAD_BUILD_EXAMPLES=OFF \
  -DFLATQUAD_INSTALL=OFF > build/fuzz-configure.log || { cat build/fuzz-configure.log; exit 1; }
targets=(fuzz_scenario fuzz_plan_csv fuzz_plan_json)
cmake --build build/fuzz -j "${FLATQUAD_JOBS:-2}" --target "${targets[@]}"

mkdir -p build/fuzz/artifacts
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for target in "${targets[@]}"; do
  name="${target#fuzz_}"
  case "$name" in
    scenario) seeds=(scenarios fuzz/corpus/scenario); dict=fuzz/scenario.dict ;;
    *) seeds=("fuzz/corpus/$name"); dict=fuzz/plan.dict ;;
  esac
  regressions="tests/hardening/fuzz_regressions/$name"
  corpus="build/fuzz/corpus/$name"  # grows across runs; never committed
  mkdir -p "$corpus"
  dirs=("$corpus")
  for d in "${seeds[@]}" "$regressions"; do [[ -d "$d" ]] && dirs+=("$d"); done
  echo "fuzz.sh: $target for ${seconds} s (corpus ${dirs[*]})"
  if ! "build/fuzz/fuzz/$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 \
      -max_len=65536 -dict="$dict" -print_final_stats=1 \
      -artifact_prefix="build/fuzz/artifacts/$target-" "${dirs[@]}" \
      > "build/fuzz/$target.log" 2>&1; then
    echo "fuzz.sh: $target FAILED; the log is build/fuzz/$target.log, the input:" >&2
    ls -1t build/fuzz/artifacts/"$target"-* 2>/dev/null | head -1 >&2 || true
    tail -40 "build/fuzz/$target.log" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "build/fuzz/$target.log" |
      sed "s/^/fuzz.sh: $target /"
  fi
done
exit "$status"
