"""Fixtures of the Python package's tests: the repository, the command-line tools and the C++
controller reference of the build directory they are compared against.

FLATQUAD_BUILD_DIR names that build directory (default: build/release). A missing executable
fails the tests that need it: nothing is skipped.
"""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def build_dir():
    return pathlib.Path(os.environ.get("FLATQUAD_BUILD_DIR", ROOT / "build" / "release")).resolve()


def executable(relative):
    path = build_dir() / relative
    if not path.is_file():
        pytest.fail(f"{path} not found: build it first (cmake --build {build_dir()}) or set "
                    "FLATQUAD_BUILD_DIR", pytrace=False)
    return str(path)


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def plan_exe():
    return executable("src/cli/flatquad-plan")


@pytest.fixture(scope="session")
def track_exe():
    return executable("src/cli/flatquad-track")


@pytest.fixture(scope="session")
def controller_reference_exe():
    return executable("tests/python/flatquad_controller_reference")


def run(args, **kwargs):
    """Runs a command; returns (exit code, stdout, stderr)."""
    p = subprocess.run(args, capture_output=True, text=True, **kwargs)
    return p.returncode, p.stdout, p.stderr


def read_csv(path):
    """A CSV of the command-line tools: (column names, list of rows of floats)."""
    lines = pathlib.Path(path).read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:] if line]
    return header, rows
