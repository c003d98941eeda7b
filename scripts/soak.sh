#!/usr/bin/env bash
# Soak test (issue 8; not in CI): at least 1e9 collisions of the sheared study system (N = 13500,
# n = 0.25, alpha = 0.7, energy-balance shear) in segments, checking after every segment that no
# spheres overlap, that momentum is conserved and that the energy bookkeeping is exact
# (tools/soak.cpp). Runs at nice 19; resumable: run it again with the same DIR to continue.
#
#   scripts/soak.sh [DIR [COLLISIONS [SEGMENT]]]      defaults: soak-run, 1e9, 1e7
#   extra arguments for granshear_soak via SOAK_ARGS, e.g. SOAK_ARGS="--N 500 --melt 1e5"
#
# Builds tools/ into build-soak (cmake -S tools) unless GRANSHEAR_SOAK is set to a built
# granshear_soak. One line per segment on stdout (and DIR/soak.log); the figures in DIR/soak.json.
# About 1 hour of one core for 1e9 collisions at N = 13500.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-soak-run}
collisions=${2:-1e9}
segment=${3:-1e7}
exe=${GRANSHEAR_SOAK:-}
if [[ -z $exe ]]; then
  cmake -S "$root/tools" -B "$root/build-soak" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$root/build-soak" -j 2 --target granshear_soak
  exe=$root/build-soak/granshear_soak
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
