"""Arrays across the boundary (issue 27): what Plan.sample, Controller.step and track() return
equals the command-line tools and the C++ controller bit for bit whatever form the inputs take
(lists, contiguous arrays, strided views, other real dtypes, another byte order, unaligned
memory), under whichever NumPy the package runs with (scripts/test.sh runs this suite under
Debian's NumPy 1.24 and under the newest NumPy 2 from PyPI); anything that is not an array of
real numbers of the right shape raises flatquad.Error naming the argument.

Built against pybind11 2.10 (no NumPy 2 support), under NumPy 2 sample() gave zeros in every
column, Controller("fb").step gave [4.905, 4.905, 4.905] and track()'s columns were zeros."""

import numpy as np
import pytest
import yaml

import flatquad
from conftest import read_csv, run
from test_plan import same_bits

# Controller()'s default vehicle, written out for the C++ reference.
DEFAULT_CONTROLLER = ("vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, "
                      "gravity: 9.81}\ntrack:\n  controllers: [fb]\n")


def forms(a):
    """The same float64 numbers as a list, a contiguous array, strided views (a column of a
    wider table, every other element of a longer array, a transposed copy), big-endian and
    unaligned memory. Each is checked to be what it claims."""
    a = np.asarray(a, dtype=np.float64)
    out = {"list": a.tolist(), "contiguous": np.ascontiguousarray(a)}
    table = np.zeros(a.shape + (3,))
    table[..., 1] = a
    out["column of a table"] = table[..., 1]
    longer = np.zeros(a.shape[:-1] + (2 * a.shape[-1],))
    longer[..., ::2] = a
    out["every other element"] = longer[..., ::2]
    if a.ndim == 2:
        out["fortran order"] = np.asfortranarray(a)
    out["big-endian"] = a.astype(">f8")
    raw = np.zeros(a.nbytes + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64).reshape(a.shape)
    unaligned[...] = a
    out["unaligned"] = unaligned
    for name, v in out.items():
        if name == "list":
            continue
        assert np.array_equal(v, a), name
        contiguous = v.flags.c_contiguous and v.flags.aligned and v.dtype == np.float64
        assert contiguous == (name == "contiguous"), name
    return out


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.fixture(scope="module")
def cli_plan(root, plan_exe, tmp_path_factory):
    """flatquad-plan's plan.csv of Simulation 1 and the same plan from Python."""
    path = root / "scenarios" / "paper-sim1.yaml"
    csv = tmp_path_factory.mktemp("plan") / "plan.csv"
    code, _, err = run([plan_exe, str(path), "-o", str(csv), "-q"])
    assert code == 0, err
    header, rows = read_csv(csv)
    return flatquad.plan(flatquad.load_scenario(path)), header, np.array(rows)


def test_sample_equals_the_cli_for_times_in_every_form(cli_plan):
    plan, header, rows = cli_plan
    t = rows[:, header.index("t")]
    assert not rows[:, 0].flags.c_contiguous  # the CSV table's own column is a strided view
    for name, times in dict(forms(t), **{"column of the CSV table": rows[:, 0]}).items():
        columns = plan.sample(times)
        assert list(columns) == header, name
        for j, column in enumerate(header):
            assert same_bits(columns[column], rows[:, j]), (name, column)
    # integer and single-precision times are converted as NumPy converts them
    whole = plan.sample(np.arange(0, 5, dtype=np.int32))
    assert same_bits(whole["x"], plan.sample([0.0, 1.0, 2.0, 3.0, 4.0])["x"])
    single = np.linspace(0, 5, 11, dtype=np.float32)
    assert same_bits(plan.sample(single)["y"], plan.sample(single.astype(np.float64))["y"])
    # one time: one sample, as a 0-d array or a number
    assert same_bits(plan.sample(np.float64(t[7]))["x"], rows[7:8, 1])
    assert same_bits(plan.sample(t[7])["vz"], rows[7:8, header.index("vz")])


