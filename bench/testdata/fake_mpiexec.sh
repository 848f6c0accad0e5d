#!/usr/bin/env bash
# Stand-in launcher for the scaling-script smoke test: drops "-n P" and runs the command once.
set -euo pipefail
[[ "$1" == "-n" ]] || { echo "fake_mpiexec: expected -n P first" >&2; exit 2; }
shift 2
exec "$@"
