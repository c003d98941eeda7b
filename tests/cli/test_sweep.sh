#!/usr/bin/env bash
# End-to-end test of `granshear sweep` (issue 7): the tiny sweep (examples/sweep_tiny.toml, 4 short
# runs) through Snakemake on 2 cores, the aggregate (table, ensemble, plots), a second invocation
# that reruns nothing, a run stopped mid-way and then SIGKILLed that the next invocation resumes
# from its checkpoint (and finishes bit-identical to the uninterrupted run), a sweep stopped by
# SIGTERM that continues, the validation of sweep files (exit 2 naming key and value), partition
# and account per run, and the hint of a failed sweep (only logs that exist).
#
#   tests/cli/test_sweep.sh GRANSHEAR SCRATCH_DIR
# Exits non-zero on the first failure. About a minute on 2 cores.
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 GRANSHEAR SCRATCH_DIR" >&2
  exit 2
fi
exe=$(realpath -- "$1")
scratch=$2
repo=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/../.." && pwd)
tiny=$repo/examples/sweep_tiny.toml
PY=/usr/bin/python3
t0=$SECONDS

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
step() { echo "== [$((SECONDS - t0)) s] $*"; }

command -v snakemake >/dev/null || fail "snakemake is not on PATH"
[[ -x "$exe" ]] || fail "no executable $exe"
"$exe" sweep --help 2>&1 | grep -q -- "--aggregate" || fail "$exe has no sweep command (register_sweep_command not wired?)"
rm -rf -- "$scratch"
mkdir -p -- "$scratch"
scratch=$(realpath -- "$scratch")
cd -- "$scratch"
export XDG_CACHE_HOME=$scratch/.cache  # snakemake's source cache: keep the test self-contained

# ------------------------------------------------------------------------------------------------
step "validation: bad sweep files exit 2 naming the key, the value and what is allowed"
expect_error() {  # expect_error NAME PATTERN  (the sweep file is $scratch/NAME.toml)
  local rc=0
  "$exe" sweep "$scratch/$1.toml" --out "$scratch/bad_$1" --dry-run >"$1.out" 2>&1 || rc=$?
  [[ $rc -eq 2 ]] || { cat "$1.out"; fail "$1: exit $rc, expected 2"; }
  grep -q -- "$2" "$1.out" || { cat "$1.out"; fail "$1: message lacks '$2'"; }
  [[ ! -e "$scratch/bad_$1/runs.csv" ]] || fail "$1: an invalid sweep wrote a run table"
}
cat >bad_alpha.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alpha = [0.7, 1.3]
EOF
expect_error bad_alpha "grid.alpha\[1\] = 1.3 is out of range: must be in (0, 1\]"
cat >bad_key.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alphas = [0.7]
EOF
expect_error bad_key "unknown key 'grid.alphas'; allowed keys in \[grid\]: alpha, N, density, seeds (did you mean 'alpha'?)"
cat >bad_n.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
N = [500, 13000]
EOF
expect_error bad_n "system.N = 13000 is not valid for lattice 'fcc'"
cat >bad_stage.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
stage = "prod"
[grid]
alpha = [0.7]
EOF
expect_error bad_stage "sweep.stage = 'prod' is not a stage of"
cat >bad_time.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alpha = [0.7]
[resources]
time = "1:xx"
EOF
expect_error bad_time "resources.time = '1:xx' is not a time"
# Stability-map keys (docs/sweeps.md): [production], [melt], [[point]] arrays.
cat >bad_prod_key.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
[grid]
alpha = [0.7]
[production]
growth_time = 5
EOF
expect_error bad_prod_key "unknown key 'production.growth_time'; allowed keys in \[production\]: growth_times, liftup_times, min_time, max_time, samples_per_time, min_samples, max_samples (did you mean 'growth_times'?)"
cat >bad_prod_value.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
[grid]
alpha = [0.7]
[production]
max_time = -1
EOF
expect_error bad_prod_value "production.max_time = -1 is out of range: must be > 0"
cat >bad_point_n.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
[[point]]
alpha = 0.7
N = [500, 4001]
EOF
expect_error bad_point_n "point\[0\].N\[1\] = 4001: system.N = 4001 is not valid for lattice 'fcc': an fcc lattice holds N = 4 M^3 grains; nearest valid values: 4000 (M = 10) and 5324 (M = 11)"
cat >bad_density.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
[[point]]
alpha = 0.7
density = [0.25, 1.5]
EOF
expect_error bad_density "point\[0\].density\[1\] = 1.5 is out of range: must be in (0, 1.2\]"
cat >bad_melt.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
stage = "melt"
[melt]
reuse = true
[grid]
alpha = [0.7]
EOF
expect_error bad_melt "\[melt\] reuse = true needs a melt"
cat >bad_melt_key.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
[melt]
reuse = "yes"
[grid]
alpha = [0.7]
EOF
expect_error bad_melt_key "melt.reuse must be true or false, got string 'yes'"

