"""The paper's figures drawn from the reproduction table (docs/reproduction.md, section "Figures and verdicts").

Each figure is one function returning a Figure record: its file, what of the paper it reproduces, the data
it shows, and what is still pending (campaign parts, or the model fit's one-line refusal). The drawing
itself is done by the plot tools (tools/plot_*.py `draw` functions); this module selects the rows, lays out
the panels and writes the titles. Figures numbered as the paper's LaTeX source numbers them (S1-S9; see
captions.md for the mapping to issue 15's numbers).
"""
import os
from dataclasses import dataclass

import numpy as np

import jamflow_plotlib as jp
import plot_contributions
import plot_flow_curves
import plot_force_profile
import plot_hb_parameters
import plot_n2_rate
import plot_state_diagram
import plot_viscosity_rate
import reproduction_table as rt

DPI = 100


@dataclass
class Figure:
    file: str  # PNG name, or "" when not drawn
    paper: str  # what it reproduces
    data: str
    pending: str = ""
    note: str = ""


class Context:
    """Everything the figures read: the table (columns and curves), the campaign, the model fit."""

    def __init__(self, table_path, out, campaign, jamflow, fit_dir, fit_message, diagram_dir, diagram_message,
                 boundaries=rt.BOUNDARIES):
        self.table_path, self.out, self.campaign, self.jamflow = table_path, out, campaign, jamflow
        self.table = rt.larger_error(jp.read_csv(table_path, required=plot_flow_curves.REQUIRED))
        if "N" not in self.table:
            self.table["N"] = np.full(len(self.table["phi"]), float(rt.DEFAULT_N))
        self.curves = rt.curves(rt.read_rows(table_path))
        self.fit_dir, self.fit_message = fit_dir, fit_message
        self.diagram_dir, self.diagram_message = diagram_dir, diagram_message
        self.fit = jp.read_json(os.path.join(fit_dir, "fit.json")) if fit_dir else None
        self.boundaries = rt.read_boundaries(boundaries)

    def rows(self, phi=None, fa=None, n=None, flowing=True):
        mask = np.ones(len(self.table["phi"]), dtype=bool)
        if flowing:
            mask &= self.table["state"] == "flowing"
        if phi is not None:
            mask &= jp.near(self.table["phi"], phi)
        if fa is not None:
            mask &= jp.near(self.table["F_A"], fa)
        if n is not None:
            mask &= self.table["N"] == n
        return jp.select(self.table, mask)

    def pending(self, *selections):
        return self.campaign.pending(self.curves, list(selections))

    def predictions(self):
        if not self.fit_dir:
            return None
        return jp.read_csv(os.path.join(self.fit_dir, "predictions.csv"),
                           required=("phi", "F_A", "sigma_hat", "stress", "eta_r"))

    def model_note(self):
        return "" if self.fit_dir else f"model lines: {self.fit_message}"


def parts_only(pending):
    """'r1, r5' from a Campaign.pending text (for titles; captions.md has the detail)."""
    return ", ".join(chunk.split(":")[0] for chunk in pending.split("; ")) if pending else ""


def title(ax, text, pending="", model=""):
    marks = []
    if pending:
        marks.append(f"pending: parts {parts_only(pending)}")
    if model:
        marks.append("model pending")
    ax.set_title(text + ("\n" + "; ".join(marks) if marks else ""), fontsize=9)


def empty(ax, what):
    ax.text(0.5, 0.5, f"no {what} yet", ha="center", va="center", transform=ax.transAxes, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def legend(ax):
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6)


def solids(ax, ctx, phi, x="stress", fa=None):
    """Stresses of the unyielded and shear-jammed points at phi as markers on the bottom edge."""
    rows = ctx.rows(phi=phi, fa=fa, flowing=False)
    for state, marker, colour in (("unyielded", "v", "tab:blue"), ("shear_jammed", "^", "tab:green")):
        mask = rows["state"] == state
        if mask.any():
            xs = rows["stress"][mask] if x == "stress" else jp.scaled_stress(rows["stress"][mask], rows["F_A"][mask])
            ax.scatter(xs, np.full(mask.sum(), 0.03), marker=marker, c=colour, s=18, alpha=0.7,
                       transform=ax.get_xaxis_transform(), label=f"{state} (stress only)")


