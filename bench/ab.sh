#!/bin/bash
# Interleaved A/B of two engine_bench binaries (the machine is shared and its load drifts, so
# the two are alternated run after run and compared by their medians of CPU-time rates).
#   bench/ab.sh SYSTEM SCALE REPS BIN_A BIN_B [more engine_bench options, e.g. --n 500]
# Prints each binary's collisions per CPU-second, run by run, their medians and B/A.
set -euo pipefail
if [ $# -lt 5 ]; then
  echo "usage: $0 SYSTEM SCALE REPS BIN_A BIN_B [engine_bench options]" >&2
  exit 2
fi
sys=$1; scale=$2; reps=$3; a=$4; b=$5; shift 5
for _ in $(seq "$reps"); do
  for bin in "$a" "$b"; do
    echo "$bin $("$bin" --only "$sys" --scale "$scale" "$@" | /usr/bin/python3 -c \
      'import json, sys; print(json.loads(sys.stdin.readline())["collisions_per_cpu_second"])')"
  done
done | /usr/bin/python3 -c '
import statistics, sys
runs = {}
for line in sys.stdin:
    name, rate = line.rsplit(" ", 1)
    runs.setdefault(name, []).append(float(rate))
(na, ra), (nb, rb) = runs.items()
for n, r in ((na, ra), (nb, rb)):
    print("%s: %s  median %.3g" % (n, " ".join("%.3g" % x for x in r), statistics.median(r)))
print("B/A (medians): %.3f" % (statistics.median(rb) / statistics.median(ra)))'
