#!/usr/bin/env python3
"""Tracking error and peak torque against the disturbance observer's bandwidth.

Runs flatquad-track on a shipped scenario (with its planned reference) once per bandwidth, with
the observer's translational bandwidth set to each value and the rotational one to `--ratio`
times it (the defaults keep that ratio: 60/30 = 2), and writes one JSON file with the metrics of
every run. scripts/report_tables.py turns it into the tuning table of docs/controllers.md.

  scripts/observer_sweep.py --track build/release/src/cli/flatquad-track \\
      --scenario scenarios/paper-sim2-min-time.yaml --plan out/paper-sim2-min-time/plan.json \\
      -o out/observer-sweep/paper-sim2-min-time.json

Exit code 0 on success, 1 when a run fails, 2 for bad arguments.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

DEFAULT_BANDWIDTHS = [5, 10, 15, 20, 30, 40, 60, 80]


def observer_yaml(bandwidth, ratio, order_t, order_r):
    return ("{translational: {order: %d, bandwidth: %g}, rotational: {order: %d, bandwidth: %g}}"
            % (order_t, bandwidth, order_r, ratio * bandwidth))


def with_observer(text, observer):
    """The scenario text with track.observer set (replaced if the file has one)."""
    if re.search(r"^  observer:.*$", text, flags=re.M):
        return re.sub(r"^  observer:.*$", "  observer: " + observer, text, count=1, flags=re.M)
    return re.sub(r"^track:\n", "track:\n  observer: " + observer + "\n", text, count=1,
                  flags=re.M)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--track", required=True, help="the flatquad-track executable")
    p.add_argument("--scenario", required=True)
    p.add_argument("--plan", required=True, help="plan.json of the scenario")
    p.add_argument("--controllers", default="fb_dob,ff_dob")
    p.add_argument("--bandwidths", default=",".join(str(b) for b in DEFAULT_BANDWIDTHS),
                   help="translational bandwidths [rad/s], comma-separated")
    p.add_argument("--ratio", type=float, default=2.0,
                   help="rotational bandwidth / translational bandwidth")
    p.add_argument("--order-translational", type=int, default=3)
    p.add_argument("--order-rotational", type=int, default=2)
    p.add_argument("-o", "--output", required=True, help="the JSON file to write")
    args = p.parse_args(argv)
    try:
        bandwidths = [float(b) for b in args.bandwidths.split(",") if b.strip()]
    except ValueError:
        print(f"observer_sweep: --bandwidths: expected numbers, got {args.bandwidths!r}",
              file=sys.stderr)
        return 2
    if not bandwidths or any(not b > 0 for b in bandwidths) or not args.ratio > 0:
        print("observer_sweep: expected bandwidths > 0 and a ratio > 0", file=sys.stderr)
        return 2
    with open(args.scenario, encoding="utf-8") as f:
        text = f.read()
    runs = []
    with tempfile.TemporaryDirectory() as work:
        for b in bandwidths:
            obs = observer_yaml(b, args.ratio, args.order_translational, args.order_rotational)
            scenario = os.path.join(work, "scenario.yaml")
            with open(scenario, "w", encoding="utf-8") as f:
                f.write(with_observer(text, obs))
            out = os.path.join(work, "out")
            r = subprocess.run([args.track, scenario, "--plan", args.plan, "-o", out,
                                "--controller", args.controllers, "--quiet"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                print(r.stdout + r.stderr, file=sys.stderr)
                print(f"observer_sweep: bandwidth {b:g} failed (exit {r.returncode})",
                      file=sys.stderr)
                return 1
            with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
                summary = json.load(f)
            for c in summary["controllers"]:
                m = c["metrics"]
                runs.append({"controller": c["name"], "bandwidth_translational": b,
                             "bandwidth_rotational": args.ratio * b,
                             "rms_error_3d": m["rms_error_3d"], "max_error_3d": m["max_error_3d"],
                             "max_abs_input": m["max_abs_input"], "status": c["status"]})
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    result = {"format": "flatquad-observer-sweep", "version": 1,
              "scenario": os.path.basename(args.scenario),
              "orders": [args.order_translational, args.order_rotational],
              "ratio": args.ratio, "runs": runs}
    tmp = args.output + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
