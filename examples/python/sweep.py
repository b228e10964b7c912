"""Sweeps the arm-length error Delta_l / l of the paper's Simulation 1 plant and compares how FB,
RFF and FF with the disturbance observer track one plan (docs/python.md).

The scenario is read as a dict, changed in a loop and loaded from the dict: the loader checks
each variant as it checks a file (a bad value raises flatquad.ScenarioError naming its key).
"""
import pathlib

import yaml

import flatquad

root = pathlib.Path(__file__).resolve().parents[2]
base = yaml.safe_load((root / "scenarios" / "paper-sim1.yaml").read_text())
plan = flatquad.plan(flatquad.load_scenario(base))  # one plan, tracked on every plant
assert plan.ok, plan.failure_reason

controllers = ["fb", "rff", "ff_dob"]
print("arm_length_error  " + "  ".join(f"{c + ' rms error':<22}" for c in controllers))
for error in [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]:
    base["track"]["plant"]["arm_length_error"] = error
    runs = flatquad.track(flatquad.load_scenario(base), plan, controllers=controllers)
    cells = [f"{r.metrics['rms_error_3d']:.4f} m ({r.status})".ljust(22) for r in runs.values()]
    print(f"{error:>16.2f}  " + "  ".join(cells))