cat >bad_partition.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alpha = [0.7]
[resources]
partition = "big nodes"
EOF
expect_error bad_partition "resources.partition = 'big nodes' is not a Slurm name: give 1 .. 64 letters, digits, '_', '.' or '-'"
cat >bad_when_key.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alpha = [0.7]
[[resources.when]]
N = 500
acount = "x"
EOF
expect_error bad_when_key "unknown key 'resources.when\[0\].acount'; allowed keys in \[resources.when\[0\]\]: N, alpha, density, cores, memory, time, partition, account (did you mean 'account'?)"

# ------------------------------------------------------------------------------------------------
step "partition and account per run in runs.csv (the Slurm profile passes them to sbatch)"
cat >accounts.toml <<EOF
[sweep]
base = "$repo/examples/study_N500_alpha0.7.toml"
[grid]
alpha = [0.7, 0.9]
[resources]
partition = "compute"
account = "proj-1"
[[resources.when]]
alpha = 0.9
partition = "long"
EOF
"$exe" sweep accounts.toml --out "$scratch/accounts" --cores 1 --dry-run >accounts.out 2>&1 ||
  { cat accounts.out; fail "dry run with partitions failed"; }
"$PY" - "$scratch/accounts/runs.csv" <<'EOF' || fail "partition/account columns of runs.csv"
import csv, sys
rows = {r["alpha"]: r for r in csv.DictReader(open(sys.argv[1], newline=""))}
assert rows["0.7"]["partition"] == "compute" and rows["0.7"]["account"] == "proj-1", rows
assert rows["0.9"]["partition"] == "long" and rows["0.9"]["account"] == "proj-1", rows
EOF

# ------------------------------------------------------------------------------------------------
step "a failed melt: the sweep names it with its log, and its production as never started"
cat >failing.toml <<EOF
[sweep]
base = "$repo/examples/stability_map_base.toml"
set = ["stage.melt.collisions=2e4", "output.h5md=false"]
[melt]
reuse = true
[production]
max_time = 5
[grid]
alpha = [0.7]
N = [500]
EOF
fd=$scratch/failing
"$exe" sweep failing.toml --out "$fd" --cores 1 --dry-run >failing0.out 2>&1 ||
  { cat failing0.out; fail "dry run of failing.toml failed"; }
mid=$(tail -n 1 "$fd/melts.csv" | cut -d, -f1)
prod=$(tail -n 1 "$fd/runs.csv" | cut -d, -f1)
mkdir -p "$fd/melts/$mid"
echo damaged >"$fd/melts/$mid/checkpoint.bin"  # its resume fails: the melt's job fails
rc=0
"$exe" sweep failing.toml --out "$fd" --cores 1 >failing.out 2>&1 || rc=$?
[[ $rc -eq 1 ]] || { cat failing.out; fail "a sweep with a failed melt exited $rc, expected 1"; }
grep -q "$mid (.*): see logs/melt_$mid.log" failing.out ||
  { cat failing.out; fail "the failed melt's log is not named"; }
grep -q "$prod (not started): never started, so it has no log" failing.out ||
  { cat failing.out; fail "the production that never started is not explained"; }
grep -q "logs/$prod.log" failing.out && { cat failing.out; fail "the hint names a log that does not exist"; }