def test_jet_is_the_same_for_times_in_every_form(cli_plan):
    plan, header, rows = cli_plan
    t = rows[::10, 0].copy()
    expected = plan.trajectory.jet(t, 6)
    assert expected.shape == (len(t), 3, 7)
    for name, times in forms(t).items():
        assert np.array_equal(bits(plan.trajectory.jet(times, 6)), bits(expected)), name
    for i in (0, 5, len(t) - 1):
        assert np.array_equal(bits(plan.jet(t[i], 6)), bits(expected[i]))
    # the positions are plan.csv's
    assert same_bits(expected[:, :, 0], rows[::10, 1:4])


def reference_steps(exe, text, tmp_path, t, states, jets):
    """The C++ controller (controller_reference.cpp) on the same ticks: u and the status."""
    path = tmp_path / "controller.yaml"
    path.write_text(text)
    lines = [f"reset {float(t[0])!r} " + " ".join(repr(float(v)) for v in states[0])]
    for i in range(len(t)):
        lines.append(f"step {float(t[i])!r} " + " ".join(repr(float(v)) for v in states[i]) + " " +
                     " ".join(repr(float(v)) for v in jets[i].reshape(-1)))
    code, out, err = run([exe, str(path), "fb"], input="\n".join(lines) + "\n")
    assert code == 0, err
    rows = [line.split(" | ") for line in out.splitlines()]
    return [np.array([float(v) for v in r[0].split()[:3]]) for r in rows], [r[1] for r in rows]


def test_controller_step_equals_the_cpp_law_for_inputs_in_every_form(cli_plan,
                                                                     controller_reference_exe,
                                                                     tmp_path):
    plan, _, _ = cli_plan
    traj = plan.trajectory
    rng = np.random.default_rng(27)
    t = np.array([0.5, 1.0, 2.0, 3.5])
    jets = traj.jet(t, 6)
    # states near the reference (positions and velocities off by up to 0.3), tilted
    states = np.empty((len(t), 10))
    for i in range(len(t)):
        J = jets[i]
        states[i] = [J[0, 0], J[0, 1], J[1, 0], J[1, 1], J[2, 0], J[2, 1], 0.05, 0.1, -0.04, 0.2]
    states[:, :6] += rng.uniform(-0.3, 0.3, (len(t), 6))
    expected, statuses = reference_steps(controller_reference_exe, DEFAULT_CONTROLLER, tmp_path,
                                         t, states, jets)
    assert statuses == ["ok"] * len(t)
    assert all(abs(u[1]) > 1e-3 and abs(u[2]) > 1e-3 and u[1] != u[0] for u in expected)
    c = flatquad.Controller("fb")
    for i in range(len(t)):
        for state_form, state in forms(states[i]).items():
            for jet_form, jet in forms(jets[i]).items():
                u = c.step(t[i], state, jet)
                assert isinstance(u, np.ndarray) and u.dtype == np.float64 and u.shape == (3,)
                assert np.array_equal(bits(u), bits(expected[i])), (i, state_form, jet_form, u)
                assert c.status == "ok"
    # a jet of derivatives 0..4 only (what fb reads), and the states of a Fortran-order table
    table = np.asfortranarray(states)
    assert not table[0].flags.c_contiguous
    for i in range(len(t)):
        u = c.step(t[i], table[i], jets[i][:, :5])
        assert np.array_equal(bits(u), bits(expected[i])), i


def test_the_issues_example_step(cli_plan, controller_reference_exe, tmp_path):
    """Controller("fb").step(1.0, state, plan.trajectory.jet(1.0, 6)) of the issue: at rest at
    the plan's position, level; u1 = m g cos(0) (4.905 N) with torques that are not."""
    plan, _, _ = cli_plan
    jet = plan.trajectory.jet(1.0, 6)
    state = [jet[0, 0], 0, jet[1, 0], 0, jet[2, 0], 0, 0, 0, 0, 0]
    expected, _ = reference_steps(controller_reference_exe, DEFAULT_CONTROLLER, tmp_path,
                                  np.array([1.0]), np.array([state]), jet[None])
    u = flatquad.Controller("fb").step(1.0, state, jet)
    assert np.array_equal(bits(u), bits(expected[0]))
    assert len(set(u.tolist())) == 3


