#!/usr/bin/python3
"""Relative viscosity vs shear rate gamma_dot/gamma_dot0 (PRL Fig. S2); slope -1 means a yield stress.

Input: the flow-curve table (columns phi, F_A, shear_rate, eta_r, eta_r_err, state); flowing rows only.
Output: a PNG.
Example: plot_viscosity_rate.py --table table.csv --phi 0.56 --out figS2a.png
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
    table = jp.read_csv(args.table, required=("phi", "F_A", "shear_rate", "eta_r", "state"))
    mask = (table["state"] == "flowing") & (table["shear_rate"] > 0)
    if args.phi is not None:
        mask &= jp.near(table["phi"], args.phi)
    data = jp.select(table, mask)
    if len(data["phi"]) == 0:
        jp.fail("no flowing rows with a positive shear rate match the selection")
    fig, ax = jp.new_figure()
    for phi, fa in jp.groups(data):
        rows = jp.select(data, jp.near(data["phi"], phi) & jp.near(data["F_A"], fa))
        order = np.argsort(rows["shear_rate"])
        ax.plot(rows["shear_rate"][order], rows["eta_r"][order], "o--", ms=4, lw=0.8,
                label=f"$\\phi$={phi:g}, $F_A$={fa:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\dot\gamma/\dot\gamma_0$")
    ax.set_ylabel(r"$\eta_r$")
    ax.set_title("Viscosity vs shear rate" + (f", $\\phi$={args.phi:g}" if args.phi is not None else ""),
                 fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
