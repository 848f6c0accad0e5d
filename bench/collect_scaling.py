#!/usr/bin/python3
"""Collect `jamflow run` timings into a scaling CSV (used by bench/scaling.sh).

  collect_scaling.py append --csv FILE --mode strong|weak --n N --ranks P --wall SECONDS
                            --rc EXIT_STATUS --run-dir DIR
      Append one row: the run's DIR/timings.json phases (neighbour, halo, pairs, assembly,
      solve, stress, in seconds), cg_iterations and steps, found at the top level or in any
      nested object (e.g. {"seconds": {"solve": ...}}), and from its per-rank loads the largest
      halo (ghosts on one rank) and the load imbalance (max/mean of owned particles and of
      busy seconds); a missing key is left empty.
  collect_scaling.py finish --csv FILE
      Add speedup and efficiency against the smallest rank count of each group (strong: same
      N, speedup = t_1/t_P, efficiency = speedup * P_1 / P; weak: same N per rank,
      efficiency = t_1/t_P, speedup = efficiency * P / P_1). t is the time per step of the
      run loop (timings.json total - output - startup), else wall time per step, else
      the wall time: the first of these that every run of the group has.
  collect_scaling.py best --csv OUT IN.csv [IN.csv ...]
      Repetitions of the same study (a noisy shared machine): for each (mode, N, ranks) keep the
      row with the smallest loop time per step, record in `repeats` how many there were and in
      `spread` max/min of their times, then recompute speedup and efficiency (as `finish`).
  collect_scaling.py --self-test
"""
import csv
import json
import os
import sys
import tempfile

PHASES = ["neighbour", "halo", "pairs", "assembly", "solve", "stress"]
LOADS = ["ghosts_max", "imbalance_owned", "imbalance_busy"]
COUNTERS = ["cg_iterations", "steps"]
FIELDS = (["mode", "N", "ranks", "N_per_rank", "rc", "wall_s"] + [f"{p}_s" for p in PHASES] + COUNTERS + LOADS
          + ["wall_per_step_s", "loop_per_step_s", "repeats", "spread", "speedup", "efficiency", "run_dir"])
TIME_METRICS = ["loop_per_step_s", "wall_per_step_s", "wall_s"]


def find_key(tree, key):
    """Value of `key` at the top of a JSON tree or in the first nested object holding it."""
    if isinstance(tree, dict):
        if key in tree and not isinstance(tree[key], (dict, list)):
            return tree[key]
        for value in tree.values():
            found = find_key(value, key)
            if found is not None:
                return found
    return None


def read_timings(run_dir):
    path = os.path.join(run_dir, "timings.json")
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        tree = json.load(f)
    found = {key: find_key(tree.get("seconds", tree), key) for key in PHASES + ["total", "output", "startup"]}
    found.update({key: find_key(tree, key) for key in COUNTERS})
    per_rank = tree.get("per_rank") or []
    found["ghosts_max"] = max((r.get("ghosts", 0) for r in per_rank), default=None)
    imbalance = tree.get("imbalance") or {}
    found["imbalance_owned"], found["imbalance_busy"] = imbalance.get("owned"), imbalance.get("busy")
    return found


def parse_options(args, names):
    opts = {}
    it = iter(args)
    for flag in it:
        if not flag.startswith("--") or flag[2:] not in names:
            raise SystemExit(f"collect_scaling: unknown option {flag}; allowed: " + ", ".join("--" + n for n in names))
        try:
            opts[flag[2:]] = next(it)
        except StopIteration:
            raise SystemExit(f"collect_scaling: {flag} needs a value")
    missing = [n for n in names if n not in opts]
    if missing:
        raise SystemExit("collect_scaling: missing " + ", ".join("--" + n for n in missing))
    return opts


