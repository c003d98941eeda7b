#!/bin/bash
# Run the whole issue-6 benchmark table and print it as a Markdown table.
#   bench/run_all.sh [--quick | --scale S] [--build DIR] [--out FILE]
# --quick: a tenth of the collisions (minutes instead of ~half an hour on a 2-vCPU machine);
# --scale S: S times the default numbers of collisions.
# DIR (default: build/ next to bench/) may be fresh or missing: it is then configured (Release).
# The JSON lines of engine_bench go to FILE (default: bench_results.jsonl in the current directory).
# CPU time is what is measured (the machines are shared); run it when the machine is quiet and
# repeat: figures on a loaded machine vary by +-20 %.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build="$here/../build"
out="bench_results.jsonl"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) args+=(--quick) ;;
    --scale) args+=(--scale "$2"); shift ;;
    --build) build="$2"; shift ;;
    --out) out="$2"; shift ;;
    *) echo "usage: $0 [--quick | --scale S] [--build DIR] [--out FILE]" >&2; exit 2 ;;
  esac
  shift
done
bin="$build/bench/engine_bench"
# A fresh (or missing) build directory is configured (Release); only engine_bench is built.
if [ ! -f "$build/CMakeCache.txt" ]; then
  echo "configuring $build (Release)" >&2
  launcher=()
  if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  cmake -S "$here/.." -B "$build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >&2
fi
cmake --build "$build" -j2 --target engine_bench >&2  # a no-op when up to date
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
flags=$(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:[A-Z]*=//p' "$build/CMakeCache.txt")
native=$(sed -n 's/^GRANSHEAR_NATIVE:[A-Z]*=//p' "$build/CMakeCache.txt")
echo "# $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) CPUs), $("${cxx:-c++}" --version | head -1), flags: ${flags} (GRANSHEAR_NATIVE=${native:-OFF})"
echo "# $bin ${args[*]:-}"
"$bin" "${args[@]}" | tee "$out" >&2
/usr/bin/python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print("| system | N | n sigma^3 | alpha | a | collisions/CPU-s | target | ns/collision | events/coll (coll, stale, cross) | stale fraction | pair tests/coll | bytes/particle |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for r in rows:
    e = r["events_per_collision"]
    print(f"| {r['system']} | {r['N']} | {r['density']:.3g} | {r['alpha']:g} | {r['shear_rate']:g} | "
          f"{r['collisions_per_cpu_second']:.3g} | {r.get('target_collisions_per_cpu_second', 0):.2g} | "
          f"{r['ns_per_collision']:.0f} | {e['total']:.2f} ({e['collision']:.0f}, {e['stale']:.2f}, {e['cell_crossing']:.2f}) | {r['stale_fraction']:.3f} | "
          f"{r['pair_tests_per_collision']:.1f} | {r['bytes_per_particle']:.0f} |")
PY
