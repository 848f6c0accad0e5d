#!/usr/bin/python3
"""Cost per strain at an unchanged steady-state answer (issue 14; bench/results/cost_per_strain/).

  cost_per_strain.py window --jamflow J --out DIR [--state N500_s1 ...] [--strain 0.05]
                            [--variant NAME=k=v,k=v ...]
  cost_per_strain.py steady --jamflow J --out DIR [--state N500_s1 ...] [--strain 3]
                            [--variant NAME=k=v,k=v ...] [--reference NAME]

`window`: for every committed sheared state (bench/testdata/states) and every variant, a
short run with kn fixed at the state's final value: steps per strain, which rule set dt
(timings.json dt_limits), CG iterations per step, CPU seconds per strain (user time of the
process) and the window's eta_r. Short enough that trajectories have not separated: the
window's eta_r differences are the settings' own, not chaos.

`steady`: the same states and variants as long runs with the default adaptive stiffness
(starting at the state's kn): the steady-state eta_r, N1, N2, frictional fraction and each
force's share of eta_r with their block error bars, and for each quantity a verdict against
the reference variant: "same" when the difference is within 2 combined standard errors,
else "differs". CPU seconds per strain and steps per strain as above.

Every run is one `jamflow run scenes/validation.toml` (phi 0.56, F_A 0, N and stress from the
state) with --quiet; variants are run one after the other for each state (interleaved, so a
drift of the VM's speed hits every variant of a state alike). Writes DIR/<mode>.csv and
DIR/<mode>.md (a table), plus the run folders under DIR/runs.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STATES = {  # name -> (committed state folder, N, stress, extra --set); kn from the folder's summary.json
    "N500_s1": ("N500_s1", 500, 1.0, []), "N500_s50": ("N500_s50", 500, 50.0, []),
    "N2000_s1": ("N2000_s1", 2000, 1.0, []), "N2000_s50": ("N2000_s50", 2000, 50.0, []),
    # Issue 14's other steady states, started from a committed state at another stress or F_A: steady
    # runs only, with a longer transient (the first 0.5 strain relaxes to the new stress).
    "N500_s10": ("N500_s50", 500, 10.0, ["statistics.transient=0.5"]),
    "N500_FA0.3_s0.1": ("N500_s1", 500, 0.1, ["attraction.contact_force=0.3", "statistics.transient=0.5"]),
}
QUANTITIES = ["eta_r", "N1", "N2", "frictional_fraction", "contact_share", "hydrodynamic_share"]


def state_kn(state):
    with open(os.path.join(ROOT, "bench", "testdata", "states", state, "summary.json")) as f:
        return json.load(f)["kn_final"]


def parse_variant(text):
    name, _, sets = text.partition("=")
    return name, [s for s in sets.split(",") if s]


def run_one(jamflow, state, sets, strain, out, fixed_kn):
    source, n, stress, state_sets = STATES[state]
    config = os.path.join(ROOT, "bench", "testdata", "states", source, "final_configuration.dat")
    cmd = [jamflow, "run", os.path.join(ROOT, "scenes", "validation.toml"), "--out", out, "--quiet",
           "--set", f"particles.configuration={config}", "--set", f"particles.count={n}",
           "--set", f"shear.stress={stress}", "--set", f"shear.strain={strain}",
           "--set", f"contact.kn={state_kn(source)}", "--set", "output.checkpoint_interval=0"]
    if fixed_kn:
        cmd += ["--set", "contact.stiffness=fixed", "--set", "output.data_interval=0.005",
                "--set", "statistics.transient=0"]
    else:
        cmd += ["--set", "output.data_interval=0.01", "--set", "statistics.transient=0.2",
                "--set", "statistics.blocks=8"]
    for s in state_sets + sets:  # the variant's own keys last, so they win
        cmd += ["--set", s]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    before = os.times()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    after = os.times()
    cpu = after.children_user - before.children_user
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(out, "timings.json")) as f:
        t = json.load(f)
    eta = s["eta_r"]["mean"]
    share = lambda k: s["eta_contributions"][k]["mean"] / eta if eta else float("nan")
    share_err = lambda k: s["eta_contributions"][k]["stderr"] / eta if eta else float("nan")
    row = {
        "state": state, "strain": s["strain"], "steps_per_strain": t["steps"] / s["strain"],
        "cpu_seconds_per_strain": cpu / s["strain"], "cg_per_step": t["cg_iterations"] / max(t["steps"], 1),
        "kn_final": s["kn_final"], "end_reason": s.get("end_reason", ""), "state_verdict": s["state"],
        "command": " ".join(cmd[1:]).replace(ROOT + "/", ""),
    }
    for k, v in t.get("dt_limits", {}).items():
        row["dt_" + k] = v
    for q in ("eta_r", "N1", "N2", "frictional_fraction"):
        row[q], row[q + "_err"] = s[q]["mean"], s[q]["stderr"]
    row["contact_share"], row["contact_share_err"] = share("contact"), share_err("contact")
    row["hydrodynamic_share"], row["hydrodynamic_share_err"] = share("hydrodynamic"), share_err("hydrodynamic")
    return row


def verdicts(rows, reference):
    by_state = {}
    for r in rows:
        by_state.setdefault(r["state"], {})[r["variant"]] = r
    for r in rows:
        ref = by_state[r["state"]].get(reference)
        for q in QUANTITIES:
            if ref is None or r is ref:
                r[q + "_verdict"] = "reference" if r is ref else ""
                continue
            combined = (r[q + "_err"] ** 2 + ref[q + "_err"] ** 2) ** 0.5
            r[q + "_verdict"] = "same" if abs(r[q] - ref[q]) <= 2 * combined else "differs"


def write(rows, out, mode, args):
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(os.path.join(out, mode + ".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    cols = ["state", "variant", "steps_per_strain", "cpu_seconds_per_strain", "cg_per_step", "eta_r", "eta_r_err",
            "N1", "N1_err", "frictional_fraction", "kn_final"]
    cols += [c for c in keys if c.startswith("dt_") or c.endswith("_verdict")]
    with open(os.path.join(out, mode + ".md"), "w") as f:
        f.write(f"# cost_per_strain.py {mode}\n\n{datetime.datetime.now():%Y-%m-%d %H:%M}, {platform.node()}, "
                f"{os.cpu_count()} cores; command: {' '.join(sys.argv[1:])}\n\n")
        f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
        for r in rows:
            cells = [f"{r[c]:.4g}" if isinstance(r.get(c), float) else str(r.get(c, "")) for c in cols]
            f.write("| " + " | ".join(cells) + " |\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["window", "steady"])
    ap.add_argument("--jamflow", default=os.path.join(ROOT, "build", "src", "cli", "jamflow"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--state", nargs="+", default=["N500_s1", "N500_s50"], choices=sorted(STATES))
    ap.add_argument("--strain", type=float, default=None)
    ap.add_argument("--variant", nargs="+", default=["default="])
    ap.add_argument("--reference", default=None, help="variant the verdicts compare with (steady; default: the first)")
    args = ap.parse_args()
    strain = args.strain or (0.05 if args.mode == "window" else 3.0)
    variants = [parse_variant(v) for v in args.variant]
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for state in args.state:
        for name, sets in variants:
            out = os.path.join(args.out, "runs", f"{args.mode}_{state}_{name}")
            row = run_one(args.jamflow, state, sets, strain, out, fixed_kn=args.mode == "window")
            row["variant"] = name
            rows.append(row)
            print(f"{state} {name}: {row['steps_per_strain']:.0f} steps/strain, "
                  f"{row['cpu_seconds_per_strain']:.1f} CPU s/strain, eta_r {row['eta_r']:.4g} +- {row['eta_r_err']:.2g}",
                  flush=True)
    if args.mode == "steady":
        verdicts(rows, args.reference or variants[0][0])
    write(rows, args.out, args.mode, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
