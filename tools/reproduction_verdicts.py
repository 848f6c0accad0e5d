"""The claims C1-C12 of issue 15 and the paper's numbers, each computed from the reproduction table by an
explicit rule (docs/reproduction.md, section "Figures and verdicts").

Every claim is split into checks. A check is True, False, "partial" or None (no data). The verdict:
- pending, when any check has no data (with the campaign parts that would supply it, and what the checks
  with data say so far);
- reproduced, when every check is True; not, when every check is False; partly, otherwise.
A verdict carries "preliminary" while a curve it reads is not yet complete in the campaign.
All error bars are standard errors; every comparison is at Z = 2 of them (reproduction_table.Z).
Slopes and segments: reproduction_table (module docstring).
"""
import math
from dataclasses import dataclass, field

import reproduction_table as rt
from reproduction_table import Z

PAPER_PHI_J_MU = 0.585
PAPER_SIGMA_ON = 0.3
PAPER_PHI_MAX = 0.635
COLLAPSE_FACTOR = 1.3  # the tolerance of "collapse" (C7, C12); our choice, see the rule texts
HIGH_SIGMA_HAT = 3.0  # C7: "intermediate to high stress" = sigma_hat >= 10 x the onset 0.3
HIGH_STRESS = 10.0  # C12: "high shear stress" = sigma/sigma0 >= 10
COHESIVE = (0.3, 0.6, 0.75, 0.91)


@dataclass
class Verdict:
    id: str
    claim: str
    figure: str
    rule: str
    checks: list = field(default_factory=list)  # (name, value)
    numbers: list = field(default_factory=list)
    pending: str = ""  # campaign parts still owed for the curves this claim reads
    reason: str = ""  # why a check has no data beyond the campaign (e.g. the fit's message)

    def values(self):
        """Check values as True / False / "partial" / None (numpy booleans made plain)."""
        return [norm(v) for _, v in self.checks]

    @property
    def verdict(self):
        values = self.values()
        if not values or any(v is None for v in values):
            return "pending"
        return combine_values(values)

    @property
    def so_far(self):
        known = [v for v in self.values() if v is not None]
        return combine_values(known) if known and self.verdict == "pending" else ""

    def as_dict(self):
        return {"id": self.id, "claim": self.claim, "figure": self.figure, "verdict": self.verdict,
                "so_far": self.so_far, "preliminary": bool(self.pending) and self.verdict != "pending",
                "pending": self.pending, "reason": self.reason, "rule": self.rule,
                "checks": [{"name": n, "value": norm(v)} for n, v in self.checks], "numbers": self.numbers}


def norm(value):
    return value if value is None or isinstance(value, str) else bool(value)


def combine_values(values):
    if all(v is True for v in values):
        return "reproduced"
    if all(v is False for v in values):
        return "not"
    return "partly"


def share(values):
    """True if all True, False if none True or partial, 'partial' otherwise, None if empty."""
    if not values:
        return None
    values = [norm(v) for v in values]
    if all(v is True for v in values):
        return True
    if not any(v is True or v == "partial" for v in values):
        return False
    return "partial"


def fmt(value, err=None, digits=3):
    if err is None or not math.isfinite(err):
        return f"{value:.{digits}g}"
    return f"{value:.{digits}g} +- {err:.2g}"


# ---------------------------------------------------------------- checks shared by several claims

def dst_check(curve, complete=True):
    """True: a segment with eta ~ sigma not excluded (kind dst) and central slope >= 1 (the rate falls as
    the stress rises); partial: dst segments, all with central slope < 1; False: none (None while the
    curve is incomplete); None: < 2 flowing."""
    if curve is None or len(curve.flowing()) < 2:
        return None, "no flowing segment"
    segs = curve.segments()
    dst = [s for s in segs if s.kind == "dst"]
    text = "slopes " + ", ".join(s.text() for s in segs)
    if not dst:
        return (False if complete else None), text
    best = max(dst, key=lambda s: s.slope)
    text += f"; steepest DST segment {best.text()}: rate {best.lo.rate:.3g} -> {best.hi.rate:.3g}"
    return (True if best.slope >= 1 else "partial"), text


def first_segment(curve):
    segs = curve.segments()
    flow = curve.flowing()
    return segs[0] if segs and flow and segs[0].lo is flow[0] else None


