#!/usr/bin/env python3
"""flatquad-campaign's progress report: a bar redrawn in place when stderr is a terminal (a
pseudo-terminal here), plain lines otherwise, nothing with --quiet (errors still shown).

CTest: campaign_progress. Usage: test_campaign_progress.py --campaign EXE --work DIR
"""

import os
import pty
import re
import subprocess

from campaign_checks import arguments, check, finish

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "short-track.yaml")


def on_terminal(cmd):
    """Runs cmd with stderr on a pseudo-terminal; returns (exit status, what it wrote there)."""
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not chunk:
            break
        out += chunk
    os.close(master)
    return p.wait(), out.decode(errors="replace")


def main():
    args = arguments()
    path = os.path.join(args.work, "c.yaml")
    with open(path, "w") as f:
        f.write(f"base: {SCENARIO}\nmode: track\nruns: 12\nseed: 2\n"
                "sample:\n  vehicle.mass: {uniform: [0.45, 0.55]}\n")
    out = lambda name: os.path.join(args.work, name)  # noqa: E731

    status, tty = on_terminal([args.campaign, path, "-o", out("tty"), "--no-plots", "--jobs", "1"])
    check(status == 0, f"on a terminal: exit {status}: {tty}")
    bars = re.findall(r"\r\[[#-]{30}\] (\d+)/12 runs +[0-9.e+]+ runs/s +ETA \S+( s| min \d+ s)? +failures 0", tty)
    check(bars and bars[-1][0] == "12", f"no progress bar ending at 12/12 on the terminal: {tty!r}")
    check("\r[##############################] 12/12" in tty, f"a full bar at the end: {tty!r}")

    p = subprocess.run([args.campaign, path, "-o", out("plain"), "--no-plots", "--jobs", "1"],
                       capture_output=True, text=True)
    check(p.returncode == 0, f"plain: exit {p.returncode}")
    check("\r" not in p.stderr and "\x1b" not in p.stderr, f"plain lines only: {p.stderr!r}")
    check(re.search(r"^flatquad-campaign: 12/12 runs +[0-9.e+]+ runs/s +ETA .* failures 0$",
                    p.stderr, re.M) is not None, f"the final plain line: {p.stderr!r}")
    check("reference planned once: verified" in p.stderr, f"the reference line: {p.stderr!r}")
    check("fb: ok 12/12" in p.stdout and "rff: ok 12/12" in p.stdout, f"the summary: {p.stdout!r}")

    status, tty = on_terminal([args.campaign, path, "-o", out("quiet"), "--no-plots", "-q"])
    check(status == 0 and tty == "", f"--quiet on a terminal: exit {status}, wrote {tty!r}")
    p = subprocess.run([args.campaign, path, "-o", out("quiet"), "--no-plots", "-q"],
                       capture_output=True, text=True)
    check(p.returncode == 2 and p.stderr.startswith("error: ") and p.stdout == "",
          f"--quiet still reports errors: {p.returncode} {p.stderr!r}")
    return finish("campaign progress")


if __name__ == "__main__":
    raise SystemExit(main())