# ------------------------------------------------------------------------------------------------
step "dry run: the run table is written, nothing runs"
"$exe" sweep "$tiny" --out "$scratch/dry" --cores 2 --dry-run >dry.out 2>&1 || { cat dry.out; fail "dry run failed"; }
[[ -f dry/runs.csv ]] || fail "dry run wrote no runs.csv"
[[ $(find dry/configs -name "*.toml" | wc -l) -eq 4 ]] || fail "dry run: expected 4 run configurations"
compgen -G "dry/runs/*/status.json" >/dev/null && fail "dry run started runs"
grep -Eq '^run +4( |$)' dry.out || { cat dry.out; fail "dry run: snakemake should plan 4 run jobs"; }

# ------------------------------------------------------------------------------------------------
step "first invocation: 4 runs through snakemake on 2 cores, then the aggregate"
sw=$scratch/sweep
"$exe" sweep "$tiny" --out "$sw" --cores 2 >first.out 2>&1 || { cat first.out; fail "first sweep failed"; }
[[ -f "$sw/sweep.csv" ]] || fail "no sweep.csv"
rows=$(($(wc -l <"$sw/sweep.csv") - 1))
[[ $rows -eq 4 ]] || fail "sweep.csv has $rows rows, expected 4"
header=$(head -n 1 "$sw/sweep.csv")
for col in id N density alpha replica seed state T_over_a2 a_star eta_star N1 N2 max_ux_thermal \
  max_uz_thermal max_n_over_floor measured_growth_rate verdict; do
  [[ ",$header," == *",$col,"* ]] || fail "sweep.csv lacks column $col"
done
[[ -f "$sw/ensemble.csv" ]] || fail "no ensemble.csv"
"$PY" - "$sw" <<'EOF' || fail "table or plot check failed"
import csv, math, sys
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.image as mpimg

d = Path(sys.argv[1])
runs = list(csv.DictReader(open(d / "sweep.csv", newline="")))
assert len(runs) == 4, len(runs)
for r in runs:
    assert r["state"] == "finished", (r["id"], r["state"])
    assert r["verdict"] in ("stable", "unstable"), r["verdict"]
    for k in ("T_over_a2", "a_star", "eta_star", "N1", "N2", "max_ux_thermal"):
        assert math.isfinite(float(r[k])), (r["id"], k, r[k])
seeds = [r["seed"] for r in runs]
assert len(set(seeds)) == 4, seeds

# The documented derived seed (docs/cluster.md).
M = (1 << 64) - 1
def splitmix64(x):
    x = (x + 0x9E3779B97F4A7C15) & M
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M
    return x ^ (x >> 31)
def fnv1a64(s):
    h = 0xCBF29CE484222325
    for c in s.encode():
        h = ((h ^ c) * 0x100000001B3) & M
    return h
for r in runs:
    key = f"N={r['N']},density={r['density']},alpha={r['alpha']},replica={r['replica']}"
    want = (splitmix64(splitmix64(1) ^ fnv1a64(key))) & ((1 << 53) - 1)
    assert int(r["seed"]) == want, (r["id"], r["seed"], want)

ens = list(csv.DictReader(open(d / "ensemble.csv", newline="")))
assert len(ens) == 3, len(ens)  # (500, 0.7), (500, 0.9), (864, 0.7) x 2 seeds
two = [e for e in ens if e["N"] == "864"]
assert len(two) == 1 and two[0]["analysed"] == "2", two
assert math.isfinite(float(two[0]["T_over_a2_sem"])), two[0]
for e in ens:
    assert float(e["theory_N_c"]) > 0 and float(e["theory_T_over_a2"]) > 0, e
theory = list(csv.DictReader(open(d / "theory_curves.csv", newline="")))
assert len(theory) > 50, len(theory)

for png in ("stability_diagram.png", "rheology.png"):
    p = d / png
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    img = mpimg.imread(p)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 300, (png, img.shape)
print("tables and plots ok")
EOF