def state_ranges(curve):
    """{state: (lowest, highest stress)} of a curve."""
    out = {}
    for p in curve.points:
        lo, hi = out.get(p.state, (p.stress, p.stress))
        out[p.state] = (min(lo, p.stress), max(hi, p.stress))
    return out


def interpolate(curve, sigma_hat):
    """(eta_r, relative error) of a curve's flowing segment at sigma_hat (linear in log-log), or None."""
    for seg in curve.segments():
        lo, hi = rt.jp.scaled_stress(seg.lo.stress, curve.fa), rt.jp.scaled_stress(seg.hi.stress, curve.fa)
        if lo <= sigma_hat <= hi:
            w = (math.log(sigma_hat) - math.log(lo)) / (math.log(hi) - math.log(lo))
            eta = math.exp((1 - w) * math.log(seg.lo.eta) + w * math.log(seg.hi.eta))
            return eta, (1 - w) * seg.lo.rel_err + w * seg.hi.rel_err
    return None


def agree(log_ratio, err):
    return abs(log_ratio) <= max(Z * err, math.log(COLLAPSE_FACTOR))


# ---------------------------------------------------------------- the claims

class Claims:
    """The table's curves, the campaign, and the model fits the claims read."""

    def __init__(self, curves, campaign, fit=None, fit_message="", free_fit=None, free_message="",
                 diagram=None, diagram_message=""):
        self.curves, self.campaign = curves, campaign
        self.fit, self.fit_message = fit, fit_message
        self.free_fit, self.free_message = free_fit, free_message
        self.diagram, self.diagram_message = diagram, diagram_message

    def curve(self, phi, fa, n=rt.DEFAULT_N):
        return rt.find(self.curves, phi, fa, n)

    def pending(self, *selections):
        return self.campaign.pending(self.curves, list(selections))

    def complete(self, curve):
        """Every point the campaign plans for this curve is in the table: only then can an absence (no DST
        segment, no unyielded point, no flow) be a verdict rather than a wait."""
        return self.campaign.complete(self.curves, curve.phi, curve.fa, curve.n)

    def absent(self, curve, value):
        """`value` of an absence-based check: False/True stand only on a complete curve, else None."""
        return value if self.complete(curve) else None

    def all(self):
        return [self.c1(), self.c2(), self.c3(), self.c4(), self.c5(), self.c6(), self.c7(), self.c8(),
                self.c9(), self.c10(), self.c11(), self.c12(), self.p1(), self.p2(), self.p3()]

    def c1(self):
        v = Verdict("C1", "DST at phi 0.56, F_A 0: eta_r proportional to sigma between flowing states", "Fig. 1a",
                    "A segment of the phi 0.56, F_A 0 curve with d ln eta_r/d ln sigma consistent with >= 1 "
                    f"(s + {Z:g} err >= 1, s - {Z:g} err > 0) and central s >= 1, i.e. the rate falls as the stress "
                    "rises (reproduced); such segments only with central s < 1 (partly); none on the complete curve "
                    "(not).",
                    pending=self.pending(dict(phi=0.56, fa=0.0, n=500)))
        curve = self.curve(0.56, 0.0)
        value, text = dst_check(curve, curve is not None and self.complete(curve))
        v.checks.append(("DST segment at phi 0.56, F_A 0", value))
        v.numbers.append(text)
        return v

    def c2(self):
        v = Verdict("C2", "Yield stress and shear thinning (eta_r ~ 1/rate) at F_A >= 0.3, then DST for F_A <= 0.6",
                    "Figs. 1a, S2a",
                    "For each F_A in 0.3, 0.6, 0.75, 0.91 at phi 0.56: (yield) an unyielded point below the lowest "
                    f"flowing stress; (thinning) the lowest flowing segment thins (s + {Z:g} err < 0; its rate "
                    "exponent t = d ln eta/d ln rate = s/(1 - s), -1 at a yield stress, is given); and for F_A "
                    "0.3 and 0.6 (DST) the rule of C1. An absence counts only once the curve is complete.",
                    pending=self.pending(*[dict(phi=0.56, fa=fa, n=500) for fa in COHESIVE]))
        for fa in COHESIVE:
            curve = self.curve(0.56, fa)
            if curve is None:
                v.checks += [(f"F_A {fa:g} yield", None), (f"F_A {fa:g} thinning", None)]
                if fa <= 0.6:
                    v.checks.append((f"F_A {fa:g} DST", None))
                continue
            bracket = rt.yield_bracket(curve)
            v.checks.append((f"F_A {fa:g} yield", (True if bracket else self.absent(curve, False))
                             if curve.flowing() else None))
            seg = first_segment(curve)
            v.checks.append((f"F_A {fa:g} thinning", None if seg is None else seg.kind == "thinning"))
            text = f"F_A {fa:g}: yield stress in " + (f"({bracket[0]:.3g}, {bracket[1]:.3g}) sigma0" if bracket
                                                      else "- (no unyielded point below the flowing ones)")
            if seg is not None:
                t = seg.slope / (1 - seg.slope)
                text += f"; lowest segment s = {seg.text()}, t = {t:.2f} +- {seg.err / (1 - seg.slope) ** 2:.2f}"
            if fa <= 0.6:
                value, dst_text = dst_check(curve, self.complete(curve))
                v.checks.append((f"F_A {fa:g} DST", value))
                text += f"; {dst_text}"
            v.numbers.append(text)
        return v

    def c3(self):
        v = Verdict("C3", "No DST at phi 0.56, F_A 0.75", "Fig. 1a",
                    f"Every segment of the phi 0.56, F_A 0.75 curve has s + {Z:g} err < 1 (reproduced); a segment "
                    "with central s >= 1 (not); otherwise, s = 1 not excluded (partly). Needs 3 flowing points; "
                    "reproduced only once the curve is complete.",
                    pending=self.pending(dict(phi=0.56, fa=0.75, n=500)))
        curve = self.curve(0.56, 0.75)
        segs = curve.segments() if curve else []
        if len(segs) < 2:
            v.checks.append(("no DST at F_A 0.75", None))
            return v
        if all(s.slope + Z * s.err < 1 for s in segs):
            value = self.absent(curve, True)
        else:
            value = False if any(s.slope >= 1 for s in segs) else "partial"
        v.checks.append(("no DST at F_A 0.75", value))
        v.numbers.append("slopes " + ", ".join(s.text() for s in segs))
        return v

    def c4(self):
        v = Verdict("C4", "Shear jamming above sigma_sj at phi 0.60, F_A 0", "Figs. 1b, S2b",
                    "The phi 0.60, F_A 0 curve flows at low stress and is shear_jammed above some stress: flowing "
                    "and shear_jammed points with every flowing stress below every jammed one (reproduced); both, "
                    "interleaved (partly); one kind only on the complete curve (not). Needs 3 points.",
                    pending=self.pending(dict(phi=0.60, fa=0.0, n=500)))
        curve = self.curve(0.60, 0.0)
        if curve is None or len(curve.points) < 3:
            v.checks.append(("flowing then shear jammed", None))
            return v
        r = state_ranges(curve)
        if "flowing" in r and "shear_jammed" in r:
            ordered = r["flowing"][1] < r["shear_jammed"][0]
            v.checks.append(("flowing then shear jammed", True if ordered else "partial"))
            v.numbers.append(f"sigma_sj in ({r['flowing'][1]:.3g}, {r['shear_jammed'][0]:.3g}) sigma0"
                             if ordered else f"states interleave: {state_text(curve)}")
        else:
            v.checks.append(("flowing then shear jammed", self.absent(curve, False)))
        v.numbers.append(f"states: {state_text(curve)}")
        return v

    def c5(self):
        v = Verdict("C5", "Unyielded, flowing and shear-jammed states in one suspension at phi 0.60 for "
                          "0 < F_A < 0.91", "Fig. 1b",
                    "For each F_A in 0.3, 0.6, 0.75 at phi 0.60: unyielded, flowing and shear_jammed points in that "
                    "order of stress (True); all three, not in order (partial); fewer than three on the complete "
                    "curve (False). Needs 3 points per curve.",
                    pending=self.pending(*[dict(phi=0.60, fa=fa, n=500) for fa in (0.3, 0.6, 0.75)]))
        for fa in (0.3, 0.6, 0.75):
            curve = self.curve(0.60, fa)
            if curve is None or len(curve.points) < 3:
                v.checks.append((f"F_A {fa:g}", None))
                continue
            r = state_ranges(curve)
            if all(k in r for k in ("unyielded", "flowing", "shear_jammed")):
                ordered = r["unyielded"][1] < r["flowing"][0] and r["flowing"][1] < r["shear_jammed"][0]
                value = True if ordered else "partial"
                if ordered:
                    v.numbers.append(f"F_A {fa:g}: flows between ({r['unyielded'][1]:.3g}, {r['flowing'][0]:.3g}) "
                                     f"and ({r['flowing'][1]:.3g}, {r['shear_jammed'][0]:.3g}) sigma0")
            else:
                value = self.absent(curve, False)
            v.checks.append((f"F_A {fa:g}", value))
            v.numbers.append(f"F_A {fa:g}: {state_text(curve)}")
        return v

    def c6(self):
        v = Verdict("C6", "No flow at any stress at phi 0.60, F_A 0.91", "Fig. 1b",
                    "The phi 0.60, F_A 0.91 curve has no flowing point (reproduced); flow only in some seeds of a "
                    "stress (partly); a flowing point (not). Needs 3 points; reproduced only once the curve is "
                    "complete.",
                    pending=self.pending(dict(phi=0.60, fa=0.91, n=500)))
        curve = self.curve(0.60, 0.91)
        if curve is None or len(curve.points) < 3:
            v.checks.append(("no flowing point", None))
            return v
        states = {p.state for p in curve.points}
        v.checks.append(("no flowing point", False if "flowing" in states else "partial" if "mixed" in states
                         else self.absent(curve, True)))
        v.numbers.append(f"states: {state_text(curve)}")
        return v

    def c7(self):
        v = Verdict("C7", "Collapse onto the non-cohesive curve at high sigma_hat", "Fig. 2",
                    f"At phi 0.56 and 0.60, every flowing point of an F_A > 0 curve with sigma_hat >= "
                    f"{HIGH_SIGMA_HAT:g} inside the F_A 0 curve's flowing range is compared with the F_A 0 curve "
                    "interpolated (log-log) at the same sigma_hat; it agrees if |ln(eta/eta_0)| <= max("
                    f"{Z:g} err, ln {COLLAPSE_FACTOR:g}) (the factor {COLLAPSE_FACTOR:g} is our choice: the paper "
                    "judges the collapse by eye on a log axis of three decades). Per curve: all agree (True), "
                    "some (partial), none (False); a curve with no such point is left out, a missing curve has no "
                    "data.",
                    pending=self.pending(*[dict(phi=phi, n=500) for phi in (0.56, 0.60)]))
        for phi in (0.56, 0.60):
            ref = self.curve(phi, 0.0)
            for fa in COHESIVE:
                curve = self.curve(phi, fa)
                if curve is None:
                    v.checks.append((f"phi {phi:g} F_A {fa:g}", None))
                    continue
                results, texts = [], []
                for p in curve.flowing():
                    s_hat = rt.jp.scaled_stress(p.stress, fa)
                    at = interpolate(ref, s_hat) if ref is not None and s_hat >= HIGH_SIGMA_HAT else None
                    if at is None:
                        continue
                    ratio = math.log(p.eta / at[0])
                    results.append(agree(ratio, math.hypot(p.rel_err, at[1])))
                    texts.append(f"{s_hat:.3g}: {p.eta / at[0]:.2f} +- {math.hypot(p.rel_err, at[1]) * p.eta / at[0]:.2f}")
                if not results:
                    v.numbers.append(f"phi {phi:g}, F_A {fa:g}: no flowing point to compare (left out)")
                    continue
                v.checks.append((f"phi {phi:g} F_A {fa:g}", share(results)))
                v.numbers.append(f"phi {phi:g}, F_A {fa:g}: eta/eta(F_A 0) at sigma_hat " + ", ".join(texts))
        return v

    def c8(self):
        v = Verdict("C8", "Herschel-Bulkley with n = 0.5 describes yielding and thinning", "Figs. 2, S6",
                    "`jamflow fit --free-n` (procedure singh2018, --skip-ill-posed): each fitted F_A > 0 curve has "
                    f"|n - 0.5| <= {Z:g} stderr(n). Per curve True/False; no curve fitted: pending.",
                    pending=self.pending(dict(fa=0.0, n=500), *[dict(fa=fa, n=500) for fa in COHESIVE]))
        fit = self.free_fit
        hb = [h for h in (fit or {}).get("herschel_bulkley", []) if h["F_A"] > 0]
        if not hb:
            v.checks.append(("HB n", None))
            v.reason = self.free_message or "no Herschel-Bulkley curve could be fitted"
        for h in hb:
            n, err = h["n"], h.get("n_stderr") or math.nan
            v.checks.append((f"phi {h['phi']:g} F_A {h['F_A']:g}", abs(n - 0.5) <= Z * err if math.isfinite(err)
                             else None))
            v.numbers.append(f"phi {h['phi']:g}, F_A {h['F_A']:g}: n = {fmt(n, err)}, sigma_hat_y = "
                             f"{fmt(h['sigma_y']['value'], h['sigma_y']['stderr'])}, {h['points']} points")
        for skipped in (fit or {}).get("skipped", []):
            v.numbers.append(f"skipped: {skipped}")
        return v

    def c9(self):
        v = Verdict("C9", "N = 2000: the same mean as N = 500, smaller spread", "Figs. 1a, S3",
                    "At phi 0.56, F_A 0.3 and 0.6, each stress with both sizes: (mean) both flowing and |eta_2000 - "
                    f"eta_500| <= {Z:g} sqrt(err_2000^2 + err_500^2); (spread) p_2000 < p_500 with p = (err/eta) "
                    "sqrt(strain), the run-length-free spread (the target-error stop fixes err/eta near 5 % "
                    "whatever N, and the table has no standard deviation of the data); p scales as N^-1/2 for "
                    "independent fluctuations, so about 0.5 is expected. Per stress: both (True), one (partial), "
                    "neither (False).",
                    pending=self.pending(*[dict(phi=0.56, fa=fa, n=n) for fa in (0.3, 0.6) for n in (500, 2000)]))
        for fa in (0.3, 0.6):
            small, big = self.curve(0.56, fa), self.curve(0.56, fa, 2000)
            pairs = [(a, b) for b in (big.points if big else []) for a in (small.points if small else [])
                     if rt.close(a.stress, b.stress)]
            if not pairs:
                v.checks.append((f"F_A {fa:g}", None))
            for a, b in pairs:
                if not (a.flowing and b.flowing):
                    v.checks.append((f"F_A {fa:g} sigma {a.stress:.3g}", False))
                    v.numbers.append(f"F_A {fa:g}, {a.stress:.3g} sigma0: N 500 {a.state}, N 2000 {b.state}")
                    continue
                same = abs(b.eta - a.eta) <= Z * math.hypot(a.eta_err, b.eta_err)
                pa, pb = a.rel_err * math.sqrt(a.strain), b.rel_err * math.sqrt(b.strain)
                if not (math.isfinite(pa) and math.isfinite(pb)):
                    v.checks.append((f"F_A {fa:g} sigma {a.stress:.3g}", None))
                    v.reason = "the table has no strain column (the spread needs it)"
                    continue
                v.checks.append((f"F_A {fa:g} sigma {a.stress:.3g}",
                                 True if same and pb < pa else "partial" if same or pb < pa else False))
                v.numbers.append(f"F_A {fa:g}, {a.stress:.3g} sigma0: eta {fmt(a.eta, a.eta_err)} (N 500), "
                                 f"{fmt(b.eta, b.eta_err)} (N 2000); spread ratio p_2000/p_500 = {pb / pa:.2f}")
        return v

    def c10(self):
        v = Verdict("C10", "The contact share of the low-stress viscosity grows with F_A", "Figs. 3, S5",
                    "At phi 0.56, c = eta_contact/eta_r at the lowest flowing stress of each F_A in 0.3, 0.6, "
                    "0.75, 0.91 (the table has no error bar for the contributions): (growth) c rises with F_A "
                    "over every neighbouring pair (True), c(largest F_A) > c(smallest) only (partial), else False, "
                    "needs 2 curves; (dominance, Figs. 3a, 3b) c < 0.5 at F_A 0.3 and c > 0.5 at F_A 0.91, "
                    "both (True), one (partial), neither (False).",
                    pending=self.pending(*[dict(phi=0.56, fa=fa, n=500) for fa in COHESIVE]))
        shares = {}
        for fa in COHESIVE:
            curve = self.curve(0.56, fa)
            if curve and curve.flowing():
                p = curve.flowing()[0]
                shares[fa] = p.contact / p.eta
                v.numbers.append(f"F_A {fa:g}: c = {shares[fa]:.3f} at {p.stress:.3g} sigma0 (eta_contact "
                                 f"{p.contact:.3g} of {p.eta:.3g})")
        values = [shares[fa] for fa in sorted(shares)]
        if len(values) < 2:
            growth = None
        elif all(b > a for a, b in zip(values, values[1:])):
            growth = True
        else:
            growth = "partial" if values[-1] > values[0] else False
        v.checks.append(("growth with F_A", growth))
        if 0.3 in shares and 0.91 in shares:
            hits = [shares[0.3] < 0.5, shares[0.91] > 0.5]
            v.checks.append(("non-contact at 0.3, contact at 0.91", True if all(hits) else "partial" if any(hits)
                             else False))
        else:
            v.checks.append(("non-contact at 0.3, contact at 0.91", None))
        return v

    def c11(self):
        v = Verdict("C11", "The F_A = 0.3 state diagram: phi_y^m below phi_J^0, phi_max about 0.635, a DST line",
                    "Figs. 4, S9",
                    "(phi_max) from the table, the bracket (phi_f, phi_n]: phi_f the largest phi of an F_A 0.3 curve "
                    "with a flowing point, phi_n the smallest larger phi whose complete curve (>= 3 points) has none; True if "
                    f"phi_f - 0.01 < {PAPER_PHI_MAX} <= phi_n + 0.01, partial if no phi_n was probed and phi_f >= "
                    f"{PAPER_PHI_MAX - 0.01:g}, else False; (phi_y^m < phi_J^0) from `jamflow diagram` on the table's "
                    "fit: True/False, partial if the fit has no divergence of sigma_y; (DST line) an F_A 0.3 curve "
                    "at phi >= 0.52 passing the C1 rule (True), DST not excluded only (partial), neither (False).",
                    pending=self.pending(dict(fa=0.3, n=500), dict(fa=0.0, n=500)))
        value, text = phi_max_check(self.curves, self.complete)
        v.checks.append(("phi_max", value))
        v.numbers.append(text)
        v.numbers += yield_brackets_text(self.curves, 0.3)
        info = self.diagram
        if info is None:
            v.checks.append(("phi_y^m < phi_J^0", None))
            v.reason = f"model diagram: {self.diagram_message}"
        else:
            ym, j0 = info.get("phi_y_m"), info.get("phi_J_0")
            v.checks.append(("phi_y^m < phi_J^0", "partial" if ym is None else ym < j0))
            v.numbers.append(f"model: phi_y^m = {ym}, phi_J^0 = {j0}, phi_J^mu = {info.get('phi_J_mu')}, "
                             f"phi_flow_max = {info.get('phi_flow_max')}, phi_C = {info.get('phi_C')}")
        dst = [dst_check(c, self.complete(c)) + (c,) for c in self.curves.values()
               if rt.close(c.fa, 0.3) and c.n == rt.DEFAULT_N and c.phi >= 0.52]
        values = [d[0] for d in dst if d[0] is not None]
        v.checks.append(("DST line", None if not values else True if True in values
                         else "partial" if "partial" in values else False))
        for value, text_, c in dst:
            if value in (True, "partial"):
                v.numbers.append(f"phi {c.phi:g}: {text_.split('; ')[-1]}")
        return v

    def c12(self):
        v = Verdict("C12", "N2 yields like the shear stress; independent of F_A at high stress", "Fig. S8",
                    "At phi 0.56 for each F_A in 0.3, 0.6, 0.75, 0.91: (yield) between the two lowest flowing "
                    f"points with -N2 > {Z:g} err, u = d ln(-N2)/d ln rate has u + {Z:g} err < 1 (a finite -N2 as "
                    f"the rate falls, not -N2 ~ rate): True; u - {Z:g} err >= 1: False; else partial; (high "
                    f"stress) at every stress >= {HIGH_STRESS:g} sigma0 where it and F_A 0 flow, -N2 agrees with "
                    f"F_A 0's within max({Z:g} err, a factor {COLLAPSE_FACTOR:g}) (all True, some partial, none "
                    "False).",
                    pending=self.pending(*[dict(phi=0.56, fa=fa, n=500) for fa in (0.0,) + COHESIVE]))
        ref = self.curve(0.56, 0.0)
        for fa in COHESIVE:
            curve = self.curve(0.56, fa)
            pts = [p for p in (curve.flowing() if curve else []) if -p.n2 > Z * p.n2_err]
            if len(pts) < 2:
                v.checks.append((f"F_A {fa:g} yield", None))
            else:
                a, b = pts[0], pts[1]
                u, err = rt.log_slope(a.rate, -a.n2, a.n2_err, b.rate, -b.n2, b.n2_err)
                v.checks.append((f"F_A {fa:g} yield", True if u + Z * err < 1 else False if u - Z * err >= 1
                                 else "partial"))
                v.numbers.append(f"F_A {fa:g}: u = {u:.2f} +- {err:.2f} (rate {a.rate:.3g}-{b.rate:.3g}, -N2 "
                                 f"{fmt(-a.n2, a.n2_err)} -> {fmt(-b.n2, b.n2_err)})")
            results, texts = [], []
            for p in (curve.flowing() if curve else []):
                q = next((q for q in (ref.flowing() if ref else []) if rt.close(q.stress, p.stress)), None)
                if p.stress < HIGH_STRESS or q is None or -p.n2 <= 0 or -q.n2 <= 0:
                    continue
                err = math.hypot(p.n2_err / p.n2, q.n2_err / q.n2)
                results.append(agree(math.log(p.n2 / q.n2), err))
                texts.append(f"{p.stress:.3g} sigma0: -N2 {fmt(-p.n2, p.n2_err)} vs {fmt(-q.n2, q.n2_err)}")
            v.checks.append((f"F_A {fa:g} high stress", share(results)))
            if texts:
                v.numbers.append(f"F_A {fa:g}: " + "; ".join(texts))
        return v

    def p1(self):
        v = Verdict("P1", f"phi_J^mu about {PAPER_PHI_J_MU} (mu = 1)", "Fig. 2 (model)",
                    f"`jamflow fit --procedure singh2018` on the table: |phi_J^mu - {PAPER_PHI_J_MU}| <= {Z:g} stderr.",
                    pending=self.pending(dict(fa=0.0, n=500)))
        fr = (self.fit or {}).get("frictional")
        if not fr:
            v.checks.append(("phi_J^mu", None))
            v.reason = f"fit: {self.fit_message}"
            return v
        x, err = fr["phi_J_mu"]["value"], fr["phi_J_mu"]["stderr"]
        v.checks.append(("phi_J^mu", abs(x - PAPER_PHI_J_MU) <= Z * err))
        v.numbers.append(f"phi_J^mu = {fmt(x, err, 4)}, phi_J^0 = {fmt(fr['phi_J_0']['value'], fr['phi_J_0']['stderr'], 4)}"
                         f" (chi2/dof {fr.get('chi2', math.nan):.3g}/{fr.get('dof', '?')})")
        return v

    def p2(self):
        v = Verdict("P2", f"Onset stress sigma_on about {PAPER_SIGMA_ON} at F_A 0", "Fig. 2a",
                    "The viscosity minimum of the phi 0.56, F_A 0 curve (where thickening begins) lies between its "
                    f"flowing neighbours (lo, hi); True if lo < {PAPER_SIGMA_ON} < hi; False if not, or if the minimum "
                    "is at an end of the complete curve.",
                    pending=self.pending(dict(phi=0.56, fa=0.0, n=500)))
        curve = self.curve(0.56, 0.0)
        flow = curve.flowing() if curve else []
        i = min(range(len(flow)), key=lambda k: flow[k].eta) if flow else None
        if i is None:
            v.checks.append(("sigma_on", None))
            return v
        if i == 0 or i == len(flow) - 1:
            v.checks.append(("sigma_on", self.absent(curve, False)))
            v.numbers.append(f"minimum eta_r at the {'lowest' if i == 0 else 'highest'} flowing stress "
                             f"{flow[i].stress:.3g} sigma0: no onset inside the curve")
            return v
        lo, hi = flow[i - 1].stress, flow[i + 1].stress
        v.checks.append(("sigma_on", lo < PAPER_SIGMA_ON < hi))
        v.numbers.append(f"minimum eta_r {fmt(flow[i].eta, flow[i].eta_err)} at {flow[i].stress:.3g} sigma0; "
                         f"sigma_on in ({lo:.3g}, {hi:.3g})")
        return v

    def p3(self):
        v = Verdict("P3", f"phi_max about {PAPER_PHI_MAX} at F_A 0.3", "Figs. 4, S9",
                    "The phi_max check of C11 (from the table); the model's phi_flow_max is given beside it.",
                    pending=self.pending(dict(fa=0.3, n=500)))
        value, text = phi_max_check(self.curves, self.complete)
        v.checks.append(("phi_max", value))
        v.numbers.append(text)
        if self.diagram:
            v.numbers.append(f"model phi_flow_max = {self.diagram.get('phi_flow_max')}")
        return v


