#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (issue 8; CI runs this).
#
#   scripts/test-sanitizers.sh [ctest arguments]      e.g. scripts/test-sanitizers.sh -R Checkpoint
#
# Configures build-asan with -DGRANSHEAR_SANITIZE=ON (-fsanitize=address,undefined,
# -fno-sanitize-recover=undefined: any UB report fails the test), builds only the unit-test
# executables (tests/unit/*_test.cpp, target unit_tests) and runs ctest -L unit. Leak checking
# is on. Build directory and job count: GRANSHEAR_ASAN_BUILD_DIR (default build-asan),
# GRANSHEAR_JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${GRANSHEAR_ASAN_BUILD_DIR:-build-asan}
jobs=${GRANSHEAR_JOBS:-$(nproc 2>/dev/null || echo 2)}

# -O1 -g1 (line tables): what ASan recommends, and a sixth of the compile time of -O2 -g with the
# sanitizers on (28 s against 172 s for engine_restart_test.cpp, measured 2026-12-18), which
# keeps CI within its budget; stack traces keep file and line.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANSHEAR_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DGRANSHEAR_BUILD_BENCH=OFF -DGRANSHEAR_BUILD_PYTHON=OFF -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null


export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

echo "test-sanitizers: building the unit-test programs in $build (ASan + UBSan)"
# One target for all of them (tests/CMakeLists.txt): a list of targets would build serially.
cmake --build "$build" -j "$jobs" --target unit_tests
ctest --test-dir "$build" -L unit --output-on-failure -j "$jobs" "$@"
