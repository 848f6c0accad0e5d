#!/usr/bin/python3
"""Second normal stress difference -N2/sigma0 vs shear rate gamma_dot/gamma_dot0 (PRL Fig. S7).

Input: the flow-curve table (columns phi, F_A, shear_rate, N2, N2_err, state); flowing rows only.
Output: a PNG (log axes; rows with -N2 <= 0 are left out of the log plot).
Example: plot_n2_rate.py --table table.csv --phi 0.56 --out figS7.png
"""
import jamflow_plotlib as jp


def positive_n2(table):
    """Rows with -N2 > 0 (the only ones a log plot can show)."""
    return -table["N2"] > 0


def draw(ax, data):
    """-N2/sigma0 vs shear rate for each (phi, F_A) curve of `data` (flowing rows, -N2 > 0)."""
    for phi, fa, rows in jp.by_rate(data):
        ax.errorbar(rows["shear_rate"], -rows["N2"], yerr=rows.get("N2_err"), fmt="o--", ms=4, lw=0.8,
                    label=f"$\\phi$={phi:g}, $F_A$={fa:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\dot\gamma/\dot\gamma_0$")
    ax.set_ylabel(r"$-N_2/\sigma_0$")


def main():
    args = jp.rate_plot_args(__doc__)
    data = jp.flowing_rows(args, ("N2",), keep=positive_n2, what="flowing rows with -N2 > 0")
    fig, ax = jp.new_figure()
    draw(ax, data)
    ax.set_title("Second normal stress difference" + (f", $\\phi$={args.phi:g}" if args.phi is not None else ""),
                 fontsize=10)
    ax.legend(fontsize=7)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
