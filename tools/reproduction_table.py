"""The reproduction table read as flow curves, and what the campaign still owes it
(docs/reproduction.md, section "Figures and verdicts").

- A **curve** is one (phi, F_A, N) of docs/reproduction/flow_curves.csv. Its **points** are its distinct
  stresses; rows of several seeds at one stress are combined (`combine`): one state if all seeds agree,
  else `mixed`; eta_r, the rate and N2 as inverse-variance weighted means of the flowing rows, their error
  1/sqrt(sum w) scaled by sqrt(max(1, chi2/dof)) (the rule of docs/model.md section 3).
- The error of eta_r is the larger of the table's two: the block error `eta_r_err` and, where the table has
  it, `eta_r_err_correlated` (from the autocorrelation time, docs/flow-states.md "Correlated errors"), as
  the target-error stop does (`larger_error`).
- A **segment** is the secant between two neighbouring flowing points of a curve (no other point between):
  s = d ln eta_r / d ln sigma, err(s) = sqrt((e1/eta1)^2 + (e2/eta2)^2) / d ln sigma (independent runs).
  s = 1 is d rate / d sigma = 0 (docs/model.md section 1, DST criterion).
- The **campaign** (campaigns/reproduction/r*.toml) says which points each part will supply, so a missing
  curve is reported as "pending: r1: phi 0.56 F_A 0.6 (0/9)" (points present / planned).
- The **model fit** is `jamflow fit` on the table (`run_fit`); it fails with one line while the table lacks
  what the fit needs (e.g. F_A = 0 at two phi), and that line is what the figures and verdicts report.
"""
import json
import math
import os
import subprocess
import tomllib
from dataclasses import dataclass, field

import numpy as np

import jamflow_plotlib as jp

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CAMPAIGNS = os.path.join(ROOT, "campaigns", "reproduction")
BOUNDARIES = os.path.join(ROOT, "docs", "reproduction")  # boundary_*.json of `jamflow boundary` runs
Z = 2.0  # every rule compares at 2 standard errors
DEFAULT_N = 500
DEFAULT_SEED = 1  # particles.seed's default (docs/scene-keys.md)


def close(a, b, rel=1e-4):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-12)


@dataclass
class Point:
    """One stress of one curve, its seeds combined."""
    stress: float
    state: str  # flowing | unyielded | shear_jammed | mixed
    seeds: int
    eta: float = math.nan
    eta_err: float = math.nan
    rate: float = math.nan
    rate_err: float = math.nan
    n2: float = math.nan
    n2_err: float = math.nan
    contact: float = math.nan  # eta_contact (no error bar in the table)
    strain: float = math.nan  # averaging strain of the flowing rows, summed over seeds

    @property
    def flowing(self):
        return self.state == "flowing"

    @property
    def rel_err(self):
        return self.eta_err / self.eta


@dataclass
class Segment:
    lo: Point
    hi: Point
    slope: float
    err: float

    @property
    def kind(self):
        return segment_kind(self.slope, self.err)

    def text(self):
        return f"{self.slope:.2f} +- {self.err:.2f} ({self.lo.stress:.3g}-{self.hi.stress:.3g})"


@dataclass
class Curve:
    phi: float
    fa: float
    n: int
    points: list = field(default_factory=list)  # sorted by stress

    def flowing(self):
        return [p for p in self.points if p.flowing]

    def with_state(self, state):
        return [p for p in self.points if p.state == state]

    def segments(self):
        """Secants between neighbouring points that both flow."""
        out = []
        for a, b in zip(self.points, self.points[1:]):
            if a.flowing and b.flowing:
                s, e = log_slope(a.stress, a.eta, a.eta_err, b.stress, b.eta, b.eta_err)
                out.append(Segment(a, b, s, e))
        return out

    def label(self):
        return f"phi {self.phi:g}, F_A {self.fa:g}" + (f", N {self.n}" if self.n != DEFAULT_N else "")


