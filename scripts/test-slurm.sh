#!/usr/bin/env bash
# A sweep on a real Slurm: a one-node cluster on this machine (slurm-wlm 22.05 and munge from
# Debian), the tiny sweep through the shipped Slurm profile (docs/cluster.md), checked against the
# same sweep run locally:
#   - every job runs with a job length of a few seconds (a third of the fastest run's CPU time in
#     the local sweep, 3 - 5 s, so that every run is cut however fast the machine), so runs checkpoint and
#     continue in new jobs (slurm-status.py) with restart-times = 0: continuing spends no retry;
#   - Slurm forgets ended jobs after 2 s (MinJobAge) and has no accounting (no sacct): the
#     status script must decide from the run directories;
#   - one job is cancelled (scancel) mid-run: that run fails, the sweep says so, and the rerun of
#     the same command resumes and completes it;
#   - every run's timeseries.csv is identical to the local sweep's.
#
#   scripts/test-slurm.sh [GRANSHEAR]     (default: build/apps/granshear)
# Needs root (it installs the packages and starts munged, slurmctld and slurmd, on free ports of
# 127.0.0.1, with their files in a temporary directory); skipped with a message otherwise. The
# daemons are stopped at the end, whatever happens. About 1 - 2 minutes on 2 cores.
set -euo pipefail
repo=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd)
exe=$(realpath -- "${1:-$repo/build/apps/granshear}")
t0=$SECONDS
step() { echo "== test-slurm [$((SECONDS - t0)) s] $*"; }

if [[ $(id -u) -ne 0 ]]; then
  echo "test-slurm: SKIPPED: needs root (installs slurm-wlm and munge, starts a one-node cluster)"
  exit 0
fi
[[ -x "$exe" ]] || { echo "test-slurm: no executable $exe (bash scripts/build.sh)" >&2; exit 1; }
command -v snakemake >/dev/null || { echo "test-slurm: snakemake missing (scripts/install-deps.sh)" >&2; exit 1; }

step "packages: slurm-wlm, munge"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  # Installing must not start system daemons (there is no init system to own them).
  made_policy=0
  if [[ ! -e /usr/sbin/policy-rc.d ]]; then
    printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
    chmod +x /usr/sbin/policy-rc.d
    made_policy=1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null 2>&1 ||
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null; }
  ((made_policy)) && rm -f /usr/sbin/policy-rc.d
fi

D=$(mktemp -d /tmp/granshear-slurm.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  set +e
  if [[ -n "${SLURM_CONF:-}" ]]; then scancel --quiet --full --partition=gs 2>/dev/null; fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null
  done
  [[ -f "$D/munged.pid" ]] && kill -TERM "$(cat "$D/munged.pid")" 2>/dev/null
  if ((rc != 0)); then
    echo "test-slurm: FAILED (exit $rc); daemon logs:" >&2
    tail -n 20 "$D"/slurmctld.log "$D"/slurmd.log 2>/dev/null >&2
    echo "test-slurm: files kept in $D" >&2
  else
    rm -rf -- "$D"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "test-slurm: FAIL: $*" >&2
  exit 1
}

