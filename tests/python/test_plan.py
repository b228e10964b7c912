"""plan() from Python equals flatquad-plan for the same scenario bit for bit: every column of
plan.csv, the CSV's bytes and the plan summary (less its timings)."""

import json

import numpy as np
import pytest

import flatquad
from conftest import read_csv, run

# Every shipped scenario that plans in about a second (the two long ones are in the CLI's tests).
CASES = [
    ("paper-sim1.yaml", None),
    ("paper-sim1.yaml", "nlopt"),
    ("nominal-tracking.yaml", None),
    ("paper-sim1-hover.yaml", None),
    ("paper-sim2-min-effort.yaml", None),
    ("paper-sim2-min-time.yaml", None),
    ("paper-sim1-full-collocation.yaml", None),
]

TIMINGS = {"setup_seconds", "solve_seconds", "csv"}


def same_bits(a, b):
    """Equal as doubles bit for bit, as far as a CSV of the tools can tell: NaN (written "nan")
    where the other is NaN, and zero for zero (the tools write -0 as "0", number_format.cpp)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    keep = ~np.isnan(a)
    a, b = a[keep] + 0.0, b[keep] + 0.0  # -0.0 + 0.0 is +0.0; every other value is unchanged
    return np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.mark.parametrize("name,solver", CASES, ids=[f"{n}-{s or 'default'}" for n, s in CASES])
def test_plan_equals_the_cli_bit_for_bit(name, solver, root, plan_exe, tmp_path):
    path = str(root / "scenarios" / name)
    args = [plan_exe, path, "-o", str(tmp_path / "plan.csv"), "--summary",
            str(tmp_path / "plan.json"), "-q"]
    if solver:
        args += ["--solver", solver]
    code, _, err = run(args)
    assert code == 0, err

    p = flatquad.plan(flatquad.load_scenario(path), solver=solver)
    assert p.ok and p.status == "verified" and p.verified

    header, rows = read_csv(tmp_path / "plan.csv")
    columns = p.sample()
    assert list(columns) == header
    for j, column in enumerate(header):
        assert same_bits(columns[column], [r[j] for r in rows]), column

    p.to_csv(str(tmp_path / "python.csv"))
    assert (tmp_path / "python.csv").read_bytes() == (tmp_path / "plan.csv").read_bytes()

    cli_summary = json.loads((tmp_path / "plan.json").read_text())
    py_summary = p.summary()
    for s in (cli_summary, py_summary):
        for key in TIMINGS:
            s.pop(key, None)
    assert py_summary == cli_summary
    assert p.objective == cli_summary["objective"]
    assert p.horizon == cli_summary["horizon"]
    assert p.iterations == cli_summary["solver"]["total_iterations"]
    assert p.report["per_constraint"] == cli_summary["verification"]["per_constraint"]
    assert p.report["passed"] == cli_summary["verification"]["passed"]


def test_sample_at_given_times_and_jet_agree_with_the_trajectory(root):
    p = flatquad.plan(flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml"))
    t = np.linspace(p.t0, p.tf, 37)
    d = p.sample(t)
    jets = p.trajectory.jet(t, 4)
    assert jets.shape == (37, 3, 5)
    names = ["x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "jx", "jy", "jz", "sx", "sy", "sz"]
    for k in range(5):
        for a in range(3):
            assert same_bits(d[names[3 * k + a]], jets[:, a, k])
    single = p.jet(1.25, 6)
    assert single.shape == (3, 7)
    assert same_bits(single[:, :5], p.trajectory.jet(np.array([1.25]), 4)[0])
    # The derivative columns are derivatives: central differences of the positions.
    h = 1e-5
    diff = (p.jet(1.25 + h, 0) - p.jet(1.25 - h, 0))[:, 0] / (2 * h)
    assert np.allclose(diff, single[:, 1], rtol=1e-6, atol=1e-7)


def test_the_cli_tracks_a_plan_written_by_python(root, track_exe, tmp_path):
    scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    p = flatquad.plan(scenario)
    p.to_json(str(tmp_path / "plan.json"))
    code, _, err = run([track_exe, str(root / "scenarios" / "paper-sim1.yaml"), "--plan",
                        str(tmp_path / "plan.json"), "--controller", "rff", "-o",
                        str(tmp_path / "out"), "-q"])
    assert code == 0, err
    runs = flatquad.track(scenario, p, controllers="rff")
    runs["rff"].to_csv(str(tmp_path / "python.csv"))
    assert (tmp_path / "python.csv").read_bytes() == (tmp_path / "out" / "track_rff.csv").read_bytes()


def test_a_failed_plan_is_a_status(root):
    import yaml
    mapping = yaml.safe_load((root / "scenarios" / "paper-sim1.yaml").read_text())
    mapping["plan"]["solver"]["max_iterations"] = 1
    p = flatquad.plan(flatquad.load_scenario(mapping))
    assert p.status == "solver failed" and not p.ok and not p.verified
    assert p.trajectory is None and p.failure_reason
    with pytest.raises(flatquad.Error):
        p.sample()
