#!/usr/bin/python3
"""Checks the issue-4 claims on a flow-curve table from `jamflow collect` (long validation).

  check_flow_curves.py TABLE.csv [CLAIM ...]      (CLAIM: thickening yielding no_flow; default all)

Claims, each printed with the numbers that decide it (exit 1 if one fails):
  1. thickening: phi 0.56, F_A 0: every point flows; the viscosity rises from the frictionless branch to the
     frictional one (eta_r at the highest stress > 3 x the lowest eta_r), with discontinuous
     thickening over part of the range: between two neighbouring stresses
     d ln eta_r / d ln sigma >= 0.8 (eta_r proportional to sigma: the rate does not grow).
  2. yielding: phi 0.56, F_A 0.3: unyielded at the lowest stress, flowing at every stress above it.
  3. no_flow: phi 0.60, F_A 0.91: no flowing state at any stress (unyielded or shear_jammed).
Rows of other (phi, F_A) are ignored; a claim without its rows fails.
"""
import csv
import math
import sys


def rows_of(table, phi, fa):
    sel = [r for r in table if abs(float(r["phi"]) - phi) < 1e-9 and abs(float(r["F_A"]) - fa) < 1e-9]
    return sorted(sel, key=lambda r: float(r["stress"]))


def thickening(table):
    rows = rows_of(table, 0.56, 0.0)
    if len(rows) < 3:
        return False, f"phi 0.56, F_A 0: {len(rows)} points (need 3 or more)"
    states = {r["state"] for r in rows}
    eta = [float(r["eta_r"]) for r in rows]
    sigma = [float(r["stress"]) for r in rows]
    slopes = [math.log(eta[k + 1] / eta[k]) / math.log(sigma[k + 1] / sigma[k]) for k in range(len(rows) - 1)]
    best = max(range(len(slopes)), key=lambda k: slopes[k])
    ok = states == {"flowing"} and eta[-1] > 3 * min(eta) and slopes[best] >= 0.8
    detail = (f"phi 0.56, F_A 0: states {sorted(states)}; eta_r " + ", ".join(f"{s:g}:{e:.3g}" for s, e in zip(sigma, eta))
              + f"; steepest d ln eta/d ln sigma = {slopes[best]:.2f} between {sigma[best]:g} and {sigma[best + 1]:g}")
    return ok, detail


def yielding(table):
    rows = rows_of(table, 0.56, 0.3)
    if len(rows) < 2:
        return False, f"phi 0.56, F_A 0.3: {len(rows)} points (need 2 or more)"
    states = [r["state"] for r in rows]
    ok = states[0] == "unyielded" and all(s == "flowing" for s in states[1:])
    return ok, "phi 0.56, F_A 0.3: " + ", ".join(f"{float(r['stress']):g}:{r['state']}" for r in rows)


def no_flow(table):
    rows = rows_of(table, 0.60, 0.91)
    if not rows:
        return False, "phi 0.60, F_A 0.91: no points"
    ok = all(r["state"] in ("unyielded", "shear_jammed") for r in rows)
    return ok, "phi 0.60, F_A 0.91: " + ", ".join(f"{float(r['stress']):g}:{r['state']}" for r in rows)


CLAIMS = {"thickening": thickening, "yielding": yielding, "no_flow": no_flow}


def main():
    if len(sys.argv) < 2 or any(c not in CLAIMS for c in sys.argv[2:]):
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        table = list(csv.DictReader(f))
    failures = 0
    for check in [CLAIMS[c] for c in (sys.argv[2:] or CLAIMS)]:
        ok, detail = check(table)
        print(("ok   " if ok else "FAIL ") + detail)
        failures += not ok
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