def yield_bracket(curve):
    """(largest unyielded stress below the lowest flowing one, lowest flowing stress) or None."""
    flow = curve.flowing()
    if not flow:
        return None
    below = [p.stress for p in curve.with_state("unyielded") if p.stress < flow[0].stress]
    return (max(below), flow[0].stress) if below else None


def jam_bracket(curve):
    """(highest flowing stress below the lowest shear-jammed one above every flowing point, that jammed
    stress) or None: the shear-jamming stress read off a flow curve."""
    flow = curve.flowing()
    if not flow:
        return None
    above = [p.stress for p in curve.with_state("shear_jammed") if p.stress > flow[-1].stress]
    return (flow[-1].stress, min(above)) if above else None


@dataclass
class Boundary:
    """A flow-state boundary located by `jamflow boundary` (docs/boundary.md): its boundary.json."""
    phi: float
    fa: float
    kind: str  # yield | jam
    interval: tuple  # (lo, hi) in sigma/sigma0; hi or lo may be None while unbracketed
    runs: int
    seeds: int
    status: str
    source: str


def scene_value(sets, key, default):
    """The value of KEY among a boundary.json's `sets` ("key=value"), else default."""
    for item in sets:
        k, _, v = item.partition("=")
        if k.strip() == key:
            return float(v)
    return default


def read_boundaries(directory):
    """Every boundary in directory/boundary_*.json (the committed states of `jamflow boundary` runs)."""
    out = []
    if not os.path.isdir(directory):
        return out
    for name in sorted(os.listdir(directory)):
        if not (name.startswith("boundary_") and name.endswith(".json")):
            continue
        with open(os.path.join(directory, name)) as f:
            data = json.load(f)
        sets = data.get("sets", [])
        phi = scene_value(sets, "particles.volume_fraction", math.nan)
        fa = scene_value(sets, "attraction.contact_force", math.nan)
        for kind in ("yield", "jam"):
            found = data.get(kind)
            if isinstance(found, dict) and "interval" in found:
                lo, hi = found["interval"]
                out.append(Boundary(phi, fa, kind, (lo, hi), int(found.get("runs", 0)), int(found.get("seeds", 0)),
                                    str(found.get("status", "")), name))
    return out


def log_slope(x1, y1, e1, x2, y2, e2):
    """(d ln y / d ln x, its error) of the secant through two independent points."""
    dx = math.log(x2) - math.log(x1)
    return (math.log(y2) - math.log(y1)) / dx, math.hypot(e1 / y1, e2 / y2) / abs(dx)


def segment_kind(s, err, z=Z):
    """dst: thickening (s - z err > 0) with eta ~ sigma not excluded (s + z err >= 1);
    cst: thickening with s + z err < 1; thinning: s + z err < 0; flat: otherwise."""
    if s - z * err > 0:
        return "dst" if s + z * err >= 1 else "cst"
    if s + z * err < 0:
        return "thinning"
    return "flat"


def weighted(values, errors):
    """Inverse-variance weighted mean and error (plain mean and standard error if an error is missing),
    scaled by sqrt(max(1, chi2/dof))."""
    v, e = np.asarray(values, float), np.asarray(errors, float)
    if len(v) == 1:
        return float(v[0]), float(e[0])
    if np.all(np.isfinite(e)) and np.all(e > 0):
        w = 1 / e**2
        mean = float(np.sum(w * v) / np.sum(w))
        chi2 = float(np.sum(w * (v - mean) ** 2))
        return mean, float(math.sqrt(1 / np.sum(w)) * math.sqrt(max(1.0, chi2 / (len(v) - 1))))
    return float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v)))


def combine(rows):
    """One Point from the table rows (dicts) of one curve at one stress."""
    states = {r["state"] for r in rows}
    point = Point(stress=rows[0]["stress"], state=states.pop() if len(states) == 1 else "mixed", seeds=len(rows))
    flow = [r for r in rows if r["state"] == "flowing"]
    if flow:
        point.eta, point.eta_err = weighted([r["eta_r"] for r in flow], [r["eta_r_err"] for r in flow])
        point.rate, point.rate_err = weighted([r["shear_rate"] for r in flow], [r["shear_rate_err"] for r in flow])
        point.n2, point.n2_err = weighted([r["N2"] for r in flow], [r["N2_err"] for r in flow])
        point.contact = float(np.mean([r["eta_contact"] for r in flow]))
        point.strain = float(np.sum([r["strain"] for r in flow]))
    return point


