#!/usr/bin/python3
"""Plot the decomposition prediction (CSV of jamflow_predict_decomposition).

Left: load imbalance (max/mean owned particles) vs rank count P, one line per N.
Right: ghost/owned ratio vs P, one line per N, with the ideal cubic 3-D decomposition
((l+2h)^3 - l^3)/l^3, l = L/P^(1/3), as dashed reference lines of the same colour.

Usage: /usr/bin/python3 bench/plot_decomposition.py CSV PNG
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


def read_rows(path):
    by_n = defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            by_n[int(row["N"])].append(row)
    if not by_n:
        raise SystemExit(f"plot_decomposition: {path} holds no rows")
    for rows in by_n.values():
        rows.sort(key=lambda r: int(r["P"]))
    return by_n


def column(rows, key, kind=float):
    return [kind(r[key]) for r in rows]


def main(argv):
    if len(argv) != 3:
        raise SystemExit(__doc__)
    by_n = read_rows(argv[1])
    fig, (ax_imb, ax_ghost) = plt.subplots(1, 2, figsize=(11, 4.3))
    for k, (n, rows) in enumerate(sorted(by_n.items())):
        colour = f"C{k}"
        p = column(rows, "P", int)
        cols = int(rows[0]["columns"])
        label = f"N = {n} ({cols} columns)"
        ax_imb.plot(p, column(rows, "imbalance"), "o-", color=colour, label=label)
        # P = 1 has no halo (ratio 0): left out of the log axis.
        multi = [r for r in rows if int(r["P"]) > 1]
        p_multi = column(multi, "P", int)
        ax_ghost.plot(p_multi, column(multi, "ghost_ratio"), "o-", color=colour, label=label)
        ax_ghost.plot(p_multi, column(multi, "cubic_ratio"), "--", color=colour, alpha=0.7)
        for ax in (ax_imb, ax_ghost):
            if cols <= max(p):
                ax.axvline(cols, color=colour, lw=0.8, ls=":")
    ax_ghost.plot([], [], "k--", label="ideal cubic 3-D (same N)")
    ax_ghost.plot([], [], "k:", label="P = number of columns")
    ax_ghost.axhline(1.0, color="grey", lw=0.8)
    for ax in (ax_imb, ax_ghost):
        ax.set_xscale("log", base=2)
        ax.set_xlabel("ranks P")
        ax.grid(True, which="both", alpha=0.3)
    ax_imb.set_yscale("log")
    ax_imb.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax_imb.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax_imb.set_yticks([1, 1.1, 1.25, 1.5, 2, 3, 5, 8])
    ax_imb.axhline(1.1, color="grey", lw=0.8)
    ax_imb.set_ylabel("load imbalance  max/mean owned")
    ax_ghost.set_yscale("log")
    ax_ghost.set_ylabel("ghosts / owned")
    phi, h = rows[0]["phi"], rows[0]["halo_width"]
    ax_imb.set_title(f"column decomposition, phi = {phi}, h = {h} (grey: 1.10)")
    ax_ghost.set_title("halo cost (ghost/owned = 1: grey line)")
    ax_imb.legend(fontsize=8)
    ax_ghost.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)


if __name__ == "__main__":
    main(sys.argv)
