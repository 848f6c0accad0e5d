#!/usr/bin/python3
"""The verdict rules of tools/reproduction_verdicts.py on hand-made tables (tests/fixtures/reproduction/):

- reproduced.csv is built so that every claim's rule holds, not_reproduced.csv so that every rule fails,
  sparse.csv (two points) so that every claim waits for the campaign parts named in its fixture campaign
  (tests/fixtures/reproduction/campaigns: r1 phi 0.56, r2 phi 0.60, r3 F_A 0.3 at phi 0.62, 0.635, r5 N 2000);
  the model results the rules read (fit.json, diagram.json keys) are the hand-made model_*.json.
- The numbers behind the rules are worked out here from the fixture values, not by the code under test:
  e.g. C1's segment of reproduced.csv between 1 and 10 sigma0 (eta 40 -> 800, 2 % errors) has
  s = log10(800/40) = 1.30103 and err = 0.02 sqrt(2)/ln 10 = 0.012284.
- The CLI writes verdicts.md and verdicts.json and embeds the summary table between the markers.
usage: test_verdict_rules.py SOURCE_DIR WORK_DIR
"""
import json
import math
import os
import subprocess
import sys

source, work = sys.argv[1:3]
sys.path.insert(0, os.path.join(source, "tools"))
import reproduction_table as rt  # noqa: E402
import reproduction_verdicts as rv  # noqa: E402

FIXTURES = os.path.join(source, "tests", "fixtures", "reproduction")
CAMPAIGNS = os.path.join(FIXTURES, "campaigns")
IDS = [f"C{i}" for i in range(1, 13)] + ["P1", "P2", "P3"]
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    failures += not ok


def near(a, b, tol=1e-4):
    return abs(a - b) <= tol * max(1.0, abs(b))


def claims(table, model=None):
    curves = rt.curves(rt.read_rows(os.path.join(FIXTURES, table)))
    m = {}
    if model:
        with open(os.path.join(FIXTURES, model)) as f:
            m = json.load(f)
    return rv.Claims(curves, rt.Campaign(CAMPAIGNS), m.get("fit"), "no fit", m.get("free_fit"), "no fit",
                     m.get("diagram"), "no diagram"), curves


# --- the numbers the rules stand on, by hand
curves = claims("reproduced.csv")[1]
f0 = rt.find(curves, 0.56, 0.0)
seg = [s for s in f0.segments() if near(s.lo.stress, 1) and near(s.hi.stress, 10)][0]
check(near(seg.slope, math.log10(20)) and near(seg.err, 0.02 * math.sqrt(2) / math.log(10)),
      f"C1 segment 1-10 sigma0: s = {seg.slope:.5f} (1.30103), err = {seg.err:.6f} (0.012284), kind {seg.kind}")
check(seg.kind == "dst", "s - 2 err > 0 and s + 2 err >= 1: a DST segment")
cst = [s for s in f0.segments() if near(s.lo.stress, 0.1)][0]  # eta 20 -> 40: s = log10 2 = 0.30103
check(near(cst.slope, math.log10(2)) and cst.kind == "cst", f"segment 0.1-1 sigma0: s = {cst.slope:.5f} (0.30103), cst")
thin = [s for s in rt.find(curves, 0.56, 0.3).segments() if near(s.lo.stress, 0.1)][0]  # 200 -> 50
check(near(thin.slope, math.log10(0.25)) and thin.kind == "thinning", f"F_A 0.3, 0.1-1 sigma0: s = {thin.slope:.5f} "
      "(-0.60206), thinning")
check(rt.yield_bracket(rt.find(curves, 0.56, 0.3)) == (0.01, 0.1), "F_A 0.3 yield bracket (0.01, 0.1)")
# C7: F_A 0.3 at sigma 10 is sigma_hat 10/1.3 = 7.6923, between the F_A 0 points 1 (eta 40) and 10 (800):
# w = ln 7.6923 / ln 10 = 0.88606, eta_0 = exp(0.11394 ln 40 + 0.88606 ln 800) = 568.7
w = math.log(10 / 1.3) / math.log(10)
eta0 = math.exp((1 - w) * math.log(40) + w * math.log(800))
got = rv.interpolate(f0, 10 / 1.3)
check(near(got[0], eta0) and near(eta0, 568.7, 1e-3), f"C7 interpolation at sigma_hat 7.69: {got[0]:.1f} ({eta0:.1f})")
# Two seeds: 10 +- 1 and 12 +- 1 -> mean 11, error (1/sqrt 2) sqrt(chi2/dof = 2) = 1
mean, err = rt.weighted([10, 12], [1, 1])
check(near(mean, 11) and near(err, 1), f"two seeds combined: {mean} +- {err} (11 +- 1)")
# Campaign: 25 + 25 points at phi 0.56 and 0.60, 6 at F_A 0.3 above, 6 at N 2000; all in reproduced.csv
camp = rt.Campaign(CAMPAIGNS)
check(len(camp.expected) == 62, f"fixture campaign plans {len(camp.expected)} points (62)")
check(camp.pending(curves, [{}]) == "", "reproduced.csv holds every planned point")

