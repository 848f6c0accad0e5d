#!/usr/bin/python3
"""Total eta_r and its hydrodynamic, contact and conservative (repulsion + attraction) contributions
vs sigma_hat at one (phi, F_A) (PRL Fig. 3, Fig. S4); dashed vertical line: fitted yield stress.

Input: the flow-curve table (columns phi, F_A, stress, eta_r, eta_hydro, eta_contact, eta_repulsion,
eta_attraction, state) and optionally fit.json (for sigma_y). Output: a PNG.
Example: plot_contributions.py --table table.csv --fit fit/fit.json --phi 0.56 --FA 0.3 --out fig3a.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp

NEED = ("phi", "F_A", "stress", "eta_r", "eta_hydro", "eta_contact", "eta_repulsion", "eta_attraction", "state")


def curve(table, phi, fa):
    """The flowing rows at (phi, F_A), sorted by stress."""
    rows = jp.select(table, (table["state"] == "flowing") & jp.near(table["phi"], phi) & jp.near(table["F_A"], fa))
    return jp.select(rows, np.argsort(rows["stress"]))


def fitted_yield_stress(fit, phi, fa):
    """sigma_hat_y of the Herschel-Bulkley fit at (phi, F_A) in a fit.json, or None."""
    for hb in fit.get("herschel_bulkley", []):
        if abs(hb["phi"] - phi) < 1e-9 and abs(hb["F_A"] - fa) < 1e-9:
            return hb["sigma_y"]["value"]
    return None


def draw(ax, rows, sigma_y=None):
    """Total eta_r and its contributions vs sigma_hat for one curve (`rows` sorted by stress); a dashed
    vertical line at sigma_y if given."""
    s = jp.scaled_stress(rows["stress"], rows["F_A"])
    series = [("total", rows["eta_r"]), ("hydrodynamic", rows["eta_hydro"]), ("contact", rows["eta_contact"]),
              ("conservative (R+A)", rows["eta_repulsion"] + rows["eta_attraction"])]
    # Contributions of any further registered kind (docs/interactions.md): "eta_<name>" columns.
    standard = {"eta_hydro", "eta_contact", "eta_repulsion", "eta_attraction"}
    series += [(column[4:], rows[column]) for column in rows
               if column.startswith("eta_") and column != "eta_r" and not column.startswith("eta_r_")
               and column not in standard]
    for (label, values), marker in zip(series, "osd^vph*"):
        keep = values > 0
        ax.plot(s[keep], values[keep], marker + "-", ms=4, lw=0.8, label=label)
    if sigma_y is not None:
        ax.axvline(sigma_y, ls="--", color="k", lw=1, label=r"$\hat\sigma_y$ (HB fit)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\hat\sigma$")
    ax.set_ylabel(r"$\eta_r$ and contributions")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", required=True, help="flow-curve table CSV")
    parser.add_argument("--fit", help="fit.json from jamflow fit (yield-stress line)")
    parser.add_argument("--phi", type=float, required=True, help="volume fraction")
    parser.add_argument("--FA", type=float, required=True, help="attraction F_A")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    rows = curve(jp.read_csv(args.table, required=NEED), args.phi, args.FA)
    if len(rows["phi"]) == 0:
        jp.fail(f"no flowing rows at phi = {args.phi}, F_A = {args.FA}")
    fig, ax = jp.new_figure()
    draw(ax, rows, fitted_yield_stress(jp.read_json(args.fit), args.phi, args.FA) if args.fit else None)
    ax.set_title(f"Viscosity contributions, $\\phi$={args.phi:g}, $F_A$={args.FA:g}", fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
