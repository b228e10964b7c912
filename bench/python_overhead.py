"""What going through Python adds to one plan and to one controller step (docs/performance.md,
"Python").

Runs bench_python_baseline (the same C++ calls: cli::run_planner on scenarios/paper-sim1.yaml,
FlatnessController / ObserverController steps; Google Benchmark, median of 5 repetitions) and
times the Python calls flatquad.plan() and Controller.step() on the same inputs the same way
(median of 5 repetitions of a timed loop), in one run, and prints a table of both, the
difference (the overhead) and the ratio.

    build/venv/bin/python bench/python_overhead.py [BUILD_DIR]     (default build/release)
"""

import json
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import flatquad

ROOT = pathlib.Path(__file__).resolve().parents[1]
REPETITIONS = 5


def cpp_medians(build):
    exe = build / "bench" / "bench_python_baseline"
    out = subprocess.run([str(exe), f"--benchmark_repetitions={REPETITIONS}",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         capture_output=True, text=True, check=True).stdout
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    medians = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            medians[b["run_name"]] = b["real_time"] * scale[b["time_unit"]]
    return medians


def python_median(call, n):
    """Median over REPETITIONS of the time per call of n calls in a loop [s]."""
    per_call = []
    for _ in range(REPETITIONS):
        start = time.perf_counter()
        for i in range(n):
            call(i)
        per_call.append((time.perf_counter() - start) / n)
    return statistics.median(per_call)


def main():
    build = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "build" / "release"
    scenario = flatquad.load_scenario(ROOT / "scenarios" / "paper-sim1.yaml")
    plan = flatquad.plan(scenario)
    # The reference at t = 2.5 s and the state 3 cm beside it, as bench_python_baseline.cpp.
    jet = plan.jet(2.5, 6)
    s = plan.sample(np.array([2.5]))
    state = np.array([s[c][0] for c in ["x", "vx", "y", "vy", "z", "vz", "theta", "theta_dot",
                                        "phi", "phi_dot"]])
    state[0] += 0.03

    rows = [("plan (paper-sim1.yaml)", "BM_Plan",
             python_median(lambda i: flatquad.plan(scenario), 20))]
    for index, kind in [(0, "fb"), (3, "rff"), (4, "fb_dob")]:
        c = flatquad.Controller.from_scenario(scenario, kind)
        rows.append((f"Controller.step {kind}", f"BM_Step/{index}",
                     python_median(lambda i: c.step(0.002 * i, state, jet), 20000)))
    cpp = cpp_medians(build)

    def fmt(seconds):
        return f"{seconds * 1e3:.3f} ms" if seconds > 1e-4 else f"{seconds * 1e6:.2f} us"

    print("| call | C++ | Python | overhead | ratio |")
    print("|---|---|---|---|---|")
    for name, benchmark, python in rows:
        base = cpp[benchmark]
        print(f"| {name} | {fmt(base)} | {fmt(python)} | {fmt(python - base)} | "
              f"{python / base:.2f} |")


if __name__ == "__main__":
    main()