def state_text(curve):
    return ", ".join(f"{p.stress:.3g} {p.state}" for p in curve.points)


def phi_max_check(curves, complete=lambda curve: True):
    """(value, text) of the phi_max bracket at F_A 0.3 (rule in Claims.c11); a curve without flow counts
    as phi_n only when `complete(curve)`."""
    fa03 = sorted((c for c in curves.values() if rt.close(c.fa, 0.3) and c.n == rt.DEFAULT_N),
                  key=lambda c: c.phi)
    flows = [c.phi for c in fa03 if c.flowing()]
    if not flows or max(c.phi for c in fa03) < 0.6:
        return None, "phi_max: no F_A 0.3 curve at phi >= 0.6 yet"
    phi_f = max(flows)
    above = [c.phi for c in fa03 if c.phi > phi_f and len(c.points) >= 3 and not c.flowing() and complete(c)]
    if not above:
        return ("partial" if phi_f >= PAPER_PHI_MAX - 0.01 else None), \
            f"phi_max > {phi_f:g} (flows there; no larger phi without flow probed)"
    phi_n = min(above)
    return (phi_f - 0.01 < PAPER_PHI_MAX <= phi_n + 0.01), f"phi_max in ({phi_f:g}, {phi_n:g}]"


def yield_brackets_text(curves, fa):
    out = []
    for c in sorted(curves.values(), key=lambda c: c.phi):
        if rt.close(c.fa, fa) and c.n == rt.DEFAULT_N:
            b = rt.yield_bracket(c)
            if b:
                out.append(f"phi {c.phi:g}: sigma_y in ({b[0]:.3g}, {b[1]:.3g}) sigma0 (sigma_hat "
                           f"({b[0] / (1 + fa):.3g}, {b[1] / (1 + fa):.3g}))")
    return out


