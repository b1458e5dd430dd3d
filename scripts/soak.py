#!/usr/bin/env python3
"""A long run as a report: what a scene's run holds over simulated time.

    python3 scripts/soak.py SCENE --time T [--backend B] [--every S] [--out DIR] [--fluidsim PATH]

Runs `fluidsim run SCENE --time T` with an output every S simulated seconds (default 1; particles
on, the surface off: `--set output.every=S --set output.particles=true --set output.surface=false`)
and samples the process every 0.5 s of wall time: its resident memory (VmRSS) and open files
(/proc/PID/fd). Writes DIR/soak.csv, one row per output: the simulated time, the particles (the
output's PLY header), the kinetic energy, the highest speed, the density error (mean, max), the
NaN count of the run so far, and the resident memory and open files at the sample nearest the
output's writing; then DIR/soak.png (gnuplot, when installed) and a summary on stdout: the
particle count first and last, the resident memory's range after the first 10 s simulated (the
target: flat within 5%), the open files' range, any NaN. Exits 1 when the run fails, a NaN
appears, the particle count changes after the emitters stop or memory grows past 5% after 10 s.
Linux only (/proc).
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import time

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("scene")
p.add_argument("--time", type=float, required=True)
p.add_argument("--backend", default="vulkan")
p.add_argument("--every", type=float, default=1.0)
p.add_argument("--out", default=None)
p.add_argument("--fluidsim", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "fluidsim"))
a = p.parse_args()
name = os.path.splitext(os.path.basename(a.scene))[0]
out = a.out or os.path.join("out", name + "_soak")
run_dir = os.path.join(out, "run")
shutil.rmtree(run_dir, ignore_errors=True)
os.makedirs(out, exist_ok=True)

cmd = [a.fluidsim, "run", a.scene, "--backend", a.backend, "--time", str(a.time), "--out", run_dir,
       "--set", f"output.every={a.every}", "--set", "output.particles=true", "--set", "output.surface=false"]
print(" ".join(cmd), flush=True)
start = time.time()
proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
samples = []  # (wall s, outputs written so far, rss MB, open files)


def outputs_written():
    try:
        with open(os.path.join(run_dir, "stats.csv")) as f:
            return max(0, sum(1 for _ in f) - 1)
    except OSError:
        return 0


while proc.poll() is None:
    try:
        with open(f"/proc/{proc.pid}/status") as f:
            rss = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:")) / 1024.0
        fds = len(os.listdir(f"/proc/{proc.pid}/fd"))
        samples.append((time.time() - start, outputs_written(), rss, fds))
    except (OSError, StopIteration):
        pass
    time.sleep(0.5)
stdout, stderr = proc.communicate()
wall = time.time() - start
if proc.returncode != 0:
    print(stderr.strip(), file=sys.stderr)
    print(f"soak: the run exited {proc.returncode}", file=sys.stderr)
    sys.exit(1)

with open(os.path.join(run_dir, "stats.csv")) as f:
    stats = list(csv.DictReader(f))


def particles(i):
    with open(os.path.join(run_dir, f"particles_{i:05d}.ply"), "rb") as f:
        for line in f:
            if line.startswith(b"element vertex"):
                return int(line.split()[2])
    return -1


rows = []
for i, s in enumerate(stats):
    # the sample taken once output i was written (the first with more than i outputs)
    near = next((x for x in samples if x[1] > i), samples[-1] if samples else (0, 0, float("nan"), 0))
    rows.append({"time_s": float(s["time_s"]), "particles": particles(i), "kinetic_energy_J": float(s["kinetic_energy_J"]),
                 "max_speed_m_s": float(s["max_speed_m_s"]), "density_error_mean": float(s["density_error_mean"]),
                 "density_error_max": float(s["density_error_max"]), "rss_MB": near[2], "open_files": near[3]})
with open(os.path.join(out, "soak.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)

import json
summary = json.load(open(os.path.join(run_dir, "summary.json")))
nan = summary.get("nan_count", 0)
late = [r for r in rows if r["time_s"] >= 10.0] or rows[len(rows) // 2:]
rss_lo, rss_hi = min(r["rss_MB"] for r in late), max(r["rss_MB"] for r in late)
fd_lo, fd_hi = min(r["open_files"] for r in rows), max(r["open_files"] for r in rows)
growth = (rss_hi - rss_lo) / rss_lo if rss_lo > 0 else float("inf")
print(f"{name}: {a.time:g} s simulated on {a.backend} in {wall:.0f} s wall, {summary.get('steps')} steps; "
      f"particles {rows[0]['particles']} at 0 s, {rows[-1]['particles']} at {rows[-1]['time_s']:g} s; "
      f"resident memory {rss_lo:.1f} to {rss_hi:.1f} MB from {late[0]['time_s']:g} s on ({100 * growth:.1f}%); "
      f"open files {fd_lo} to {fd_hi}; kinetic energy at the end {rows[-1]['kinetic_energy_J']:.3g} J, "
      f"highest speed {rows[-1]['max_speed_m_s']:.3g} m/s; {nan} NaN")
if shutil.which("gnuplot"):
    gp = f"""set terminal pngcairo noenhanced size 900,600 font 'sans,10'
set output '{os.path.join(out, "soak.png")}'
set datafile separator ','
set multiplot layout 2,2 title '{name}: {a.time:g} s on {a.backend}'
set xlabel 't (s)'; set grid
set title 'particles'; plot '{os.path.join(out, "soak.csv")}' skip 1 using 1:2 with lines notitle
set title 'kinetic energy (J)'; plot '' skip 1 using 1:3 with lines notitle
set title 'resident memory (MB)'; plot '' skip 1 using 1:7 with lines notitle
set title 'density error: mean, max'; plot '' skip 1 using 1:5 with lines title 'mean', '' skip 1 using 1:6 with lines title 'max'
unset multiplot
"""
    subprocess.run(["gnuplot"], input=gp, text=True, check=False)
scene = json.load(open(a.scene))
duration = scene.get("time", {}).get("duration", 0.0)
stop = max([e.get("stop", duration) for e in scene.get("emitters", [])], default=0.0)
after = {r["particles"] for r in rows if r["time_s"] > stop + 1e-9}
if len(after) > 1:
    print(f"soak: the particle count changed after the emitters stopped at {stop:g} s: {sorted(after)}", file=sys.stderr)
failed = nan > 0 or growth > 0.05 or len(after) > 1 or any(r["particles"] < 0 for r in rows)
sys.exit(1 if failed else 0)
