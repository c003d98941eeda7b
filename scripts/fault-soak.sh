#!/usr/bin/env bash
# The long, opt-in version of the SIGKILL fault test (issue 8; the figures of RELIABILITY.md):
# many more kills over a longer run, the kill statistics written as JSON.
#
#   scripts/fault-soak.sh [KILLS [SCALE [SEED]]]     defaults: 300 kills, production x4, seed 7
#
# Uses GRANSHEAR_EXECUTABLE, else build-rel/apps/granshear, else build/apps/granshear. Writes
# fault-soak-<seed>.json in the current directory. Every kill is followed by `granshear run
# --resume`; at the end the outputs must equal those of the uninterrupted run.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
kills=${1:-300}
scale=${2:-4}
seed=${3:-7}
exe=${GRANSHEAR_EXECUTABLE:-}
for cand in "$here/build-rel/apps/granshear" "$here/build/apps/granshear"; do
  [[ -z $exe && -x $cand ]] && exe=$cand
done
[[ -n $exe ]] || { echo "fault-soak: no granshear executable (build first)" >&2; exit 1; }
report=$(pwd)/fault-soak-$seed.json
start=$(date +%s)
GRANSHEAR_EXECUTABLE=$exe GRANSHEAR_FAULT_KILLS=$kills GRANSHEAR_FAULT_SCALE=$scale \
  GRANSHEAR_FAULT_SEED=$seed GRANSHEAR_FAULT_REPORT=$report \
  /usr/bin/python3 "$here/tests/cli/test_faults.py" Kills
echo "fault-soak: $kills kills, production x$scale, seed $seed: passed in $(($(date +%s) - start)) s; figures in $report"
