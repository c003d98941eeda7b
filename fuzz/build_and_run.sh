#!/usr/bin/env bash
# Build and run the libFuzzer targets (issue 8): the configuration parser, the checkpoint reader
# and the XYZ state reader, under AddressSanitizer + UndefinedBehaviorSanitizer.
#
#   fuzz/build_and_run.sh --ci            build, then 45 s per target (CI; FUZZ_SECONDS overrides)
#   fuzz/build_and_run.sh --long SECONDS  build, then SECONDS per target (the reported runs)
#   fuzz/build_and_run.sh --build         build and make the seed corpora only
#   options: --only TARGET (fuzz_config, fuzz_checkpoint or fuzz_xyz), --jobs N (build jobs)
#
# Needs clang-14 and libclang-rt-14-dev (Debian 12). Build directory: build-fuzz (or
# GRANSHEAR_FUZZ_BUILD_DIR). Seeds: examples/*.toml, generated checkpoints and XYZ files
# (make_seeds), and the checkpoint and a snapshot of a tiny real run when a granshear
# executable is found (GRANSHEAR_EXECUTABLE, build-rel/, build/). The growing corpus is kept in
# BUILD/corpus/TARGET between runs; crashes go to BUILD/artifacts/ and fail the script.
# A summary (target, seconds, executions, exec/s, corpus, coverage) is printed and written to
# BUILD/fuzz-summary.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${GRANSHEAR_FUZZ_BUILD_DIR:-$root/build-fuzz}
mode=""
seconds=${FUZZ_SECONDS:-45}
jobs=2
only=""
while (($#)); do
  case "$1" in
    --ci) mode=run ;;
    --long) mode=run; seconds=$2; shift ;;
    --build) mode=build ;;
    --only) only=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "build_and_run: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ -n $mode ]] || { sed -n '2,17p' "$0"; exit 2; }

cc=$(command -v clang-14 || command -v clang || true)
cxx=$(command -v clang++-14 || command -v clang++ || true)
[[ -n $cxx ]] || { echo "build_and_run: clang++ not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 1; }

cmake -S fuzz -B "$build" -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" >/dev/null
cmake --build "$build" -j "$jobs"

# --- seed corpora -------------------------------------------------------------------------------
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds/fuzz_config" "$seeds/fuzz_checkpoint" "$seeds/fuzz_xyz"
cp examples/*.toml "$seeds/fuzz_config/"
"$build/make_seeds" "$build/generated-seeds" >/dev/null
cp "$build"/generated-seeds/checkpoint/*.bin "$seeds/fuzz_checkpoint/"
cp "$build"/generated-seeds/xyz/*.xyz "$seeds/fuzz_xyz/"
exe=${GRANSHEAR_EXECUTABLE:-}
for cand in "$root/build-rel/apps/granshear" "$root/build/apps/granshear"; do
  [[ -z $exe && -x $cand ]] && exe=$cand
done
if [[ -n $exe && -x $exe ]]; then
  tiny=$build/tiny-run
  rm -rf "$tiny" "$tiny.toml"
  cat > "$tiny.toml" <<'EOF'
[system]
N = 108
density = 0.25
seed = 9
[[stage]]
name = "melt"
alpha = 1.0
collisions = 3000
[[stage]]
name = "production"
alpha = 0.7
tc = 1e-4
shear_rate = "energy-balance"
collisions = 3000
[output]
every_collisions = 1000
snapshot_every_collisions = 3000
EOF
  if "$exe" run "$tiny.toml" --out "$tiny" --quiet; then
    cp "$tiny/checkpoint.bin" "$seeds/fuzz_checkpoint/real_run.bin"
    cp "$tiny/config.toml" "$seeds/fuzz_config/real_run_config.toml"
    cp "$(ls "$tiny"/snapshots/*.xyz | tail -1)" "$seeds/fuzz_xyz/real_run.xyz"
    echo "build_and_run: seeds include a real run by $exe"
  fi
fi
[[ $mode == build ]] && { echo "build_and_run: built in $build, seeds in $seeds"; exit 0; }

# --- runs ---------------------------------------------------------------------------------------
declare -A maxlen=([fuzz_config]=8192 [fuzz_checkpoint]=32768 [fuzz_xyz]=8192)
declare -A dict=([fuzz_config]=fuzz/toml.dict [fuzz_checkpoint]="" [fuzz_xyz]=fuzz/xyz.dict)
mkdir -p "$build/artifacts"
summary=$build/fuzz-summary.txt
printf "%-16s %8s %12s %9s %8s %8s %s\n" target seconds executions exec/s corpus cov result \
  | tee "$summary"
status=0
for t in fuzz_config fuzz_checkpoint fuzz_xyz; do
  [[ -n $only && $only != "$t" ]] && continue
  corpus=$build/corpus/$t
  mkdir -p "$corpus"
  log=$build/$t.log
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="${maxlen[$t]}"
        -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-")
  [[ -n ${dict[$t]} ]] && args+=(-dict="$root/${dict[$t]}")
  start=$(date +%s)
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     "$build/$t" "${args[@]}" "$corpus" "$seeds/$t" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log and $build/artifacts/)"
    status=1
  fi
  elapsed=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  files=$(find "$corpus" -type f | wc -l)
  printf "%-16s %8s %12s %9s %8s %8s %s\n" "$t" "$elapsed" "${execs:-?}" "${rate:-?}" "$files" \
    "${cov:-?}" "$result" | tee -a "$summary"
done
exit $status
