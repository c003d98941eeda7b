#!/usr/bin/env bash
# The engine's scalar forms (src/engine/simd.hpp) against its SSE2 forms: builds engine_bench
# with -DGRANSHEAR_NO_SIMD=ON into build-nosimd and compares its trajectories with those of
# build/bench/engine_bench (bench/same_trajectory.sh: 8 short runs, state hashes and event
# counts). Exit status 0 only if they are identical. Run after scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
if [ ! -x build/bench/engine_bench ]; then
  echo "test-no-simd: build/bench/engine_bench is missing; run scripts/build.sh first" >&2
  exit 2
fi
cmake -S . -B build-nosimd -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DGRANSHEAR_NO_SIMD=ON -DGRANSHEAR_BUILD_TESTS=OFF
cmake --build build-nosimd -j "$jobs" --target engine_bench
bash bench/same_trajectory.sh build/bench/engine_bench build-nosimd/bench/engine_bench
