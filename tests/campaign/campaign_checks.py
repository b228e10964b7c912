"""What the campaign's Python tests share: their command line (--campaign, --work), checks that
collect their failures instead of stopping at the first, running flatquad-campaign on a campaign
text, and the exit status at the end."""

import argparse
import os
import shutil
import subprocess
import sys

failures = []


def arguments():
    """--campaign EXE --work DIR; DIR is emptied (created) before the test writes into it."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--campaign", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    return args


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL: {message}", file=sys.stderr)
    return condition


def run(cmd, env=None, expect=0):
    """Runs cmd without a display; checks its exit status."""
    e = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    e.update(env or {})
    p = subprocess.run(cmd, capture_output=True, text=True, env=e)
    check(p.returncode == expect, f"{' '.join(cmd)}: exit {p.returncode}, expected {expect}: {p.stderr}")
    return p


def run_campaign(exe, work, name, text, flags=("-q",), env=None):
    """Writes WORK/NAME.yaml and runs the campaign into WORK/NAME; returns (directory, process)."""
    path = os.path.join(work, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    out = os.path.join(work, name)
    return out, run([exe, path, "-o", out, *flags], env=env)


def finish(what):
    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print(f"{what}: all checks passed")
    return 0
