#!/usr/bin/python3
"""The reproduction campaign of docs/reproduction.md: run it, harvest its small outputs, and draw the
paper's figures and verdicts from the collected table.

  tools/reproduction.py run      [--jamflow J] [--parts r1_phi056 r2_phi060 ...]
  tools/reproduction.py harvest  [--jamflow J]
  tools/reproduction.py park                      # end of a session: unfinished points' checkpoints
  tools/reproduction.py restore                   # committed state -> runs/ (run does it first)
  tools/reproduction.py figures  [--table docs/reproduction/flow_curves.csv] [--out docs/reproduction/figures]
                                 [--boundaries docs/reproduction]
                                 [--jamflow J] [--campaigns DIR]
  tools/reproduction.py verdicts [--table docs/reproduction/flow_curves.csv] [--out docs/reproduction/verdicts.md]
                                 [--json PATH] [--embed docs/reproduction.md] [--jamflow J] [--campaigns DIR]

`run` runs the campaign parts (campaigns/reproduction/r*.toml) one after the other with
`jamflow campaign PART --jobs 1`: one point at a time on one core. The runner is resumable
(docs/campaigns.md section 4), so the same command continues an interrupted campaign. Before it
starts, `run` restores the committed state into runs/reproduction/ (`restore`), so that a fresh clone
or a new machine continues the campaign instead of starting it again.

`park` keeps what an unfinished point needs to continue (its checkpoint.h5 and rheology.csv, gzipped,
and its scene.toml) in docs/reproduction/parked/<part>/<point>/, for every run folder with a
checkpoint and no summary: run it at the end of a session, after stopping the runner, and commit the
folder, so that the next session continues those points from their last checkpoint instead of from
their start. harvest removes the parked copy of a point once it has finished.

`restore` writes, for every committed point docs/reproduction/points/<part>/<point>/ whose run folder
has neither summary.json nor checkpoint.h5, the point's summary.json and timings.json (the runner then
counts it finished) and, where one was kept, its final configuration (the next point of its chain
continues from it), and for every parked point whose run folder has neither, its parked files (the
runner then restarts it from its checkpoint).

`harvest` copies every finished point's summary.json and timings.json from
runs/reproduction/<part>/<point>/ to docs/reproduction/points/<part>/<point>/ (small files,
committed), and the final configuration, gzipped, of each finished point of a chain whose top stress
has not finished yet (the continuation sources the rest of the chain may need; deleted once the chain
is complete), then writes docs/reproduction/flow_curves.csv: `jamflow collect`'s columns
(docs/output-formats.md) with run_dir relative to the repository, plus what each point cost
and why it ended (seed, strain, steps, wall_seconds of the whole run and its basis wall_basis,
cpu_seconds_per_strain, end_reason, version) and eta_r's error from its autocorrelation time with the decorrelation strain
(eta_r_err_correlated, decorrelation_strain; docs/flow-states.md "Correlated errors"). The figures and verdicts are made from that table alone.

`figures` draws every figure of the paper the table can feed (Figs. 1-4, S1-S3, S5, S6, S8, S9 in the
numbering of the paper's LaTeX source; tools/reproduction_figures.py) as PNG (dpi 100) into --out, with
captions.md saying what each reproduces, from which rows, and what is pending. The model lines come from
`jamflow fit TABLE --procedure singh2018 --skip-ill-posed` (written to OUT/fit/, with `jamflow diagram
--attraction 0.3` in OUT/fit/diagram/); while the table cannot be fitted, the fit's one-line refusal is
written to OUT/fit/refused.txt and the figures are drawn without model lines, marked "model pending".
Fig. S1 comes from `jamflow force-profile`. A figure whose points are missing is drawn with what exists and
titled "pending: parts rX"; captions.md lists the missing points (present/planned per curve, from the
campaign files in --campaigns).

`verdicts` computes the claims C1-C12 of issue 15 and the paper's numbers P1-P3 from the table, each by
the rule written next to it (tools/reproduction_verdicts.py), and writes the verdict document (--out), its
JSON form (--json, default: the same name with .json) and, with --embed, the summary table into the
block between "<!-- verdicts:begin -->" and "<!-- verdicts:end -->" of that Markdown file.

Exit status: 0 done, 2 bad input (missing table or campaign folder), 1 a figure could not be drawn.
"""
import argparse
import csv
import glob
import gzip
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARTS = ["r1_phi056", "r6_seeds", "r2_phi060", "r3_FA03_phi", "r4_FA0_phi", "r5_N2000", "r7_phi058_seeds",
         "r8_phi058_N2000"]  # run order
