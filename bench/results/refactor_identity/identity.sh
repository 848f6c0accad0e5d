#!/bin/bash
# Does a refactored jamflow behave as the one before it? Runs two given binaries (builds
# nothing) on the same short runs and compares what they wrote, then their command lines.
#   bench/results/refactor_identity/identity.sh REF_JAMFLOW NEW_JAMFLOW WORKDIR
# Runs (each with both binaries):
#   default_np1  scenes/default.toml --set shear.strain=0.05, 1 rank
#   default_np2  the same under mpiexec -np 2
#   cohesive_np1 scenes/cohesive.toml --set shear.strain=0.02 --set output.data_interval=0.002
#   cohesive_np2 the same under mpiexec -np 2
# then cmp of rheology.csv, summary.json without wall_seconds(_total) and version, and timings.json's
# keys and counts (all but the clock readings: seconds, and the busy/local imbalance). Then
# `--help` of every subcommand, bad inputs and a wall limit: stdout, stderr and exit code.
# Prints one line per check; exit 1 if any differs. MPIEXEC (default mpiexec) launches the
# 2-rank run.
set -u
[ $# -eq 3 ] || { echo "usage: $0 REF_JAMFLOW NEW_JAMFLOW WORKDIR" >&2; exit 2; }
root=$(cd "$(dirname "$0")/../../.." && pwd)
work=$(mkdir -p "$3" && cd "$3" && pwd)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_mpi_yield_when_idle=1 \
  OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
# Both binaries are called ./jamflow from their own folder, so that argv[0] (in CLI11's
# usage lines) is the same.
for side in ref new; do
  mkdir -p "$work/$side"
  ln -sfn "$(readlink -f "$([ $side = ref ] && echo "$1" || echo "$2")")" "$work/$side/jamflow"
done
failed=0
report() {  # report NAME same|differ
  echo "$1: $2"
  [ "$2" = same ] || failed=1
}

run_case() {  # run_case NAME RANKS SCENE [--set ...]
  local name=$1 np=$2 scene=$3
  shift 3
  for side in ref new; do
    rm -rf "$work/$side/$name"
    local launch=()
    [ "$np" -gt 1 ] && launch=(${MPIEXEC:-mpiexec} -np "$np")
    (cd "$work/$side" && "${launch[@]}" ./jamflow run "$root/$scene" "$@" --out "$name" --quiet) \
      > "$work/$side/$name.log" 2>&1
    echo "$side $name: exit $?"
  done
  if cmp -s "$work/ref/$name/rheology.csv" "$work/new/$name/rheology.csv"; then
    report "$name rheology.csv ($(($(wc -l < "$work/ref/$name/rheology.csv") - 1)) rows)" same
  else
    report "$name rheology.csv" differ
  fi
  python3 - "$work/ref/$name" "$work/new/$name" <<'PY' || failed=1
import json, sys
def load(d, f):
    return json.load(open(f"{d}/{f}"))
CLOCK = ("seconds", "wall_seconds", "busy", "local")  # measured times and their ratios
def shape(v):  # the key tree of timings.json, with every number that is not a clock reading
    if isinstance(v, dict):
        return {k: ("clock" if k in CLOCK else shape(x)) for k, x in v.items()}
    if isinstance(v, list):
        return [shape(x) for x in v]
    return v
def no_clock(s):  # wall_seconds and (from 854db93) wall_seconds_total are clock readings
    return {k: v for k, v in s.items() if not k.startswith("wall_seconds") and k != "version"}
ref, new = sys.argv[1], sys.argv[2]
ok = True
for f, key in (("summary.json", no_clock), ("timings.json", shape)):
    same = key(load(ref, f)) == key(load(new, f))
    print(f"{ref.rsplit('/', 1)[1]} {f} ({'without wall_seconds, version' if f == 'summary.json' else 'keys and counts'}): {'same' if same else 'differ'}")
    ok &= same
sys.exit(0 if ok else 1)
PY
}

run_case default_np1 1 scenes/default.toml --set shear.strain=0.05
run_case default_np2 2 scenes/default.toml --set shear.strain=0.05
run_case cohesive_np1 1 scenes/cohesive.toml --set shear.strain=0.02 --set output.data_interval=0.002
run_case cohesive_np2 2 scenes/cohesive.toml --set shear.strain=0.02 --set output.data_interval=0.002

cli_case() {  # cli_case NAME ARGS...: stdout, stderr and exit code of ./jamflow ARGS
  local name=$1
  shift
  for side in ref new; do
    (cd "$work/$side" && ./jamflow "$@" > "cli_$name.out" 2> "cli_$name.err"; echo "exit $?" > "cli_$name.code")
  done
  local what
  for what in out err code; do
    if ! cmp -s "$work/ref/cli_$name.$what" "$work/new/cli_$name.$what"; then
      report "cli $name ($(cat "$work/new/cli_$name.code"))" differ
      return
    fi
  done
  report "cli $name ($(cat "$work/new/cli_$name.code"))" same
}

cli_case help --help
for sub in run fit diagram collect force-profile campaign boundary; do cli_case "help_$sub" "$sub" --help; done
cli_case no_subcommand
cli_case unknown_subcommand frobnicate
cli_case run_no_scene run
cli_case run_unknown_option run "$root/scenes/default.toml" --bogus
cli_case run_bad_key run "$root/scenes/default.toml" --set shear.strain=-1 --out bad_key
cli_case run_missing_scene run no_such_scene.toml
cli_case run_both_starts run "$root/scenes/default.toml" --restart nowhere --continue-from nowhere
cli_case run_bad_petsc run "$root/scenes/default.toml" --out bad_petsc -- -ksp_type nonsense
cli_case run_wall_limit run "$root/scenes/default.toml" --set run.wall_limit=1e-6 --out wall_limit --quiet
cli_case fit_bad_procedure fit table.csv --procedure other
cli_case fit_missing_table fit no_such_table.csv
cli_case collect_missing collect no_such_run
cli_case force_profile_bad_radius force-profile --ai -1
cli_case force_profile_csv force-profile --attraction 0.5
cli_case boundary_missing_args boundary "$root/scenes/default.toml"
cli_case boundary_unknown_option boundary "$root/scenes/default.toml" --bogus
cli_case campaign_missing campaign no_such_campaign.toml
exit $failed
