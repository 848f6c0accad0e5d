#!/usr/bin/python3
"""Writes a tiny HDF5 snapshot (8 particles, 6 pairs) in the layout the plot tool reads:
/particles/position (N x 3), /particles/radius (N), /pairs/gid (M x 2), /pairs/contact_force (M x 3),
/pairs/kind (M; 0 contact, 1 repulsion, 2 attraction). Usage: make_snapshot_fixture.py OUT.h5
"""
import sys

import h5py
import numpy as np

out = sys.argv[1]
position = np.array([[1, 1, 1], [3, 1, 1], [3, 3, 1], [1, 3, 1.5], [5, 2, 2], [5, 4, 3], [2, 5, 2], [4, 5, 1]], float)
radius = np.array([1, 1, 1.4, 1, 1.4, 1, 1, 1.4])
gid = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [2, 4], [5, 7]])
force = np.array([[1, 0, 0], [0, 2, 0], [0.5, 0.5, 0], [0, 0, 1], [3, 0, 0], [0.2, 0.1, 0]])
kind = np.array([0, 0, 1, 2, 0, 2])
with h5py.File(out, "w") as f:
    f["/particles/position"] = position
    f["/particles/radius"] = radius
    f["/pairs/gid"] = gid
    f["/pairs/contact_force"] = force
    f["/pairs/kind"] = kind
print(f"wrote {out}")
