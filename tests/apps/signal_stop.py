#!/usr/bin/env python3
"""signal_stop.py FLUIDSIM SCENE WORK_DIR: SIGTERM and SIGINT stop a run cleanly, and it resumes.

For each signal: a CPU run of SCENE is sent the signal once its third output is written; it must
exit 128 + the signal's number, saying on stderr which signal stopped it and the --resume command
to go on; leave no temporary file and no summary.json (the run is not done), but its outputs and
checkpoint; and `fluidsim run SCENE --resume DIR` must then finish it (exit 0, summary.json, as
many outputs as an uninterrupted run).
"""
import os
import shutil
import signal
import subprocess
import sys
import time

fluidsim, scene, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def rows(path):
    try:
        with open(path) as f:
            return max(0, sum(1 for _ in f) - 1)
    except OSError:
        return 0


whole = os.path.join(work, "whole")
subprocess.run([fluidsim, "run", scene, "--backend", "cpu", "--out", whole], check=True, stdout=subprocess.DEVNULL)
want = rows(os.path.join(whole, "stats.csv"))
for sig in (signal.SIGTERM, signal.SIGINT):
    out = os.path.join(work, sig.name)
    p = subprocess.Popen([fluidsim, "run", scene, "--backend", "cpu", "--out", out], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while rows(os.path.join(out, "stats.csv")) < 3 and p.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    if p.poll() is not None:
        fail(f"{sig.name}: the run ended (exit {p.returncode}) before its third output; use a longer scene")
    p.send_signal(sig)
    stdout, stderr = p.communicate(timeout=120)
    print(stderr.strip())
    if p.returncode != 128 + sig.value:
        fail(f"{sig.name}: exit code {p.returncode}, expected {128 + sig.value}")
    if f"stopped by {sig.name}" not in stderr or f"--resume {out}" not in stderr:
        fail(f"{sig.name}: stderr does not name the signal and the --resume command")
    names = os.listdir(out)
    temps = [n for n in names if n.endswith(".tmp")]
    if temps or "summary.json" in names or "checkpoint.bin" not in names:
        fail(f"{sig.name}: left {sorted(names)}: temporary files, a summary.json or no checkpoint")
    r = subprocess.run([fluidsim, "run", scene, "--backend", "cpu", "--resume", out], capture_output=True, text=True)
    if r.returncode != 0 or not os.path.exists(os.path.join(out, "summary.json")):
        fail(f"{sig.name}: --resume exited {r.returncode}: {r.stderr.strip()}")
    if rows(os.path.join(out, "stats.csv")) != want:
        fail(f"{sig.name}: the resumed run has {rows(os.path.join(out, 'stats.csv'))} outputs, the whole run {want}")
    print(f"{sig.name}: exit {p.returncode}, resumed to {want} outputs")
print("PASS")