# ------------------------------------------------------------------------------------------------
step "second invocation: nothing is rerun"
stamp() { stat -c '%Y.%y %n' "$sw"/runs/*/done "$sw"/runs/*/timeseries.csv "$sw"/sweep.csv "$sw"/configs/*.toml; }
stamp >before.txt
"$exe" sweep "$tiny" --out "$sw" --cores 2 >second.out 2>&1 || { cat second.out; fail "second sweep failed"; }
grep -q "Nothing to be done" second.out || { cat second.out; fail "the second invocation did something"; }
stamp >after.txt
diff before.txt after.txt >/dev/null || { diff before.txt after.txt; fail "files changed on the second invocation"; }

# ------------------------------------------------------------------------------------------------
step "a run stopped mid-way, then SIGKILLed while resuming, is resumed by the next invocation"
id=N500_n0.25_a0.7_r1
run=$sw/runs/$id
cp "$run/timeseries.csv" reference_timeseries.csv
cp "$run/summary.json" reference_summary.json
rm -rf -- "$run"
rc=0
"$exe" run "$sw/configs/$id.toml" --out "$run" --quiet --stop-at-collisions 60000 || rc=$?
[[ $rc -eq 143 ]] || fail "--stop-at-collisions: exit $rc, expected 143"
grep -q '"interrupted"' "$run/status.json" || fail "stopped run is not 'interrupted'"
[[ -f "$run/checkpoint.bin" ]] || fail "stopped run wrote no checkpoint"
# Continue it by hand and SIGKILL it once it is running (no chance to write anything more).
"$exe" run --resume "$run" --quiet &
pid=$!
for _ in $(seq 1 500); do
  grep -q '"running"' "$run/status.json" 2>/dev/null && break
  sleep 0.01
done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
grep -q '"finished"' "$run/status.json" && fail "the resumed run finished before it could be killed"
"$exe" sweep "$tiny" --out "$sw" --cores 2 >third.out 2>&1 || { cat third.out; fail "third sweep failed"; }
grep -Eq '^run +1( |$)' third.out || { cat third.out; fail "expected exactly one run job"; }
grep -q "resuming from" "$sw/logs/$id.log" || { cat "$sw/logs/$id.log"; fail "the run was not resumed from its checkpoint"; }
grep -q '"finished"' "$run/status.json" || fail "the resumed run did not finish"
[[ -f "$run/done" ]] || fail "no done marker after the resume"
cmp -s reference_timeseries.csv "$run/timeseries.csv" ||
  fail "the resumed run's timeseries.csv differs from the uninterrupted run's"
[[ "$sw/sweep.csv" -nt before.txt ]] || fail "the aggregate was not redone after the resumed run"
stamp >after3.txt
# Only the resumed run changed.
diff <(grep -v -e "/$id/" -e sweep.csv before.txt) <(grep -v -e "/$id/" -e sweep.csv after3.txt) >/dev/null ||
  fail "runs other than $id changed"

# ------------------------------------------------------------------------------------------------
step "SIGTERM to a running sweep: the runs checkpoint, the next invocation continues them"
sig=$scratch/sigterm
"$exe" sweep "$tiny" --out "$sig" --cores 2 >sig1.out 2>&1 &
spid=$!
started=0
for _ in $(seq 1 3000); do
  if grep -qs '"running"' "$sig"/runs/*/status.json; then
    started=1
    break
  fi
  sleep 0.01
done
[[ $started -eq 1 ]] || { kill -TERM "$spid" || true; fail "no run started within 30 s"; }
kill -TERM "$spid"
rc=0
wait "$spid" || rc=$?
[[ $rc -eq 143 ]] || { cat sig1.out; fail "stopped sweep: exit $rc, expected 143"; }
grep -qs '"interrupted"' "$sig"/runs/*/status.json || { cat sig1.out; fail "no run was interrupted with a checkpoint"; }
"$exe" sweep "$tiny" --out "$sig" --cores 2 >sig2.out 2>&1 || { cat sig2.out; fail "continuing the stopped sweep failed"; }
grep -qs "resuming from" "$sig"/logs/*.log || fail "no run of the stopped sweep was resumed"
[[ $(grep -c ',finished,' "$sig/sweep.csv") -eq 4 ]] || fail "the continued sweep did not finish all 4 runs"
# The runs of both sweeps are the same runs (same configurations and seeds): identical results.
for d in "$sw"/runs/*/; do
  cmp -s "$d/timeseries.csv" "$sig/runs/$(basename "$d")/timeseries.csv" ||
    fail "$(basename "$d"): the interrupted sweep's result differs from the uninterrupted one"
done

step "all sweep tests passed in $((SECONDS - t0)) s"