def dst_guides(ax, ctx, phi):
    """Dotted eta ~ sigma lines through the DST segments (reproduction_table.segment_kind) at phi."""
    for curve in ctx.curves.values():
        if not (rt.close(curve.phi, phi) and curve.n == rt.DEFAULT_N):
            continue
        for seg in curve.segments():
            if seg.kind == "dst":
                x = np.array([seg.lo.stress / 1.5, seg.hi.stress * 1.5])
                ax.plot(x, seg.lo.eta * x / seg.lo.stress, ":", color="k", lw=0.8)


def clip_to_data(ax, data):
    """Keeps the viscosity axis on the data (a model line diverges at the yield stress)."""
    eta = data["eta_r"][np.isfinite(data["eta_r"]) & (data["eta_r"] > 0)] if len(data["phi"]) else []
    if len(eta):
        ax.set_ylim(eta.min() / 3, eta.max() * 3)


def save(fig, ctx, name):
    jp.save(fig, os.path.join(ctx.out, name), dpi=DPI)
    return name


def flow_curve_panels(ctx, name, x, text, errorbars, model):
    fig, axes = jp.new_figure(ncols=2, width=4.6, height=4.0)
    for ax, phi, tag in zip(axes, (0.56, 0.60), "ab"):
        data = ctx.rows(phi=phi)
        p = ctx.pending(dict(phi=phi))
        if len(data["phi"]):
            plot_flow_curves.draw(ax, data, ctx.predictions() if model else None, x, errorbars=errorbars)
            if x == "stress":
                dst_guides(ax, ctx, phi)
        else:
            empty(ax, f"flowing point at phi {phi:g} in the table")
        solids(ax, ctx, phi, x)
        clip_to_data(ax, data)
        title(ax, f"({tag}) phi = {phi:g}", p, ctx.model_note() if model else "")
        legend(ax)
    fig.suptitle(text, fontsize=10)
    return save(fig, ctx, name), ctx.pending(dict(phi=0.56), dict(phi=0.60))


def fig1(ctx):
    name, pending = flow_curve_panels(ctx, "fig1_eta_vs_stress.png", "stress",
                                      "PRL Fig. 1: eta_r vs sigma/sigma0 (open: N = 2000; dotted: eta ~ sigma "
                                      "on DST segments)", False, False)
    return Figure(name, "Fig. 1 (a) phi 0.56, (b) phi 0.60: eta_r vs sigma/sigma0 for every F_A; open symbols "
                  "N = 2000; dotted lines eta_r ~ sigma through the segments the C1 rule calls DST",
                  "flowing rows (unyielded / shear-jammed stresses as triangles on the axis)", pending)


def fig2(ctx):
    name, pending = flow_curve_panels(ctx, "fig2_eta_vs_sigma_hat.png", "sigma_hat",
                                      "PRL Fig. 2: eta_r vs sigma_hat = sigma/sigma0^RA, lines: model (Eq. 4)",
                                      False, True)
    return Figure(name, "Fig. 2 (a) phi 0.56, (b) phi 0.60: eta_r vs sigma_hat with the model's lines (Eq. 4)",
                  "flowing rows; lines from predictions.csv of `jamflow fit` on the table", pending,
                  ctx.model_note())


def contribution_panels(ctx, name, attractions, text, paper, note=""):
    fig, axes = jp.new_figure(ncols=2, width=4.6, height=4.0)
    for ax, fa, tag in zip(axes, attractions, "ab"):
        rows = plot_contributions.curve(ctx.table, 0.56, fa)
        p = ctx.pending(dict(phi=0.56, fa=fa, n=500))
        curve = rt.find(ctx.curves, 0.56, fa)
        if len(rows["phi"]):
            sigma_y = plot_contributions.fitted_yield_stress(ctx.fit, 0.56, fa) if ctx.fit else None
            plot_contributions.draw(ax, rows, sigma_y)
            bracket = rt.yield_bracket(curve) if curve else None
            if bracket:
                ax.axvspan(bracket[0] / (1 + fa), bracket[1] / (1 + fa), color="0.85", zorder=0,
                           label="yield stress bracket (table)")
        else:
            empty(ax, f"flowing point at phi 0.56, F_A {fa:g} in the table")
        title(ax, f"({tag}) phi = 0.56, F_A = {fa:g}", p)
        legend(ax)
    fig.suptitle(text, fontsize=10)
    return Figure(save(fig, ctx, name), paper, "flowing rows: eta_r, eta_hydro, eta_contact, eta_repulsion + "
                  "eta_attraction; grey band: (largest unyielded, smallest flowing) stress; dashed: HB sigma_hat_y "
                  "of the fit", ctx.pending(*[dict(phi=0.56, fa=fa, n=500) for fa in attractions]), note)


