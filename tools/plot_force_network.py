#!/usr/bin/python3
"""Force network of one snapshot in projections (PRL Fig. S3): contact (red), repulsion (green),
attraction (blue); line width proportional to the pair force normalised by its mean.

Input: an HDF5 snapshot with /particles/position (N x 3), /particles/radius (N), /pairs/gid (M x 2),
/pairs/contact_force (M x 3 or M), /pairs/kind (M; 0 contact, 1 repulsion, 2 attraction). Pair ids are rows
of /particles unless a /particles/gid dataset maps them. Pairs whose partners are farther apart than half the box (periodic images) are not drawn.
Output: a PNG with the xy (flow-gradient), xz and yz projections.
Example: plot_force_network.py --snapshot snap.h5 --title "phi=0.56, F_A=0.3" --out figS3a.png
"""
import argparse

import h5py
import numpy as np

import jamflow_plotlib as jp

KIND_COLOURS = {0: ("tab:red", "contact"), 1: ("tab:green", "repulsion"), 2: ("tab:blue", "attraction")}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--snapshot", required=True, help="HDF5 snapshot")
    parser.add_argument("--title", default="", help="scene for the title, e.g. 'phi=0.56, F_A=0.3'")
    parser.add_argument("--out", required=True, help="output PNG")
    args = parser.parse_args()
    try:
        with h5py.File(args.snapshot, "r") as f:
            pos = np.asarray(f["/particles/position"], dtype=float)
            radius = np.asarray(f["/particles/radius"], dtype=float)
            gid = np.asarray(f["/pairs/gid"], dtype=int)
            force = np.asarray(f["/pairs/contact_force"], dtype=float)
            kind = np.asarray(f["/pairs/kind"], dtype=int)
            ids = np.asarray(f["/particles/gid"], dtype=int) if "/particles/gid" in f else np.arange(len(pos))
    except (OSError, KeyError) as error:
        jp.fail(f"'{args.snapshot}': {error}")
    row_of = {int(g): r for r, g in enumerate(ids)}  # pair gids -> rows (gid = row without /particles/gid)
    try:
        gid = np.array([[row_of[int(a)], row_of[int(b)]] for a, b in gid], dtype=int).reshape(-1, 2)
    except KeyError as error:
        jp.fail(f"'{args.snapshot}': pair refers to unknown particle id {error}")
    magnitude = np.linalg.norm(force, axis=1) if force.ndim == 2 else np.abs(force)
    scale = magnitude.mean() if magnitude.size and magnitude.mean() > 0 else 1.0
    extent = pos.max(axis=0) - pos.min(axis=0) + 2 * radius.max()
    fig, axes = jp.new_figure(ncols=3, width=4.0, height=4.0)
    for ax, (i, j, names) in zip(axes, [(0, 1, "xy"), (0, 2, "xz"), (1, 2, "yz")]):
        ax.scatter(pos[:, i], pos[:, j], s=(radius / radius.max()) ** 2 * 20, c="0.8", zorder=1)
        for (a, b), k, m in zip(gid, kind, magnitude):
            separation = pos[b] - pos[a]
            if np.any(np.abs(separation) > 0.5 * extent):
                continue  # crosses the periodic boundary
            colour = KIND_COLOURS.get(int(k), ("k", "?"))[0]
            ax.plot([pos[a, i], pos[b, i]], [pos[a, j], pos[b, j]], "-", color=colour,
                    lw=0.5 + 2.0 * m / scale, zorder=2)
        ax.set_aspect("equal")
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.set_title(f"{names} projection", fontsize=9)
    for k, (colour, label) in KIND_COLOURS.items():
        axes[0].plot([], [], "-", color=colour, label=label)
    axes[0].legend(fontsize=7)
    fig.suptitle("Force network" + (f", {args.title}" if args.title else ""), fontsize=10)
    jp.save(fig, args.out)


if __name__ == "__main__":
    main()
