#!/usr/bin/env python3
"""render_pass_timings.py FLUIDSIM SCENE WORK_DIR: summary.json's per-pass GPU times of a Vulkan
run with --render are those of the same run without it.

On lavapipe a device that has drawn no longer times its compute passes (every pass read 0.02-0.04
ms), so `fluidsim run --render` gives the pictures a device of their own unless they draw from the
backend's buffers. The check: the step passes' summed mean time with --render is at least 0.3x
the run's without (measured 1.0-1.9x on a loaded 2-core host; 0.04x with the shared device),
a ratio of two runs on one machine, not a time.
"""
import json
import os
import shutil
import subprocess
import sys

fluidsim, scene, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
STEP_PASSES = ["grid_count", "grid_scatter", "grid_order", "density", "forces", "integrate"]


def run(name, extra):
    out = os.path.join(work, name)
    cmd = [fluidsim, "run", scene, "--backend", "vulkan", "--steps", "20", "--out", out] + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    passes = json.load(open(os.path.join(out, "summary.json")))["pass_ms"]
    missing = [p for p in STEP_PASSES if p not in passes]
    if missing:
        print(f"FAIL: {name}: summary.json's pass_ms has no {missing}: {sorted(passes)}")
        sys.exit(1)
    return sum(passes[p] for p in STEP_PASSES), passes


plain, a = run("plain", [])
pictures, b = run("render", ["--render"])
ratio = pictures / plain if plain > 0 else 0.0
print(f"step passes {plain:.3f} ms without --render, {pictures:.3f} ms with it (x{ratio:.2f})")
for p in STEP_PASSES:
    print(f"  {p}: {a[p]:.3f} / {b[p]:.3f} ms")
if ratio < 0.3:
    print("FAIL: with --render the passes' timestamps do not measure them")
    sys.exit(1)
