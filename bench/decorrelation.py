#!/usr/bin/python3
"""Decorrelation strain of steady shear flow, from finished runs (issue 14, item 3).

  python3 bench/decorrelation.py RUN_DIR [RUN_DIR ...] [--csv OUT.csv] [--quantity Q]
  python3 bench/decorrelation.py --self-test

For every flowing run (summary.json state "flowing"), the rows of rheology.csv after the
statistics transient (summary.json statistics.strain_from) form a series x_k at strain
spacing d_gamma. The default quantity, time_per_strain, is each row interval's
d_time/d_strain: eta_r = sigma <time per strain> in stress control, so its relative error is
eta_r's, the series the engine's own correlated error uses (src/simulation/statistics.cpp,
docs/flow-states.md "Correlated errors"); any rheology.csv column can be given instead. Its integrated autocorrelation time, in rows,

    tau_int = 1/2 + sum_{k=1}^{M} rho(k),    rho(k) = C(k)/C(0),

is summed up to Sokal's self-consistent window M >= 5 tau_int (Sokal, "Monte Carlo methods in
statistical mechanics", 1997, section 3). The decorrelation strain is gamma_c = 2 tau_int
d_gamma: the strain between effectively independent samples, so that the error of the mean
over a strain Gamma is about std(x) sqrt(gamma_c / Gamma). Printed per run: gamma_c, the
number of effectively independent samples n_eff = Gamma/gamma_c, the error of the mean from
tau_int against the 8-block error summary.json reports, and the strain that a relative error
`--target` (default 0.05) needs, (std/mean / target)^2 gamma_c.
"""
import argparse
import csv
import glob
import json
import math
import os
import sys

import numpy as np


def integrated_autocorrelation(x, c=5.0):
    """(tau_int in samples, window M) by Sokal's automatic window; tau_int >= 1/2."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    d = x - x.mean()
    var = d.dot(d) / n
    if n < 4 or var == 0.0:
        return 0.5, 0
    # C(k) for all k by FFT (zero-padded, so no wrap-around), normalised by n - k.
    f = np.fft.rfft(d, 2 * n)
    acov = np.fft.irfft(f * np.conj(f))[:n] / (n - np.arange(n))
    rho = acov / acov[0]
    tau = 0.5
    for m in range(1, n):
        tau += rho[m]
        if m >= c * tau:
            return max(tau, 0.5), m
    return max(tau, 0.5), n - 1


def analyse_run(run_dir, quantity, target):
    with open(os.path.join(run_dir, "summary.json")) as fh:
        summary = json.load(fh)
    if summary.get("state") != "flowing":
        return None
    start = summary["statistics"]["strain_from"]
    with open(os.path.join(run_dir, "rheology.csv")) as fh:
        rows = [r for r in csv.DictReader(fh) if float(r["strain"]) >= start - 1e-12]
    if len(rows) < 16:
        return None
    strain = np.array([float(r["strain"]) for r in rows])
    if quantity == "time_per_strain":
        time = np.array([float(r["time"]) for r in rows])
        keep = np.diff(strain) != 0
        x = (np.diff(time) / np.abs(np.diff(strain)))[keep]
        strain = strain[1:][keep]
    else:
        x = np.array([float(r[quantity]) for r in rows])
    spacing = float(np.median(np.abs(np.diff(strain))))
    key = "eta_r" if quantity == "time_per_strain" else quantity
    tau, window = integrated_autocorrelation(x)
    gamma_c = 2.0 * tau * spacing
    span = strain[-1] - strain[0]
    mean, std = x.mean(), x.std()
    err_tau = std * math.sqrt(2.0 * tau / max(1.0, len(x) - 2.0 * tau))
    scene = summary["scene"]
    return {
        "run": os.path.basename(os.path.normpath(run_dir)),
        "phi": scene["particles"]["volume_fraction"],
        "F_A": scene["attraction"]["contact_force"],
        "stress": summary["stress"],
        "rows": len(x),
        "strain_span": f"{span:.3f}",
        "row_spacing": f"{spacing:.4g}",
        "tau_int_rows": f"{tau:.2f}",
        "window_rows": window,
        "gamma_c": f"{gamma_c:.4f}",
        "n_eff": f"{span / gamma_c:.1f}",
        "mean": f"{mean:.4g}",
        "rel_std": f"{std / mean:.3f}",
        "rel_err_tau": f"{err_tau / mean:.4f}",
        "rel_err_blocks": f"{summary[key]['stderr'] / summary[key]['mean']:.4f}" if key in summary else "",
        "strain_for_target": f"{(std / mean / target) ** 2 * gamma_c:.3f}",
    }


def self_test():
    rng = np.random.default_rng(7)
    # AR(1) with coefficient a has tau_int = (1 + a) / (2 (1 - a)) exactly.
    for a in (0.0, 0.5, 0.9):
        n = 200000
        e = rng.standard_normal(n)
        x = np.empty(n)
        x[0] = e[0]
        for k in range(1, n):
            x[k] = a * x[k - 1] + e[k]
        tau, _ = integrated_autocorrelation(x)
        exact = (1 + a) / (2 * (1 - a))
        if abs(tau - exact) > 0.05 * exact + 0.02:
            print(f"self-test FAILED: a = {a}: tau {tau:.3f}, exact {exact:.3f}")
            return 1
        print(f"a = {a}: tau_int {tau:.3f} (exact {exact:.3f})")
    print("self-test passed")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="*", help="run folders (globs allowed)")
    p.add_argument("--quantity", default="time_per_strain")
    p.add_argument("--target", type=float, default=0.05)
    p.add_argument("--csv")
    p.add_argument("--self-test", action="store_true")
    args = p.parse_args()
    if args.self_test:
        return self_test()
    dirs = sorted({d for pattern in args.runs for d in glob.glob(pattern)
                   if os.path.isfile(os.path.join(d, "summary.json"))})
    results = [r for r in (analyse_run(d, args.quantity, args.target) for d in dirs) if r]
    if not results:
        print("decorrelation: no flowing run with enough rows", file=sys.stderr)
        return 2
    out = open(args.csv, "w", newline="") if args.csv else sys.stdout
    w = csv.DictWriter(out, fieldnames=list(results[0].keys()))
    w.writeheader()
    w.writerows(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