# --- every rule holds on reproduced.csv, fails on not_reproduced.csv
for table, model, want in (("reproduced.csv", "model_reproduced.json", "reproduced"),
                           ("not_reproduced.csv", "model_not_reproduced.json", "not")):
    for v in claims(table, model)[0].all():
        check(v.verdict == want and not v.pending, f"{table}: {v.id} {v.verdict} ({want}); checks "
              + ", ".join(f"{n}={rv.value_text(x)}" for n, x in v.checks))

# Specific numbers of the verdicts (worked out from the fixture values)
result = {v.id: v for v in claims("reproduced.csv", "model_reproduced.json")[0].all()}
# C9: N 500 err/eta 0.02, strain 2 -> p = 0.028284; N 2000 0.01, strain 1 -> 0.01: ratio 0.354
check(any("p_2000/p_500 = 0.35" in n for n in result["C9"].numbers), "C9 spread ratio 0.35")
# C10: shares 20/200, 90/300, 180/400, 700/1000
check([n.split("c = ")[1][:5] for n in result["C10"].numbers] == ["0.100", "0.300", "0.450", "0.700"],
      "C10 contact shares 0.1, 0.3, 0.45, 0.7")
# C4: flowing up to 1, jammed from 10
check(any("sigma_sj in (1, 10)" in n for n in result["C4"].numbers), "C4 sigma_sj in (1, 10)")
# C11 / P3: F_A 0.3 flows at 0.62, not at 0.635
check(any("phi_max in (0.62, 0.635]" in n for n in result["C11"].numbers), "C11 phi_max in (0.62, 0.635]")
# C12 F_A 0.3: -N2 0.01 -> 0.02 while the rate goes 0.1/200 -> 1/50: u = ln 2/ln 40 = 0.188
check(any(n.startswith("F_A 0.3: u = 0.19") for n in result["C12"].numbers), "C12 u = 0.19 at F_A 0.3")

# C9 without a strain column: the spread has no data (pending, saying why), not a "not"
rows = rt.read_rows(os.path.join(FIXTURES, "reproduced.csv"))
for r in rows:
    r["strain"] = math.nan
c9 = rv.Claims(rt.curves(rows), camp).c9()
check(c9.verdict == "pending" and "strain" in c9.reason, f"C9 without strains: {c9.verdict} ({c9.reason})")

# --- missing data: pending, with the parts that would supply it
for v in claims("sparse.csv")[0].all():
    check(v.verdict == "pending", f"sparse.csv: {v.id} pending ({v.verdict})")
owed = {v.id: v.pending for v in claims("sparse.csv")[0].all()}
check(owed["C4"].startswith("r2:") and "r5" in owed["C9"] and "r3" in owed["C11"] and "(2/5)" in owed["C1"],
      f"parts named: C1 '{owed['C1']}', C4 '{owed['C4']}'")
# C1 on the incomplete curve: no DST segment yet is a wait, not a "not"
check(claims("sparse.csv")[0].c1().checks[0][1] is None, "an absence on an incomplete curve has no verdict")

# --- boundaries for Fig. 4: the flow curves' brackets and the files of `jamflow boundary`
curve = rt.Curve(0.6, 0.3, rt.DEFAULT_N, [rt.Point(0.01, "unyielded", 1), rt.Point(0.03, "unyielded", 1),
                                          rt.Point(0.1, "flowing", 1), rt.Point(10.0, "flowing", 1),
                                          rt.Point(30.0, "shear_jammed", 1), rt.Point(100.0, "shear_jammed", 1)])
