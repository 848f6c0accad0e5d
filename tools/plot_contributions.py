#!/usr/bin/python3
"""Total eta_r and its hydrodynamic, contact and conservative (repulsion + attraction) contributions
vs sigma_hat at one (phi, F_A) (PRL Fig. 3, Fig. S4); dashed vertical line: fitted yield stress.

Input: the flow-curve table (columns phi, F_A, stress, eta_r, eta_hydro, eta_contact, eta_repulsion,
eta_attraction, state; every further eta_<name> column, a stress contribution of another interaction
kind, is drawn under its name) and optionally fit.json (for sigma_y). Output: a PNG.
Example: plot_contributions.py --table table.csv --fit fit/fit.json --phi 0.56 --FA 0.3 --out fig3a.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", required=True, help="flow-curve table CSV")
    parser.add_argument("--fit", help="fit.json from jamflow fit (yield-stress line)")
    parser.add_argument("--phi", type=float, required=True, help="volume fraction")
    parser.add_argument("--FA", type=float, required=True, help="attraction F_A")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    need = ("phi", "F_A", "stress", "eta_r", "eta_hydro", "eta_contact", "eta_repulsion", "eta_attraction", "state")
    table = jp.read_csv(args.table, required=need)
    rows = jp.select(table, (table["state"] == "flowing") & jp.near(table["phi"], args.phi)
                     & jp.near(table["F_A"], args.FA))
    if len(rows["phi"]) == 0:
        jp.fail(f"no flowing rows at phi = {args.phi}, F_A = {args.FA}")
    order = np.argsort(rows["stress"])
    s = jp.scaled_stress(rows["stress"], rows["F_A"])[order]
    fig, ax = jp.new_figure()
    series = [("total", rows["eta_r"]), ("hydrodynamic", rows["eta_hydro"]), ("contact", rows["eta_contact"]),
              ("conservative (R+A)", rows["eta_repulsion"] + rows["eta_attraction"])]
    standard = {"eta_r", "eta_r_err", "eta_hydro", "eta_contact", "eta_repulsion", "eta_attraction"}
    series += [(column[4:], rows[column]) for column in table if column.startswith("eta_") and column not in standard]
    for (label, values), marker in zip(series, "osd^vph*"):
        v = values[order]
        keep = v > 0
        ax.plot(s[keep], v[keep], marker + "-", ms=4, lw=0.8, label=label)
    if args.fit:
        for hb in jp.read_json(args.fit).get("herschel_bulkley", []):
            if abs(hb["phi"] - args.phi) < 1e-9 and abs(hb["F_A"] - args.FA) < 1e-9:
                ax.axvline(hb["sigma_y"]["value"], ls="--", color="k", lw=1, label=r"$\hat\sigma_y$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\hat\sigma$")
    ax.set_ylabel(r"$\eta_r$ and contributions")
    ax.set_title(f"Viscosity contributions, $\\phi$={args.phi:g}, $F_A$={args.FA:g}", fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