RUNS = os.path.join(ROOT, "runs", "reproduction")
DOCS = os.path.join(ROOT, "docs", "reproduction")
EXTRA = ["seed", "strain", "steps", "wall_seconds", "cpu_seconds_per_strain", "end_reason", "version",
         "eta_r_err_correlated", "decorrelation_strain", "wall_basis"]


def default_jamflow():
    return os.path.join(ROOT, "build", "src", "cli", "jamflow")


CONFIG = "final_configuration.dat"
KEPT_CONFIG = CONFIG + ".gz"


def chain_of(point_name):
    """The chain a point belongs to: its folder name without the stress (docs/campaigns.md section 3)."""
    return re.sub(r"_stress[^_]+$", "", point_name)


def top_stress(part):
    """The largest |stress| of a campaign part's stress axis (its chains end there)."""
    with open(os.path.join(ROOT, "campaigns", "reproduction", part + ".toml"), "rb") as f:
        axis = tomllib.load(f)["sweep"]["shear.stress"]
    values = [axis["log_to"], axis["log_from"]] if isinstance(axis, dict) else axis
    return max(abs(float(v)) for v in values)


def stress_of(point_name):
    m = re.search(r"_stress([^_]+)$", point_name)
    return abs(float(m.group(1))) if m else None


def incomplete_chains(part, finished_names):
    """Chains of `part` that have finished points but not their top-stress one."""
    top = top_stress(part)
    chains = {chain_of(n) for n in finished_names}
    done = {chain_of(n) for n in finished_names if stress_of(n) is not None and stress_of(n) >= top * (1 - 1e-4)}
    return chains - done


PARKED = ("checkpoint.h5", "rheology.csv", "scene.toml")  # what `jamflow run --restart DIR` reads


def parked_root():
    return os.path.join(DOCS, "parked")


def copy_atomically(source, dest, compress=False, decompress=False):
    opener = gzip.open if decompress else open
    with opener(source, "rb") as src:
        out = gzip.GzipFile(dest + ".tmp", "wb", mtime=0) if compress else open(dest + ".tmp", "wb")
        with out:
            shutil.copyfileobj(src, out)
    os.replace(dest + ".tmp", dest)


def has_own_state(point):
    """Whether a run folder holds a result or a checkpoint of its own (restore never writes over it)."""
    return os.path.exists(os.path.join(point, "summary.json")) or os.path.exists(os.path.join(point, "checkpoint.h5"))


def park(args=None):
    parked = 0
    for checkpoint in sorted(glob.glob(os.path.join(RUNS, "*", "*", "checkpoint.h5"))):
        point = os.path.dirname(checkpoint)
        if os.path.exists(os.path.join(point, "summary.json")):
            continue
        part, name = os.path.basename(os.path.dirname(point)), os.path.basename(point)
        dest = os.path.join(parked_root(), part, name)
        os.makedirs(dest, exist_ok=True)
        for f in PARKED:
            if os.path.exists(os.path.join(point, f)):
                gz = f != "scene.toml"
                copy_atomically(os.path.join(point, f), os.path.join(dest, f + (".gz" if gz else "")), compress=gz)
        parked += 1
    print(f"park: {parked} unfinished points with a checkpoint -> {relative(parked_root())}")
    return 0


