#!/usr/bin/python3
"""Flow curves eta_r vs sigma/sigma0 (PRL Fig. 1) or vs sigma_hat (PRL Fig. 2, Fig. S8), with model lines.

Input: the flow-curve table (`jamflow collect` output; columns phi, F_A, stress, eta_r, eta_r_err,
state) and optionally predictions.csv from `jamflow fit`. Only flowing rows are drawn; rows with an
N column above 500 (the N = 2000 runs) are drawn as open symbols.
Output: a PNG.
Example: plot_flow_curves.py --table table.csv --predictions fit/predictions.csv --phi 0.56 --x sigma_hat --out fig2a.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp

REQUIRED = ("phi", "F_A", "stress", "eta_r", "eta_r_err", "state")


def flowing(table, phi=None, fa=None):
    """The flowing rows of a table, at phi and F_A if given."""
    mask = table["state"] == "flowing"
    if phi is not None:
        mask &= jp.near(table["phi"], phi)
    if fa is not None:
        mask &= jp.near(table["F_A"], fa)
    return jp.select(table, mask)


def abscissa(rows, x):
    return rows["stress"] if x == "stress" else jp.scaled_stress(rows["stress"], rows["F_A"])


def draw(ax, data, pred=None, x="stress", errorbars=True):
    """Draws each (phi, F_A) curve of `data` (flowing rows) with its model line from `pred`; returns
    {(phi, F_A): colour}. Rows with N > 500 get open symbols."""
    keys = jp.groups(data)
    colours = jp.plt.cm.viridis(np.linspace(0, 0.9, max(1, len(keys))))
    big = data["N"] > 500 if "N" in data else np.zeros(len(data["phi"]), dtype=bool)
    used = {}
    for colour, (phi, fa) in zip(colours, keys):
        used[(phi, fa)] = colour
        curve = jp.near(data["phi"], phi) & jp.near(data["F_A"], fa)
        for mask, open_symbol in ((curve & ~big, False), (curve & big, True)):
            if not mask.any():
                continue
            rows = jp.select(data, mask)
            order = np.argsort(rows["stress"])
            label = f"$\\phi$={phi:g}, $F_A$={fa:g}" + (f", N={int(rows['N'][0])}" if open_symbol else "")
            ax.errorbar(abscissa(rows, x)[order], rows["eta_r"][order],
                        yerr=rows["eta_r_err"][order] if errorbars else None, fmt="o", ms=4 if not open_symbol else 6,
                        color=colour, mfc="none" if open_symbol else colour, capsize=2 if errorbars else 0,
                        label=label, ls="--" if not open_symbol else "none", lw=0.6)
        if pred is not None:
            line = jp.select(pred, jp.near(pred["phi"], phi) & jp.near(pred["F_A"], fa))
            if len(line["phi"]):
                ax.plot(line[x], line["eta_r"], "-", color=colour, lw=1.2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\sigma/\sigma_0$" if x == "stress" else r"$\hat\sigma=\sigma/\sigma_0^{RA}$")
    ax.set_ylabel(r"$\eta_r$")
    return used


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--table", required=True, help="flow-curve table CSV")
    parser.add_argument("--predictions", help="predictions.csv from jamflow fit (model lines)")
    parser.add_argument("--out", required=True, help="output PNG")
    parser.add_argument("--x", choices=["stress", "sigma_hat"], default="stress",
                        help="abscissa: sigma/sigma0 (Fig. 1) or sigma_hat = (sigma/sigma0)/(1+F_A) (Fig. 2)")
    parser.add_argument("--phi", type=float, help="only this volume fraction")
    parser.add_argument("--FA", type=float, help="only this attraction F_A (e.g. Fig. S8: --FA 0.3)")
    args = parser.parse_args()

    data = flowing(jp.read_csv(args.table, required=REQUIRED), args.phi, args.FA)
    if len(data["phi"]) == 0:
        jp.fail("no flowing rows match the selection")
    pred = jp.read_csv(args.predictions, required=("phi", "F_A", "sigma_hat", "stress", "eta_r")) \
        if args.predictions else None

    fig, ax = jp.new_figure()
    draw(ax, data, pred, args.x)
    scene = []
    if args.phi is not None:
        scene.append(f"$\\phi$={args.phi:g}")
    if args.FA is not None:
        scene.append(f"$F_A$={args.FA:g}")
    ax.set_title("Flow curves" + (", " + ", ".join(scene) if scene else "") + (", lines: model" if pred else ""),
                 fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
