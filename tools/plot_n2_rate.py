#!/usr/bin/python3
"""Second normal stress difference -N2/sigma0 vs shear rate gamma_dot/gamma_dot0 (PRL Fig. S7).

Input: the flow-curve table (columns phi, F_A, shear_rate, N2, N2_err, state); flowing rows only.
Output: a PNG (log axes; rows with -N2 <= 0 are left out of the log plot).
Example: plot_n2_rate.py --table table.csv --phi 0.56 --out figS7.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", required=True, help="flow-curve table CSV")
    parser.add_argument("--phi", type=float, help="only this volume fraction")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    table = jp.read_csv(args.table, required=("phi", "F_A", "shear_rate", "N2", "state"))
    mask = (table["state"] == "flowing") & (table["shear_rate"] > 0) & (-table["N2"] > 0)
    if args.phi is not None:
        mask &= jp.near(table["phi"], args.phi)
    data = jp.select(table, mask)
    if len(data["phi"]) == 0:
        jp.fail("no flowing rows with -N2 > 0 match the selection")
    fig, ax = jp.new_figure()
    for phi, fa in jp.groups(data):
        rows = jp.select(data, jp.near(data["phi"], phi) & jp.near(data["F_A"], fa))
        order = np.argsort(rows["shear_rate"])
        err = rows["N2_err"][order] if "N2_err" in rows else None
        ax.errorbar(rows["shear_rate"][order], -rows["N2"][order], yerr=err, fmt="o--", ms=4, lw=0.8,
                    label=f"$\\phi$={phi:g}, $F_A$={fa:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\dot\gamma/\dot\gamma_0$")
    ax.set_ylabel(r"$-N_2/\sigma_0$")
    ax.set_title("Second normal stress difference" + (f", $\\phi$={args.phi:g}" if args.phi is not None else ""),
                 fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
