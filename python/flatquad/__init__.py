"""flatquad: flatness-based quadrotor trajectory planning and robust tracking control.

The C++ library flatquad with the command-line tools' scenario loader, planner and tracking
bridges, from Python with NumPy arrays (docs/python.md):

    import flatquad
    scenario = flatquad.load_scenario("scenarios/paper-sim1.yaml")
    plan = flatquad.plan(scenario)            # the GIL is released while it solves
    runs = flatquad.track(scenario, plan)     # {"fb": Track, ...}
    u = flatquad.Controller("fb").step(t, state, plan.trajectory.jet(t, 6))
"""

from ._flatquad import (
    Controller,
    Error,
    Plan,
    Scenario,
    ScenarioError,
    Track,
    Trajectory,
    load_scenario,
    plan,
    track,
)

__all__ = [
    "Controller",
    "Error",
    "Plan",
    "Scenario",
    "ScenarioError",
    "Track",
    "Trajectory",
    "load_scenario",
    "plan",
    "track",
]
__version__ = "0.1.0"
