#!/usr/bin/env bash
# The whole test suite from a fresh clone: installs what is missing, checks the C++ sources'
# format, builds (warnings as errors), runs every test, installs the Python package into a virtual
# environment (build/venv) with pip and runs its tests, then rebuilds under AddressSanitizer +
# UndefinedBehaviorSanitizer and runs the fast tests again, then fuzzes the input parsers for a
# bounded time.
#
#   scripts/test.sh              everything (what CI runs)
#   FLATQUAD_SKIP_ASAN=1 ...     skip the sanitizer pass
#   FLATQUAD_FUZZ_SECONDS=N ...  fuzzing time per target (default 20; 0 skips)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

scripts/install-deps.sh
scripts/check_format.sh  # every tracked C++ source as .clang-format writes it

# Debian's interpreter: pybind11-dev, python3-numpy and python3-pytest are built for it.
python=/usr/bin/python3
[[ -x "$python" ]] || python=$(command -v python3)

# The tests, examples and install rules are named: `pip install` below configures the same
# directory, and a configuration pip started without them must not drop them.
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATQUAD_WERROR=ON \
  -DFLATQUAD_BUILD_BENCH=ON -DFLATQUAD_BUILD_TESTS=ON -DFLATQUAD_BUILD_EXAMPLES=ON \
  -DFLATQUAD_INSTALL=ON -DPython_EXECUTABLE="$python"
cmake --build build/release -j "$jobs"
ctest --test-dir build/release --output-on-failure -j "$jobs" --timeout 900

# The Python package (docs/python.md): `pip install .` into a virtual environment that sees
# Debian's NumPy and pytest. pip builds in build/release, so it compiles nothing that the build
# above compiled (scikit-build-core is installed into the environment and used without build
# isolation: a new isolated environment on every run would make it clear that CMake cache);
# then its pytest suite, against the command-line tools of that build.
[[ -x build/venv/bin/python ]] || "$python" -m venv --system-site-packages build/venv
build/venv/bin/python -m pip install --quiet 'scikit-build-core>=0.10'
build/venv/bin/python -m pip install --quiet --no-build-isolation . \
  --config-settings=build-dir=build/release
FLATQUAD_BUILD_DIR=build/release build/venv/bin/python -m pytest -q tests/python

if [[ "${FLATQUAD_SKIP_ASAN:-0}" != "1" ]]; then
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DFLATQUAD_SANITIZE=ON \
    -DFLATQUAD_WERROR=ON -DFLATQUAD_BUILD_EXAMPLES=OFF
  cmake --build build/asan -j "$jobs" --target flatquad_fast_tests  # only what -L fast runs
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build/asan --output-on-failure -j "$jobs" -L fast --timeout 900
fi

if [[ -x scripts/fuzz.sh && "${FLATQUAD_FUZZ_SECONDS:-20}" != "0" ]]; then
  scripts/fuzz.sh "${FLATQUAD_FUZZ_SECONDS:-20}"
fi
echo "test.sh: all tests passed"
