"""Controller.step equals the C++ controller (FlatnessController, ObserverController, called
directly by tests/python/controller_reference.cpp) bit for bit on random states and
references, for every kind and for options given as mappings or taken from a scenario."""

import numpy as np
import pytest
import yaml

import flatquad
from conftest import run

VEHICLE = "vehicle: {mass: 0.62, inertia: [0.0023, 0.0021, 0.004], arm_length: 0.18}\n"
# Options away from the defaults, so that a binding that dropped one would differ.
TRACK = """track:
  controllers: [{kind}]
  gains: {{x: [1296, 864, 216, 24], y: [625, 500, 150, 20], z: [36, 12]}}
  robust: {{alpha: 0.3, beta: 0.8, epsilon: 0.05, Q: 2, form: {form}}}
  feedforward_reconstruction: {reconstruction}
  attitude_limit_deg: 80
  observer:
    translational: {{order: 2, bandwidth: 25}}
    rotational: {{poles: [-50, -70, -90]}}
    startup: 0.02
"""

KINDS = [("fb", "per_axis", "quasi_static"), ("ff", "per_axis", "applied_thrust"),
         ("rfb", "per_axis", "quasi_static"), ("rff", "per_axis", "quasi_static"),
         ("rff", "vector", "quasi_static"), ("fb_dob", "per_axis", "quasi_static"),
         ("ff_dob", "per_axis", "applied_thrust")]


