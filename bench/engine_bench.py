#!/usr/bin/python3
"""Engine benchmarks: cost per step and per unit strain, and speed against error.

  engine_bench.py steps  --jamflow J --out bench/results/engine_steps   [--ranks 1 2] [--n 500 2000] [--stress 1 50]
  engine_bench.py error  --jamflow J --out bench/results/speed_vs_error [--n 500] [--stress 1]
  engine_bench.py local  --jamflow J --from RUN_DIR [--stress 1] [--strain 0.02] [--set k=v ...] [--variant ...]
  engine_bench.py variants --jamflow J --variant NAME=k=v,k=v ... [--repeats 3] [--corun] [--n 2000] [--ranks 1 2]
  engine_bench.py compare --pair RUN_A:RUN_B ... [--tag T] [--note TEXT]

`steps`: short stress-controlled runs (phi = 0.56, F_A = 0) from the same initial
configuration; reports wall time per step and per unit strain, steps per strain, CG
iterations per step and the phase split from timings.json.
`error`: the same scene with one accuracy setting changed at a time (disp_max, CG tolerance,
lubrication cut-off, squeeze-only lubrication), each compared with a tight reference run
(disp_max 2.5e-4, rtol 1e-10): cost per strain and the difference of the time-averaged eta_r
over the same strain window. Results as CSV + markdown with machine, command, ranks, date.
`variants`: solver (or any scene) settings compared on the `steps` scene, repetitions
interleaved (variant after variant, rank count after rank count) so that a drift of this VM's
speed hits every variant alike; reports the best of the repetitions and their spread
(max/min), the 2-rank speed-up of each variant and its time against the first variant.
`--corun` adds the machine's own ceiling: two 1-rank copies of the first variant pinned to
cores 0 and 1 at the same time; their slowdown against one copy alone is what sharing the
VM's cores (caches, memory bandwidth, host) costs before any communication.
`local`: the same variants over a short window (default strain 0.02) from the final (steady)
configuration of a finished run, with its final kn held fixed (so that no stiffness adaptation
differs between variants), short enough that trajectories have not separated chaotically: the
differences from the reference (time-averaged eta_r over the window, largest particle
displacement difference at its end) are the numerical errors themselves, not chaotic noise.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import subprocess
import sys


def run(jamflow, ranks, out, sets, petsc=(), prefix=(), wait=True):
    # Ranks bound one per core when they fit (Open MPI's own default, which --oversubscribe
    # would switch off); more ranks than cores only oversubscribed.
    placement = ["--bind-to", "core"] if ranks <= (os.cpu_count() or 1) else ["--oversubscribe"]
    cmd = list(prefix) + ([jamflow] if ranks == 1 else ["mpiexec", *placement, "-np", str(ranks), jamflow])
    cmd += ["run", os.path.join(ROOT, "scenes", "validation.toml"), "--out", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    if petsc:
        cmd += ["--"] + list(petsc)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_mpi_yield_when_idle="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    if not wait:
        return subprocess.Popen(cmd, env=env), " ".join(cmd)
    subprocess.run(cmd, check=True, env=env)
    return read_run(out) + (" ".join(cmd),)


def read_run(out):
    with open(os.path.join(out, "timings.json")) as f:
        t = json.load(f)
    with open(os.path.join(out, "rheology.csv")) as f:
        rows = list(csv.DictReader(f))
    return t, rows


def binary_version(out):
    """The version string a run reports in its summary.json (git describe at build time)."""
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f).get("version", "unknown")


def loop_seconds(timings):
    """Seconds of the step loop: timings.json total without output and start-up."""
    s = timings["seconds"]
    return s["total"] - s["output"] - s.get("startup", 0.0)


def mean_eta(rows, strain_from):
    """Time-averaged eta_r = stress * dt_total / d_strain over rows past strain_from."""
    sel = [r for r in rows if float(r["strain"]) >= strain_from - 1e-12]
    ds = float(sel[-1]["strain"]) - float(sel[0]["strain"])
    dt = float(sel[-1]["time"]) - float(sel[0]["time"])
    return float(sel[0]["stress"]) * dt / ds


def machine():
    load = os.getloadavg()
    return f"{platform.node()} ({os.cpu_count()} cores, {platform.machine()}, load {load[0]:.1f} at start)"


def write(out, name, header, table, commands, note):
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, name + ".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table)
    with open(os.path.join(out, name + ".md"), "w") as f:
        f.write(f"# {name}\n\nMachine: {machine()}. Date: {datetime.date.today()}.\n\n{note}\n\n")
        f.write("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n")
        for row in table:
            f.write("| " + " | ".join(str(c) for c in row) + " |\n")
        f.write("\nCommands:\n\n```\n" + "\n".join(commands) + "\n```\n")


def steps_sets(n, stress, strain):
    return [f"particles.count={n}", f"shear.stress={stress}", f"shear.strain={strain}", "output.data_interval=0.01",
            "output.checkpoint_interval=0"]


def steps(args):
    header = ["N", "stress", "ranks", "steps", "strain", "s_per_step", "s_per_strain", "steps_per_strain",
              "cg_per_step", "assembly_s", "solve_s", "pairs_s", "stress_s", "rebuild_s"]
    table, commands = [], []
    for n in args.n:
        for stress in args.stress:
            for ranks in args.ranks:
                out = os.path.join(args.work, f"steps{args.tag}_N{n}_s{stress}_np{ranks}")
                t, rows, cmd = run(args.jamflow, ranks, out, steps_sets(n, stress, args.strain) + args.set,
                                   args.petsc.split())
                commands.append(cmd)
                s = t["seconds"]
                strain = float(rows[-1]["strain"])
                loop = loop_seconds(t)
                table.append([n, stress, ranks, t["steps"], f"{strain:.3g}", f"{loop / t['steps']:.4f}",
                              f"{loop / strain:.1f}", f"{t['steps'] / strain:.0f}", f"{t['cg_iterations'] / t['steps']:.1f}",
                              f"{s['assembly']:.2f}", f"{s['solve']:.2f}", f"{s['pairs']:.2f}", f"{s['stress']:.2f}",
                              f"{s['rebuild']:.2f}"])
                print(table[-1], flush=True)
    write(args.out, "engine_steps" + args.tag, header, table, commands,
          f"phi = 0.56, F_A = 0, stress control, Heun, disp_max 1e-3, default CG rtol (1e-6), from the generated "
          f"configuration (seed 1), strain {args.strain}. Per-step times exclude output evaluations; the "
          f"first strain units after start-up are not steady state, so steps/strain is indicative. "
          f"Binary version {binary_version(out)}.")


def parse_variant(text):
    """NAME=k=v,k=v -> (NAME, ["k=v", ...]); NAME alone means the scene defaults."""
    name, _, sets = text.partition("=")
    return name, [kv for kv in sets.split(",") if kv]


def variants(args):
    chosen = [parse_variant(v) for v in args.variant] or [("defaults", [])]
    n, stress = args.n[0], args.stress[0]
    source = os.path.abspath(getattr(args, "from")) if getattr(args, "from") else None
    if source:  # a steady state: the final configuration of a finished run, its kn fixed
        base, kn = from_sets(source, stress, args.strain)
        with open(os.path.join(source, "summary.json")) as f:
            n = json.load(f)["scene"]["particles"]["count"]
        start = f"the final configuration of {source} (kn fixed at its final {kn:.4g})"
    else:
        base = steps_sets(n, stress, args.strain)
        start = "the generated configuration (seed 1)"
    base += args.set
    per_step = {}  # (variant, ranks) -> [ms per step of each repetition]
    info, commands = {}, []
    copies_per_rep = []  # [ms per step of the core-0 copy, of the core-1 copy] of each co-run

    def record(key, out, cmd):
        t, _ = read_run(out)
        per_step.setdefault(key, []).append(1e3 * loop_seconds(t) / t["steps"])
        info[key] = (t["steps"], t["cg_iterations"] / t["steps"])
        if cmd not in commands:
            commands.append(cmd)
        print(key, f"{per_step[key][-1]:.2f} ms/step", flush=True)

    for rep in range(args.repeats):
        for name, sets in chosen:
            for ranks in args.ranks:
                out = os.path.join(args.work, f"variant_{name}_np{ranks}")
                _, _, cmd = run(args.jamflow, ranks, out, base + sets)
                record((name, str(ranks)), out, cmd)
        if args.corun:  # two pinned 1-rank copies of the first variant at once
            name, sets = chosen[0]
            procs = []
            for core in (0, 1):
                out = os.path.join(args.work, f"corun_core{core}")
                p, cmd = run(args.jamflow, 1, out, base + sets, prefix=["taskset", "-c", str(core)], wait=False)
                procs.append((p, out, cmd))
            copies = []
            for p, out, cmd in procs:
                if p.wait() != 0:
                    raise SystemExit(f"co-run copy failed: {cmd}")
                t, _ = read_run(out)
                copies.append(1e3 * loop_seconds(t) / t["steps"])
                info[(name, "2 x 1 (co-run)")] = (t["steps"], t["cg_iterations"] / t["steps"])
                if cmd not in commands:
                    commands.append(cmd)
            per_step.setdefault((name, "2 x 1 (co-run)"), []).append(sum(copies) / len(copies))  # mean copy
            copies_per_rep.append(copies)
            print("co-run copies", [f"{c:.2f}" for c in copies], "ms/step", flush=True)
    header = ["variant", "N", "stress", "ranks", "steps", "cg_per_step", "best_ms_per_step", "spread",
              "best_s_per_strain", "speedup_vs_1_rank", "time_vs_first_variant"]
    table = []
    for (name, ranks), times in per_step.items():
        best = min(times)
        one = min(per_step[(name, "1")]) if (name, "1") in per_step else float("nan")
        first = min(per_step[(chosen[0][0], ranks)]) if (chosen[0][0], ranks) in per_step else float("nan")
        steps_, cg = info[(name, ranks)]
        table.append([name, n, stress, ranks, steps_, f"{cg:.1f}", f"{best:.2f}", f"{max(times) / best:.2f}",
                      f"{best * steps_ / args.strain / 1e3:.0f}", f"{one / best:.2f}", f"{best / first:.2f}"])
    variants_text = "; ".join(f"{name}: {', '.join(sets) or 'scene defaults'}" for name, sets in chosen)
    version = binary_version(os.path.join(args.work, f"variant_{chosen[0][0]}_np{args.ranks[0]}"))
    ceiling = ceiling_table(per_step, chosen[0][0], copies_per_rep) if copies_per_rep else ""
    write(args.out, "engine_variants" + args.tag, header, table, commands, ceiling +
          f"Binary version {version}. phi = 0.56, F_A = 0, N = {n}, sigma = {stress} sigma0, strain {args.strain} from "
          f"{start}; overrides for all: {args.set or 'none'}. Variants: {variants_text}. Best of {args.repeats} interleaved repetitions "
          f"(spread = max/min); ms per step of the step loop (no output, no start-up); best_s_per_strain = best ms per step x steps / strain. speedup_vs_1_rank: the "
          f"variant's 1-rank best over this row's best (for the co-run row: one copy alone over one of two "
          f"copies together, the mean of the two copies, i.e. below 1 when the copies slow each other down).")


def ceiling_table(per_step, name, copies_per_rep):
    """Markdown: per repetition, the first variant's 2-rank speed-up against what the two cores
    could give at that moment.

    A 2-rank run with balanced work goes at the pace of the slower core, so within one
    repetition its best possible time is (the slower co-run copy) / 2 and its ceiling is
    2 x (1-rank time) / (slower copy). This VM's cores differ in speed by up to 1.4x, and
    which one is slower changes within minutes; the mean of the copies (the co-run row of the
    main table) hides that, the slower copy does not."""
    one, two = per_step.get((name, "1"), []), per_step.get((name, "2"), [])
    lines = [f"Two-rank ceiling per repetition (variant {name}; times in ms per step; ceiling = 2 x 1-rank / "
             "slower co-run copy; a balanced 2-rank run cannot beat it; efficiency = speed-up / ceiling):", "",
             "| repetition | 1 rank | 2 ranks | speed-up | co-run core 0 | co-run core 1 | ceiling | efficiency |",
             "|---|---|---|---|---|---|---|---|"]
    for k, copies in enumerate(copies_per_rep):
        if k >= len(one) or k >= len(two):
            break
        speedup, ceil = one[k] / two[k], 2.0 * one[k] / max(copies)
        lines.append(f"| {k + 1} | {one[k]:.2f} | {two[k]:.2f} | {speedup:.2f} | {copies[0]:.2f} | {copies[1]:.2f} | "
                     f"{ceil:.2f} | {speedup / ceil:.2f} |")
    return "\n".join(lines) + "\n\n"


def read_positions(path):
    """Positions (gid order) and box of an LF_DEM-format configuration file, in jamflow's axes.

    LF_DEM's columns are x (flow), y (vorticity), z (gradient); jamflow's y is the gradient
    and z the vorticity (docs/conventions.md), so the last two columns swap."""
    with open(path) as f:
        lines = f.readlines()
    lx, ly_lf, lz_lf = (float(v) for v in lines[1].split()[4:7])
    box = [lx, lz_lf, ly_lf]
    shift = float(lines[1].split()[9])
    pos = []
    for line in lines[2:]:
        if line.strip():
            x, y_lf, z_lf = (float(v) for v in line.split()[:3])
            pos.append([x, z_lf, y_lf])
    return pos, box, shift


def max_displacement_difference(a, b):
    """Largest |x_a - x_b| over particles, through the Lees-Edwards periodic images (x flow, y gradient)."""
    pa, box, shift = read_positions(a)
    pb, _, _ = read_positions(b)
    worst = 0.0
    for p, q in zip(pa, pb):
        d = [p[k] - q[k] for k in range(3)]
        ny = round(d[1] / box[1])
        d[1] -= ny * box[1]
        d[0] -= ny * shift
        d[0] -= round(d[0] / box[0]) * box[0]
        d[2] -= round(d[2] / box[2]) * box[2]
        worst = max(worst, sum(x * x for x in d) ** 0.5)
    return worst


VARIANTS = [("reference (disp_max 2.5e-4, rtol 1e-10)", ["integrator.disp_max=2.5e-4", "solver.ksp_rtol=1e-10"]),
            ("disp_max 1e-3, rtol 1e-8", ["solver.ksp_rtol=1e-8"]),
            ("disp_max 2e-3", ["integrator.disp_max=2e-3"]),
            ("disp_max 4e-3", ["integrator.disp_max=4e-3"]),
            ("default (disp_max 1e-3, rtol 1e-6)", []),
            ("rtol 1e-4", ["solver.ksp_rtol=1e-4"]),
            ("lubrication cut-off 0.25", ["lubrication.max_gap=0.25"]),
            ("squeeze-only lubrication", ["lubrication.model=\"normal\""]),
            ("Euler, disp_max 1e-3", ["integrator.method=\"euler\""]),
            ("Euler, disp_max 5e-4", ["integrator.method=\"euler\"", "integrator.disp_max=5e-4"])]


def from_sets(source, stress, strain):
    """Scene overrides that start from a finished run's final (steady) configuration with its
    final kn held fixed, for `strain`: (sets, kn)."""
    with open(os.path.join(source, "summary.json")) as f:
        kn = json.load(f)["kn_final"]
    config = os.path.join(source, "final_configuration.dat")
    return [f"shear.stress={stress}", f"shear.strain={strain}", f"output.data_interval={strain / 4}",
            "output.checkpoint_interval=0", f"particles.configuration=\"{config}\"", "contact.stiffness=\"fixed\"",
            f"contact.kn={kn!r}"], kn


def local(args):
    source = os.path.abspath(getattr(args, "from"))
    base, kn = from_sets(source, args.stress[0], args.strain)
    base += args.set
    header = ["N", "variant", "steps_per_strain", "s_per_strain", "cg_per_step", "eta_r", "eta_r_rel_diff", "max_dx"]
    table, commands, ref, ref_out = [], [], None, None
    n = None
    chosen = [parse_variant(v) for v in args.variant] or VARIANTS  # the first one is the reference
    for k, (name, sets) in enumerate(chosen):
        out = os.path.join(args.work, f"local_{os.path.basename(source)}_{k}")
        t, rows, cmd = run(args.jamflow, 1, out, base + sets)
        commands.append(cmd)
        n = n or len(read_positions(os.path.join(out, "final_configuration.dat"))[0])
        strain = float(rows[-1]["strain"])
        eta = mean_eta(rows, 0.0)
        if ref is None:
            ref, ref_out = eta, out
        dx = max_displacement_difference(os.path.join(out, "final_configuration.dat"),
                                         os.path.join(ref_out, "final_configuration.dat"))
        loop = loop_seconds(t)
        table.append([n, name, f"{t['steps'] / strain:.0f}", f"{loop / strain:.1f}", f"{t['cg_iterations'] / t['steps']:.1f}",
                      f"{eta:.6g}", f"{abs(eta - ref) / ref:.2e}", f"{dx:.2e}"])
        print(table[-1], flush=True)
    write(args.out, f"speed_vs_local_error_N{n}{args.tag}", header, table, commands,
          f"N = {n}, phi = 0.56, sigma = {args.stress[0]} sigma0, 1 rank, overrides {args.set or 'none'}; strain "
          f"{args.strain} from the final configuration of {source} (steady), kn fixed at its final {kn:.4g}. eta_r is time-averaged over the window (sigma Delta t / Delta strain); "
          f"max_dx is the largest difference of a particle's position from the reference run at the end of the "
          f"window, in a. Over so short a window the trajectories have not separated chaotically, so both columns "
          f"measure the numerical error of each setting.")


def error(args):
    base = [f"particles.count={args.n[0]}", f"shear.stress={args.stress[0]}", f"shear.strain={args.strain}",
            "output.data_interval=0.01", "output.checkpoint_interval=0"]
    variants = VARIANTS
    header = ["variant", "steps_per_strain", "s_per_strain", "cg_per_step", "eta_r", "eta_r_rel_diff"]
    table, commands, ref = [], [], None
    for k, (name, sets) in enumerate(variants):
        out = os.path.join(args.work, f"error_{k}")
        t, rows, cmd = run(args.jamflow, 1, out, base + sets)
        commands.append(cmd)
        strain = float(rows[-1]["strain"])
        eta = mean_eta(rows, 0.5 * strain)
        ref = eta if ref is None else ref
        loop = loop_seconds(t)
        table.append([name, f"{t['steps'] / strain:.0f}", f"{loop / strain:.1f}", f"{t['cg_iterations'] / t['steps']:.1f}",
                      f"{eta:.5g}", f"{abs(eta - ref) / ref:.2e}"])
        print(table[-1], flush=True)
    write(args.out, "speed_vs_error", header, table, commands,
          f"N = {args.n[0]}, phi = 0.56, sigma = {args.stress[0]} sigma0, F_A = 0, 1 rank; strain {args.strain} from "
          f"the same generated configuration; eta_r is time-averaged over the second half of the strain window, "
          f"the difference is relative to the reference row. Trajectories of different settings separate "
          f"chaotically, so differences far below the run-to-run scatter of steady-state averages are not "
          f"resolved by this short window.")


def compare(args):
    """Pairs of finished runs, A against B: the largest position difference of their final
    configurations (max_dx, a), the relative difference of the rate in their first rheology row
    (the same start configuration, so a measure of the solver's error alone), and each run's
    mean dt (time / steps)."""
    header = ["A", "B", "max_dx", "rate_row0_rel_diff", "mean_dt_A", "mean_dt_B"]
    table = []
    for pair in args.pair:
        a, b = pair.split(":")
        ta, ra = read_run(a)
        tb, rb = read_run(b)
        dx = max_displacement_difference(os.path.join(a, "final_configuration.dat"),
                                         os.path.join(b, "final_configuration.dat"))
        r0a, r0b = float(ra[0]["rate"]), float(rb[0]["rate"])
        dt = [float(r[-1]["time"]) / t["steps"] for r, t in ((ra, ta), (rb, tb))]
        table.append([a, b, f"{dx:.2e}", f"{abs(r0a - r0b) / abs(r0b):.2e}", f"{dt[0]:.3e}", f"{dt[1]:.3e}"])
        print(table[-1], flush=True)
    command = "python3 bench/engine_bench.py compare " + " ".join(f"--pair {p}" for p in args.pair)
    write(args.out, "compare" + args.tag, header, table, [command], args.note or "Pairs of finished runs (A against B).")


def self_test():
    """The comparison reads LF_DEM's (x, vorticity, gradient) columns as jamflow's (x, z, y): a
    particle that crossed the gradient boundary, shifted by the Lees-Edwards offset, differs
    from its uncrossed twin only by the small real displacement."""
    import tempfile
    L, shift = 10.0, 3.0
    header = f"# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.1 {L} {L} {L} 0.1 0 {shift}\n"
    # LF_DEM columns: x, y (vorticity), z (gradient), radius.
    a = header + "5.0 4.0 9.99 1\n1.0 1.0 1.0 1\n"
    b = header + f"{5.0 - shift + 0.001} 4.0 0.0 1\n1.0 1.0 1.0 1\n"  # crossed the top in z_LF
    with tempfile.TemporaryDirectory() as tmp:
        fa, fb = os.path.join(tmp, "a.dat"), os.path.join(tmp, "b.dat")
        with open(fa, "w") as f:
            f.write(a)
        with open(fb, "w") as f:
            f.write(b)
        pos, box, s = read_positions(fa)
        assert pos[0] == [5.0, 9.99, 4.0] and box == [L, L, L] and s == shift, (pos, box, s)
        d = max_displacement_difference(fa, fb)
    assert abs(d - (0.001 ** 2 + 0.01 ** 2) ** 0.5) < 1e-9, d
    print("engine_bench self-test passed")


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        self_test()
        sys.exit(0)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=["steps", "error", "local", "variants", "compare"])
    p.add_argument("--pair", action="append", default=[], help="`compare`: RUN_A:RUN_B (finished run folders)")
    p.add_argument("--note", default="", help="`compare`: the text above the table")
    p.add_argument("--petsc", default="", help="`steps`: PETSc options for every run, e.g. '-pc_type pbjacobi'")
    p.add_argument("--tag", default="", help="`steps`: suffix of the result files (engine_steps<TAG>)")
    p.add_argument("--from", help="`local`, `variants`: a finished run whose final configuration (steady state) "
                                  "starts the window, with its final kn fixed")
    p.add_argument("--set", action="append", default=[], help="`steps`, `local`: extra scene override k=v")
    p.add_argument("--variant", action="append", default=[],
                   help="`variants`, `local`: NAME=k=v,k=v (scene overrides); in `local` the first is the reference")
    p.add_argument("--repeats", type=int, default=3, help="`variants`: interleaved repetitions")
    p.add_argument("--corun", action="store_true", help="`variants`: also time two pinned 1-rank copies at once")
    p.add_argument("--jamflow", default="", help="the jamflow executable (every command but `compare`)")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--work", default="/tmp/jamflow_bench")
    p.add_argument("--n", type=int, nargs="+", default=[500])
    p.add_argument("--stress", type=float, nargs="+", default=[1.0])
    p.add_argument("--ranks", type=int, nargs="+", default=[1])
    p.add_argument("--strain", type=float, default=0.1)
    a = p.parse_args()
    if not a.jamflow and a.what != "compare":
        p.error("--jamflow is required")
    {"steps": steps, "error": error, "local": local, "variants": variants, "compare": compare}[a.what](a)
