#!/usr/bin/env bash
# Soak test (issue 8; not in CI): at least 1e9 collisions of the sheared study system (N = 13500,
# n = 0.25, alpha = 0.7, energy-balance shear) in segments, checking after every segment that no
# spheres overlap, that momentum is conserved and that the energy bookkeeping is exact
# (tools/soak.cpp). Runs at nice 19; resumable: run it again with the same DIR to continue.
#
#   scripts/soak.sh [DIR [COLLISIONS [SEGMENT]]]      defaults: soak-run, 1e9, 1e7
#   extra arguments for granshear_soak via SOAK_ARGS, e.g. SOAK_ARGS="--N 500 --melt 1e5"
#
# Builds granshear_soak in the main build directory (build/, configured Release if it is not
# yet) unless GRANSHEAR_SOAK is set to a built granshear_soak. One line per segment on stdout
# (and DIR/soak.log); the figures in DIR/soak.json. Measured: 2.6e5 - 5.3e5 sheared
# collisions per CPU second at N = 13500 on a shared 2-core EPYC, i.e. 30 - 65 CPU minutes
# for 1e9 (RELIABILITY.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-soak-run}
collisions=${2:-1e9}
segment=${3:-1e7}
exe=${GRANSHEAR_SOAK:-}
if [[ -z $exe ]]; then
  if [[ ! -f $root/build/CMakeCache.txt ]]; then
    cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release \
      -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
  fi
  cmake --build "$root/build" -j 2 --target granshear_soak
  exe=$root/build/tools/granshear_soak
fi
mkdir -p "$dir"
resume=()
[[ -f $dir/soak_state.bin ]] && resume=(--resume)
# shellcheck disable=SC2086
nice -n 19 "$exe" --out "$dir" --collisions "$collisions" --segment "$segment" \
  "${resume[@]}" ${SOAK_ARGS:-} 2>&1 | tee -a "$dir/soak.log"
rc=${PIPESTATUS[0]}
echo "soak: exit $rc; figures in $dir/soak.json"
exit "$rc"
