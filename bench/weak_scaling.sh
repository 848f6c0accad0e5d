#!/usr/bin/env bash
# Weak scaling of `jamflow run`: fixed particles per rank (N = per-rank count x ranks), growing
# rank count. One run per rank count; wall time measured here, per-phase seconds from
# RUN/timings.json; rows go to a CSV with efficiency t_1/t_P against the smallest rank count
# (bench/collect_scaling.py). Ideal weak scaling keeps the wall time per step constant.
# Expectations from the partitioner alone: bench/results/decomposition_prediction.md.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(dirname "$here")"

usage() {
  cat <<USAGE
usage: bench/weak_scaling.sh [options] [-- extra k=v overrides]
  -j PATH    jamflow executable (default: \$JAMFLOW, else 'jamflow' on PATH)
  -s SCENE   scene file (default: $repo/scenes/default.toml)
  -p COUNT   particles per rank (default: 1000)
  -r LIST    rank counts, space or comma separated (default: "1 2"; e.g. -r "1 2 4 8 16 32")
  -o CSV     output table (default: $repo/bench/results/weak_scaling.csv; replaced)
  -w DIR     folder for the run outputs (default: \${TMPDIR:-/tmp}/jamflow_weak_scaling)
  -m CMD     MPI launcher (default: mpiexec; the rank flag -n is appended)
  -x K=V     extra --set override, repeatable (e.g. -x shear.strain=0.01 to keep runs short)
  -h         this text
Every run: MPI -n P jamflow run SCENE --set particles.count=(COUNT x P) [--set K=V ...] --out DIR --quiet
USAGE
}

jamflow="${JAMFLOW:-jamflow}"
scene="$repo/scenes/default.toml"
per_rank=1000
ranks="1 2"
csv="$repo/bench/results/weak_scaling.csv"
workdir="${TMPDIR:-/tmp}/jamflow_weak_scaling"
launcher="mpiexec"
sets=()
while getopts "j:s:p:r:o:w:m:x:h" opt; do
  case "$opt" in
    j) jamflow="$OPTARG" ;;
    s) scene="$OPTARG" ;;
    p) per_rank="$OPTARG" ;;
    r) ranks="${OPTARG//,/ }" ;;
    o) csv="$OPTARG" ;;
    w) workdir="$OPTARG" ;;
    m) launcher="$OPTARG" ;;
    x) sets+=(--set "$OPTARG") ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
for kv in "$@"; do sets+=(--set "$kv"); done

command -v "$jamflow" >/dev/null 2>&1 || { echo "weak_scaling: -j: jamflow executable '$jamflow' not found" >&2; exit 2; }
[[ -f "$scene" ]] || { echo "weak_scaling: -s: scene '$scene' does not exist" >&2; exit 2; }
for v in $per_rank $ranks; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "weak_scaling: -p/-r: '$v' is not a positive integer" >&2; exit 2; }
done

# One thread per rank: the timings must measure the MPI decomposition, not BLAS threads.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
# Open MPI refuses to start as root unless told (containers); harmless elsewhere.
if [[ $EUID -eq 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
mkdir -p "$workdir" "$(dirname "$csv")"
rm -f "$csv"
for p in $ranks; do
  n=$((per_rank * p))
  out="$workdir/N${n}_np${p}"
  rm -rf "$out"
  echo "weak_scaling: N=$n ranks=$p -> $out"
  start=$(date +%s.%N)
  rc=0
  $launcher -n "$p" "$jamflow" run "$scene" --set "particles.count=$n" ${sets[@]+"${sets[@]}"} --out "$out" --quiet \
    >"$workdir/N${n}_np${p}.log" 2>&1 || rc=$?
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')
  [[ $rc -eq 0 ]] || echo "weak_scaling: run failed (exit $rc), see $workdir/N${n}_np${p}.log" >&2
  /usr/bin/python3 "$here/collect_scaling.py" append --csv "$csv" --mode weak --n "$n" --ranks "$p" \
    --wall "$wall" --rc "$rc" --run-dir "$out"
done
/usr/bin/python3 "$here/collect_scaling.py" finish --csv "$csv"
echo "weak_scaling: wrote $csv"
