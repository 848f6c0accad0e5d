#!/usr/bin/python3
"""The reproduction campaign's state survives a new machine (tools/reproduction.py restore, harvest).

A hand-made tree: one campaign part with the stress axis [1, 10, 100] and two chains, `a` (finished at
1 and 10: incomplete) and `b` (finished at 1, 10 and 100: complete). Checks:
- keep_configurations keeps the gzipped final configurations of a's points and none of b's;
- restore into an empty runs/ gives every committed point its summary.json and timings.json, and the
  points of a their final configuration byte for byte (the runner's continuation source);
- restore leaves a run folder that has its own summary.json or checkpoint.h5 alone;
- a chain that completes loses its kept configurations at the next harvest step;
- park keeps an unfinished point's checkpoint.h5, rheology.csv and scene.toml, restore brings them
  back byte for byte (checkpoint last), and the parked copy goes once the point has finished.
usage: test_campaign_state.py REPO_ROOT SCRATCH
"""
import json
import os
import shutil
import sys

repo, scratch = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(repo, "tools"))
import reproduction as rp  # noqa: E402

shutil.rmtree(scratch, ignore_errors=True)
root = os.path.join(scratch, "repo")
rp.ROOT = root
rp.RUNS = os.path.join(root, "runs", "reproduction")
rp.DOCS = os.path.join(root, "docs", "reproduction")
os.makedirs(os.path.join(root, "campaigns", "reproduction"))
with open(os.path.join(root, "campaigns", "reproduction", "rX.toml"), "w") as f:
    f.write('[campaign]\nname = "rX"\n[sweep]\n"shear.stress" = [1, 10, 100]\n')

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def config_text(name):
    return f"# np 3 vf 0.5 lx 10 ly 10 lz 10\n1.0 2.0 3.0 1.0 {name}\n"


finished = ["a_stress1", "a_stress10", "b_stress1", "b_stress10", "b_stress100"]
for name in finished:
    run = os.path.join(rp.RUNS, "rX", name)
    dest = os.path.join(rp.DOCS, "points", "rX", name)
    for d in (run, dest):
        os.makedirs(d)
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump({"point": name}, f)
        with open(os.path.join(d, "timings.json"), "w") as f:
            json.dump({"steps": 1}, f)
    with open(os.path.join(run, rp.CONFIG), "w") as f:
        f.write(config_text(name))

check(rp.incomplete_chains("rX", finished) == {"a"}, "incomplete chains: only a")
kept = rp.keep_configurations()
check(kept == 2, f"two configurations kept (got {kept})")
for name in finished:
    has = os.path.exists(os.path.join(rp.DOCS, "points", "rX", name, rp.KEPT_CONFIG))
    check(has == name.startswith("a_"), f"{name}: configuration kept: {has}")

# A new machine: no runs/ at all, except one folder with a checkpoint of its own.
shutil.rmtree(os.path.join(root, "runs"))
own = os.path.join(rp.RUNS, "rX", "b_stress10")
os.makedirs(own)
with open(os.path.join(own, "checkpoint.h5"), "w") as f:
    f.write("a checkpoint")
rp.restore()
for name in finished:
    run = os.path.join(rp.RUNS, "rX", name)
    if name == "b_stress10":
        check(sorted(os.listdir(run)) == ["checkpoint.h5"], "a folder with its own checkpoint is left alone")
        continue
    check(json.load(open(os.path.join(run, "summary.json"))) == {"point": name}, f"{name}: summary.json restored")
    check(os.path.exists(os.path.join(run, "timings.json")), f"{name}: timings.json restored")
    cfg = os.path.join(run, rp.CONFIG)
    if name.startswith("a_"):
        check(os.path.exists(cfg) and open(cfg).read() == config_text(name), f"{name}: configuration byte for byte")
    else:
        check(not os.path.exists(cfg), f"{name}: no configuration (its chain is complete)")
    check(not any(f.endswith(".tmp") for f in os.listdir(run)), f"{name}: no temporary left")

# Chain a completes: its kept configurations go.
dest = os.path.join(rp.DOCS, "points", "rX", "a_stress100")
os.makedirs(dest)
with open(os.path.join(dest, "summary.json"), "w") as f:
    json.dump({"point": "a_stress100"}, f)
rp.keep_configurations()
left = [n for n in finished + ["a_stress100"]
        if os.path.exists(os.path.join(rp.DOCS, "points", "rX", n, rp.KEPT_CONFIG))]
check(left == [], f"no configuration kept once every chain is complete (left: {left})")

# An unfinished point (checkpoint, no summary) is parked at the end of a session ...
running = os.path.join(rp.RUNS, "rX", "c_stress1")
os.makedirs(running)
files = {"checkpoint.h5": b"\x89HDF\r\n\x1a\n" + bytes(range(256)) * 40, "rheology.csv": b"strain,time\n0.01,0.1\n",
         "scene.toml": b"[shear]\nstress = 1.0\n"}
for f, data in files.items():
    with open(os.path.join(running, f), "wb") as out:
        out.write(data)
rp.park()
parked = os.path.join(rp.DOCS, "parked", "rX", "c_stress1")
check(sorted(os.listdir(parked)) == ["checkpoint.h5.gz", "rheology.csv.gz", "scene.toml"],
      f"parked files: {sorted(os.listdir(parked)) if os.path.isdir(parked) else 'none'}")
check(not os.path.exists(os.path.join(rp.DOCS, "parked", "rX", "a_stress1")), "a finished point is not parked")
# ... and continues on the next machine from its checkpoint.
shutil.rmtree(os.path.join(root, "runs"))
rp.restore()
for f, data in files.items():
    path = os.path.join(rp.RUNS, "rX", "c_stress1", f)
    check(os.path.exists(path) and open(path, "rb").read() == data, f"parked {f} restored byte for byte")
check(not os.path.exists(os.path.join(rp.RUNS, "rX", "c_stress1", "summary.json")), "the parked point is not finished")
# Once it has finished and been harvested, the parked copy goes.
os.makedirs(os.path.join(rp.DOCS, "points", "rX", "c_stress1"))
with open(os.path.join(rp.DOCS, "points", "rX", "c_stress1", "summary.json"), "w") as f:
    json.dump({"point": "c_stress1"}, f)
rp.drop_finished_parked()
check(not os.path.exists(parked), "the parked copy of a finished point is removed")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
