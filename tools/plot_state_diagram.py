#!/usr/bin/python3
"""Flow-state diagram in the (phi, sigma_hat) plane at one F_A (PRL Fig. 4).

Input: the folder written by `jamflow diagram` (diagram.json, yield_line.csv, jamming_line.csv,
shear_jamming_line.csv, dst_line.csv and, if present, points.csv with classified simulated points).
Regions: unyielded (blue, below the yield line), shear jammed (green, phi > phi_m(sigma_hat)),
inaccessible (grey, phi > phi_flow_max), flowing (white); red dashed: DST line (d rate/d sigma = 0).
Output: a PNG.
Example: plot_state_diagram.py --diagram out/diagram --out fig4.png
"""
import argparse
import os

import numpy as np

import jamflow_plotlib as jp

MARKERS = {  # PRL Fig. 4 symbols
    "shear_thinning": ("+", "tab:blue", "shear thinning"),
    "newtonian": (".", "tab:blue", "Newtonian"),
    "thickened": ("o", "tab:blue", "thickened"),
    "cst": ("x", "tab:red", "CST"),
    "dst_flowing": ("v", "tab:red", "DST (flowing-flowing)"),
    "dst_jammed": ("D", "tab:green", "DST (flowing-jammed)"),
}
SOLIDS = {  # simulated non-flowing points (not drawn in the PRL's Fig. 4)
    "unyielded": ("s", "tab:blue", "unyielded (simulated)"),
    "shear_jammed": ("s", "tab:green", "shear jammed (simulated)"),
}


def draw(ax, diagram_dir, markers=MARKERS):
    """The model's regions and lines from a `jamflow diagram` folder, and its classified points.csv if
    present; returns diagram.json."""
    path = lambda name: os.path.join(diagram_dir, name)  # noqa: E731
    info = jp.read_json(path("diagram.json"))
    yield_line = jp.read_csv(path("yield_line.csv"), required=("phi", "sigma_hat_y"))
    jam = jp.read_csv(path("jamming_line.csv"), required=("sigma_hat", "phi_m"))
    dst = jp.read_csv(path("dst_line.csv"), required=("phi", "sigma_hat_low", "sigma_hat_high"))

    s_lo, s_hi = jam["sigma_hat"].min(), jam["sigma_hat"].max()
    phi_lo = min(yield_line["phi"].min() if len(yield_line["phi"]) else 0.5, 0.5)
    phi_hi = info["phi_J_0"] + 0.01
    if len(jam["phi_m"]):
        ax.fill_betweenx(jam["sigma_hat"], jam["phi_m"], phi_hi, color="tab:green", alpha=0.3, lw=0)
        ax.plot(jam["phi_m"], jam["sigma_hat"], "-", color="tab:green", lw=2, label=r"jamming line $\phi_m(\hat\sigma)$")
    if len(yield_line["phi"]):
        ax.fill_between(yield_line["phi"], s_lo, yield_line["sigma_hat_y"], color="tab:blue", alpha=0.3, lw=0)
        ax.plot(yield_line["phi"], yield_line["sigma_hat_y"], "-", color="tab:blue", lw=2, label="yield line")
    if info.get("phi_flow_max"):
        ax.axvspan(info["phi_flow_max"], phi_hi, color="0.6", alpha=0.5, lw=0)
    if len(dst["phi"]):
        phi_d = np.concatenate([dst["phi"], dst["phi"][::-1]])
        s_d = np.concatenate([dst["sigma_hat_low"], dst["sigma_hat_high"][::-1]])
        keep = np.isfinite(s_d)
        ax.plot(phi_d[keep], s_d[keep], "--", color="tab:red", lw=1.5, label=r"DST line $d\dot\gamma/d\sigma=0$")
    for key, name in (("phi_J_mu", r"$\phi_J^\mu$"), ("phi_y_m", r"$\phi_y^m$"), ("phi_J_0", r"$\phi_J^0$")):
        if info.get(key):
            ax.axvline(info[key], ls="-.", color="k", lw=0.8)
            ax.text(info[key], 0.97, name, fontsize=8, ha="right", va="top", transform=ax.get_xaxis_transform())
    if info.get("phi_C"):
        ax.axvline(info["phi_C"], ls=":", color="tab:red", lw=0.8)
    if os.path.isfile(path("points.csv")):
        draw_points(ax, jp.read_csv(path("points.csv"), required=("phi", "sigma_hat", "class")), markers)
    ax.set_yscale("log")
    ax.set_xlim(phi_lo, phi_hi)
    ax.set_ylim(s_lo, s_hi)
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\hat\sigma = \sigma/\sigma_0^{RA}$")
    return info


def draw_points(ax, points, markers=MARKERS):
    """Classified points (columns phi, sigma_hat, class) with the PRL Fig. 4 symbols."""
    for cls, (marker, colour, label) in markers.items():
        mask = points["class"] == cls
        if mask.any():
            ax.scatter(points["phi"][mask], points["sigma_hat"][mask], marker=marker, c=colour, s=25,
                       label=label, zorder=5)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--diagram", required=True, help="folder written by jamflow diagram")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    fig, ax = jp.new_figure(width=6.0, height=4.5)
    info = draw(ax, args.diagram)
    ax.set_title(f"Flow-state diagram, $F_A$={info['F_A']:g}", fontsize=10)
    ax.legend(fontsize=6, loc="lower left")
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
