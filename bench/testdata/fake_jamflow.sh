#!/usr/bin/env bash
# Stand-in for `jamflow run SCENE ... --out DIR --quiet` in the scaling-script smoke test:
# writes DIR/summary.json and DIR/timings.json with fixed numbers.
set -euo pipefail
out=""
while [[ $# -gt 0 ]]; do
  if [[ "$1" == "--out" ]]; then out="$2"; shift; fi
  shift
done
[[ -n "$out" ]] || { echo "fake_jamflow: --out missing" >&2; exit 2; }
mkdir -p "$out"
echo '{"status": "completed"}' >"$out/summary.json"
echo '{"phases": {"neighbour": 0.1, "halo": 0.2, "assembly": 0.3, "solve": 1.5, "stress": 0.05}, "cg_iterations": 321, "steps": 4}' >"$out/timings.json"
