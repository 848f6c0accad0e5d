#!/usr/bin/python3
"""Failure protocol tests (docs/testing.md, "Failure classes" and "Fault injection").

usage: faults.py JAMFLOW SCENE WORKDIR MPIEXEC RANKS SUITE [--kills K,K,...] [--csv OUT.csv]

SUITE
  stages  one rank fails (JAMFLOW_INJECT_FAULT) in pair evaluation, assembly, solve, output and
          checkpoint, at the end of the stage's local work (the ranks agree) and once before
          the solve's collective calls (the failing rank stops all after the agreement
          timeout), and a NaN force (assembly) or velocity (solve) on one rank
          (ACTION nan): every rank exits within 60 s, exit 3, one line naming the failing rank and
          the stage, failure.json, no summary.json, no temporary or half-written output, and
          the last good checkpoint restarts to the uninterrupted run's rows.
  kills   SIGKILL of one rank at the K-th HDF5 write call (--kills, default 1..40 until a K
          past the last call) of the second checkpoint and of a snapshot: the previous
          checkpoint is kept, no half-written file under a final name, and the restart equals
          the uninterrupted run. --csv writes one row per kill point.
  disk    a file-size limit (JAMFLOW_TEST_FILE_SIZE_LIMIT: RLIMIT_FSIZE, SIGXFSZ ignored) that the second checkpoint, and
          one that the first rheology.csv row of a restart, exceed: exit 3 with the reason
          ('File too large'), the last checkpoint byte for byte unchanged, no temporary left,
          and the restart without the limit equals the uninterrupted run.
  enospc  a real full disk: the run's folder on a 4 MiB tmpfs (mounted in a private mount
          namespace: root and unshare -m needed, else the test is skipped, exit 77) that
          fill@K fills up to ENOSPC at the K-th HDF5 write call of a checkpoint or a snapshot
          of a restart (before the creation, the room check, a dataset): exit 3, one line
          saying the disk is full ('No space left on device' or '0 bytes free'), no crash,
          the last checkpoint byte for byte unchanged, no temporary and no half-written file
          left, and with room again the restart equals the uninterrupted run.
Rows are compared bitwise on 1 rank and to 1e-9 relative on more.
"""
import argparse
import csv
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

from run_folders import processes_naming, rows

BASE = ["--set", "shear.strain=0.03", "--set", "output.data_interval=0.005",
        "--set", "output.checkpoint_interval=0.01", "--set", "output.snapshot_interval=0.01",
        "--set", "output.checkpoint_wall_seconds=0"]
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def parse():
    p = argparse.ArgumentParser()
    for name in ("jamflow", "scene", "work", "mpiexec"):
        p.add_argument(name)
    p.add_argument("ranks", type=int)
    p.add_argument("suite", choices=["stages", "kills", "disk", "enospc"])
    p.add_argument("--kills", default="")
    p.add_argument("--csv", default=None)
    return p.parse_args()


