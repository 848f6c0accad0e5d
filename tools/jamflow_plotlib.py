"""Shared helpers of the jamflow plot tools (tools/plot_*.py): CSV reading and figure output.

Matplotlib runs with the Agg backend, so the tools need no display. Call them with
/usr/bin/python3 (Debian's, which has numpy, matplotlib and h5py).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend must be chosen first)
import numpy as np  # noqa: E402

STRING_COLUMNS = {"state", "run_dir", "source", "class", "end_reason", "version", "wall_basis"}


def fail(message):
    """One-line error and exit status 1."""
    print(f"{os.path.basename(sys.argv[0])}: {message}", file=sys.stderr)
    sys.exit(1)


def read_csv(path, required=()):
    """Reads a CSV with a header into a dict of numpy arrays (strings for STRING_COLUMNS)."""
    if not os.path.isfile(path):
        fail(f"cannot open '{path}'")
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        rows = list(reader)
        columns = {}
        names = reader.fieldnames or []  # a header-only table has its columns, empty
    for name in names:
        values = [row[name] for row in rows]
        if name in STRING_COLUMNS:
            columns[name] = np.array(values, dtype=object)
        else:
            columns[name] = np.array([float(v) if v not in ("", "nan") else math.nan for v in values])
    for name in required:
        if name not in columns:
            fail(f"'{path}': required column '{name}' missing")
    return columns


def read_json(path):
    if not os.path.isfile(path):
        fail(f"cannot open '{path}'")
    with open(path) as handle:
        return json.load(handle)


def select(columns, mask):
    return {name: values[mask] for name, values in columns.items()}


def near(values, target, tol=1e-9):
    return np.abs(values - target) < tol


def scaled_stress(stress, attraction):
    """sigma_hat = (sigma/sigma0)/(1 + F_A)   (PRL: sigma0^RA = (F_A + F_R(0))/(6 pi a^2))."""
    return stress / (1.0 + attraction)


def groups(columns, keys=("phi", "F_A")):
    """Distinct value tuples of the key columns, sorted."""
    tuples = sorted({tuple(float(columns[k][i]) for k in keys) for i in range(len(columns[keys[0]]))})
    return tuples


def rate_plot_args(description):
    """--table/--phi/--out, the arguments of the per-rate plots of a flow-curve table."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", required=True, help="flow-curve table CSV")
    parser.add_argument("--phi", type=float, help="only this volume fraction")
    parser.add_argument("--out", required=True, help="output PNG")
    return parser.parse_args()


def flowing_rows(args, required, keep=None, what="flowing rows with a positive shear rate"):
    """Flowing rows with a positive rate (and `keep(table)`), at args.phi if given; fails if none."""
    table = read_csv(args.table, required=("phi", "F_A", "shear_rate", "state") + tuple(required))
    mask = (table["state"] == "flowing") & (table["shear_rate"] > 0)
    if keep is not None:
        mask &= keep(table)
    if args.phi is not None:
        mask &= near(table["phi"], args.phi)
    data = select(table, mask)
    if len(data["phi"]) == 0:
        fail(f"no {what} match the selection")
    return data


def by_rate(data):
    """(phi, F_A, rows) for each (phi, F_A) group, for plots against the shear rate. The rows are in the order
    of the flow curve, by stress when the table has it (across DST the rate falls as the stress rises, so an
    order by rate would zigzag), else by shear rate."""
    for phi, fa in groups(data):
        rows = select(data, near(data["phi"], phi) & near(data["F_A"], fa))
        yield phi, fa, select(rows, np.argsort(rows["stress"] if "stress" in rows else rows["shear_rate"]))


def save(fig, path, dpi=120):
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    print(f"wrote {path}")


def new_figure(ncols=1, width=5.0, height=4.0):
    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height))
    return fig, axes
