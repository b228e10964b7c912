#!/usr/bin/env python3
"""scripts/plot_replanning.py on a real run: flatquad-track replans scenarios/moving-obstacle.yaml
(one controller), the script draws the path and latency figures and the animated GIF; checks
that every file is written, that the GIF has a frame per 1/20 s of the flight, and that
replans.csv agrees with summary.json's counts."""
import argparse
import csv
import json
import os
import subprocess
import sys

from PIL import Image


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--track", required=True)
    p.add_argument("--scenario", required=True)
    p.add_argument("--script", required=True)
    p.add_argument("--work", required=True)
    a = p.parse_args()
    out = os.path.join(a.work, "run")
    figs = os.path.join(a.work, "figures")
    os.makedirs(a.work, exist_ok=True)
    subprocess.run([a.track, a.scenario, "-o", out, "--controller", "fb_dob", "--quiet"],
                   check=True)
    subprocess.run([sys.executable, a.script, out, "-o", figs, "--gif", "--quiet"], check=True)
    for name in ("replan_path_xy.png", "replan_path_xy.svg", "replan_latency.png",
                 "replan_latency.svg", "replan_flight.gif"):
        path = os.path.join(figs, name)
        assert os.path.getsize(path) > 1000, f"{path} missing or empty"
    gif = Image.open(os.path.join(figs, "replan_flight.gif"))
    assert gif.n_frames >= 5 * 20, f"expected a frame per 50 ms of the 5 s flight, got {gif.n_frames}"
    summary = json.load(open(os.path.join(out, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(out, "replans.csv"))))
    rp = summary["replan"]
    assert len(rows) == rp["updates"] + 1
    accepted = sum(1 for r in rows[1:] if r["accepted"] == "1")
    kept = sum(1 for r in rows[1:] if r["kept"] == "1")
    assert accepted == rp["accepted"] and kept == rp["kept"], (accepted, kept, rp)
    segments = {r["segment"] for r in csv.DictReader(open(os.path.join(out, "replan_segments.csv")))}
    assert len(segments) == rp["segments"] == accepted + 1
    print("replanning figures: ok,", gif.n_frames, "frames,", accepted, "accepted replans")


if __name__ == "__main__":
    main()
