#!/usr/bin/env bash
# The whole test suite from a fresh clone: installs what is missing, checks the C++ sources'
# format, builds (warnings as errors), runs every test, installs the Python package with pip into
# two virtual environments and runs its tests in each (build/venv with Debian's NumPy 1.24;
# build/venv-pypi as a user installs it, with the newest NumPy from PyPI), then rebuilds under
# AddressSanitizer +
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

# Debian's interpreter: python3-numpy and python3-pytest are built for it.
python=/usr/bin/python3
[[ -x "$python" ]] || python=$(command -v python3)

# The Python package's module needs pybind11 >= 2.12 (the first with NumPy 2 support; Debian
# 12's pybind11-dev is 2.10): from PyPI into the virtual environment build/venv (which sees
# Debian's NumPy and pytest), made before the configure below so that build/release's module is
# built with it too (-Dpybind11_DIR).
[[ -x build/venv/bin/python ]] || "$python" -m venv --system-site-packages build/venv
build/venv/bin/python -m pip install --quiet 'scikit-build-core>=0.10' 'pybind11>=2.12'
pybind11_dir=$(build/venv/bin/python -m pybind11 --cmakedir)

# The tests, examples and install rules are named: `pip install` below configures the same
# directory, and a configuration pip started without them must not drop them.
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATQUAD_WERROR=ON \
  -DFLATQUAD_BUILD_BENCH=ON -DFLATQUAD_BUILD_TESTS=ON -DFLATQUAD_BUILD_EXAMPLES=ON \
  -DFLATQUAD_INSTALL=ON -DPython_EXECUTABLE="$python" -Dpybind11_DIR="$pybind11_dir"
cmake --build build/release -j "$jobs"
ctest --test-dir build/release --output-on-failure -j "$jobs" --timeout 900

# The Python package (docs/python.md, "NumPy and Python versions"), run 1: `pip install .` into
# build/venv, with Debian's NumPy 1.24 and pytest. pip builds in build/release, so it compiles
# nothing that the build above compiled (scikit-build-core and pybind11 are installed into the
# environment and used without build isolation: a new isolated environment on every run would
# make it clear that CMake cache); then its pytest suite, against the command-line tools of that
# build.
build/venv/bin/python -m pip install --quiet --no-build-isolation . \
  --config-settings=build-dir=build/release
FLATQUAD_BUILD_DIR=build/release build/venv/bin/python -m pytest -q tests/python

# Run 2, the users' path: a new virtual environment without Debian's packages, `pip install .`
# with build isolation, so that scikit-build-core, pybind11 and NumPy (the newest 2.x) come from
# PyPI as they do for a user, and the test suite's own imports (pytest, PyYAML, matplotlib for
# the examples) too. Its build directory build/py-pypi is kept: a rerun compiles only the
# binding (its pybind11 lies in a new isolated environment each time), a fresh clone (CI) also
# the scenario loader, the planner and the tracking bridge. The same pytest suite, against the
# same command-line tools of build/release.
pypi_start=$SECONDS
rm -rf build/venv-pypi
"$python" -m venv build/venv-pypi
build/venv-pypi/bin/python -m pip install --quiet . --config-settings=build-dir=build/py-pypi
build/venv-pypi/bin/python -m pip install --quiet pytest pyyaml matplotlib
build/venv-pypi/bin/python -c 'import numpy; print("test.sh: PyPI run, NumPy", numpy.__version__)'
FLATQUAD_BUILD_DIR=build/release build/venv-pypi/bin/python -m pytest -q tests/python
echo "test.sh: the PyPI run took $((SECONDS - pypi_start)) s"

if [[ "${FLATQUAD_SKIP_ASAN:-0}" != "1" ]]; then
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DFLATQUAD_SANITIZE=ON \
    -DFLATQUAD_WERROR=ON -DFLATQUAD_BUILD_EXAMPLES=OFF -Dpybind11_DIR="$pybind11_dir"
  cmake --build build/asan -j "$jobs" --target flatquad_fast_tests  # only what -L fast runs
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build/asan --output-on-failure -j "$jobs" -L fast --timeout 900
fi

if [[ -x scripts/fuzz.sh && "${FLATQUAD_FUZZ_SECONDS:-20}" != "0" ]]; then
  scripts/fuzz.sh "${FLATQUAD_FUZZ_SECONDS:-20}"
fi
echo "test.sh: all tests passed"
