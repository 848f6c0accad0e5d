#!/bin/bash
# Runs a benchmark on a quiet machine while campaigns are running in the background: every
# process whose command line matches PATTERN is stopped (SIGSTOP) for the duration of CMD and
# continued afterwards, even if CMD fails. This script, its ancestors (whose command lines
# contain the pattern too) and CMD itself are never stopped. Timings then measure CMD alone;
# the load average printed by the benchmarks still shows the paused work (it decays over
# minutes).
#   bench/quiet.sh PATTERN CMD...     e.g.  bench/quiet.sh 'jamflow[^ ]* run .*runs/' python3 bench/engine_bench.py steps ...
set -u
pattern=${1:?usage: quiet.sh PATTERN CMD...}
shift
ancestors=" "
pid=$$
while [ "$pid" -gt 1 ]; do
  ancestors+="$pid "
  pid=$(ps -o ppid= -p "$pid" | tr -d ' ')
  [ -n "$pid" ] || break
done
pids=""
for p in $(pgrep -f "$pattern" || true); do
  [[ "$ancestors" == *" $p "* ]] || pids+="$p "
done
[ -n "$pids" ] && kill -STOP $pids
trap '[ -n "$pids" ] && kill -CONT $pids 2>/dev/null' EXIT
sleep 3  # let the paused work leave the cores
"$@"
