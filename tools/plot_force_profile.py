#!/usr/bin/python3
"""Conservative force vs surface separation (PRL Fig. S1): repulsion F_R, attraction F_A and their sum.

Input: one or more CSV files with columns h, F_R, F_A, F_total (forces in F0, h in a; as written by the
jamflow interactions code), one file per attraction strength; the label F_A = F_A(0)/F_R(0) is read at the
smallest h. Sign convention as in the file (the plot shows |F_A| dotted).
Output: a PNG.
Example: plot_force_profile.py --csv fp_FA0.3.csv fp_FA0.91.csv --out figS1.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp


def draw(ax, paths):
    """Total force, |F_A(h)| and F_R(h) of each force-profile CSV; returns the F_A labels."""
    labels = []
    for path, colour in zip(paths, ["k", "tab:red", "tab:green", "tab:purple"]):
        d = jp.read_csv(path, required=("h", "F_R", "F_A", "F_total"))
        order = np.argsort(d["h"])
        h = d["h"][order]
        # The paper's F_A is the ratio F_A(0)/F_R(0) (both carry the pair's a_red in the file).
        fa0 = abs(d["F_A"][order][0]) / abs(d["F_R"][order][0])
        labels.append(f"{fa0:.2g}")
        ax.plot(h, d["F_total"][order], "-", color=colour, lw=1.5, label=f"total, $F_A$={fa0:.2g}")
        ax.plot(h, np.abs(d["F_A"][order]), ":", color=colour, lw=1.2, label=f"$|F_A(h)|$, $F_A$={fa0:.2g}")
        ax.plot(h, d["F_R"][order], "-.", color=colour, lw=1.0, label="$F_R(h)$" if colour == "k" else None)
    ax.axhline(0.0, color="tab:blue", lw=0.8)
    ax.set_xlabel(r"surface separation $h/a$")
    ax.set_ylabel(r"$F/F_0$")
    return labels


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", nargs="+", required=True, help="force-profile CSV files (h,F_R,F_A,F_total)")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    fig, ax = jp.new_figure()
    labels = draw(ax, args.csv)
    ax.set_title("Conservative force profile, $F_A$ = " + ", ".join(labels), fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
