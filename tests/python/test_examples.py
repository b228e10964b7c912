"""The examples of examples/python run and do what docs/python.md says."""

import re
import sys

from conftest import run


def test_quickstart_plots_the_plan_and_the_tracks(root, tmp_path):
    out = tmp_path / "quickstart.png"
    code, stdout, err = run([sys.executable, str(root / "examples" / "python" / "quickstart.py"),
                             str(out)])
    assert code == 0, err
    assert stdout.startswith("verified: objective ")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000
    assert len((root / "examples" / "python" / "quickstart.py").read_text().splitlines()) <= 25


def test_sweep_prints_one_row_per_value(root):
    code, stdout, err = run([sys.executable, str(root / "examples" / "python" / "sweep.py")])
    assert code == 0, err
    lines = stdout.splitlines()
    assert lines[0].split()[0] == "arm_length_error"
    rows = lines[1:]
    assert [float(r.split()[0]) for r in rows] == [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]
    # FF with the observer estimates the paper's disturbances and the arm-length error and
    # tracks far better than FB in every row.
    for r in rows:
        fb, rff, ff_dob = (float(v) for v in re.findall(r"([0-9.]+) m \(", r))
        assert ff_dob < fb / 5