def larger_error(table):
    """The table's columns with eta_r_err replaced by max(eta_r_err, eta_r_err_correlated) where the second
    is finite (tables harvested before the correlated error have only the first)."""
    if "eta_r_err_correlated" in table:
        corr = table["eta_r_err_correlated"]
        table["eta_r_err"] = np.where(np.isfinite(corr), np.fmax(table["eta_r_err"], corr), table["eta_r_err"])
    return table


def read_rows(path):
    """The table as a list of row dicts (numbers as floats; N defaults to 500, strain to nan; eta_r_err the
    larger error, `larger_error`)."""
    table = larger_error(jp.read_csv(path, required=("phi", "F_A", "stress", "eta_r", "eta_r_err", "state")))
    count = len(table["phi"])
    rows = [{name: values[i] for name, values in table.items()} for i in range(count)]
    for r in rows:
        r.setdefault("N", DEFAULT_N)
        for name in ("shear_rate", "shear_rate_err", "N2", "N2_err", "eta_contact", "strain"):
            r.setdefault(name, math.nan)
        r["N"] = int(r["N"]) if math.isfinite(r["N"]) else DEFAULT_N
    return rows


def curves(rows):
    """{(phi, F_A, N): Curve} with points sorted by stress and seeds combined."""
    groups = {}
    for r in rows:
        key = (round(r["phi"], 6), round(r["F_A"], 6), r["N"])
        by_stress = groups.setdefault(key, [])
        for bucket in by_stress:
            if close(bucket[0]["stress"], r["stress"]):
                bucket.append(r)
                break
        else:
            by_stress.append([r])
    out = {}
    for (phi, fa, n), buckets in sorted(groups.items()):
        points = sorted((combine(b) for b in buckets), key=lambda p: p.stress)
        out[(phi, fa, n)] = Curve(phi, fa, n, points)
    return out


def find(all_curves, phi, fa, n=DEFAULT_N):
    return all_curves.get((round(phi, 6), round(fa, 6), n))


class Campaign:
    """The points the campaign parts (campaigns/reproduction/r*.toml) will supply."""

    def __init__(self, directory=CAMPAIGNS):
        self.expected = []  # (part, phi, F_A, N, stress)
        if os.path.isdir(directory):
            for name in sorted(os.listdir(directory)):
                if name.endswith(".toml"):
                    self.expected += part_points(os.path.join(directory, name))

    def _matching(self, phi=None, fa=None, n=None):
        return [e for e in self.expected
                if (phi is None or close(e[1], phi)) and (fa is None or close(e[2], fa)) and (n is None or e[3] == n)]

    def missing(self, all_curves, phi=None, fa=None, n=None):
        """{(part, phi, F_A, N): (present, expected)} for the curves not yet complete.

        The curves combine the seeds of a stress into one point (`combine`), so a planned point counts as
        present when that point has at least as many seeds as the parts plan at its stress up to and
        including this seed: with seed 1 in r1 and seed 2 in r6, r6's point is present from 2 seeds on."""
        out = {}
        for part, p, f, nn, stress, seed in self._matching(phi, fa, n):
            key = (part, p, f, nn)
            have, want = out.get(key, (0, 0))
            curve = find(all_curves, p, f, nn)
            point = next((q for q in curve.points if close(q.stress, stress)), None) if curve else None
            present = point is not None and point.seeds >= self.seed_rank(p, f, nn, stress, seed)
            out[key] = (have + present, want + 1)
        return {k: v for k, v in out.items() if v[0] < v[1]}

    def seed_rank(self, phi, fa, n, stress, seed):
        """1 + the number of distinct smaller seeds that any part plans at this point."""
        seeds = {e[5] for e in self.expected
                 if close(e[1], phi) and close(e[2], fa) and e[3] == n and close(e[4], stress)}
        return 1 + sum(1 for s in seeds if s < seed)

    def complete(self, all_curves, phi, fa, n=DEFAULT_N):
        """True when every point the campaign plans for this curve is in the table (or it plans none)."""
        return not self.missing(all_curves, phi, fa, n)

    def pending(self, all_curves, selections):
        """'r1: phi 0.56 F_A 0.6 (0/9), ...; r5: ...' for the incomplete curves among `selections` (each a
        dict of phi/fa/n filters); '' when all are complete."""
        notes = {}
        for sel in selections:
            for (part, p, f, nn), (have, want) in self.missing(all_curves, **sel).items():
                text = f"phi {p:g} F_A {f:g}" + (f" N {nn}" if nn != DEFAULT_N else "") + f" ({have}/{want})"
                notes.setdefault(part, [])
                if text not in notes[part]:
                    notes[part].append(text)
        return "; ".join(f"{part}: {', '.join(texts)}" for part, texts in sorted(notes.items()))