class Case:
    def __init__(self, a):
        self.a = a
        self.failures = []

    def command(self, args, ranks=None):
        n = ranks or self.a.ranks
        base = [self.a.mpiexec, "--oversubscribe", "-np", str(n), self.a.jamflow] if n > 1 else [self.a.jamflow]
        return base + args

    def run(self, args, env_extra=None, limit_bytes=None, timeout=120):
        env = dict(os.environ)
        env.pop("JAMFLOW_INJECT_FAULT", None)
        env.pop("JAMFLOW_TEST_FILE_SIZE_LIMIT", None)
        env.update(env_extra or {})
        if limit_bytes is not None:
            # Set by jamflow itself once MPI runs (RLIMIT_FSIZE, SIGXFSZ ignored): a limit set
            # here would also stop MPI's own start-up files.
            env["JAMFLOW_TEST_FILE_SIZE_LIMIT"] = str(limit_bytes)
        t0 = time.time()
        p = subprocess.Popen(self.command(args), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            out, err = p.communicate()
            return None, out, err, time.time() - t0
        return p.returncode, out, err, time.time() - t0

    def check(self, ok, what):
        if not ok:
            self.failures.append(what)
            print("FAIL:", what)
        return ok


def jamflow_lines(err):
    """stderr lines of jamflow itself (Open MPI adds banners of its own around an abort)."""
    return [ln for ln in err.splitlines() if ln.startswith("jamflow")]


def leftover_ranks(run_dir):
    """Processes still running with run_dir on their command line (none may be left)."""
    return processes_naming(run_dir)


def kill_leftovers(run_dir):
    for pid in leftover_ranks(run_dir):
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def complete_outputs(case, run_dir, allow_tmp=False, sidecars=True):
    """No half-written file under a final name: HDF5 files are whole (signature; a snapshot
    has its XDMF sidecar, written after it: a kill between the two leaves the snapshot whole
    and no sidecar yet, so not after a kill), rheology.csv rows are complete, no temporary
    is left (a kill may leave one, which the restart replaces)."""
    ok = True
    for root, _, files in os.walk(run_dir):
        for name in files:
            path = os.path.join(root, name)
            if name.endswith(".tmp") or name.endswith(".tmp.room"):
                ok &= case.check(allow_tmp, f"temporary left behind: {path}")
            elif name.endswith(".h5"):
                with open(path, "rb") as f:
                    ok &= case.check(f.read(8) == HDF5_SIGNATURE, f"not a whole HDF5 file: {path}")
                if name.startswith("snapshot_") and sidecars:
                    ok &= case.check(os.path.exists(path[:-3] + ".xmf"), f"snapshot without its sidecar: {path}")
    table = rows(os.path.join(run_dir, "rheology.csv"))
    if table:
        ok &= case.check(all(len(r) == len(table[0]) for r in table), "rheology.csv has an incomplete row")
    return ok


def same_rows(case, reference, run_dir, what):
    a, b = rows(reference), rows(os.path.join(run_dir, "rheology.csv"))
    if not case.check(len(a) == len(b) and len(a) > 1, f"{what}: {len(b) - 1} rows, uninterrupted run {len(a) - 1}"):
        return False
    if case.a.ranks == 1:
        return case.check(a == b, f"{what}: rows not bitwise identical to the uninterrupted run")
    header, worst = a[0], 0.0
    for ra, rb in zip(a[1:], b[1:]):
        for k, name in enumerate(header):
            x, y = float(ra[k]), float(rb[k])
            if x != y and not (x != x and y != y):
                worst = max(worst, abs(x - y) / max(abs(x), 1e-300))
    return case.check(worst <= 1e-9, f"{what}: restarted rows differ by {worst:.3g} relative")


def restart_equals(case, run_dir, reference, what):
    code, out, err, _ = case.run(["run", "--restart", run_dir, "--quiet"])
    if not case.check(code == 0, f"{what}: restart exit {code}: {err.strip()[-300:]}"):
        return False
    return same_rows(case, reference, run_dir, what)


def straight_run(case, name, extra=()):
    d = os.path.join(case.a.work, name)
    code, _, err, _ = case.run(["run", case.a.scene, "--out", d, "--quiet"] + BASE + list(extra))
    if code != 0:
        sys.exit(f"the uninterrupted run failed (exit {code}): {err.strip()}")
    return os.path.join(d, "rheology.csv")


def stages(case):
    a = case.a
    # A malformed switch (also an action in a stage that has no such action) is bad input:
    # one line, exit 2, nothing run.
    for bad in ("pairs:x:1", "output:0:40:nan", "solve:0:40:fill@3"):
        d = os.path.join(a.work, "bad_switch")
        code, _, err, _ = case.run(["run", a.scene, "--out", d, "--quiet"] + BASE, {"JAMFLOW_INJECT_FAULT": bad})
        lines = jamflow_lines(err)
        case.check(code == 2 and len(lines) == 1 and "JAMFLOW_INJECT_FAULT" in lines[0],
                   f"malformed JAMFLOW_INJECT_FAULT={bad}: exit {code}, {err.strip()[-300:]}")
    reference = straight_run(case, "straight")
    last = a.ranks - 1
    # (spec, failing rank, stage named, restart checked): steps after the first checkpoint
    # (strain 0.01, step ~20), the second checkpoint write (#2).
    specs = [(f"pairs:{last}:40", last, "pairs", True),
             (f"assembly:{last}:40", last, "assembly", False),
             (f"solve:{last}:40", last, "solve", False),
             (f"output:0:40", 0, "output", False),
             (f"output:{last}:40", last, "output", False),
             (f"checkpoint:{last}:#2", last, "checkpoint", True),
             # Early: before the stage's collective calls. In the solve the first one is the
             # assembly's agreement, which meets the failing rank's; in the checkpoint it is the
             # writer's MPI_Comm_dup, so the failing rank stops all after the timeout.
             (f"solve:{last}:40:early", last, "solve", False),
             (f"checkpoint:{last}:#2:early", last, "checkpoint", True),
             # A NaN force (assembly) or velocity (solve) on one rank: found by that rank's
             # finiteness check before the global solve spreads it, so the line names it.
             (f"assembly:{last}:40:nan", last, "assembly", True),
             (f"solve:{last}:40:nan", last, "solve", False)]
    for spec, rank, stage, restart in specs:
        d = os.path.join(a.work, "fault_" + spec.replace(":", "_").replace("#", "n"))
        code, out, err, wall = case.run(["run", a.scene, "--out", d, "--quiet"] + BASE,
                                        {"JAMFLOW_INJECT_FAULT": spec}, timeout=90)
        left = leftover_ranks(d)
        kill_leftovers(d)
        lines = jamflow_lines(err)
        print(f"{spec}: exit {code} after {wall:.1f} s: {lines}")
        case.check(code == 3, f"{spec}: exit {code}, expected 3")
        case.check(not left, f"{spec}: ranks left running: {left}")
        case.check(len(lines) == 1, f"{spec}: {len(lines)} jamflow lines on stderr, expected 1: {err.strip()[-500:]}")
        if lines:
            # A thrown fault says so; an injected NaN must be found as any NaN is ("not finite").
            why = "is not finite" if spec.endswith(":nan") else "injected fault"
            case.check(f"rank {rank} failed" in lines[0] and f"({stage})" in lines[0] and why in lines[0],
                       f"{spec}: the line does not name rank {rank}, stage {stage} and '{why}': {lines[0]}")
        case.check(os.path.exists(os.path.join(d, "failure.json")), f"{spec}: no failure.json")
        case.check(not os.path.exists(os.path.join(d, "summary.json")), f"{spec}: summary.json written")
        case.check(os.path.exists(os.path.join(d, "checkpoint.h5")), f"{spec}: no checkpoint kept")
        complete_outputs(case, d)
        if restart:
            os.remove(os.path.join(d, "failure.json"))
            restart_equals(case, d, reference, spec)


def kill_points(case):
    a = case.a
    reference = straight_run(case, "straight")
    points = [int(k) for k in a.kills.split(",") if k] or list(range(1, 41))
    table = []
    for target, spec_of in (("checkpoint", lambda r, k: f"checkpoint:{r}:#2:kill@{k}"),
                            ("snapshot", lambda r, k: f"output:{r}:30:kill@{k}")):
        for rank in sorted({0, a.ranks - 1}):
            for k in points:
                spec = spec_of(rank, k)
                d = os.path.join(a.work, f"kill_{target}_r{rank}_k{k}")
                code, _, err, wall = case.run(["run", a.scene, "--out", d, "--quiet"] + BASE,
                                              {"JAMFLOW_INJECT_FAULT": spec}, timeout=90)
                kill_leftovers(d)
                if code == 0:  # k is past the last write call of that file: the run finished
                    print(f"{spec}: no kill (k past the last write call); run finished")
                    table.append([target, a.ranks, rank, k, "no_kill", "", ""])
                    break
                killed = code is not None and code != 3
                ckpt = os.path.exists(os.path.join(d, "checkpoint.h5"))
                case.check(killed, f"{spec}: exit {code}: not killed ({err.strip()[-300:]})")
                case.check(ckpt, f"{spec}: no checkpoint after the kill")
                case.check(not os.path.exists(os.path.join(d, "summary.json")), f"{spec}: summary.json exists")
                whole = complete_outputs(case, d, allow_tmp=True, sidecars=False)
                same = ckpt and restart_equals(case, d, reference, spec)
                # After the restart every file is whole and no temporary is left.
                whole = complete_outputs(case, d) and whole
                print(f"{spec}: exit {code} after {wall:.1f} s; previous checkpoint kept: {ckpt}; "
                      f"outputs whole: {whole}; restart equal: {same}")
                table.append([target, a.ranks, rank, k, code, int(bool(ckpt and whole)), int(bool(same))])
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["file", "ranks", "killed_rank", "kill_at_write_call", "exit_code", "checkpoint_kept_outputs_whole",
                        "restart_equal"])
            w.writerows(table)


