"""Every bad-input class the command-line tools reject raises flatquad.ScenarioError with the
message they print (file, line, column, key path, what was expected), for a file, and with the
same key path for the same scenario given as a mapping (as yaml.safe_load reads it).

The cases follow tests/cli/test_bad_scenarios.cpp: its valid scenario with one thing broken. The
expected message is not written here: it is what flatquad-track prints for the same file.
"""

import pathlib
import re

import pytest
import yaml

import flatquad
from conftest import run

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The valid scenario each case breaks one thing in: the C++ table's own (kBase), read from it.
BASE = re.search(r'const std::string kBase = R"\((.*?)\)";',
                 (ROOT / "tests" / "cli" / "test_bad_scenarios.cpp").read_text(),
                 re.S).group(1)


def replaced(frm, to):
    assert BASE.count(frm) == 1, frm
    return BASE.replace(frm, to)


def observer(yaml_line):
    return replaced("  controllers: [fb, rff]\n", "  controllers: [fb, rff, fb_dob]\n" +
                    yaml_line + "\n")


# (name, scenario text, whether yaml.safe_load reads it as the same mapping the loader sees)
CASES = [
    ("empty file", "", False),
    ("only comments", "# nothing here\n\n", False),
    ("not YAML", "name: x\nvehicle: {mass: 0.5, inertia: [1, 1\n", False),
    ("binary garbage", "\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00", False),
    ("a list, not a mapping", "- 1\n- 2\n", True),
    ("a scalar, not a mapping", "hello\n", False),
    ("truncated", BASE[:BASE.index("semi_axes: [0.9")], False),
    ("tab indentation", "name: x\nplan:\n\thorizon: 5\n", False),
    ("missing vehicle", replaced(
        "vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}\n",
        ""), True),
    ("missing mass", replaced("mass: 0.5, ", ""), True),
    ("missing start", replaced(
        "  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], "
        "rates_deg: [0, 0]}\n", ""), True),
    ("missing goal position", replaced("goal:  {position: [5, 11, 0], ", "goal:  {"), True),
    ("missing spline order", replaced("{intervals: 1, order: 12, smoothness: 11}",
                                      "{intervals: 1, smoothness: 11}"), True),
    ("missing beta", replaced("beta: 1.0, ", ""), True),
    ("typo at top level", replaced("vehicle: {mass", "vehicel: {mass"), True),
    ("typo spline", replaced("  spline: {", "  splin: {"), True),
    ("typo semi_axes", replaced("semi_axes: [2, 1, 5]", "semiaxes: [2, 1, 5]"), True),
    ("typo in a track key", replaced("  controllers: [fb, rff]", "  controlers: [fb, rff]"),
     True),
    ("unknown key", replaced("  cost: min_jerk\n", "  cost: min_jerk\n  frobnicate: 3\n"), True),
    ("typo in a value", replaced("cost: min_jerk", "cost: min_jerks"), True),
    ("unknown controller", replaced("[fb, rff]", "[fb, rffx]"), True),
    ("duplicate key", replaced("  cost: min_jerk\n", "  cost: min_jerk\n  cost: min_snap\n"),
     False),
    ("mass is a word", replaced("mass: 0.5", "mass: heavy"), True),
    ("mass is a quoted number", replaced("mass: 0.5", 'mass: "0.5"'), True),
    ("inertia is a number", replaced("inertia: [0.002, 0.002, 0.004]", "inertia: 0.002"), True),
    ("spline is a number", replaced("spline: {intervals: 1, order: 12, smoothness: 11}",
                                    "spline: 12"), True),
    ("order is not an integer", replaced("order: 12,", "order: 12.5,"), True),
    ("refine is not a boolean", replaced("refine: true", "refine: maybe"), True),
    ("position of length 2", replaced("start: {position: [0, 0, 0]", "start: {position: [0, 0]"),
     True),
    ("gains of length 3", replaced("x: [625, 500, 150, 20]", "x: [625, 500, 150]"), True),
    ("NaN mass", replaced("mass: 0.5", "mass: .nan"), True),
    ("infinite horizon", replaced("horizon: 5.0", "horizon: .inf"), True),
    ("overflowing number", replaced("tolerance: 1.0e-8", "tolerance: 1.0e999"), True),
    ("zero mass", replaced("mass: 0.5", "mass: 0"), True),
    ("negative inertia", replaced("inertia: [0.002, 0.002, 0.004]",
                                  "inertia: [0.002, -0.002, 0.004]"), True),
    ("exponent below 2", replaced("exponents: [2, 2, 10]", "exponents: [1, 2, 10]"), True),
    ("inverted position box", replaced("max: [10, 15, 10]", "max: [10, -15, 10]"), True),
    ("inverted horizon", replaced("horizon: 5.0\n  cost: min_jerk",
                                  "horizon: {min: 10, max: 2}\n  cost: min_time"), True),
    ("start inside an obstacle", replaced("start: {position: [0, 0, 0]",
                                          "start: {position: [2, 3, 0]"), True),
    ("goal outside the box", replaced("goal:  {position: [5, 11, 0]",
                                      "goal:  {position: [5, 16, 0]"), True),
    ("order below 5", replaced("order: 12, smoothness: 11", "order: 3, smoothness: 2"), True),
    ("smoothness equal to order", replaced("smoothness: 11", "smoothness: 12"), True),
    ("min_time with a fixed horizon", replaced("cost: min_jerk", "cost: min_time"), True),
    ("a million collocation points", replaced("points: 25", "points: 1000000"), True),
    ("huge dense grid", replaced("points_per_interval: 100", "points_per_interval: 1000000"),
     True),
    ("disturbance does not parse", replaced('x: "cos(2*t)+1"', 'x: "cos(2*t+1"'), True),
    ("disturbance with an unknown variable", replaced('x: "cos(2*t)+1"', 'x: "cos(2*s)+1"'),
     True),
    ("non-Hurwitz gains", replaced("x: [625, 500, 150, 20]", "x: [625, 500, 150, -20]"), True),
    ("alpha of 1", replaced("alpha: 0.4", "alpha: 1.0"), True),
    ("bad control rate", replaced("control_rate: continuous", "control_rate: fast"), True),
    ("observer order 0", observer("  observer: {translational: {order: 0}}"), True),
    ("observer bandwidth negative", observer("  observer: {rotational: {bandwidth: -40}}"), True),
    ("observer pole in the right half plane",
     observer("  observer: {translational: {poles: [-10, 5, -20]}}"), True),
    ("observer bandwidth and poles",
     observer("  observer: {rotational: {bandwidth: 9, poles: [-1, -2]}}"), True),
    ("observer typo", observer("  observer: {translational: {bandwith: 9}}"), True),
    ("observer startup word", observer("  observer: {startup: soon}"), True),
    ("fail_on_collision not a boolean", observer("  fail_on_collision: maybe"), True),
    ("hover_before negative", observer("  hover_before: -1"), True),
    ("unknown observer controller", replaced("[fb, rff]", "[fb, fb_dobb]"), True),
]

