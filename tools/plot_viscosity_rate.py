#!/usr/bin/python3
"""Relative viscosity vs shear rate gamma_dot/gamma_dot0 (PRL Fig. S2); slope -1 means a yield stress.

Input: the flow-curve table (columns phi, F_A, shear_rate, eta_r, eta_r_err, state); flowing rows only.
Output: a PNG.
Example: plot_viscosity_rate.py --table table.csv --phi 0.56 --out figS2a.png
"""
import jamflow_plotlib as jp


def draw(ax, data):
    """eta_r vs shear rate for each (phi, F_A) curve of `data` (flowing rows, positive rate)."""
    for phi, fa, rows in jp.by_rate(data):
        ax.plot(rows["shear_rate"], rows["eta_r"], "o--", ms=4, lw=0.8, label=f"$\\phi$={phi:g}, $F_A$={fa:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\dot\gamma/\dot\gamma_0$")
    ax.set_ylabel(r"$\eta_r$")


def main():
    args = jp.rate_plot_args(__doc__)
    data = jp.flowing_rows(args, ("eta_r",))
    fig, ax = jp.new_figure()
    draw(ax, data)
    ax.set_title("Viscosity vs shear rate" + (f", $\\phi$={args.phi:g}" if args.phi is not None else ""),
                 fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