def unpark():
    """Parked points into runs/ where their run folder has neither a summary nor a checkpoint."""
    unparked = 0
    for dest in sorted(glob.glob(os.path.join(parked_root(), "*", "*"))):
        point = os.path.join(RUNS, os.path.basename(os.path.dirname(dest)), os.path.basename(dest))
        if not os.path.exists(os.path.join(dest, "checkpoint.h5.gz")):
            continue
        if has_own_state(point):
            continue
        os.makedirs(point, exist_ok=True)
        # checkpoint.h5 last: it is what makes the runner restart the point.
        for f in ("scene.toml", "rheology.csv", "checkpoint.h5"):
            gz = f != "scene.toml"
            source = os.path.join(dest, f + (".gz" if gz else ""))
            if os.path.exists(source):
                copy_atomically(source, os.path.join(point, f), decompress=gz)
        unparked += 1
    return unparked


def drop_finished_parked():
    for dest in glob.glob(os.path.join(parked_root(), "*", "*")):
        part, name = os.path.basename(os.path.dirname(dest)), os.path.basename(dest)
        if os.path.exists(os.path.join(DOCS, "points", part, name, "summary.json")):
            shutil.rmtree(dest)


def restore(args=None):
    restored = configs = 0
    for dest in sorted(glob.glob(os.path.join(DOCS, "points", "*", "*"))):
        if not os.path.isfile(os.path.join(dest, "summary.json")):
            continue
        point = os.path.join(RUNS, os.path.basename(os.path.dirname(dest)), os.path.basename(dest))
        if has_own_state(point):
            continue
        os.makedirs(point, exist_ok=True)
        kept = os.path.join(dest, KEPT_CONFIG)
        if os.path.exists(kept):
            copy_atomically(kept, os.path.join(point, CONFIG), decompress=True)
            configs += 1
        # summary.json last: it is what marks the point finished for the runner.
        for f in ("timings.json", "summary.json"):
            if os.path.exists(os.path.join(dest, f)):
                copy_atomically(os.path.join(dest, f), os.path.join(point, f))
        restored += 1
    unparked = unpark()
    print(f"restore: {restored} committed points into {relative(RUNS)} ({configs} with their final configuration), "
          f"{unparked} parked points to continue from their checkpoints")
    return 0


def keep_configurations():
    """Gzipped final configurations of the finished points of incomplete chains, in their committed
    point folders; those of complete chains are removed (git keeps them)."""
    kept = 0
    for part_dir in sorted(glob.glob(os.path.join(DOCS, "points", "*"))):
        part = os.path.basename(part_dir)
        names = [os.path.basename(d) for d in glob.glob(os.path.join(part_dir, "*"))
                 if os.path.isfile(os.path.join(d, "summary.json"))]
        open_chains = incomplete_chains(part, names) if os.path.exists(
            os.path.join(ROOT, "campaigns", "reproduction", part + ".toml")) else set()
        for name in names:
            dest = os.path.join(part_dir, name, KEPT_CONFIG)
            source = os.path.join(RUNS, part, name, CONFIG)
            if chain_of(name) not in open_chains:
                if os.path.exists(dest):
                    os.remove(dest)
                continue
            if os.path.exists(source) and not os.path.exists(dest):
                copy_atomically(source, dest, compress=True)
            kept += os.path.exists(dest)
    return kept


def run(args):
    restore()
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


def run_wall_seconds(summary, timings):
    """(wall seconds of the whole run, basis). summary.json's wall_seconds is the last segment's
    alone (docs/output-formats.md): a point continued with --restart spent more. `total`: the
    engine's own sum over its segments; `segment`: a run of one segment (its steps are all the
    run's); `extrapolated`: an older resumed run, whose last segment's seconds per step are
    scaled to all its steps (an estimate; blank when the segment took no step)."""
    total = summary.get("wall_seconds_total")
    if isinstance(total, (int, float)):
        return float(total), "total"
    wall = float(summary.get("wall_seconds", 0.0))
    steps, segment_steps = summary.get("steps", 0), timings.get("steps", 0)
    if not segment_steps or segment_steps >= steps:
        return wall, "segment"
    return wall * steps / segment_steps, "extrapolated"