def first_part(case, d, extra, what):
    """A run to strain 0.015 in d (its first checkpoint at 0.01), made restartable to 0.03:
    the checkpoint's hash, or None if it failed."""
    code, _, err, _ = case.run(["run", case.a.scene, "--out", d, "--quiet"] + BASE + extra +
                               ["--set", "shear.strain=0.015"])
    if not case.check(code == 0 and os.path.exists(os.path.join(d, "checkpoint.h5")),
                      f"{what}: the first part failed (exit {code}): {err.strip()[-300:]}"):
        return None
    for name in ("summary.json", "timings.json", "final_configuration.dat"):
        os.remove(os.path.join(d, name))
    scene = os.path.join(d, "scene.toml")
    text = open(scene).read().replace("strain = 0.015", "strain = 0.03")
    open(scene, "w").write(text)
    return sha(os.path.join(d, "checkpoint.h5"))


def disk_full(case):
    a = case.a
    extra = ["--set", "output.snapshot_interval=0"]
    reference = straight_run(case, "straight", extra)
    for what, limit in (("checkpoint", 8192), ("rheology", 512)):
        d = os.path.join(a.work, f"full_{what}")
        # The first checkpoint (strain 0.01) without a limit: the run stops at strain 0.015.
        before = first_part(case, d, extra, what)
        if before is None:
            continue
        # Restart under the limit: the second checkpoint (14 kB at N = 100) or the first row fails.
        code, _, err, wall = case.run(["run", "--restart", d, "--quiet"], limit_bytes=limit, timeout=90)
        kill_leftovers(d)
        lines = jamflow_lines(err)
        print(f"file-size limit {limit} B ({what}): exit {code} after {wall:.1f} s: {lines}")
        case.check(code == 3, f"{what}: exit {code}, expected 3")
        case.check(len(lines) == 1 and "File too large" in lines[0],
                   f"{what}: expected one line with the reason 'File too large': {err.strip()[-500:]}")
        case.check(sha(os.path.join(d, "checkpoint.h5")) == before, f"{what}: the last checkpoint changed")
        complete_outputs(case, d)
        if os.path.exists(os.path.join(d, "failure.json")):
            os.remove(os.path.join(d, "failure.json"))
        restart_equals(case, d, reference, f"{what} after the limit")


