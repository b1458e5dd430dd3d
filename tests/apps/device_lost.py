#!/usr/bin/env python3
"""device_lost.py FLUIDSIM SCENE WORK_DIR: a Vulkan device lost mid-run keeps what was written.

A Vulkan run of SCENE whose device is lost at its 700th submission (injected:
FLUID_FAULT_LOSE_DEVICE_AT, VulkanOptions::lose_device_at) must exit 4 naming the lost device and
the --resume command; leave no temporary file and no summary.json, but its outputs to the last
checkpoint; and `fluidsim run SCENE --backend vulkan --resume DIR` must then finish it with the
uninterrupted run's bytes in stats.csv and every particle file.
"""
import filecmp
import os
import shutil
import subprocess
import sys

fluidsim, scene, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(args, env=None):
    return subprocess.run([fluidsim, "run", scene, "--backend", "vulkan"] + args, capture_output=True, text=True,
                          env=env)


whole, lost = os.path.join(work, "whole"), os.path.join(work, "lost")
r = run(["--out", whole])
if r.returncode != 0:
    fail(f"the whole run exited {r.returncode}: {r.stderr.strip()}")
env = dict(os.environ, FLUID_FAULT_LOSE_DEVICE_AT="700")
r = run(["--out", lost], env)
print(r.stderr.strip())
if r.returncode != 4:
    fail(f"the run that lost its device exited {r.returncode}, expected 4")
if "was lost during a submission" not in r.stderr or f"--resume {lost}" not in r.stderr:
    fail("stderr does not name the lost device and the --resume command")
names = os.listdir(lost)
if [n for n in names if n.endswith(".tmp")] or "summary.json" in names or "checkpoint.bin" not in names:
    fail(f"left {sorted(names)}: temporary files, a summary.json or no checkpoint")
kept = len([n for n in names if n.startswith("particles_") and n.endswith(".ply")])
total = len([n for n in os.listdir(whole) if n.startswith("particles_") and n.endswith(".ply")])
if not 0 < kept < total:
    fail(f"{kept} particle files kept of {total}: the device was not lost mid-run")
r = run(["--resume", lost])
if r.returncode != 0:
    fail(f"--resume exited {r.returncode}: {r.stderr.strip()}")
files = sorted(n for n in os.listdir(whole) if n == "stats.csv" or n.endswith(".ply"))
differ = [n for n in files if not filecmp.cmp(os.path.join(whole, n), os.path.join(lost, n), shallow=False)]
if differ:
    fail(f"{len(differ)} of {len(files)} files differ from the whole run's: {differ[:5]}")
print(f"lost at the 700th submission with {kept} of {total} outputs written; resumed: {len(files)} files as the whole run's")
print("PASS")