def extra_columns(summary, timings, point):
    ranks = summary.get("ranks", 1)
    strain = summary.get("strain", 0.0)
    wall, basis = run_wall_seconds(summary, timings)
    return {
        "seed": summary["scene"]["particles"]["seed"],
        "strain": f"{strain:.6g}",
        "steps": summary.get("steps", ""),
        "wall_seconds": f"{wall:.1f}",
        # Every rank busy for the wall time: CPU seconds = ranks x wall (one rank here).
        "cpu_seconds_per_strain": f"{ranks * wall / strain:.1f}" if strain > 0 else "",
        "end_reason": summary.get("end_reason", ""),
        "version": summary.get("version", ""),
        "wall_basis": basis,
        **dict(zip(("eta_r_err_correlated", "decorrelation_strain"),
                   (f"{v:.6g}" if v != "" else "" for v in correlated_error(summary, point)))),
    }


def committed_rows():
    """The committed table's rows by run_dir (values harvest cannot recompute for a restored point)."""
    path = os.path.join(DOCS, "flow_curves.csv")
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        return {r["run_dir"].rstrip("/"): r for r in csv.DictReader(f)}


def harvest(args):
    rows_extra = {}
    dirs = []
    previous = committed_rows()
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
        extra = extra_columns(summary, timings, point)
        # A restored point has no rheology.csv: an older run's correlated error stays as committed.
        for k in ("eta_r_err_correlated", "decorrelation_strain"):
            if extra[k] == "" and previous.get(rel, {}).get(k):
                extra[k] = previous[rel][k]
        rows_extra[rel] = extra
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
    kept = keep_configurations()
    drop_finished_parked()
    print(f"harvest: {len(out_rows)} points -> docs/reproduction/flow_curves.csv; "
          f"{kept} final configurations kept for incomplete chains")
    return 0


def relative(path):
    path = os.path.abspath(path)
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


def model_fit(jamflow, table, out):
    """(fit folder or None, note, diagram folder or None, diagram note) of the table's singh2018 fit."""
    import reproduction_table as rt
    fit, message = rt.run_fit(jamflow, table, out)
    if fit is None:
        return None, f"`jamflow fit --procedure singh2018` refused: {message}", None, message
    diagram_dir = os.path.join(out, "diagram")
    info, diagram_message = rt.run_diagram(jamflow, out, 0.3, table, diagram_dir)
    fr = fit["frictional"]
    note = (f"`jamflow fit --procedure singh2018 --skip-ill-posed`: phi_J^0 {fr['phi_J_0']['value']:.4f}, "
            f"phi_J^mu {fr['phi_J_mu']['value']:.4f}; {len(fit.get('herschel_bulkley', []))} HB curves")
    return out, note, (diagram_dir if info else None), diagram_message


def check_inputs(args):
    if not os.path.isfile(args.table):
        print(f"reproduction.py: cannot open table '{args.table}'", file=sys.stderr)
        sys.exit(2)
    if not os.path.isdir(args.campaigns):
        print(f"reproduction.py: no campaign folder '{args.campaigns}'", file=sys.stderr)
        sys.exit(2)


def figures(args):
    import reproduction_figures as rf
    import reproduction_table as rt
    check_inputs(args)
    os.makedirs(args.out, exist_ok=True)
    fit_out = os.path.join(args.out, "fit")
    shutil.rmtree(fit_out, ignore_errors=True)
    os.makedirs(fit_out)
    fit_dir, note, diagram_dir, diagram_message = model_fit(args.jamflow, args.table, fit_out)
    if fit_dir is None:
        with open(os.path.join(fit_out, "refused.txt"), "w") as f:
            f.write(note + "\n")
    ctx = rf.Context(args.table, args.out, rt.Campaign(args.campaigns), args.jamflow, fit_dir, note,
                     diagram_dir, diagram_message, args.boundaries)
    made = [draw(ctx) for draw in rf.ALL] + rf.NOT_DRAWN
    with open(os.path.join(args.out, "captions.md"), "w") as f:
        f.write(rf.captions(made, relative(args.table), note))
    print(f"figures: {sum(1 for m in made if m.file)} PNG files and captions.md in {relative(args.out)}")
    return 0


