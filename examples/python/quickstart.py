"""Plans the paper's Simulation 1, tracks it with its six controllers, plots it (docs/python.md)."""
import pathlib, sys
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt
import flatquad

root = pathlib.Path(__file__).resolve().parents[2]
scenario = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
plan = flatquad.plan(scenario)  # Ipopt; the GIL is released while it solves
print(f"{plan.status}: objective {plan.objective:.4f} in {plan.iterations} iterations")
reference = plan.sample()       # every plan.csv column as a NumPy array
runs = flatquad.track(scenario, plan)  # {"fb": Track, "ff": ..., "ff_dob": ...}
fig, (path, error) = plt.subplots(1, 2, figsize=(11, 4.5))
path.plot(reference["x"], reference["y"], "k--", label="plan", zorder=3)
for name, run in runs.items():
    path.plot(run["x"], run["y"], label=name)
    error.semilogy(run["t"], (run["ex"]**2 + run["ey"]**2 + run["ez"]**2) ** 0.5,
                   label=f"{name} ({run.status}, rms {run.metrics['rms_error_3d']:.3g} m)")
path.set(xlabel="x [m]", ylabel="y [m]", aspect="equal"), path.legend()
error.set(xlabel="t [s]", ylabel="3-D tracking error [m]"), error.legend(fontsize=8)
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "quickstart.png", dpi=120)
