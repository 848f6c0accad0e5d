#!/usr/bin/python3
"""A small campaign end to end on 2 ranks (issue 6): 2 volume fractions x 2 attractions x
4 stresses, N = 100, short strain; interrupted with SIGKILL part-way, resumed, and finished
with the collected table, the model fit and the plots.
usage: e2e_campaign.py JAMFLOW SOURCE_DIR WORKDIR"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

jamflow, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
runs = os.path.join(work, "runs")
campaign = os.path.join(work, "small.toml")
with open(campaign, "w") as f:
    f.write(f'''[campaign]
name = "small"
base = "{source}/scenes/default.toml"
out = "{runs}"

[sweep]
"particles.volume_fraction" = [0.54, 0.56]
"attraction.contact_force" = [0, 0.3]
"shear.stress" = [0.5, 1, 2, 4]

[fixed]
"shear.strain" = 0.01
"output.data_interval" = 0.001
"output.checkpoint_interval" = 0.005
"output.snapshot_interval" = 0
''')
base = [jamflow, "campaign", campaign, "--jobs", "1", "--ranks-per-job", "2", "--progress-interval", "30"]


def finished():
    if not os.path.isdir(runs):
        return []
    return sorted(d for d in os.listdir(runs) if os.path.exists(os.path.join(runs, d, "summary.json")))


proc = subprocess.Popen(base, start_new_session=True, stdout=subprocess.DEVNULL)
while len(finished()) < 4 and proc.poll() is None:
    time.sleep(0.2)
os.killpg(proc.pid, signal.SIGKILL)  # the runner, its mpirun and the ranks
proc.wait()
subprocess.run(["pkill", "-9", "-f", runs], check=False)  # ranks in process groups of their own
time.sleep(0.5)
first = finished()
if len(first) >= 16:
    sys.exit("the campaign finished before it could be interrupted")
stamps = {d: os.path.getmtime(os.path.join(runs, d, "summary.json")) for d in first}
print(f"interrupted after {len(first)} of 16 points")

p = subprocess.run(base + ["--fit", "--plots"], capture_output=True, text=True)
print(p.stdout[-2000:], p.stderr[-2000:])
if p.returncode != 0:
    sys.exit(f"resumed campaign exited {p.returncode}")
done = finished()
if len(done) != 16:
    sys.exit(f"{len(done)} of 16 points finished")
for d in first:  # finished points were skipped, not rerun
    if os.path.getmtime(os.path.join(runs, d, "summary.json")) != stamps[d]:
        sys.exit(f"{d} was rerun after the resume")
with open(os.path.join(runs, "table.csv")) as f:
    rows = list(csv.DictReader(f))
if len(rows) != 16 or len({r["run_dir"] for r in rows}) != 16:
    sys.exit(f"table.csv has {len(rows)} rows")
if {(r["phi"], r["F_A"]) for r in rows} != {("0.54", "0"), ("0.54", "0.3"), ("0.56", "0"), ("0.56", "0.3")}:
    sys.exit("table.csv does not cover the 2 x 2 (phi, F_A) grid")
with open(os.path.join(runs, "fit", "fit.json")) as f:
    fit = json.load(f)
if "frictional" not in fit or "herschel_bulkley" not in fit:
    sys.exit("fit.json lacks its sections")
pngs = [x for x in os.listdir(os.path.join(runs, "plots")) if x.endswith(".png")]
if not pngs or any(os.path.getsize(os.path.join(runs, "plots", x)) < 1000 for x in pngs):
    sys.exit("plots missing or empty")
print(f"ok: 16 points ({len(first)} before the interruption), table, fit and {len(pngs)} plots")