SKIP = 77  # CTest SKIP_RETURN_CODE of fault_enospc_np*: the machine does not allow the mount
FILLER = "test_disk_filler"  # written by JAMFLOW_INJECT_FAULT=...:fill@K in the run's folder
# fill@K points (found with the kill sweep's numbering, bench/results/kill_during_write/):
# K = 1 fills the disk before the file's creation (the close's reserve cannot be allocated),
# 2 before the room check, 3 before the first dataset, which HDF5 writes at once (checkpoint:
# /particles/position; snapshot: particles/gid); a later dataset of a snapshot (12: pairs).
# Those must fail with exit 3. At N = 100 the later datasets of a checkpoint are small, and
# HDF5 keeps them until the close, which has room from the reserve (docs/output-formats.md,
# "Full disk"): checkpoint K = 12 may finish the run (then its rows must be the
# uninterrupted run's) or fail like the others.
FILL_POINTS = {"checkpoint": ((1, True), (2, True), (3, True), (12, False)),
               "snapshot": ((3, True), (12, True))}
FULL = ("No space left on device", "0 bytes free on its filesystem")


def skip(why):
    print("SKIP:", why)
    sys.exit(SKIP)


def enter_private_mount_namespace():
    """Re-runs this script in a private mount namespace (unshare -m), so that the tmpfs it
    mounts vanishes with it, whatever ends it (a CTest timeout included); skips the test where
    the machine does not allow it."""
    if os.environ.get("JAMFLOW_FAULTS_NAMESPACE") == "1":
        return
    unshare = shutil.which("unshare")
    if os.geteuid() != 0 or unshare is None:
        skip("a real full disk needs root and unshare(1) to mount a small tmpfs")
    command = [unshare, "--mount", "--propagation", "private"]
    probe = subprocess.run(command + ["true"], capture_output=True, text=True)
    if probe.returncode != 0:
        skip(f"mounting is not permitted here (unshare --mount: {probe.stderr.strip()})")
    env = dict(os.environ, JAMFLOW_FAULTS_NAMESPACE="1")
    sys.exit(subprocess.run(command + [sys.executable] + sys.argv, env=env).returncode)


