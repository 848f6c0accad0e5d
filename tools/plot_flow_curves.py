#!/usr/bin/python3
"""Flow curves eta_r vs sigma/sigma0 (PRL Fig. 1) or vs sigma_hat (PRL Fig. 2, Fig. S8), with model lines.

Input: the flow-curve table (`jamflow collect` output; columns phi, F_A, stress, eta_r, eta_r_err,
state) and optionally predictions.csv from `jamflow fit`. Only flowing rows are drawn.
Output: a PNG.
Example: plot_flow_curves.py --table table.csv --predictions fit/predictions.csv --phi 0.56 --x sigma_hat --out fig2a.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp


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

    table = jp.read_csv(args.table, required=("phi", "F_A", "stress", "eta_r", "eta_r_err", "state"))
    mask = table["state"] == "flowing"
    if args.phi is not None:
        mask &= jp.near(table["phi"], args.phi)
    if args.FA is not None:
        mask &= jp.near(table["F_A"], args.FA)
    data = jp.select(table, mask)
    if len(data["phi"]) == 0:
        jp.fail("no flowing rows match the selection")
    pred = jp.read_csv(args.predictions, required=("phi", "F_A", "sigma_hat", "stress", "eta_r")) \
        if args.predictions else None

    fig, ax = jp.new_figure()
    colours = jp.plt.cm.viridis(np.linspace(0, 0.9, max(1, len(jp.groups(data)))))
    for colour, (phi, fa) in zip(colours, jp.groups(data)):
        rows = jp.select(data, jp.near(data["phi"], phi) & jp.near(data["F_A"], fa))
        x = rows["stress"] if args.x == "stress" else jp.scaled_stress(rows["stress"], rows["F_A"])
        ax.errorbar(x, rows["eta_r"], yerr=rows["eta_r_err"], fmt="o", ms=4, color=colour,
                    label=f"$\\phi$={phi:g}, $F_A$={fa:g}")
        if pred is not None:
            line = jp.select(pred, jp.near(pred["phi"], phi) & jp.near(pred["F_A"], fa))
            if len(line["phi"]):
                ax.plot(line[args.x], line["eta_r"], "-", color=colour, lw=1.2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\sigma/\sigma_0$" if args.x == "stress" else r"$\hat\sigma=\sigma/\sigma_0^{RA}$")
    ax.set_ylabel(r"$\eta_r$")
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
