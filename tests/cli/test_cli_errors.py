#!/usr/bin/python3
"""Bad input to `jamflow run` gets ONE line on stderr naming the key (and the allowed range)
and exit code 2; nothing is left behind as a finished run. Damaged files (configurations,
checkpoints, tables, fit.json, summaries, campaigns) and bad PETSc options get the same, for
every subcommand (damaged_files.py). usage: test_cli_errors.py JAMFLOW SCENE WORKDIR [MPIEXEC]"""
import os
import shutil
import subprocess
import sys

import damaged_files

jamflow, scene, work = sys.argv[1], sys.argv[2], sys.argv[3]
mpiexec = sys.argv[4] if len(sys.argv) > 4 else None
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
cases = [
    (["run", os.path.join(work, "missing.toml")], "cannot read"),
    (["run", scene, "--set", "particles.volume_fraction=0.7"], "particles.volume_fraction"),
    (["run", scene, "--set", "contact.kn=-5"], "contact.kn"),
    (["run", scene, "--set", "repulsion.debye_length=-0.1"], "repulsion.debye_length"),
    (["run", scene, "--set", "particles.colour=3"], "particles.colour"),
    (["run", scene, "--set", "shear.stress"], "missing '='"),
    (["run", scene, "--set", "particles.count=12"], "box edge"),  # box too small for the pair range
    (["run", "--restart", os.path.join(work, "nowhere")], "cannot read"),
    (["run", scene, "--continue-from", os.path.join(work, "nowhere")], "--continue-from"),
    # A restart continues its folder's run: what would change it is refused, not ignored.
    (["run", "--restart", os.path.join(work, "nowhere"), "--set", "shear.strain=2"], "--set does not apply"),
    (["run", scene, "--restart", os.path.join(work, "nowhere")], "a scene file does not apply"),
    (["run", "--restart", os.path.join(work, "nowhere"), "--continue-from", os.path.join(work, "x")],
     "--continue-from does not apply"),
]
failures = 0
# A run that fails (overlap blow-up: contacts far too soft for the stress) exits 3 with a
# one-line diagnosis, writes failure.json, keeps its last checkpoint and no summary.
blow = os.path.join(work, "blowup")
p = subprocess.run([jamflow, "run", scene, "--set", 'contact.stiffness="fixed"', "--set", "contact.kn=20",
                    "--set", "shear.stress=200", "--set", "particles.volume_fraction=0.6", "--set", "shear.strain=0.5",
                    "--set", "output.checkpoint_interval=0.01", "--out", blow, "--quiet"], capture_output=True, text=True)
lines = [l for l in p.stderr.splitlines() if l.strip()]
ok = (p.returncode == 3 and len(lines) == 1 and "overlap blow-up" in lines[0]
      and os.path.exists(os.path.join(blow, "failure.json")) and os.path.exists(os.path.join(blow, "checkpoint.h5"))
      and not os.path.exists(os.path.join(blow, "summary.json"))
      and not any(f.endswith(".tmp") for f in os.listdir(blow)))
print(("ok   " if ok else "FAIL ") + f"overlap blow-up -> exit {p.returncode}: {p.stderr.strip()!r}")
failures += not ok
# The wall-clock limit stops a run cleanly (exit 4, checkpoint, no summary) and a restart
# continues it from the checkpoint.
wall = os.path.join(work, "wall")
def last_strain(d):
    with open(os.path.join(d, "rheology.csv")) as f:
        return float(f.read().strip().splitlines()[-1].split(",")[0])
p1 = subprocess.run([jamflow, "run", scene, "--set", "run.wall_limit=2", "--set", "shear.strain=5", "--out", wall, "--quiet"],
                    capture_output=True, text=True)
s1 = last_strain(wall) if os.path.exists(os.path.join(wall, "rheology.csv")) else -1
p2 = subprocess.run([jamflow, "run", "--restart", wall, "--quiet"], capture_output=True, text=True)
s2 = last_strain(wall)
ok = (p1.returncode == 4 and p2.returncode == 4 and os.path.exists(os.path.join(wall, "checkpoint.h5"))
      and not os.path.exists(os.path.join(wall, "summary.json")) and s2 > s1 > 0 and "wall-clock limit" in p1.stderr)
print(("ok   " if ok else "FAIL ") + f"wall limit -> exits {p1.returncode}, {p2.returncode}; strain {s1:.4g} then {s2:.4g}")
failures += not ok
# --continue-from starts from the previous run's final configuration with its adapted kn
# rescaled to the new stress: kn = kn_final x sigma_new / sigma_previous.
import json
first, second = os.path.join(work, "chain1"), os.path.join(work, "chain2")
pa = subprocess.run([jamflow, "run", scene, "--set", "shear.stress=1", "--set", "shear.strain=0.01", "--out", first, "--quiet"],
                    capture_output=True, text=True)
pb = subprocess.run([jamflow, "run", scene, "--set", "shear.stress=3", "--set", "shear.strain=0.01", "--continue-from",
                     os.path.basename(first), "--out", second, "--quiet"], capture_output=True, text=True, cwd=work)
ok = pa.returncode == 0 and pb.returncode == 0
if ok:
    with open(os.path.join(first, "summary.json")) as f:
        kn_first = json.load(f)["kn_final"]
    with open(os.path.join(second, "summary.json")) as f:
        resolved = json.load(f)["scene"]
    kn_expected = min(max(kn_first * 3.0, 10.0), 1e8)
    ok = (abs(resolved["contact"]["kn"] - kn_expected) <= 1e-12 * kn_expected
          and resolved["particles"]["configuration"] == os.path.join(first, "final_configuration.dat"))
    print(("ok   " if ok else "FAIL ") + f"--continue-from: kn {resolved['contact']['kn']:.6g} (expected {kn_expected:.6g}), "
          f"configuration {resolved['particles']['configuration']}")
else:
    print(f"FAIL --continue-from runs exited {pa.returncode}, {pb.returncode}: {pa.stderr.strip()!r} {pb.stderr.strip()!r}")
failures += not ok
for k, (args, expected) in enumerate(cases):
    out = os.path.join(work, f"case{k}")
    p = subprocess.run([jamflow] + args + ["--out", out, "--quiet"], capture_output=True, text=True)
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    ok = p.returncode == 2 and len(lines) == 1 and expected in lines[0] and not os.path.exists(os.path.join(out, "summary.json"))
    print(("ok   " if ok else "FAIL ") + " ".join(args[1:]) + f" -> exit {p.returncode}: {p.stderr.strip()!r}")
    failures += not ok
failures += damaged_files.run_all(jamflow, scene, os.path.join(work, "damaged"), mpiexec)
sys.exit(1 if failures else 0)
