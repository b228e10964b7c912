"""track() from Python equals flatquad-track for the same scenario bit for bit: every column of
each track_<name>.csv, the CSV's bytes and each controller's entry of summary.json."""

import json

import numpy as np
import pytest

import flatquad
from conftest import read_csv, run
from test_plan import same_bits

# The shipped scenarios with a track section that plan and track in seconds: the paper's
# Simulation 1 runs all six controllers (fb_dob, ff_dob with their observer), the hover scenario
# hover_before, nominal-tracking the sampled loop.
SCENARIOS = ["paper-sim1.yaml", "paper-sim1-hover.yaml", "nominal-tracking.yaml"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_track_equals_the_cli_bit_for_bit(name, root, track_exe, tmp_path):
    path = str(root / "scenarios" / name)
    out = tmp_path / "out"
    code, _, err = run([track_exe, path, "-o", str(out), "-q"])
    summary = json.loads((out / "summary.json").read_text())
    scenario = flatquad.load_scenario(path)
    runs = flatquad.track(scenario, flatquad.plan(scenario))
    assert list(runs) == scenario.controllers == [c["name"] for c in summary["controllers"]]
    assert (code == 0) == all(r.ok for r in runs.values()), err
    for entry in summary["controllers"]:
        r = runs[entry["name"]]
        csv = out / f"track_{r.name}.csv"
        header, rows = read_csv(csv)
        assert r.columns == header
        data = r.data
        assert len(rows) > 100
        for j, column in enumerate(header):
            assert same_bits(data[column], [row[j] for row in rows]), (r.name, column)
        r.to_csv(str(tmp_path / "python.csv"))
        assert (tmp_path / "python.csv").read_bytes() == csv.read_bytes()
        entry.pop("csv")
        mine = r.summary
        assert mine.pop("csv") == ""
        assert mine == entry
        assert r.metrics == entry["metrics"] and r.status == entry["status"]


def test_observer_controllers_carry_the_estimate_columns(root):
    scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    runs = flatquad.track(scenario, flatquad.plan(scenario), controllers=["fb", "ff_dob"])
    assert "dx_hat" not in runs["fb"].columns
    assert runs["ff_dob"].columns[-5:] == ["dx_hat", "dy_hat", "dz_hat", "dtheta_hat",
                                           "dphi_hat"]
    # The scenario's d_x = cos(2t) + 1 [N] (paper-sim1.yaml): the observer follows it.
    r = runs["ff_dob"]
    t = r["t"]
    late = t > 2.0
    assert np.max(np.abs(r["dx_hat"][late] - (np.cos(2 * t[late]) + 1))) < 0.05


def ticks_while(call):
    """How often another Python thread ran (once per millisecond at most) during call()."""
    import threading
    import time
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.01)
    start = time.perf_counter()
    call()
    end = time.perf_counter()
    done.set()
    counter.join()
    return sum(1 for x in ticks if start < x < end)


def test_plan_and_track_release_the_gil(root):
    """Another Python thread keeps running while C++ plans and simulates: with the GIL held
    it could not run at all until the call returned."""
    scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim2-min-time.yaml")
    assert ticks_while(lambda: flatquad.plan(scenario)) >= 5
    sim1 = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    p = flatquad.plan(sim1)
    assert ticks_while(lambda: flatquad.track(sim1, p)) >= 5


def test_a_replanning_scenario_is_refused_in_words_not_tracked_as_one_plan(root):
    # track.replan asks for replanning in the loop, which flatquad.track does not run: it says
    # so instead of tracking the single plan
    scenario = flatquad.load_scenario(str(root / "scenarios" / "moving-obstacle.yaml"))
    plan = flatquad.plan(scenario)
    with pytest.raises(flatquad.Error, match="track.replan"):
        flatquad.track(scenario, plan, "fb")