def mount_small_disk(path):
    os.makedirs(path)
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", path], capture_output=True, text=True)
    if p.returncode != 0:
        skip(f"cannot mount a tmpfs: {p.stderr.strip()}")


def enospc(case):
    """The filesystem of the run's folder (a 4 MiB tmpfs) is filled (fill@K: up to the
    kernel's ENOSPC) at the K-th HDF5 write call of a checkpoint or a snapshot of a restart."""
    a = case.a
    disk = os.path.join(a.work, "disk")
    mount_small_disk(disk)
    no_snapshots = ["--set", "output.snapshot_interval=0"]
    references = {"checkpoint": straight_run(case, "straight_no_snapshots", no_snapshots),
                  "snapshot": straight_run(case, "straight")}
    last = a.ranks - 1
    for target, spec_of, extra in (("checkpoint", lambda k: f"checkpoint:{last}:30:fill@{k}", no_snapshots),
                                   ("snapshot", lambda k: f"output:{last}:30:fill@{k}", [])):
        for k, must_fail in FILL_POINTS[target]:
            spec = spec_of(k)
            d = os.path.join(disk, f"{target}_k{k}")
            before = first_part(case, d, extra, spec)
            if before is None:
                continue
            code, _, err, wall = case.run(["run", "--restart", d, "--quiet"], {"JAMFLOW_INJECT_FAULT": spec},
                                          timeout=90)
            kill_leftovers(d)
            lines = jamflow_lines(err)
            print(f"{spec}: exit {code} after {wall:.1f} s: {lines}")
            case.check(os.path.exists(os.path.join(d, FILLER)), f"{spec}: the disk was not filled")
            if code == 0 and not must_fail:
                # The close's reserve carried the write: a whole run, as the uninterrupted one.
                complete_outputs(case, d)
                same_rows(case, references[target], d, spec + " (finished)")
                shutil.rmtree(d)
                continue
            case.check(code == 3, f"{spec}: exit {code}, expected 3")
            case.check(len(lines) == 1 and any(reason in lines[0] for reason in FULL),
                       f"{spec}: expected one line saying the disk is full: {err.strip()[-500:]}")
            case.check(sha(os.path.join(d, "checkpoint.h5")) == before, f"{spec}: the last checkpoint changed")
            case.check(not os.path.exists(os.path.join(d, "summary.json")), f"{spec}: summary.json written")
            complete_outputs(case, d)
            # Room again: the last good checkpoint restarts to the uninterrupted run.
            os.remove(os.path.join(d, FILLER))
            if os.path.exists(os.path.join(d, "failure.json")):
                os.remove(os.path.join(d, "failure.json"))
            restart_equals(case, d, references[target], spec)
            shutil.rmtree(d)  # room for the next case


def main():
    a = parse()
    if a.suite == "enospc":
        enter_private_mount_namespace()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    a.work = os.path.abspath(a.work)
    case = Case(a)
    {"stages": stages, "kills": kill_points, "disk": disk_full, "enospc": enospc}[a.suite](case)
    if case.failures:
        sys.exit(f"{len(case.failures)} failure(s): " + " | ".join(case.failures[:8]))
    print("all passed")


if __name__ == "__main__":
    main()
