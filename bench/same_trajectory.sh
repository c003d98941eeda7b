#!/bin/bash
# Did an engine change alter any trajectory? Runs the same short benchmarks (every system, and
# small in-cache variants) with two engine_bench binaries and compares the state_hash of their
# final states (bits of all positions and velocities, the time and the collision count) and
# their event counts. Exit status 0 only if all are identical.
#   bench/same_trajectory.sh BIN_A BIN_B
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 BIN_A BIN_B" >&2
  exit 2
fi
runs() {
  local bin=$1
  for args in "--only dilute_elastic --scale 0.05" "--only dilute_sheared --scale 0.05" \
      "--only dense_elastic --scale 0.05" "--only phi049_elastic --scale 0.05" \
      "--only dilute_sheared --n 500 --scale 2" "--only dense_elastic --n 864 --scale 1" \
      "--only large_dilute_elastic --scale 0.02" "--only huge_dilute_sheared --scale 0.01"; do
    # shellcheck disable=SC2086
    "$bin" $args | /usr/bin/python3 -c 'import json, sys
d = json.loads(sys.stdin.readline())
print(d["system"], d["collisions"], d["events_per_collision"], d["pair_tests_per_collision"], d["state_hash"])'
  done
}
diff <(runs "$1") <(runs "$2") && echo "identical trajectories (8 runs)"
