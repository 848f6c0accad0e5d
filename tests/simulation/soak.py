#!/usr/bin/python3
"""Soak: a long run on 2 ranks whose resident memory must stay flat and whose restart from
a late checkpoint must repeat the uninterrupted run (docs/testing.md, "Long validations").

usage: soak.py JAMFLOW SCENE WORKDIR MPIEXEC [--ranks 2] [--particles 500] [--strain S]
               [--min-steps 100000] [--sample-seconds 10] [--checkpoint-interval C]
               [--csv RSS.csv] [--wall-limit SECONDS]

Runs SCENE with N = --particles on --ranks ranks to strain S, samples VmRSS of every rank
from /proc every --sample-seconds into RSS.csv (wall_s, rank, pid, vmrss_kb, rheology_rows)
and keeps a copy of each new checkpoint. Then a copy of the run folder is restarted from the
checkpoint before the last one, up to the next checkpoint point, and its rows are compared
with the uninterrupted run's. Fails (exit 1) when the run fails, takes fewer than
--min-steps steps (unless it stopped at --wall-limit: exit 4, reported), when the median
resident size of a rank over the last fifth of the samples exceeds its median over the
second fifth by more than 5 % + 4 MiB, or when the restarted rows differ by more than 1e-9
relative (bitwise identity is reported).
"""
import argparse
import csv
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time

from run_folders import processes_naming, rows


def parse():
    p = argparse.ArgumentParser()
    p.add_argument("jamflow")
    p.add_argument("scene")
    p.add_argument("work")
    p.add_argument("mpiexec")
    p.add_argument("--ranks", type=int, default=2)
    p.add_argument("--particles", type=int, default=500)
    p.add_argument("--strain", type=float, default=8.0)
    p.add_argument("--min-steps", type=int, default=100000)
    p.add_argument("--sample-seconds", type=float, default=10.0)
    p.add_argument("--checkpoint-interval", type=float, default=0.5)
    p.add_argument("--wall-limit", type=float, default=0.0)
    p.add_argument("--csv", default=None)
    return p.parse_args()


def rank_pids(run_dir):
    """Processes whose executable is jamflow and whose command line names run_dir (the ranks)."""
    return processes_naming(run_dir, "jamflow")


def vmrss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def keep_checkpoints(run_dir, saved):
    """Copies a new run_dir/checkpoint.h5 to latest.h5 and the one before to prev.h5. The
    checkpoint appears by an atomic rename, so the copy is always a complete file."""
    path = os.path.join(run_dir, "checkpoint.h5")
    try:
        st = os.stat(path)
    except OSError:
        return
    stamp = (st.st_ino, st.st_mtime_ns)
    if stamp == saved["stamp"]:
        return
    latest, prev = os.path.join(saved["dir"], "latest.h5"), os.path.join(saved["dir"], "prev.h5")
    try:
        shutil.copyfile(path, latest + ".copy")
    except OSError:
        return
    if os.path.exists(latest):
        os.replace(latest, prev)
    os.replace(latest + ".copy", latest)
    saved["stamp"] = stamp


def set_strain(scene_path, strain):
    """Rewrites shear.strain of a resolved scene.toml (as jamflow writes it: one key a line)."""
    lines, section = open(scene_path).read().splitlines(), None
    for k, line in enumerate(lines):
        if line.startswith("["):
            section = line.strip()
        elif section == "[shear]" and line.startswith("strain ="):
            lines[k] = f"strain = {strain!r}"
    open(scene_path, "w").write("\n".join(lines) + "\n")


def command(a, args):
    base = [a.mpiexec, "--oversubscribe", "-np", str(a.ranks), a.jamflow] if a.ranks > 1 else [a.jamflow]
    return base + args