def fig3(ctx):
    return contribution_panels(ctx, "fig3_contributions_FA0.3_0.91.png", (0.3, 0.91),
                               "PRL Fig. 3: viscosity contributions vs sigma_hat",
                               "Fig. 3 (a) F_A 0.3, (b) F_A 0.91 at phi 0.56: eta_r and its contributions")


def figS5(ctx):
    return contribution_panels(ctx, "figS5_contributions_FA0.6_0.75.png", (0.6, 0.75),
                               "PRL Fig. S5: viscosity contributions vs sigma_hat",
                               "Fig. S5 (a) F_A 0.6, (b) F_A 0.76 in the paper (0.75 in our campaign) at phi 0.56",
                               "the paper's panel (b) is F_A 0.76; the campaign ran 0.75")


def fig4(ctx):
    fig, ax = jp.new_figure(width=6.0, height=4.5)
    pending = ctx.pending(dict(fa=0.3, n=500), dict(fa=0.0, n=500))
    model = ""
    if ctx.diagram_dir:
        plot_state_diagram.draw(ax, ctx.diagram_dir)
        points = os.path.join(ctx.diagram_dir, "points.csv")
        if os.path.isfile(points):
            plot_state_diagram.draw_points(ax, jp.read_csv(points, required=("phi", "sigma_hat", "class")),
                                           plot_state_diagram.SOLIDS)
    else:
        model = f"model: {ctx.diagram_message}"
        table_state_points(ax, ctx.rows(fa=0.3, n=500, flowing=False))
    boundary_intervals(ax, ctx, 0.3)
    title(ax, "PRL Fig. 4: flow-state diagram, F_A = 0.3", pending, model)
    legend(ax)
    return Figure(save(fig, ctx, "fig4_state_diagram_FA0.3.png"),
                  "Fig. 4: flow-state diagram in the (phi, sigma_hat) plane at F_A 0.3 (regions and lines from "
                  "`jamflow diagram` on the table's fit, symbols: the table's points classified by it; bars: the "
                  "yield and shear-jamming stresses as intervals, grey from the flow curves' neighbouring points, "
                  "red located by `jamflow boundary`)",
                  "F_A 0.3 rows; without a model, the table's points by state; "
                  f"{len(ctx.boundaries)} boundary file interval(s) from docs/reproduction/boundary_*.json",
                  pending, model)


def boundary_intervals(ax, ctx, fa):
    """The boundaries at F_A = fa as vertical bars in sigma_hat at their phi: the brackets that the flow curves
    give (reproduction_table.yield_bracket, jam_bracket; grey) and those `jamflow boundary` located (red),
    offset a little in phi so that both stay visible."""
    drawn = set()
    for curve in ctx.curves.values():
        if not (rt.close(curve.fa, fa) and curve.n == rt.DEFAULT_N):
            continue
        for kind, bracket in (("yield", rt.yield_bracket(curve)), ("jam", rt.jam_bracket(curve))):
            if bracket:
                label = "" if "curve" in drawn else "boundary from the flow curve (neighbouring points)"
                interval_bar(ax, curve.phi - 0.002, bracket, fa, "0.45", label)
                drawn.add("curve")
    for b in ctx.boundaries:
        if rt.close(b.fa, fa) and None not in b.interval:
            label = "" if "search" in drawn else "jamflow boundary (bisection)"
            interval_bar(ax, b.phi + 0.002, b.interval, fa, "tab:red", label)
            drawn.add("search")
    lo, hi = ax.get_xlim()
    if hi - lo < 0.2:  # the paper's phi range (0.45-0.635 at F_A 0.3), not one column of points
        ax.set_xlim(min(lo, 0.44), max(hi, 0.65))


def interval_bar(ax, phi, interval, fa, colour, label):
    lo, hi = (jp.scaled_stress(s, fa) for s in interval)
    ax.plot([phi, phi], [lo, hi], "-", color=colour, lw=3, alpha=0.8, solid_capstyle="butt", label=label or None)


def table_state_points(ax, rows):
    for state, marker, colour in (("flowing", "o", "k"), ("unyielded", "s", "tab:blue"),
                                  ("shear_jammed", "s", "tab:green"), ("mixed", "*", "tab:orange")):
        mask = rows["state"] == state
        if mask.any():
            ax.scatter(rows["phi"][mask], jp.scaled_stress(rows["stress"][mask], rows["F_A"][mask]), marker=marker,
                       facecolors="none" if state == "flowing" else colour, edgecolors=colour, s=25, label=state)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\hat\sigma = \sigma/\sigma_0^{RA}$")


