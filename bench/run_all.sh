#!/bin/bash
# Run the whole issue-6 benchmark table and print it as a Markdown table.
#   bench/run_all.sh [--quick] [--build DIR] [--out FILE]
# --quick: a tenth of the collisions (minutes instead of ~half an hour on a 2-vCPU machine).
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
    --build) build="$2"; shift ;;
    --out) out="$2"; shift ;;
    *) echo "usage: $0 [--quick] [--build DIR] [--out FILE]" >&2; exit 2 ;;
  esac
  shift
done
bin="$build/bench/engine_bench"
if [ ! -x "$bin" ]; then
  echo "no $bin: configure and build first, e.g." >&2
  echo "  cmake -S $here/.. -B $build && cmake --build $build --target engine_bench" >&2
  exit 1
fi
echo "# $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) CPUs), $(${CXX:-c++} --version | head -1)"
echo "# $bin ${args[*]:-}"
"$bin" "${args[@]}" | tee "$out" >&2
python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print("| system | N | n sigma^3 | alpha | a | collisions/CPU-s | target | ns/collision | events/coll (coll, stale, cross) | pair tests/coll | bytes/particle |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for r in rows:
    e = r["events_per_collision"]
    print(f"| {r['system']} | {r['N']} | {r['density']:.3g} | {r['alpha']:g} | {r['shear_rate']:g} | "
          f"{r['collisions_per_cpu_second']:.3g} | {r.get('target_collisions_per_cpu_second', 0):.2g} | "
          f"{r['ns_per_collision']:.0f} | {e['total']:.2f} ({e['collision']:.0f}, {e['stale']:.2f}, {e['cell_crossing']:.2f}) | "
          f"{r['pair_tests_per_collision']:.1f} | {r['bytes_per_particle']:.0f} |")
PY