def flat(samples):
    """Median of the second and of the last fifth of one rank's samples, and whether flat."""
    n = len(samples)
    if n < 10:
        return True, f"only {n} samples"
    early = statistics.median(samples[n // 5: 2 * n // 5])
    late = statistics.median(samples[4 * n // 5:])
    ok = late <= early * 1.05 + 4096
    return ok, f"median VmRSS {early / 1024:.1f} MiB (2nd fifth) -> {late / 1024:.1f} MiB (last fifth)"


def compare_rows(a, b, from_strain):
    """Largest relative difference over the rows of b past from_strain, rows matched by strain."""
    header = a[0]
    by_strain = {r[0]: r for r in a[1:]}
    worst, compared, bitwise = 0.0, 0, True
    for r in b[1:]:
        if float(r[0]) <= from_strain + 1e-9:  # rows up to the checkpoint are kept, not recomputed
            continue
        ra = by_strain.get(r[0])
        if ra is None:
            return None, compared, False
        compared += 1
        bitwise = bitwise and ra == r
        for name in ("rate", "eta_r", "N1", "N2", "contacts_per_particle", "kn"):
            k = header.index(name)
            x, y = float(ra[k]), float(r[k])
            if x != y:
                worst = max(worst, abs(x - y) / max(abs(x), 1e-300))
    return worst, compared, bitwise


def soak_run(a, run_dir, csv_path, saved):
    """The long run, sampled; returns (exit code, wall seconds, samples per rank)."""
    overrides = ["--set", f"particles.count={a.particles}", "--set", f"shear.strain={a.strain}",
                 "--set", "output.data_interval=0.05", "--set", f"output.checkpoint_interval={a.checkpoint_interval}",
                 "--set", "output.snapshot_interval=5", "--set", "output.checkpoint_wall_seconds=0",
                 "--set", f"run.wall_limit={a.wall_limit}"]
    t0 = time.time()
    proc = subprocess.Popen(command(a, ["run", a.scene, "--out", run_dir, "--quiet"] + overrides),
                            start_new_session=True)
    per_rank = {}
    with open(csv_path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["wall_s", "rank", "pid", "vmrss_kb", "rheology_rows"])
        try:
            while proc.poll() is None:
                time.sleep(a.sample_seconds)
                pids = rank_pids(run_dir)
                n_rows = max(len(rows(os.path.join(run_dir, "rheology.csv"))) - 1, 0)
                for k, pid in enumerate(pids):
                    kb = vmrss_kb(pid)
                    if kb is not None:
                        out.writerow([f"{time.time() - t0:.1f}", k, pid, kb, n_rows])
                        per_rank.setdefault(k, []).append(kb)
                f.flush()
                keep_checkpoints(run_dir, saved)
        except KeyboardInterrupt:
            os.killpg(proc.pid, signal.SIGKILL)
            raise
    code = proc.wait()
    keep_checkpoints(run_dir, saved)
    return code, time.time() - t0, per_rank


def restart_check(a, run_dir, saved):
    """Restart a copy from the checkpoint before the last to the next checkpoint point;
    returns (checkpoint strain, largest relative difference or None, rows compared, bitwise)."""
    original = rows(os.path.join(run_dir, "rheology.csv"))
    prev = os.path.join(saved["dir"], "prev.h5")
    start = prev if os.path.exists(prev) else os.path.join(saved["dir"], "latest.h5")
    copy = os.path.abspath(os.path.join(a.work, "restarted"))
    shutil.copytree(run_dir, copy, ignore=shutil.ignore_patterns("snapshots"))
    for name in ("summary.json", "timings.json", "final_configuration.dat"):
        if os.path.exists(os.path.join(copy, name)):
            os.remove(os.path.join(copy, name))
    shutil.copyfile(start, os.path.join(copy, "checkpoint.h5"))
    # The strain of that checkpoint (no h5py needed): a restart whose run ends at once says it.
    set_strain(os.path.join(copy, "scene.toml"), 1e-9)
    probe = subprocess.run(command(a, ["run", "--restart", copy]), capture_output=True, text=True)
    said = [ln.split()[2] for ln in probe.stdout.splitlines() if ln.startswith("restart: strain ")]
    if probe.returncode != 0 or not said:
        sys.exit(f"cannot restart from the saved checkpoint (exit {probe.returncode}): {probe.stderr.strip()}")
    ckpt_strain = float(said[0])
    # Up to the next checkpoint point (an output point, so the steps are clipped alike).
    end = max((float(r[0]) for r in original[1:] if float(r[0]) <= ckpt_strain + a.checkpoint_interval + 1e-9),
              default=ckpt_strain)
    set_strain(os.path.join(copy, "scene.toml"), end)
    r = subprocess.run(command(a, ["run", "--restart", copy, "--quiet"]), capture_output=True, text=True)
    if r.returncode not in (0, 4):
        sys.exit(f"the restart failed with exit code {r.returncode}: {r.stderr.strip()}")
    restarted = rows(os.path.join(copy, "rheology.csv"))
    worst, compared, bitwise = compare_rows(original, restarted, ckpt_strain)
    return ckpt_strain, end, worst, compared, bitwise


def main():
    a = parse()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    run_dir = os.path.abspath(os.path.join(a.work, "soak"))
    csv_path = a.csv or os.path.join(a.work, "rss.csv")
    saved = {"dir": os.path.join(a.work, "checkpoints"), "stamp": None}
    os.makedirs(saved["dir"])
    code, wall, per_rank = soak_run(a, run_dir, csv_path, saved)
    if code not in (0, 4):
        sys.exit(f"the soak run failed with exit code {code}")
    failures = []
    timings = os.path.join(run_dir, "timings.json")
    steps = json.load(open(timings))["steps"] if os.path.exists(timings) else None
    print(f"soak: exit {code}, {steps if steps is not None else '?'} steps in {wall:.0f} s, "
          f"{len(per_rank.get(0, []))} samples per rank -> {csv_path}")
    if code == 4:
        print(f"soak: stopped at the wall-clock limit {a.wall_limit} s (exit 4) before strain {a.strain}")
    elif steps is not None and steps < a.min_steps:
        failures.append(f"{steps} steps, fewer than {a.min_steps}: raise --strain")
    for k in sorted(per_rank):
        ok, what = flat(per_rank[k])
        print(f"rank {k}: {what}: {'flat' if ok else 'GROWS'}")
        if not ok:
            failures.append(f"rank {k} resident memory grows: {what}")
    ckpt, end, worst, compared, bitwise = restart_check(a, run_dir, saved)
    if worst is None or compared == 0:
        # E.g. a run stopped at --wall-limit right after a checkpoint: no uninterrupted rows follow it.
        failures.append(f"restart from strain {ckpt}: no uninterrupted rows after it up to {end} ({compared} compared)")
    else:
        print(f"restart from strain {ckpt:.6g} to {end:.6g}: {compared} rows, largest relative difference "
              f"{worst:.3g}{' (bitwise identical)' if bitwise else ''}")
        if worst > 1e-9:
            failures.append(f"restart differs by {worst:.3g} relative")
    if failures:
        sys.exit("soak failed: " + "; ".join(failures))
    print("soak passed")


if __name__ == "__main__":
    main()