def figS1(ctx):
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for fa in (0.3, 0.91):
            path = os.path.join(tmp, f"force_profile_FA{fa:g}.csv")
            rc, message = rt.run_jamflow(ctx.jamflow, ["force-profile", "--attraction", f"{fa:g}", "--out", path])
            if rc != 0:
                return Figure("", "Fig. S1: conservative force profile", "`jamflow force-profile`",
                              note=f"not drawn: {message}")
            paths.append(path)
        fig, ax = jp.new_figure()
        plot_force_profile.draw(ax, paths)
        ax.set_title("PRL Fig. S1: conservative force vs separation, F_A 0.3 and 0.91", fontsize=9)
        legend(ax)
        name = save(fig, ctx, "figS1_force_profile.png")
    return Figure(name, "Fig. S1: F_R(h), the magnitude of F_A(h) and their sum for F_A 0.3 and 0.91",
                  "`jamflow force-profile --attraction 0.3` and `0.91` (the engine's force kernels, not the table)")


def figS2(ctx):
    fig, axes = jp.new_figure(ncols=2, width=4.6, height=4.0)
    for ax, phi, tag in zip(axes, (0.56, 0.60), "ab"):
        data = ctx.rows(phi=phi, n=500)
        data = jp.select(data, data["shear_rate"] > 0)
        p = ctx.pending(dict(phi=phi, n=500))
        if len(data["phi"]):
            plot_viscosity_rate.draw(ax, data)
            x = np.array([data["shear_rate"].min(), data["shear_rate"].max()])
            ax.plot(x, data["eta_r"].max() * x[0] / x, ":", color="0.4", lw=0.8, label="slope -1 (yield stress)")
        else:
            empty(ax, f"flowing point at phi {phi:g} in the table")
        title(ax, f"({tag}) phi = {phi:g}", p)
        legend(ax)
    fig.suptitle("PRL Fig. S2: eta_r vs shear rate (N = 500)", fontsize=10)
    return Figure(save(fig, ctx, "figS2_eta_vs_rate.png"), "Fig. S2 (a) phi 0.56, (b) phi 0.60: eta_r vs "
                  "gamma_dot/gamma_dot0 (slope -1 = yield stress)", "flowing rows, N = 500",
                  ctx.pending(dict(phi=0.56, n=500), dict(phi=0.60, n=500)))


def figS3(ctx):
    fig, ax = jp.new_figure(width=5.5, height=4.2)
    data = ctx.rows(phi=0.56)
    pending = ctx.pending(dict(phi=0.56))
    if len(data["phi"]):
        plot_flow_curves.draw(ax, data, None, "sigma_hat", errorbars=True)
    else:
        empty(ax, "flowing point at phi 0.56 in the table")
    title(ax, "PRL Fig. S3: eta_r with error bars, phi 0.56 (filled N 500, open N 2000)\n"
              "error bars: standard errors (the larger of block and correlated)", pending)
    legend(ax)
    return Figure(save(fig, ctx, "figS3_errorbars_N500_N2000.png"),
                  "Fig. S3: flow curves at phi 0.56 with error bars, N = 500 (filled) and 2000 (open)",
                  "flowing rows; the error bars are standard errors of the mean (the larger of the table's "
                  "eta_r_err and eta_r_err_correlated), not the paper's standard deviation of the data, which the "
                  "table does not hold", pending)


def figS6(ctx):
    fig, axes = jp.new_figure(ncols=2, width=4.6, height=4.0)
    pending = ctx.pending(dict(fa=0.3, n=500), dict(fa=0.0, n=500))
    hb, laws = plot_hb_parameters.fits_at(ctx.fit, 0.3) if ctx.fit else ([], [])
    if hb:
        plot_hb_parameters.draw(axes, hb, laws)
    brackets = [(c.phi, rt.yield_bracket(c)) for c in sorted(ctx.curves.values(), key=lambda c: c.phi)
                if rt.close(c.fa, 0.3) and c.n == rt.DEFAULT_N and rt.yield_bracket(c)]
    for phi, (lo, hi) in brackets:
        axes[0].plot([phi, phi], [jp.scaled_stress(lo, 0.3), jp.scaled_stress(hi, 0.3)], "-", color="tab:blue", lw=4,
                     alpha=0.4,
                     label="yield bracket (table)" if phi == brackets[0][0] else None)
    axes[0].set_yscale("log")
    axes[0].set_xlabel(r"$\phi$")
    axes[0].set_ylabel(r"$\hat\sigma_y$")
    if not hb:
        empty(axes[1], "Herschel-Bulkley fit (K): the table cannot be fitted")
        if not brackets:
            empty(axes[0], "yield stress in the table")
    model = "" if hb else (ctx.model_note() or "no HB fit at F_A 0.3")
    title(axes[0], "(a) sigma_hat_y, F_A 0.3", pending, model)
    title(axes[1], "(b) K, F_A 0.3", pending, model)
    legend(axes[0])
    legend(axes[1])
    fig.suptitle("PRL Fig. S6: Herschel-Bulkley parameters vs phi", fontsize=10)
    return Figure(save(fig, ctx, "figS6_hb_parameters_FA0.3.png"), "Fig. S6: (a) sigma_hat_y and (b) K vs phi at "
                  "F_A 0.3", "HB fits of `jamflow fit` on the table (n = 0.5); bars: the table's yield-stress "
                  "brackets in sigma_hat", pending, model)


