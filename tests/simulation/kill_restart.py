#!/usr/bin/python3
"""Kill -9 a run in the middle, restart it from its checkpoint, and compare with the
uninterrupted run: bitwise on 1 rank, to solver tolerance on more.

usage: kill_restart.py JAMFLOW SCENE RANKS WORKDIR [MPIEXEC]
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

jamflow, scene, ranks, work = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
mpiexec = sys.argv[5] if len(sys.argv) > 5 else "mpiexec"
overrides = ["--set", "shear.strain=0.06", "--set", "output.data_interval=0.005",
             "--set", "output.checkpoint_interval=0.02", "--set", "output.snapshot_interval=0",
             "--set", "output.checkpoint_wall_seconds=0"]


def command(args):
    base = [mpiexec, "--oversubscribe", "-np", str(ranks), jamflow] if ranks > 1 else [jamflow]
    return base + args


def rows(path):
    with open(path) as f:
        return list(csv.reader(f))


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
straight, killed = os.path.join(work, "straight"), os.path.join(work, "killed")
subprocess.run(command(["run", scene, "--out", straight, "--quiet"] + overrides), check=True)

proc = subprocess.Popen(command(["run", scene, "--out", killed, "--quiet"] + overrides), start_new_session=True)
checkpoint = os.path.join(killed, "checkpoint.h5")
while not os.path.exists(checkpoint) and proc.poll() is None:
    time.sleep(0.005)
if proc.poll() is not None:
    sys.exit("the run ended before it could be killed; make it longer")
os.killpg(proc.pid, signal.SIGKILL)  # the whole process group: mpiexec and its ranks
proc.wait()
# mpiexec may start its ranks in process groups of their own: kill any that survived, so that
# no orphaned rank keeps a core busy for the tests that follow.
subprocess.run(["pkill", "-9", "-f", killed], check=False)
time.sleep(0.5)
if os.path.exists(os.path.join(killed, "summary.json")):
    sys.exit("summary.json exists after the kill: the run was not interrupted")
print("killed at checkpoint; rows written so far:", len(rows(os.path.join(killed, "rheology.csv"))) - 1)

subprocess.run(command(["run", "--restart", killed, "--quiet"]), check=True)
a, b = rows(os.path.join(straight, "rheology.csv")), rows(os.path.join(killed, "rheology.csv"))
if len(a) != len(b):
    sys.exit(f"row counts differ: {len(a)} uninterrupted vs {len(b)} restarted")
if ranks == 1:
    if a != b:
        bad = next(k for k in range(len(a)) if a[k] != b[k])
        sys.exit(f"not bitwise identical from row {bad}: {a[bad][:5]} vs {b[bad][:5]}")
    print(f"bitwise identical: {len(a) - 1} rows")
else:
    worst = 0.0
    header = a[0]
    for ra, rb in zip(a[1:], b[1:]):
        for name in ("rate", "eta_r", "N1", "N2"):
            k = header.index(name)
            x, y = float(ra[k]), float(rb[k])
            worst = max(worst, abs(x - y) / max(abs(x), 1e-12))
    if worst > 1e-5:
        sys.exit(f"restarted run differs by {worst:.3g} relative")
    print(f"agree to {worst:.2g} relative over {len(a) - 1} rows")

# What the run cost (docs/output-formats.md, summary.json): the uninterrupted run is one segment
# whose total is its own wall time; the restarted one is two, and its total adds the killed
# segment's seconds up to its checkpoint to the restart's own.
sa = json.load(open(os.path.join(straight, "summary.json")))
sb = json.load(open(os.path.join(killed, "summary.json")))
if sa["segments"] != 1 or sa["wall_seconds_total"] != sa["wall_seconds"]:
    sys.exit(f"uninterrupted run: segments {sa['segments']}, total {sa['wall_seconds_total']} s, "
             f"own {sa['wall_seconds']} s")
if sb["segments"] != 2 or not sb["wall_seconds_total"] > sb["wall_seconds"]:
    sys.exit(f"restarted run: segments {sb['segments']}, total {sb['wall_seconds_total']} s, "
             f"own {sb['wall_seconds']} s")
if ranks == 1 and sb["steps"] != sa["steps"]:
    sys.exit(f"steps of the whole run differ: {sa['steps']} uninterrupted vs {sb['steps']} restarted")
print(f"cost: {sb['segments']} segments, {sb['wall_seconds_total']:.2f} s in all, {sb['wall_seconds']:.2f} s after the restart")