def part_points(path):
    """(part, phi, F_A, N, stress, seed) of every point of one campaign file (its sweep is a full product)."""
    with open(path, "rb") as handle:
        spec = tomllib.load(handle)
    part = spec["campaign"]["name"].split("_")[0]
    values = {k: v for k, v in spec.get("fixed", {}).items()}
    values.update(spec.get("sweep", {}))
    count = values.get("particles.count", [base_value(path, spec, "count", DEFAULT_N)])
    seeds = values.get("particles.seed", [base_value(path, spec, "seed", DEFAULT_SEED)])
    axes = [as_list(values.get(k, [d])) for k, d in
            (("particles.volume_fraction", math.nan), ("attraction.contact_force", 0.0), ("shear.stress", math.nan))]
    return [(part, float(p), float(f), int(n), float(s), int(seed))
            for p in axes[0] for f in axes[1] for n in as_list(count) for seed in as_list(seeds) for s in axes[2]]


def as_list(value):
    if isinstance(value, dict):
        return list(np.logspace(math.log10(value["log_from"]), math.log10(value["log_to"]), int(value["points"])))
    return value if isinstance(value, list) else [value]


def base_value(path, spec, key, default):
    """particles.KEY of the part's base scene, else `default` (the scene default, docs/scene-keys.md)."""
    base = spec["campaign"].get("base")
    if not base:
        return default
    try:
        with open(os.path.join(os.path.dirname(path), base), "rb") as handle:
            return tomllib.load(handle).get("particles", {}).get(key, default)
    except OSError:
        return default


def run_jamflow(jamflow, args):
    """(exit status, one-line message) of a jamflow command; 127 when there is no binary."""
    if not jamflow or not os.access(jamflow, os.X_OK):
        return 127, f"no jamflow binary at '{jamflow}' (give --jamflow)"
    p = subprocess.run([jamflow, *args], capture_output=True, text=True)
    message = (p.stderr.strip() or p.stdout.strip()).splitlines()
    return p.returncode, message[-1] if message else ""


def run_fit(jamflow, table, out, procedure="singh2018", extra=()):
    """fit.json of `jamflow fit TABLE --procedure P --skip-ill-posed` in `out`, or (None, why)."""
    rc, message = run_jamflow(jamflow, ["fit", table, "--out", out, "--procedure", procedure, "--skip-ill-posed",
                                        *extra])
    if rc != 0:
        return None, message
    return jp.read_json(os.path.join(out, "fit.json")), ""


def run_diagram(jamflow, fit_dir, fa, table, out):
    """diagram.json of `jamflow diagram` on a fit, with the table's points classified, or (None, why)."""
    rc, message = run_jamflow(jamflow, ["diagram", os.path.join(fit_dir, "fit.json"), "--attraction", f"{fa:g}",
                                        "--table", table, "--out", out])
    if rc != 0:
        return None, message
    return jp.read_json(os.path.join(out, "diagram.json")), ""
