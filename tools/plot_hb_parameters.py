#!/usr/bin/python3
"""Herschel-Bulkley parameters sigma_hat_y and K vs phi at one F_A (PRL Fig. S5), with error bars and
the fitted phi law (divergence form c (phi_y^m - phi)^-p, or piecewise-linear) from fit.json.

Input: fit.json from `jamflow fit`. Output: a PNG with two panels.
Example: plot_hb_parameters.py --fit fit/fit.json --FA 0.3 --out figS5.png
"""
import argparse

import numpy as np

import jamflow_plotlib as jp


def law_curve(law, phi):
    if law["form"] == "divergence":
        div = law["phi_div"]["value"]
        phi = phi[phi < div]
        return phi, law["c"]["value"] * (div - phi) ** (-law["p"]["value"])
    return np.array(law["phi"]), np.array(law["values"])


def fits_at(fit, fa):
    """(Herschel-Bulkley fits at F_A sorted by phi, phi laws at F_A) of a fit.json."""
    hb = sorted((h for h in fit.get("herschel_bulkley", []) if abs(h["F_A"] - fa) < 1e-9), key=lambda h: h["phi"])
    laws = [d for d in fit.get("phi_dependence", []) if abs(d["F_A"] - fa) < 1e-9]
    return hb, laws


def draw(axes, hb, laws):
    """sigma_hat_y (axes[0]) and K (axes[1]) of the fits `hb` vs phi, with the first phi law of `laws`."""
    phi = np.array([h["phi"] for h in hb])
    for ax, key, label in zip(axes, ("sigma_y", "K"), (r"$\hat\sigma_y$", r"$K$")):
        ax.errorbar(phi, [h[key]["value"] for h in hb], yerr=[h[key]["stderr"] or 0 for h in hb],
                    fmt="o", ms=5, capsize=3, label="HB fits")
        if laws:
            grid = np.linspace(phi.min() - 0.02, phi.max() + 0.05, 400)
            x, y = law_curve(laws[0][key], grid)
            ax.plot(x, y, "-", lw=1, label=laws[0][key]["form"])
        ax.set_yscale("log")
        ax.set_xlabel(r"$\phi$")
        ax.set_ylabel(label)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fit", required=True, help="fit.json")
    parser.add_argument("--FA", type=float, required=True, help="attraction F_A")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    hb, laws = fits_at(jp.read_json(args.fit), args.FA)
    if not hb:
        jp.fail(f"fit.json has no Herschel-Bulkley fits at F_A = {args.FA}")
    fig, axes = jp.new_figure(ncols=2)
    draw(axes, hb, laws)
    for ax, key in zip(axes, ("sigma_y", "K")):
        ax.set_title(f"HB {key} vs $\\phi$, $F_A$={args.FA:g}, n={hb[0]['n']:g}", fontsize=10)
        ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