def test_track_columns_equal_the_cli_for_a_scenario_of_arrays(root, track_exe, tmp_path):
    """track() of paper-sim1.yaml read as a mapping whose vectors are lists, arrays and strided
    views, against flatquad-track on the file: every column of track_fb.csv and
    track_ff_dob.csv (with the observer's estimate columns)."""
    path = root / "scenarios" / "paper-sim1.yaml"
    out = tmp_path / "out"
    code, _, err = run([track_exe, str(path), "--controller", "fb,ff_dob", "-o", str(out), "-q"])
    assert code == 0, err
    mapping = yaml.safe_load(path.read_text())
    inertia = np.zeros((3, 2))
    inertia[:, 0] = mapping["vehicle"]["inertia"]
    mapping["vehicle"]["inertia"] = inertia[:, 0]                       # a strided view
    mapping["plan"]["goal"]["position"] = np.array(mapping["plan"]["goal"]["position"],
                                                   dtype=np.float64)   # contiguous
    reversed_gains = np.array(mapping["track"]["gains"]["x"][::-1], dtype=np.int64)
    mapping["track"]["gains"]["x"] = reversed_gains[::-1]               # a negative stride
    bounds = mapping["plan"]["bounds"]["position"]
    bounds["max"] = np.asfortranarray(np.array([bounds["max"]] * 2))[0]  # a Fortran-order row
    scenario = flatquad.load_scenario(mapping)
    runs = flatquad.track(scenario, flatquad.plan(scenario), controllers=["fb", "ff_dob"])
    assert list(runs) == ["fb", "ff_dob"]
    for name, r in runs.items():
        header, rows = read_csv(out / f"track_{name}.csv")
        rows = np.array(rows)
        assert r.columns == header and len(rows) > 100
        for j, column in enumerate(header):
            assert same_bits(r[column], rows[:, j]), (name, column)
            assert same_bits(r.data[column], rows[:, j]), (name, column)
        assert np.max(np.abs(r["x"])) > 1.0  # the flight goes somewhere: not zeros
        assert r.metrics["rms_error_3d"] > 0


STATE, JET = np.zeros(10), np.zeros((3, 7))
# (id, call on Controller("fb") c and Controller("fb_dob") d, the argument the message names,
# what it says came)
BAD_CALLS = [
    ("complex state", lambda c, d: c.step(0.0, np.zeros(10, dtype=complex), JET), "measurement",
     "dtype complex128"),
    ("strings", lambda c, d: c.step(0.0, ["1"] * 10, JET), "measurement", "dtype <U1"),
    ("a None", lambda c, d: c.step(0.0, [0.0] * 9 + [None], JET), "measurement", "dtype object"),
    ("None", lambda c, d: c.step(0.0, None, JET), "measurement", "dtype object"),
    ("a str", lambda c, d: c.step(0.0, "0123456789", JET), "measurement", "dtype <U10"),
    ("dates", lambda c, d: c.step(0.0, np.array(["2020-01-01"] * 10, dtype="datetime64[D]"), JET),
     "measurement", "dtype datetime64[D]"),
    ("9 numbers", lambda c, d: c.step(0.0, np.zeros(9), JET), "measurement", "shape (9,)"),
    ("2 x 5", lambda c, d: c.step(0.0, np.zeros((2, 5)), JET), "measurement", "shape (2, 5)"),
    ("10 x 1", lambda c, d: c.step(0.0, np.zeros((10, 1)), JET), "measurement", "shape (10, 1)"),
    ("a number", lambda c, d: c.step(0.0, 1.0, JET), "measurement", "shape ()"),
    ("jet 7 x 3", lambda c, d: c.step(0.0, STATE, np.zeros((7, 3))), "reference_jet",
     "shape (7, 3)"),
    ("jet flat", lambda c, d: c.step(0.0, STATE, np.zeros(21)), "reference_jet", "shape (21,)"),
    ("jet too short", lambda c, d: c.step(0.0, STATE, np.zeros((3, 4))), "reference_jet",
     "shape (3, 4)"),
    ("jet 3-D", lambda c, d: c.step(0.0, STATE, np.zeros((1, 3, 7))), "reference_jet",
     "shape (1, 3, 7)"),
    ("complex jet", lambda c, d: c.step(0.0, STATE, np.zeros((3, 7), dtype=np.complex64)),
     "reference_jet", "dtype complex64"),
    ("ragged jet", lambda c, d: c.step(0.0, STATE, [[0.0] * 7, [0.0] * 7, [0.0] * 6]),
     "reference_jet", "NumPy cannot make an array of"),
    ("jet of strings", lambda c, d: c.step(0.0, STATE, np.array(["x"] * 21).reshape(3, 7)),
     "reference_jet", "dtype <U1"),
    ("reset 11", lambda c, d: d.reset(0.0, np.zeros(11)), "measurement", "shape (11,)"),
    ("estimate 4", lambda c, d: d.reset(0.0, STATE, np.zeros(4)), "estimate", "shape (4,)"),
    ("complex estimate", lambda c, d: d.reset(0.0, STATE, [1j] * 5), "estimate",
     "dtype complex128"),
    ("u 4", lambda c, d: d.set_applied_input(np.zeros(4)), "u", "shape (4,)"),
    ("u strings", lambda c, d: d.set_applied_input(np.array(["a", "b", "c"])), "u", "dtype <U1"),
]


