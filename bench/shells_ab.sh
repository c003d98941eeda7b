#!/bin/bash
# Interleaved A/B of the cell engine and the neighbour-shell engine (docs/engine.md) in one
# engine_bench binary: cell run, shell run, again, REPS times; medians of collisions per CPU
# second, their ratio, and the shell engine's pair tests, shell exits and list length per
# collision beside the cell engine's pair tests and cell crossings.
#   bench/shells_ab.sh BIN SYSTEM SCALE REPS [engine_bench options for both, e.g. --density 0.95]
# Options for the shell engine only (--skin, --span) go after a literal --: BIN ... -- --skin 0.4
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 BIN SYSTEM SCALE REPS [options for both] [-- options for the shell engine]" >&2
  exit 2
fi
bin=$1; sys=$2; scale=$3; reps=$4; shift 4
both=(); shell=()
while (($#)); do
  if [ "$1" = "--" ]; then shift; shell=("$@"); break; fi
  both+=("$1"); shift
done
for _ in $(seq "$reps"); do
  for kind in cells shells; do
    extra=()
    [ "$kind" = shells ] && extra=(--shells "${shell[@]}")
    echo "$kind $("$bin" --only "$sys" --scale "$scale" "${both[@]}" "${extra[@]}" | /usr/bin/python3 -c \
      'import json, sys; d = json.loads(sys.stdin.readline()); e = d["events_per_collision"]
print(d["collisions_per_cpu_second"], d["pair_tests_per_collision"], e["cell_crossing"], d["shell_neighbours"])')"
  done
done | /usr/bin/python3 -c '
import statistics, sys
runs, extra = {}, {}
for line in sys.stdin:
    f = line.split()
    runs.setdefault(f[0], []).append(float(f[1]))
    extra[f[0]] = f[2:]
med = {k: statistics.median(r) for k, r in runs.items()}
for k, r in runs.items():
    print("%-6s %s  median %.3g  pair tests %s, exits %s, list %s per collision" %
          (k, " ".join("%.3g" % x for x in r), med[k], *extra[k]))
print("shells/cells (medians): %.3f" % (med["shells"] / med["cells"]))'