LOCATED = re.compile(r"^(?P<where>.*?(?::\d+)*): (?P<message>.*)$")


def cli_error(track_exe, tmp_path, text):
    """What flatquad-track prints for the scenario file s.yaml: the message after 'error: '."""
    (tmp_path / "s.yaml").write_bytes(text.encode("utf-8", "surrogateescape"))
    code, out, err = run([track_exe, "s.yaml", "-o", "out", "-q"], cwd=tmp_path)
    assert code == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0][len("error: "):]


def key_of(message):
    """The key path of a CLI message: after 'file:line:column: ', before the next ': '."""
    m = re.match(r"^s\.yaml(?::\d+){0,2}: (.*)$", message)
    assert m, message
    return m.group(1).split(": ")[0]


def python_error(source):
    """The ScenarioError that loading, planning and tracking `source` raises first."""
    with pytest.raises(flatquad.ScenarioError) as info:
        scenario = flatquad.load_scenario(source)
        flatquad.track(scenario, flatquad.plan(scenario))
    return info.value


def test_there_are_at_least_fifty_cases():
    assert len(CASES) >= 50
    assert sum(1 for _, _, as_mapping in CASES if as_mapping) >= 40


@pytest.mark.parametrize("name,text,as_mapping", CASES, ids=[c[0] for c in CASES])
def test_file_raises_the_cli_message(name, text, as_mapping, track_exe, tmp_path, monkeypatch):
    expected = cli_error(track_exe, tmp_path, text)
    monkeypatch.chdir(tmp_path)
    e = python_error("s.yaml")
    assert isinstance(e, ValueError)
    assert str(e) == expected
    assert e.file == "s.yaml"
    assert e.key == key_of(expected)
    assert f"{e.key}: " in e.message or e.message == e.key
    assert expected.endswith(e.message)


@pytest.mark.parametrize("name,text", [(c[0], c[1]) for c in CASES if c[2]],
                         ids=[c[0] for c in CASES if c[2]])
def test_mapping_raises_the_same_key(name, text, track_exe, tmp_path):
    expected = cli_error(track_exe, tmp_path, text)
    mapping = yaml.safe_load(text)
    assert isinstance(mapping, (dict, list))
    e = python_error(mapping)
    assert e.file == "<mapping>"
    assert e.key == key_of(expected), (str(e), expected)


def test_a_mapping_value_without_a_yaml_form_names_its_key():
    mapping = yaml.safe_load(BASE)
    mapping["vehicle"]["mass"] = object()
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.load_scenario(mapping)
    assert info.value.key == "vehicle.mass"


def test_numpy_values_in_a_mapping_are_their_numbers():
    import numpy as np
    mapping = yaml.safe_load(BASE)
    mapping["vehicle"]["inertia"] = np.array([0.002, 0.002, 0.004])
    mapping["vehicle"]["mass"] = np.float64(0.5)
    mapping["plan"]["spline"]["order"] = np.int64(12)
    assert flatquad.load_scenario(mapping).vehicle == flatquad.load_scenario(
        yaml.safe_load(BASE)).vehicle


def test_plan_and_track_require_their_sections_with_the_cli_message(plan_exe, track_exe,
                                                                     tmp_path, monkeypatch):
    no_plan = BASE[:BASE.index("plan:")] + BASE[BASE.index("track:"):]
    no_track = BASE[:BASE.index("track:")]
    (tmp_path / "p.yaml").write_text(no_plan)
    (tmp_path / "t.yaml").write_text(no_track)
    _, _, plan_err = run([plan_exe, "p.yaml", "-o", "x.csv"], cwd=tmp_path)
    _, _, track_err = run([track_exe, "t.yaml", "-o", "out"], cwd=tmp_path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.plan(flatquad.load_scenario("p.yaml"))
    assert "error: " + str(info.value) == plan_err.strip()
    scenario = flatquad.load_scenario("t.yaml")
    plan = flatquad.plan(scenario)
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.track(scenario, plan)
    assert "error: " + str(info.value) == track_err.strip()


def test_unknown_solver_and_controller_arguments_raise(root):
    scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.plan(scenario, solver="snopt")
    assert info.value.key == "solver"
    plan = flatquad.plan(scenario)
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.track(scenario, plan, controllers=["fb", "rbf"])
    assert info.value.key == "controllers" and "did you mean 'rff'" in str(info.value)
