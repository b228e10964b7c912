// Controller and closed-loop benchmarks (issue 6). Work in progress: filled in below.
#include <benchmark/benchmark.h>

#include "flatquad/control/trajectory_tracker.hpp"

static void BM_Placeholder(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(state.iterations());
}
BENCHMARK(BM_Placeholder);