def figS8(ctx):
    fig, ax = jp.new_figure()
    data = ctx.rows(phi=0.56, n=500)
    data = jp.select(data, (data["shear_rate"] > 0) & plot_n2_rate.positive_n2(data))
    pending = ctx.pending(dict(phi=0.56, n=500))
    if len(data["phi"]):
        plot_n2_rate.draw(ax, data)
    else:
        empty(ax, "flowing point with -N2 > 0 at phi 0.56 in the table")
    title(ax, "PRL Fig. S8: -N2/sigma0 vs shear rate, phi 0.56", pending)
    legend(ax)
    return Figure(save(fig, ctx, "figS8_N2_vs_rate.png"), "Fig. S8: -N2/sigma0 vs gamma_dot/gamma_dot0 at phi 0.56",
                  "flowing rows with -N2 > 0 (N2 and N2_err columns), N = 500", pending)


def figS9(ctx):
    fig, ax = jp.new_figure(width=5.5, height=4.2)
    data = ctx.rows(fa=0.3, n=500)
    pending = ctx.pending(dict(fa=0.3, n=500))
    if len(data["phi"]):
        plot_flow_curves.draw(ax, data, ctx.predictions(), "sigma_hat", errorbars=False)
        clip_to_data(ax, data)
    else:
        empty(ax, "flowing point at F_A 0.3 in the table")
    title(ax, "PRL Fig. S9: flow curves at F_A 0.3 vs sigma_hat, lines: model", pending, ctx.model_note())
    legend(ax)
    return Figure(save(fig, ctx, "figS9_FA0.3_flow_curves.png"),
                  "Fig. S9: eta_r vs sigma_hat at F_A 0.3 for every phi, with the model's lines",
                  "flowing rows at F_A 0.3, N = 500; lines from predictions.csv", pending, ctx.model_note())


NOT_DRAWN = [
    Figure("", "Fig. S4: force-network snapshots at phi 0.56, F_A 0.3 and 0.91",
           "needs HDF5 snapshots (tools/plot_force_network.py); the campaign runs with output.snapshot_interval = 0",
           note="not drawn: not in the table"),
    Figure("", "Fig. S7: non-cohesive Brownian suspension (data of Mari et al. 2015)",
           "the paper's data are another group's Brownian simulations; jamflow has no Brownian force",
           note="not drawn: no data of ours"),
]

ALL = [fig1, fig2, fig3, fig4, figS1, figS2, figS3, figS5, figS6, figS8, figS9]


def captions(figures, table_path, fit_note):
    lines = ["# Figures of the paper from our runs", "",
             f"Generated by `tools/reproduction.py figures` from `{table_path}` (do not edit by hand; rerun it).",
             f"Model fit: {fit_note}", "",
             "Numbers as in the paper's LaTeX source: S1 force profile, S2 eta vs rate, "
             "S3 error bars N 500/2000, S4 force network, S5 contributions F_A 0.6/0.76, S6 HB parameters, "
             "S7 Brownian, S8 N2, S9 F_A 0.3 flow curves. Issue 15 and docs/model.md number the supplement without "
             "the error-bar figure from S4 on: their S4, S5, S7, S8 are S5, S6, S8, S9 here (their S3 is the "
             "N = 2000 error-bar figure, S3 here; docs/model.md calls the force network S3).", "",
             "| file | reproduces | data | pending | note |", "|---|---|---|---|---|"]
    for f in figures:
        lines.append(f"| {f.file and '`' + f.file + '`' or '-'} | {f.paper} | {f.data} | {f.pending or '-'} | "
                     f"{f.note or '-'} |")
    return "\n".join(lines) + "\n"