def verdicts(args):
    import reproduction_table as rt
    import reproduction_verdicts as rv
    check_inputs(args)
    with tempfile.TemporaryDirectory() as tmp:
        fit_dir, note, diagram_dir, diagram_message = model_fit(args.jamflow, args.table, os.path.join(tmp, "fit"))
        fit = json.load(open(os.path.join(fit_dir, "fit.json"))) if fit_dir else None
        free, free_message = rt.run_fit(args.jamflow, args.table, os.path.join(tmp, "free"), extra=["--free-n"])
        diagram = json.load(open(os.path.join(diagram_dir, "diagram.json"))) if diagram_dir else None
    claims = rv.Claims(rt.curves(rt.read_rows(args.table)), rt.Campaign(args.campaigns), fit, note,
                       free, free_message, diagram, diagram_message if fit_dir else note)
    results = claims.all()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(rv.markdown(results, relative(args.table), note) + "\n")
    with open(args.json or os.path.splitext(args.out)[0] + ".json", "w") as f:
        json.dump({"table": relative(args.table), "fit": note, "verdicts": [v.as_dict() for v in results]}, f,
                  indent=1)
        f.write("\n")
    if args.embed:
        embed(args.embed, rv.summary_table(results), relative(args.table), relative(args.out))
    for v in results:
        print(f"{v.id}: {rv.verdict_text(v)}")
    return 0


BEGIN, END = "<!-- verdicts:begin -->", "<!-- verdicts:end -->"


def embed(doc, table, source, details):
    """Replaces the block between BEGIN and END of `doc` with the summary table."""
    with open(doc) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        print(f"reproduction.py: '{doc}' has no {BEGIN} ... {END} block", file=sys.stderr)
        sys.exit(2)
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    block = (f"{BEGIN}\n<!-- generated by tools/reproduction.py verdicts from {source} (rules and numbers: {details});"
             f" do not edit -->\n{table}\n{END}")
    with open(doc, "w") as f:
        f.write(head + block + tail)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--jamflow", default=default_jamflow())
    r.add_argument("--parts", nargs="+", default=PARTS, choices=PARTS)
    sub.add_parser("restore", help="committed points -> runs/reproduction (run does it first)")
    sub.add_parser("park", help="unfinished points' checkpoints -> docs/reproduction/parked (end of a session)")
    h = sub.add_parser("harvest")
    h.add_argument("--jamflow", default=default_jamflow())
    table = os.path.join(DOCS, "flow_curves.csv")
    campaigns = os.path.join(ROOT, "campaigns", "reproduction")
    f = sub.add_parser("figures", help="the paper's figures from the table (PNG)")
    f.add_argument("--table", default=table)
    f.add_argument("--out", default=os.path.join(DOCS, "figures"))
    f.add_argument("--boundaries", default=DOCS, help="folder of `jamflow boundary` states boundary_*.json (Fig. 4)")
    v = sub.add_parser("verdicts", help="the claims C1-C12 from the table")
    v.add_argument("--table", default=table)
    v.add_argument("--out", default=os.path.join(DOCS, "verdicts.md"))
    v.add_argument("--json", help="JSON form of the verdicts (default: --out with .json)")
    v.add_argument("--embed", help="Markdown file whose verdicts block gets the summary table")
    for p in (f, v):
        p.add_argument("--jamflow", default=default_jamflow(), help="jamflow binary (fit, diagram, force-profile)")
        p.add_argument("--campaigns", default=campaigns, help="campaign files (what each part will supply)")
    args = ap.parse_args()
    return {"run": run, "restore": restore, "park": park, "harvest": harvest, "figures": figures, "verdicts": verdicts}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