@pytest.mark.parametrize("call,argument,detail", [b[1:] for b in BAD_CALLS],
                         ids=[b[0] for b in BAD_CALLS])
def test_a_wrong_dtype_or_shape_raises_an_error_naming_the_argument(call, argument, detail):
    """Refused, not converted. Before (issue 27), under NumPy 1.24 too, a complex state lost its
    imaginary part with only a warning, strings were parsed as numbers, None became NaN, and a
    state of shape (2, 5) or (10, 1) was read as its 10 numbers."""
    c, d = flatquad.Controller("fb"), flatquad.Controller("fb_dob")
    with pytest.raises(flatquad.Error) as info:
        call(c, d)
    message = str(info.value)
    assert f": {argument}: expected " in message and detail in message, message


def test_wrong_times_raise_an_error_naming_t(cli_plan):
    plan, _, _ = cli_plan
    for call, detail in [
        (lambda: plan.sample(np.zeros((2, 3))), "(2, 3)"),
        (lambda: plan.sample(np.array([1.0 + 1j])), "complex128"),
        (lambda: plan.sample(["1.0", "2.0"]), "<U3"),
        (lambda: plan.sample([[1.0, 2.0], [3.0]]), "NumPy cannot"),
        (lambda: plan.jet(np.zeros((2, 2)), 4), "(2, 2)"),
        (lambda: plan.trajectory.jet("1.0", 4), "<U3"),
        (lambda: plan.trajectory.jet([None], 4), "object"),
    ]:
        with pytest.raises(flatquad.Error) as info:
            call()
        message = str(info.value)
        assert ": t: expected a time or a 1-D array of times [s]" in message, message
        assert detail in message, message


def test_other_real_dtypes_are_converted_as_numpy_converts_them(cli_plan):
    plan, _, _ = cli_plan
    c = flatquad.Controller("fb")
    jet = plan.trajectory.jet(2.0, 6)
    state = np.array([jet[0, 0], 0.1, jet[1, 0], -0.2, jet[2, 0], 0.3, 0.05, 0, -0.05, 0])

    def u(X, J=jet):
        return bits(c.step(2.0, X, J))

    single = state.astype(np.float32)
    assert np.array_equal(u(single), u(single.astype(np.float64)))
    assert np.array_equal(u(state, jet.astype(np.float32)), u(state, jet.astype(np.float32)
                                                              .astype(np.float64)))
    whole = np.round(state * 10).astype(np.int64)
    assert np.array_equal(u(whole), u(whole.astype(np.float64)))
    assert np.array_equal(u(state.astype(np.longdouble)), u(state))  # float64 values: exact
    assert np.array_equal(u(np.zeros(10, dtype=bool)), u(np.zeros(10)))
    assert np.array_equal(u(state.tolist(), jet.tolist()), u(state))
    assert np.array_equal(u(tuple(state), tuple(map(tuple, jet))), u(state))
    # NaN is a number: the controller's guard answers it (zero inputs, a status), not the binding
    assert np.array_equal(c.step(2.0, [np.nan] * 10, jet), np.zeros(3)) and c.status != "ok"
