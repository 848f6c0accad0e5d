#!/usr/bin/python3
"""The reproduction campaign of docs/reproduction.md: run it, and harvest its small outputs.

  tools/reproduction.py run     [--jamflow J] [--parts r1_phi056 r2_phi060 ...]
  tools/reproduction.py harvest [--jamflow J]

`run` runs the campaign parts (campaigns/reproduction/r*.toml) one after the other with
`jamflow campaign PART --jobs 1`: one point at a time on one core. The runner is resumable
(docs/campaigns.md section 4), so the same command continues an interrupted campaign.

`harvest` copies every finished point's summary.json and timings.json from
runs/reproduction/<part>/<point>/ to docs/reproduction/points/<part>/<point>/ (small files,
committed), then writes docs/reproduction/flow_curves.csv: `jamflow collect`'s columns
(docs/output-formats.md) with run_dir relative to the repository, plus what each point cost
and why it ended (seed, strain, steps, wall_seconds, cpu_seconds_per_strain, end_reason,
version) and eta_r's error from its autocorrelation time with the decorrelation strain
(eta_r_err_correlated, decorrelation_strain; docs/flow-states.md "Correlated errors"). The figures and verdicts are made from that table alone.
"""
import argparse
import csv
import glob
import io
import json
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARTS = ["r1_phi056", "r2_phi060", "r3_FA03_phi", "r4_FA0_phi", "r5_N2000"]
RUNS = os.path.join(ROOT, "runs", "reproduction")
DOCS = os.path.join(ROOT, "docs", "reproduction")
EXTRA = ["seed", "strain", "steps", "wall_seconds", "cpu_seconds_per_strain", "end_reason", "version",
         "eta_r_err_correlated", "decorrelation_strain"]


def default_jamflow():
    return os.path.join(ROOT, "build", "src", "cli", "jamflow")


def run(args):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_mpi_yield_when_idle="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    worst = 0
    for part in args.parts:
        campaign = os.path.join(ROOT, "campaigns", "reproduction", part + ".toml")
        print(f"reproduction: {part}", flush=True)
        rc = subprocess.call([args.jamflow, "campaign", campaign, "--jobs", "1"], env=env)
        worst = max(worst, rc)
    return worst


def finished_points():
    for summary in sorted(glob.glob(os.path.join(RUNS, "*", "*", "summary.json"))):
        point = os.path.dirname(summary)
        yield os.path.basename(os.path.dirname(point)), os.path.basename(point), point


def correlated_error(summary, point):
    """(eta_r error from the autocorrelation time, decorrelation strain): summary.json's own
    (docs/flow-states.md, "Correlated errors") or, for runs older than it, the same estimate
    from the run's rheology.csv (bench/decorrelation.py)."""
    if "stderr_correlated" in summary.get("eta_r", {}):
        return summary["eta_r"]["stderr_correlated"], summary["statistics"].get("decorrelation_strain", "")
    sys.path.insert(0, os.path.join(ROOT, "bench"))
    import decorrelation
    r = decorrelation.analyse_run(point, "time_per_strain", 0.05) if os.path.exists(
        os.path.join(point, "rheology.csv")) else None
    if r is None:
        return "", ""
    return float(r["rel_err_tau"]) * summary["eta_r"]["mean"], float(r["gamma_c"])


def extra_columns(summary, timings, point):
    ranks = summary.get("ranks", 1)
    strain = summary.get("strain", 0.0)
    wall = summary.get("wall_seconds", 0.0)
    return {
        "seed": summary["scene"]["particles"]["seed"],
        "strain": f"{strain:.6g}",
        "steps": summary.get("steps", ""),
        "wall_seconds": f"{wall:.1f}",
        # Every rank busy for the wall time: CPU seconds = ranks x wall (one rank here).
        "cpu_seconds_per_strain": f"{ranks * wall / strain:.1f}" if strain > 0 else "",
        "end_reason": summary.get("end_reason", ""),
        "version": summary.get("version", ""),
        **dict(zip(("eta_r_err_correlated", "decorrelation_strain"),
                   (f"{v:.6g}" if v != "" else "" for v in correlated_error(summary, point)))),
    }


def harvest(args):
    rows_extra = {}
    dirs = []
    for part, name, point in finished_points():
        dest = os.path.join(DOCS, "points", part, name)
        os.makedirs(dest, exist_ok=True)
        for f in ("summary.json", "timings.json"):
            if os.path.exists(os.path.join(point, f)):
                shutil.copyfile(os.path.join(point, f), os.path.join(dest, f))
        with open(os.path.join(point, "summary.json")) as f:
            summary = json.load(f)
        timings = {}
        if os.path.exists(os.path.join(point, "timings.json")):
            with open(os.path.join(point, "timings.json")) as f:
                timings = json.load(f)
        rel = os.path.relpath(dest, ROOT)
        rows_extra[rel] = extra_columns(summary, timings, point)
        dirs.append(dest)
    if not dirs:
        print("harvest: no finished point yet")
        return 0
    table = subprocess.run([args.jamflow, "collect", *dirs], check=True, capture_output=True, text=True).stdout
    reader = csv.DictReader(io.StringIO(table))
    out_rows = []
    for r in reader:
        r["run_dir"] = os.path.relpath(r["run_dir"], ROOT) if os.path.isabs(r["run_dir"]) else r["run_dir"]
        r.update(rows_extra.get(r["run_dir"].rstrip("/"), {k: "" for k in EXTRA}))
        out_rows.append(r)
    fields = reader.fieldnames + EXTRA
    tmp = os.path.join(DOCS, "flow_curves.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(out_rows)
    os.replace(tmp, os.path.join(DOCS, "flow_curves.csv"))
    print(f"harvest: {len(out_rows)} points -> docs/reproduction/flow_curves.csv")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--jamflow", default=default_jamflow())
    r.add_argument("--parts", nargs="+", default=PARTS, choices=PARTS)
    h = sub.add_parser("harvest")
    h.add_argument("--jamflow", default=default_jamflow())
    args = ap.parse_args()
    return run(args) if args.cmd == "run" else harvest(args)


if __name__ == "__main__":
    sys.exit(main())
