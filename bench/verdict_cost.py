#!/usr/bin/python3
"""CPU cost of a flow-state verdict (issue 14, target: an unyielded or shear-jammed verdict
within 60 CPU s at N = 500), and that flowing states stay flowing.

  python3 bench/verdict_cost.py --jamflow J --out DIR [--case NAME ...] [--set KEY=VALUE ...] [--list]

Every case is one `jamflow run scenes/validation.toml --set ...` on one rank from the scene's
generated configuration (the hard_step_s100 case starts from hard_step_s0.1's final
configuration: the stress step of bench/validation_states.sh). CPU seconds are the user +
system time of the finished child process (resource.getrusage), so other load on the
machine inflates them less than wall time. `--set` adds scene overrides to every case (an
option under study, e.g. integrator.max_dt=10). Writes DIR/verdict_cost.csv and prints a
markdown table: case, expected and found state, end_reason, arrest_rule, strain and time
reached, steps, CPU s.
Exit 1 when a case ends in a state other than its expected one.
"""
import argparse
import csv
import json
import os
import resource
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "validation.toml")

# name: (expected state, strain, overrides)
CASES = {
    "phi056_FA0.3_s0.001": ("unyielded", 1.0, ["particles.volume_fraction=0.56", "attraction.contact_force=0.3",
                                               "shear.stress=0.001"]),
    "phi056_FA0.3_s0.00316": ("unyielded", 1.0, ["particles.volume_fraction=0.56", "attraction.contact_force=0.3",
                                                 "shear.stress=0.00316"]),
    "phi056_FA0.3_s0.01": ("unyielded", 1.0, ["particles.volume_fraction=0.56", "attraction.contact_force=0.3",
                                              "shear.stress=0.01"]),
    "phi060_FA0_s100": ("shear_jammed", 1.0, ["particles.volume_fraction=0.60", "attraction.contact_force=0",
                                              "shear.stress=100"]),
    "hard_step_s0.1": ("flowing", 0.2, ["particles.volume_fraction=0.56", "shear.stress=0.1"]),
    "hard_step_s100": ("flowing", 0.2, ["particles.volume_fraction=0.56", "shear.stress=100",
                                        "particles.configuration=\"{work}/hard_step_s0.1/final_configuration.dat\""]),
}


def run_case(jamflow, work, name, extra=()):
    expected, strain, sets = CASES[name]
    sets = list(sets) + list(extra)
    out = os.path.join(work, name)
    cmd = [jamflow, "run", SCENE, "--out", out, "--quiet", "--set", f"shear.strain={strain}"]
    for s in sets:
        cmd += ["--set", s.format(work=work)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    code = subprocess.call(cmd, stdin=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    row = {"case": name, "expected": expected, "state": f"exit {code}", "end_reason": "", "arrest_rule": "",
           "strain": "", "time": "", "steps": "", "cpu_seconds": f"{cpu:.1f}",
           "overrides": " ".join(sets).replace(work, "WORK")}
    summary = os.path.join(out, "summary.json")
    if code == 0 and os.path.exists(summary):
        with open(summary) as f:
            s = json.load(f)
        row.update(state=s["state"], end_reason=s.get("end_reason", ""), arrest_rule=s.get("arrest_rule", ""),
                   strain=f"{s['strain']:.4g}", time=f"{s['time']:.5g}", steps=s["steps"])
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jamflow", default=os.path.join(ROOT, "build", "src", "cli", "jamflow"))
    ap.add_argument("--out", required=False)
    ap.add_argument("--case", nargs="+", choices=list(CASES), default=list(CASES))
    ap.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE", help="extra overrides for every case")
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    if args.list:
        for k, (e, strain, sets) in CASES.items():
            print(f"{k}: expect {e}, strain {strain}, {' '.join(sets)}")
        return 0
    if not args.out:
        ap.error("--out is required")
    os.makedirs(args.out, exist_ok=True)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rows = []
    for name in args.case:
        row = run_case(args.jamflow, os.path.abspath(args.out), name, args.set)
        rows.append(row)
        print(f"| {row['case']} | {row['expected']} | {row['state']} | {row['end_reason']} | {row['arrest_rule']} | "
              f"{row['strain']} | {row['time']} | {row['steps']} | {row['cpu_seconds']} |", flush=True)
    with open(os.path.join(args.out, "verdict_cost.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return 0 if all(r["state"] == r["expected"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