def append(args):
    o = parse_options(args, ["csv", "mode", "n", "ranks", "wall", "rc", "run-dir"])
    if o["mode"] not in ("strong", "weak"):
        raise SystemExit("collect_scaling: --mode must be strong or weak")
    n, ranks, wall = int(o["n"]), int(o["ranks"]), float(o["wall"])
    if n < 1 or ranks < 1:
        raise SystemExit("collect_scaling: --n and --ranks must be >= 1")
    t = read_timings(o["run-dir"])
    row = {"mode": o["mode"], "N": n, "ranks": ranks, "N_per_rank": f"{n / ranks:g}", "rc": o["rc"],
           "wall_s": f"{wall:.3f}", "run_dir": o["run-dir"]}
    for p in PHASES:
        row[f"{p}_s"] = "" if t.get(p) is None else t[p]
    for c in COUNTERS + LOADS:
        row[c] = "" if t.get(c) is None else t[c]
    steps = t.get("steps")
    row["wall_per_step_s"] = f"{wall / steps:.6g}" if steps else ""
    loop = t["total"] - (t["output"] or 0.0) - (t["startup"] or 0.0) if t.get("total") is not None else None
    row["loop_per_step_s"] = f"{loop / steps:.6g}" if steps and loop is not None else ""
    new = not os.path.isfile(o["csv"]) or os.path.getsize(o["csv"]) == 0
    with open(o["csv"], "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new:
            w.writeheader()
        w.writerow(row)


def finish(args):
    o = parse_options(args, ["csv"])
    with open(o["csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    groups = {}
    for r in rows:
        if r["rc"] != "0" or not r["wall_s"]:
            continue
        key = r["N"] if r["mode"] == "strong" else r["N_per_rank"]
        groups.setdefault((r["mode"], key), []).append(r)
    for (mode, _), members in groups.items():
        metric = next(m for m in TIME_METRICS if all(r.get(m) for r in members))
        base = min(members, key=lambda r: int(r["ranks"]))
        t1, p1 = float(base[metric]), int(base["ranks"])
        for r in members:
            tp, p = float(r[metric]), int(r["ranks"])
            if mode == "strong":
                speedup = t1 / tp
                efficiency = speedup * p1 / p
            else:
                efficiency = t1 / tp
                speedup = efficiency * p / p1
            r["speedup"], r["efficiency"] = f"{speedup:.4f}", f"{efficiency:.4f}"
    with open(o["csv"], "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)


def best(args):
    if len(args) < 3 or args[0] != "--csv":
        raise SystemExit("collect_scaling: best --csv OUT IN.csv [IN.csv ...]")
    out, inputs = args[1], args[2:]
    chosen, times = {}, {}
    for path in inputs:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r["rc"] != "0":
                    continue
                key = (r["mode"], r["N"], r["ranks"])
                t = float(r.get("loop_per_step_s") or r.get("wall_per_step_s") or r["wall_s"])
                times.setdefault(key, []).append(t)
                if key not in chosen or t < min(times[key][:-1]):
                    chosen[key] = r
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for key, r in chosen.items():
            r["repeats"], r["spread"] = len(times[key]), f"{max(times[key]) / min(times[key]):.3f}"
            w.writerow(r)
    finish(["--csv", out])


def self_test():
    # Two fake strong runs (N = 100 on 1 and 2 ranks, 10 s and 8 s: speedup 1.25, efficiency
    # 0.625) and two weak runs (50 per rank, 4 s and 5 s: efficiency 0.8, speedup 1.6).
    with tempfile.TemporaryDirectory() as tmp:
        table = os.path.join(tmp, "s.csv")
        runs = [("strong", 100, 1, 10.0, {"seconds": {"solve": 6.5, "halo": 0.5}, "steps": 20, "cg_iterations": 900,
                                          "per_rank": [{"owned": 100, "ghosts": 0, "seconds": {"halo": 9}}],
                                          "imbalance": {"owned": 1.0, "busy": 1.0}}),
                ("strong", 100, 2, 8.0, {"solve": 5.0, "steps": 20}),
                ("weak", 50, 1, 4.0, {"steps": 10}),
                ("weak", 100, 2, 5.0, {})]
        for k, (mode, n, p, wall, timings) in enumerate(runs):
            d = os.path.join(tmp, f"run{k}")
            os.mkdir(d)
            with open(os.path.join(d, "timings.json"), "w") as f:
                json.dump(timings, f)
            append(["--csv", table, "--mode", mode, "--n", str(n), "--ranks", str(p), "--wall", str(wall),
                    "--rc", "0", "--run-dir", d])
        finish(["--csv", table])
        with open(table, newline="") as f:
            rows = list(csv.DictReader(f))
    assert [float(r["speedup"]) for r in rows] == [1.0, 1.25, 1.0, 1.6], rows
    assert [float(r["efficiency"]) for r in rows] == [1.0, 0.625, 1.0, 0.8], rows
    assert rows[0]["solve_s"] == "6.5" and rows[0]["halo_s"] == "0.5" and rows[0]["cg_iterations"] == "900"
    assert rows[0]["wall_per_step_s"] == "0.5" and rows[3]["steps"] == "" and rows[3]["wall_per_step_s"] == ""
    assert rows[1]["solve_s"] == "5.0" and rows[1]["N_per_rank"] == "50"
    assert rows[0]["ghosts_max"] == "0" and rows[0]["imbalance_owned"] == "1.0" and rows[1]["ghosts_max"] == ""
    # best: two repetitions of one study; the faster row of each (mode, N, ranks) is kept.
    with tempfile.TemporaryDirectory() as tmp:
        reps = []
        for k, times in enumerate([(10.0, 6.0), (8.0, 7.0)]):
            path = os.path.join(tmp, f"rep{k}.csv")
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=FIELDS)
                w.writeheader()
                for p, t in zip((1, 2), times):
                    w.writerow({"mode": "strong", "N": 100, "ranks": p, "N_per_rank": 100 / p, "rc": 0, "wall_s": t,
                                "loop_per_step_s": t / 10, "steps": 10})
            reps.append(path)
        merged = os.path.join(tmp, "best.csv")
        best(["--csv", merged] + reps)
        with open(merged, newline="") as f:
            rows = {r["ranks"]: r for r in csv.DictReader(f)}
    assert rows["1"]["wall_s"] == "8.0" and rows["2"]["wall_s"] == "6.0" and rows["1"]["repeats"] == "2", rows
    assert abs(float(rows["2"]["speedup"]) - 0.8 / 0.6) < 1e-3 and rows["1"]["spread"] == "1.250", rows
    print("collect_scaling self-test passed")


def main(argv):
    if len(argv) >= 2 and argv[1] == "--self-test":
        self_test()
    elif len(argv) >= 2 and argv[1] == "append":
        append(argv[2:])
    elif len(argv) >= 2 and argv[1] == "finish":
        finish(argv[2:])
    elif len(argv) >= 2 and argv[1] == "best":
        best(argv[2:])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
