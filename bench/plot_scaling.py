#!/usr/bin/python3
"""Strong- and weak-scaling figure from bench/results/{strong,weak}_scaling.csv.
usage: plot_scaling.py [--strong CSV] [--weak CSV] --out PNG"""
import argparse
import csv
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("--strong", default="bench/results/strong_scaling.csv")
p.add_argument("--weak", default="bench/results/weak_scaling.csv")
p.add_argument("--out", required=True)
a = p.parse_args()
strong = list(csv.DictReader(open(a.strong)))
weak = list(csv.DictReader(open(a.weak)))
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
for n in sorted({int(r["N"]) for r in strong}):
    rows = sorted((r for r in strong if int(r["N"]) == n), key=lambda r: int(r["ranks"]))
    ranks = [int(r["ranks"]) for r in rows]
    t1 = float(rows[0]["wall_per_step_s"])
    ax1.plot(ranks, [t1 / float(r["wall_per_step_s"]) for r in rows], "o-", label=f"N = {n}")
ax1.plot([1, 2], [1, 2], "k:", label="ideal")
ax1.set_xlabel("ranks"), ax1.set_ylabel("speed-up (wall time per step)"), ax1.legend()
ax1.set_title("strong scaling, phi = 0.56, sigma = 1")
rows = sorted(weak, key=lambda r: int(r["ranks"]))
ax2.plot([int(r["ranks"]) for r in rows], [1e3 * float(r["wall_per_step_s"]) for r in rows], "o-",
         label=f"{rows[0]['N_per_rank']} particles per rank")
ax2.set_xlabel("ranks"), ax2.set_ylabel("wall time per step (ms)"), ax2.legend()
ax2.set_title("weak scaling (ideal: flat)")
fig.tight_layout()
fig.savefig(a.out, dpi=120)
print("wrote", a.out)
