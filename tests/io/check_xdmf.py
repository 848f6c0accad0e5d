"""Independent check of a jamflow XDMF sidecar (used by test_io).

Parses the .xmf with Python's XML parser and, for every HDF DataItem, opens the named
dataset with h5py and checks that it exists and has the declared Dimensions, and that the
Polyvertex/Polyline element counts match the datasets. Exit status 0 on success.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py


def main(xmf_path):
    root = ET.parse(xmf_path).getroot()
    base = os.path.dirname(os.path.abspath(xmf_path))
    errors = []
    for item in root.iter("DataItem"):
        if item.get("Format") != "HDF":
            continue
        h5_name, dataset = item.text.strip().split(":", 1)
        dims = tuple(int(d) for d in item.get("Dimensions").split())
        with h5py.File(os.path.join(base, h5_name), "r") as f:
            if dataset not in f:
                errors.append(f"{dataset}: missing")
                continue
            shape = f[dataset].shape
            if shape != dims:
                errors.append(f"{dataset}: shape {shape}, XDMF says {dims}")
            if f[dataset].dtype.itemsize != int(item.get("Precision")):
                errors.append(f"{dataset}: itemsize {f[dataset].dtype.itemsize}")
    for grid in root.iter("Grid"):
        topo = grid.find("Topology")
        geom = grid.find("Geometry/DataItem")
        n_points = int(geom.get("Dimensions").split()[0])
        n_elem = int(topo.get("NumberOfElements"))
        per_elem = int(topo.get("NodesPerElement"))
        if topo.get("TopologyType") == "Polyvertex" and n_elem != n_points:
            errors.append(f"grid {grid.get('Name')}: {n_elem} vertices, {n_points} points")
        if topo.get("TopologyType") == "Polyline" and n_elem * per_elem != n_points:
            errors.append(f"grid {grid.get('Name')}: {n_elem} lines, {n_points} points")
    for e in errors:
        print("check_xdmf:", e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