step "one-node cluster in $D"
free_port() { /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
node=$(hostname -s)
mkdir -p "$D/state" "$D/spool"
head -c 1024 /dev/urandom >"$D/munge.key"
chmod 400 "$D/munge.key"
cat >"$D/slurm.conf" <<EOF
ClusterName=granshear-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$D/munge.sock
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
ReturnToService=2
# Forget ended jobs quickly, as a busy cluster does after its MinJobAge.
MinJobAge=2
KillWait=10
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=gs Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$D/slurm.conf
/usr/sbin/munged --force --socket="$D/munge.sock" --key-file="$D/munge.key" \
  --pid-file="$D/munged.pid" --log-file="$D/munged.log" --seed-file="$D/munge.seed"
slurmctld -D -f "$SLURM_CONF" >"$D/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >"$D/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do
  [[ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" == idle ]] && break
  sleep 0.2
done
[[ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" == idle ]] || fail "the node did not come up: $(sinfo 2>&1)"

# The tiny sweep, with productions long enough to be cut into several job lengths.
sed -e "s|^base = \"study_N500_alpha0.7.toml\"|base = \"$repo/examples/study_N500_alpha0.7.toml\"|" \
  -e 's|"stage.production.collisions=2e5"|"stage.production.collisions=6e6"|' \
  -e 's|"output.checkpoint_every_collisions=5e4"|"output.checkpoint_every_collisions=1e5"|' \
  -e 's|"output.every_collisions=2000"|"output.every_collisions=20000"|' \
  "$repo/examples/sweep_tiny.toml" >"$D/tiny.toml"
grep -q 'collisions=6e6' "$D/tiny.toml" && grep -q 'every_collisions=20000' "$D/tiny.toml" ||
  fail "examples/sweep_tiny.toml changed: adapt this test"
cd "$D"
export XDG_CACHE_HOME=$D/.cache
# snakemake 7 polls its jobs every 10 s, every second with CI=true.
export CI=true

step "reference: the same sweep locally"
"$exe" sweep tiny.toml --out "$D/local" --cores 2 >local.out 2>&1 || { cat local.out; fail "local sweep failed"; }

# Each run must need several job lengths: a third of the fastest local run, in whole seconds, but
# at least 3 s (a resumed run needs about 0.3 CPU s to start, and a job that ends before the run
# has advanced is, rightly, not continued) and at most 5 s.
fastest=$(sort -g local/runs/*/cpu_seconds | head -n 1)
job_seconds=$(awk -v t="$fastest" 'BEGIN { j = int(t / 3); print (j < 3 ? 3 : (j > 5 ? 5 : j)) }')
awk -v t="$fastest" -v j="$job_seconds" 'BEGIN { exit !(t > 1.5 * j) }' ||
  fail "the fastest local run took only $fastest CPU s: too short to cut into jobs of $job_seconds s"

step "through Slurm: job length $job_seconds s (fastest local run $fastest CPU s), restart-times 0, one job cancelled mid-run"
cp -r "$repo/workflow/profiles/slurm" "$D/profile"
sed -i 's/^restart-times: .*/restart-times: 0/' "$D/profile/config.yaml"
run() {
  GRANSHEAR_JOB_SECONDS=$job_seconds GRANSHEAR_STOP_MARGIN=0 \
    "$exe" sweep tiny.toml --out "$D/slurm" --profile "$D/profile" "$@"
}
run >first.out 2>&1 &
sweep_pid=$!
victim=N864_n0.25_a0.7_r2
jobid=
for _ in $(seq 1 600); do
  jobid=$(squeue -h -n "gs-$victim" -t RUNNING -o %i 2>/dev/null | head -n 1)
  [[ -n "$jobid" && -f "slurm/runs/$victim/checkpoint.bin" ]] && break
  jobid=
  kill -0 "$sweep_pid" 2>/dev/null || break
  sleep 0.1
done
[[ -n "$jobid" ]] || { cat first.out; fail "no running job of $victim with a checkpoint"; }
scancel "$jobid"
rc=0
wait "$sweep_pid" || rc=$?
[[ $rc -eq 1 ]] || { cat first.out; fail "the sweep with a cancelled job exited $rc, expected 1"; }
[[ ! -e "slurm/runs/$victim/done" ]] || fail "the cancelled run has a done marker"
finished=$(find slurm/runs -name done | wc -l)
[[ $finished -eq 3 ]] || { cat first.out; fail "$finished runs finished in the first invocation, expected 3"; }
grep -q "continues from its checkpoint in job" first.out ||
  { cat first.out; fail "no run was continued in a new job"; }
grep -q "^[0-9]* 75$" slurm/runs/*/exit_codes || fail "no job ended with the continue status 75"
grep -q "$victim" first.out || fail "the failed run is not named"

step "rerun: the cancelled run resumes and completes"
run >second.out 2>&1 || { cat second.out; fail "the rerun failed"; }
grep -q "resuming from" "slurm/logs/$victim.log" || fail "$victim was not resumed from its checkpoint"
[[ $(ls slurm/runs/*/done | wc -l) -eq 4 ]] || fail "not every run finished after the rerun"
[[ $(grep -c ',finished,' slurm/sweep.csv) -eq 4 ]] || fail "sweep.csv does not list 4 finished runs"
for d in local/runs/*/; do
  id=$(basename "$d")
  cmp -s "$d/timeseries.csv" "slurm/runs/$id/timeseries.csv" ||
    fail "$id: the Slurm sweep's timeseries.csv differs from the local sweep's"
done
jobs_run=$(ls slurm/logs/slurm/jobs/*.json | wc -l)
step "passed: $jobs_run Slurm jobs for 4 runs, results identical to the local sweep ($((SECONDS - t0)) s)"