check(rt.yield_bracket(curve) == (0.03, 0.1), f"yield bracket {rt.yield_bracket(curve)} = (0.03, 0.1)")
check(rt.jam_bracket(curve) == (10.0, 30.0), f"jam bracket {rt.jam_bracket(curve)} = (10, 30)")
flows_only = rt.Curve(0.56, 0.0, rt.DEFAULT_N, [rt.Point(1.0, "flowing", 1), rt.Point(10.0, "flowing", 1)])
check(rt.jam_bracket(flows_only) is None and rt.yield_bracket(flows_only) is None, "no arrest: no brackets")
found = rt.read_boundaries(os.path.join(FIXTURES, "boundaries"))
check([(b.kind, b.phi, b.fa, b.interval, b.runs, b.seeds) for b in found]
      == [("yield", 0.58, 0.3, (0.02, 0.03), 6, 2), ("jam", 0.58, 0.3, (12.0, None), 3, 1)],
      f"boundary files read: {found}")
check(rt.read_boundaries(os.path.join(FIXTURES, "no-such-folder")) == [], "no boundary folder: none")

# --- a second seed at a planned stress: present only once the table's point combines two seeds
seeds_dir = os.path.join(work, "seed_campaigns")
os.makedirs(seeds_dir, exist_ok=True)
for name, sweep in (("r1_one.toml", '"shear.stress" = [0.1, 1.0]'),
                    ("r6_two.toml", '"particles.seed" = [2]\n"shear.stress" = [0.1]')):
    with open(os.path.join(seeds_dir, name), "w") as f:
        f.write(f'[campaign]\nname = "{name[:-5]}"\n[sweep]\n"particles.volume_fraction" = [0.56]\n'
                f'"attraction.contact_force" = [0.3]\n{sweep}\n')
camp2 = rt.Campaign(seeds_dir)
one_seed = {(0.56, 0.3, 500): rt.Curve(0.56, 0.3, 500, [rt.Point(0.1, "flowing", 1), rt.Point(1.0, "flowing", 1)])}
two_seeds = {(0.56, 0.3, 500): rt.Curve(0.56, 0.3, 500, [rt.Point(0.1, "mixed", 2), rt.Point(1.0, "flowing", 1)])}
check(camp2.missing(one_seed) == {("r6", 0.56, 0.3, 500): (0, 1)},
      f"seed 2 missing while the point has one seed: {camp2.missing(one_seed)}")
check(camp2.missing(two_seeds) == {}, f"complete with two seeds: {camp2.missing(two_seeds)}")

# --- the command line: files, JSON, embedding
os.makedirs(work, exist_ok=True)
doc = os.path.join(work, "doc.md")
with open(doc, "w") as f:
    f.write("# head\n\n<!-- verdicts:begin -->\nold table\n<!-- verdicts:end -->\n\n## tail\n")
out = os.path.join(work, "verdicts.md")
p = subprocess.run([sys.executable, os.path.join(source, "tools", "reproduction.py"), "verdicts", "--table",
                    os.path.join(FIXTURES, "reproduced.csv"), "--campaigns", CAMPAIGNS, "--jamflow",
                    os.path.join(work, "no-jamflow"), "--out", out, "--embed", doc], capture_output=True, text=True)
check(p.returncode == 0, f"reproduction.py verdicts exit {p.returncode} {p.stderr.strip()}")
if p.returncode == 0:
    data = json.load(open(os.path.join(work, "verdicts.json")))
    got = {v["id"]: v["verdict"] for v in data["verdicts"]}
    check(sorted(got) == sorted(IDS), f"verdicts.json has {sorted(got)}")
    # Without a jamflow binary the model checks have no data: C8 and P1 wait, C11 so far reproduced
    check(got["C8"] == "pending" and got["P1"] == "pending" and got["C1"] == "reproduced",
          f"no fit: C8 {got['C8']}, P1 {got['P1']}, C1 {got['C1']}")
    text = open(doc).read()
    check("old table" not in text and "| C1 " in text and text.startswith("# head") and text.endswith("## tail\n"),
          "summary table embedded between the markers, the rest kept")
    md = open(out).read()
    check(all(f"## {i}:" in md for i in IDS) and md.count("- rule: ") == len(IDS), "verdicts.md: a rule per claim")
p = subprocess.run([sys.executable, os.path.join(source, "tools", "reproduction.py"), "verdicts", "--table",
                    os.path.join(work, "missing.csv"), "--out", out], capture_output=True, text=True)
check(p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, f"missing table: exit {p.returncode}, one line")

print(f"{failures} failure(s)")
sys.exit(1 if failures else 0)
