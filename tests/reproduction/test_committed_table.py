#!/usr/bin/python3
"""Smoke test: `tools/reproduction.py figures` and `verdicts` run on the committed table
(docs/reproduction/flow_curves.csv) and write every expected file: the PNG of each figure the table can
feed, captions.md naming each of them, verdicts.md with a rule and a verdict for every claim, and
verdicts.json. Uses the built jamflow for the fit, the diagram and the force profile; no display (Agg).
usage: test_committed_table.py JAMFLOW SOURCE_DIR WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

jamflow, source, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
tool = os.path.join(source, "tools", "reproduction.py")
table = os.path.join(source, "docs", "reproduction", "flow_curves.csv")
PNG = ["fig1_eta_vs_stress.png", "fig2_eta_vs_sigma_hat.png", "fig3_contributions_FA0.3_0.91.png",
       "fig4_state_diagram_FA0.3.png", "figS1_force_profile.png", "figS2_eta_vs_rate.png",
       "figS3_errorbars_N500_N2000.png", "figS5_contributions_FA0.6_0.75.png", "figS6_hb_parameters_FA0.3.png",
       "figS8_N2_vs_rate.png", "figS9_FA0.3_flow_curves.png"]
IDS = [f"C{i}" for i in range(1, 13)] + ["P1", "P2", "P3"]
VERDICTS = {"reproduced", "partly", "not", "pending"}
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    failures += not ok


env = dict(os.environ, MPLBACKEND="Agg")
env.pop("DISPLAY", None)
figures = os.path.join(work, "figures")
p = subprocess.run([sys.executable, tool, "figures", "--table", table, "--out", figures, "--jamflow", jamflow],
                   capture_output=True, text=True, env=env)
check(p.returncode == 0, f"figures: exit {p.returncode} {p.stderr.strip()[-300:]}")
for name in PNG:
    path = os.path.join(figures, name)
    ok = os.path.isfile(path) and open(path, "rb").read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 5000
    check(ok, f"{name} is a PNG ({os.path.getsize(path) if os.path.isfile(path) else 0} bytes)")
captions = open(os.path.join(figures, "captions.md")).read() if os.path.isfile(os.path.join(figures, "captions.md")) else ""
check(all(f"`{name}`" in captions for name in PNG), "captions.md names every figure")
fit = os.path.join(figures, "fit")
check(os.path.isfile(os.path.join(fit, "fit.json")) or os.path.isfile(os.path.join(fit, "refused.txt")),
      "fit/ holds fit.json or the fit's refusal")

out = os.path.join(work, "verdicts.md")
p = subprocess.run([sys.executable, tool, "verdicts", "--table", table, "--out", out, "--jamflow", jamflow],
                   capture_output=True, text=True, env=env)
check(p.returncode == 0, f"verdicts: exit {p.returncode} {p.stderr.strip()[-300:]}")
md = open(out).read() if os.path.isfile(out) else ""
check(all(f"## {i}:" in md for i in IDS) and md.count("- rule: ") == len(IDS), "verdicts.md: every claim with its rule")
data = json.load(open(os.path.join(work, "verdicts.json"))) if os.path.isfile(os.path.join(work, "verdicts.json")) else {}
got = {v["id"]: v["verdict"] for v in data.get("verdicts", [])}
check(sorted(got) == sorted(IDS) and set(got.values()) <= VERDICTS, f"verdicts.json: {got}")
check(all(v["pending"] or v["verdict"] != "pending" or v["reason"] for v in data.get("verdicts", [])),
      "every pending verdict says what it waits for")
# Not a failure (the lead harvests new rows before rerunning the commands), but said:
committed = os.path.join(source, "docs", "reproduction", "verdicts.md")
if os.path.isfile(committed) and open(committed).read() != md:
    print("note: docs/reproduction/verdicts.md is not what the committed table gives; rerun "
          "tools/reproduction.py figures and verdicts (docs/reproduction.md, 'Figures and verdicts')")
print(f"{failures} failure(s)")
sys.exit(1 if failures else 0)