def random_steps(rng, n):
    """n control ticks: increasing times, states near hover (some beyond the 80 deg guard),
    and reference jets with derivatives 0..6."""
    t = np.cumsum(rng.uniform(0.001, 0.02, n))
    # (x, vx, y, vy, z, vz, theta, theta_dot, phi, phi_dot)
    X = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(-2, 2, n),
                         rng.uniform(-1, 1, n), rng.uniform(-2, 2, n), rng.uniform(-1, 1, n),
                         rng.uniform(-0.4, 0.4, n), rng.uniform(-1, 1, n),
                         rng.uniform(-0.4, 0.4, n), rng.uniform(-1, 1, n)])
    X[rng.choice(n, n // 20, replace=False), 6] = 1.45  # theta at 83 deg: the attitude guard
    scale = np.array([1.0, 1.0, 2.0, 5.0, 20.0, 50.0, 100.0])
    F = rng.normal(size=(n, 3, 7)) * scale
    return t, X, F


def command_lines(t0, X0, t, X, F):
    # float(): under NumPy 2 the repr of a NumPy scalar is "np.float64(...)"
    rows = [f"reset {float(t0)!r} " + " ".join(repr(float(v)) for v in X0)]
    for i in range(len(t)):
        rows.append(f"step {float(t[i])!r} " + " ".join(repr(float(v)) for v in X[i]) + " " +
                    " ".join(repr(float(v)) for v in F[i].reshape(-1)))
    return "\n".join(rows) + "\n"


def steps_equal_the_reference(c, t, X, F, expected):
    """Steps the Controller c through the ticks and asserts each command, estimate and status
    equal the C++ reference's line to the bit; returns the statuses seen."""
    statuses = set()
    for i in range(len(t)):
        u = c.step(t[i], X[i], F[i])
        numbers = np.array([float(v) for v in expected[i][0].split()])
        assert np.array_equal(u.view(np.uint64), numbers[:3].view(np.uint64)), (i, u)
        estimate = c.estimate if c.has_observer else np.zeros(5)
        assert np.array_equal(estimate.view(np.uint64), numbers[3:].view(np.uint64)), i
        assert c.status == expected[i][1]
        statuses.add(c.status)
    return statuses


@pytest.mark.parametrize("kind,form,reconstruction", KINDS,
                         ids=[f"{k}-{f}-{r}" for k, f, r in KINDS])
def test_step_equals_the_cpp_controller(kind, form, reconstruction, controller_reference_exe,
                                        tmp_path):
    text = VEHICLE + TRACK.format(kind=kind, form=form, reconstruction=reconstruction)
    path = tmp_path / "controller.yaml"
    path.write_text(text)
    rng = np.random.default_rng(abs(hash((kind, form, reconstruction))) % 2**32)
    n = 400
    t, X, F = random_steps(rng, n)
    t0, X0 = 0.0, X[0]
    code, out, err = run([controller_reference_exe, str(path), kind],
                         input=command_lines(t0, X0, t, X, F))
    assert code == 0, err
    expected = [line.split(" | ") for line in out.splitlines()]
    assert len(expected) == n

    mapping = yaml.safe_load(text)
    options = dict(mapping["track"])
    del options["controllers"]
    from_mapping = flatquad.Controller(kind, vehicle=mapping["vehicle"], **options)
    from_scenario = flatquad.Controller.from_scenario(flatquad.load_scenario(str(path)), kind)
    statuses = set()
    for c in (from_mapping, from_scenario):
        assert c.kind == kind and c.has_observer == kind.endswith("_dob")
        assert c.reference_order == (6 if form == "vector" and kind == "rff" else 4)
        c.reset(t0, X0)
        statuses |= steps_equal_the_reference(c, t, X, F, expected)
    assert "ok" in statuses and len(statuses) >= 2  # the guards were exercised too


COMPENSATION = """  compensation:
    actuator: {{layout: x, lag_up: 0.0125, lag_down: 0.025, thrust_max: 4.0}}
    measurement_delay: 0.01
    input_delay: 0.004
    rigid_body: {rigid}
    observer_lag: 0.04
  integrator: {{control_rate: 500}}
"""


@pytest.mark.parametrize("kind,rigid", [("fb", "false"), ("rff", "true"), ("fb_dob", "true"),
                                        ("ff_dob", "false")])
def test_compensated_step_equals_the_cpp_controller(kind, rigid, controller_reference_exe,
                                                    tmp_path):
    """track.compensation through Controller: the law with its rotor model, prediction, lead and
    rigid-body torque map is the C++ CompensatedController's step to the bit, and it takes
    nothing but the measurement and the jet."""
    text = (VEHICLE + TRACK.format(kind=kind, form="per_axis", reconstruction="quasi_static") +
            COMPENSATION.format(rigid=rigid))
    path = tmp_path / "controller.yaml"
    path.write_text(text)
    rng = np.random.default_rng(7)
    n = 300
    t, X, F = random_steps(rng, n)
    X[:, [7, 9]] *= 0.2  # rates the rotors' lead can follow
    code, out, err = run([controller_reference_exe, str(path), kind],
                         input=command_lines(0.0, X[0], t, X, F))
    assert code == 0, err
    expected = [line.split(" | ") for line in out.splitlines()]
    mapping = yaml.safe_load(text)
    options = dict(mapping["track"])
    del options["controllers"], options["integrator"]
    c = flatquad.Controller(kind, vehicle=mapping["vehicle"], **options)
    assert c.compensated
    c.reset(0.0, X[0])
    assert "ok" in steps_equal_the_reference(c, t, X, F, expected)
    with pytest.raises(flatquad.Error, match="takes nothing more"):
        c.set_applied_input([4.9, 0.0, 0.0])
    with pytest.raises(flatquad.Error, match="no warm start"):
        c.reset(0.0, X[0], estimate=[0.1, 0, 0, 0, 0])


def test_compensation_with_nothing_modelled_is_the_plain_law():
    plain = flatquad.Controller("fb")
    same = flatquad.Controller("fb", compensation={"lead": True})
    assert not same.compensated  # nothing modelled: the plain law itself
    jet = np.zeros((3, 7))
    state = np.zeros(10)
    state[1] = 0.3
    assert np.array_equal(plain.step(0.0, state, jet), same.step(0.0, state, jet))


def test_bad_compensation_raises_a_scenario_error_naming_the_key():
    with pytest.raises(flatquad.ScenarioError, match="track.compensation.lead_gain"):
        flatquad.Controller("fb", compensation={"measurement_delay": 0.01, "lead_gain": 2})
    with pytest.raises(flatquad.ScenarioError, match="track.compensation.measurement_delay"):
        flatquad.Controller("fb", compensation={"measurement_delay": -0.01})


def test_a_jet_shorter_than_the_controller_reads_is_refused():
    c = flatquad.Controller("rff", robust={"beta": 1.0, "form": "vector"})
    with pytest.raises(flatquad.Error):
        c.step(0.0, np.zeros(10), np.zeros((3, 5)))
    with pytest.raises(flatquad.Error):
        flatquad.Controller("fb").step(0.0, np.zeros(9), np.zeros((3, 5)))


def test_bad_options_raise_scenario_errors_naming_the_key():
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.Controller("fb", gains={"x": [625, 500, 150, -20]})
    assert info.value.key == "track.gains.x" and "Hurwitz" in str(info.value)
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.Controller("fb_dob", observer={"translational": {"bandwith": 9}})
    assert info.value.key == "track.observer.translational.bandwith"
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.Controller("rbf")
    assert info.value.key == "track.controllers[0]" and "did you mean" in str(info.value)
    with pytest.raises(flatquad.ScenarioError) as info:
        flatquad.Controller("rff")
    assert "beta" in str(info.value)


def test_closing_the_loop_in_python_tracks_the_plan(root):
    """A user's own loop: the plan's reference, Controller.step at 500 Hz, the nominal model
    integrated by a fixed-step RK4 here in Python. fb on the nominal plant tracks to
    millimetres (the paper's Simulation 1 without uncertainty)."""
    scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    plan = flatquad.plan(scenario)
    v = scenario.vehicle
    M, (Ix, Iy, _), l, g = v["mass"], v["inertia"], v["arm_length"], v["gravity"]

    def f(X, u):  # the model (7)-(11) with psi = 0; X = (x, vx, y, vy, z, vz, th, thd, ph, phd)
        _, vx, _, vy, _, vz, th, thd, ph, phd = X
        u1, u2, u3 = u
        return np.array([vx, u1 / M * np.sin(th) * np.cos(ph), vy, -u1 / M * np.sin(ph), vz,
                         u1 / M * np.cos(th) * np.cos(ph) - g, thd, l / Iy * u2, phd,
                         l / Ix * u3])

    c = flatquad.Controller("fb")
    traj = plan.trajectory
    J = traj.jet(traj.t0, 1)  # the plan starts at rest, level
    X = np.array([J[0, 0], J[0, 1], J[1, 0], J[1, 1], J[2, 0], J[2, 1], 0, 0, 0, 0])
    dt, worst = 0.002, 0.0
    for k in range(int(round(traj.duration / dt))):
        t = traj.t0 + k * dt
        u = c.step(t, X, traj.jet(t, 6))
        assert c.ok, c.status
        k1 = f(X, u)
        k2 = f(X + dt / 2 * k1, u)
        k3 = f(X + dt / 2 * k2, u)
        k4 = f(X + dt * k3, u)
        X = X + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        worst = max(worst, np.linalg.norm(X[[0, 2, 4]] - traj.jet(t + dt, 0)[:, 0]))
    assert worst < 0.01