# ---------------------------------------------------------------- the document

def markdown(verdicts, table_path, fit_note):
    lines = ["# Verdicts: the paper's claims from our runs", "",
             f"Generated by `tools/reproduction.py verdicts` from `{table_path}` (do not edit by hand; rerun it).",
             "Rules: tools/reproduction_verdicts.py and docs/reproduction.md, section \"Figures and verdicts\". "
             f"Error bars are standard errors; comparisons at {Z:g} of them. A verdict is `pending` while a check has "
             "no data, and carries \"preliminary\" while a curve it reads is incomplete in the campaign.",
             f"Model fit: {fit_note}", "", summary_table(verdicts), ""]
    for v in verdicts:
        lines += [f"## {v.id}: {v.claim}", "", f"- figure: {v.figure}", f"- rule: {v.rule}",
                  "- checks: " + (", ".join(f"{n} = {value_text(x)}" for n, x in v.checks) or "-")]
        lines += [f"- from the table: {n}" for n in v.numbers] or ["- from the table: nothing yet"]
        if v.pending:
            lines.append(f"- pending: {v.pending}")
        if v.reason:
            lines.append(f"- no data because: {v.reason}")
        lines += [f"- **verdict: {v.verdict}**" + verdict_text(v, False)[len(v.verdict):], ""]
    return "\n".join(lines)


def summary_table(verdicts):
    rows = ["| claim | figure | verdict |", "|---|---|---|"]
    rows += [f"| {v.id} {v.claim} | {v.figure} | **{v.verdict}**{verdict_text(v, False)[len(v.verdict):]} |"
             for v in verdicts]
    return "\n".join(rows)


def verdict_text(v, detail=True):
    """The verdict with what it waits for: in full (detail) or with the part names only (summary table)."""
    owed = v.pending if detail else ", ".join(chunk.split(":")[0] for chunk in v.pending.split("; ") if chunk)
    if v.verdict == "pending":
        text = "pending" + (f" (so far {v.so_far})" if v.so_far else "")
        text += f"; parts {owed}" if owed else ""
        return text + ("; model fit refused" if v.reason and not detail else f"; {v.reason}" if v.reason else "")
    return v.verdict + (f" (preliminary; still to come: {owed})" if owed else "")


def value_text(x):
    return {True: "yes", False: "no", "partial": "partly", None: "no data"}[norm(x)]
