#!/usr/bin/env bash
# One run of a granshear sweep, called by workflow/Snakefile (rules run and melt):
#   run_one.sh GRANSHEAR CONFIG RUNDIR DONE
# - RUNDIR/status.json says "finished": nothing is run, only the DONE marker is written
#   (a finished run is never redone, whatever snakemake decided);
# - RUNDIR/checkpoint.bin exists: `granshear run --resume RUNDIR` continues bit-exactly from it
#   (after SIGINT/SIGTERM, a Slurm time limit, or SIGKILL / node failure at the last periodic
#   checkpoint);
# - otherwise the run starts fresh (a directory left without a checkpoint is cleared first,
#   unless a live run holds its run.lock: then nothing is touched and the exit status is 2).
# DONE is written only when status.json says "finished". The CPU seconds of each attempt are
# appended to RUNDIR/cpu_seconds, its exit status to RUNDIR/exit_codes ("<job> <status>", job =
# the Slurm job id or "local"; slurm-status.py reads it once Slurm has forgotten the job).
#
# Job length (docs/cluster.md): inside a Slurm job, or when GRANSHEAR_JOB_SECONDS is set, the run
# gets the job's remaining time less a margin (GRANSHEAR_STOP_MARGIN seconds; default a tenth of
# the remaining time, at least 60 s and at most 600 s, and at most half of it). When that is used
# up the run is sent SIGTERM, writes its checkpoint and this script exits 75 ("continue"): the
# Slurm profile then submits the same job again and the run resumes there, for as many job
# lengths as it needs, without spending a retry.
#
# Exit status: 0 finished; 75 job length used up, checkpoint written; otherwise the run's (130 /
# 143 when it was stopped by a signal and wrote a checkpoint).
set -euo pipefail
if [[ $# -ne 4 ]]; then
  echo "usage: run_one.sh GRANSHEAR CONFIG RUNDIR DONE" >&2
  exit 2
fi
exe=$1 config=$2 dir=$3 done=$4

state() {
  [[ -f "$dir/status.json" ]] || return 0
  sed -n 's/.*"state"[[:space:]]*:[[:space:]]*"\([a-z]*\)".*/\1/p' "$dir/status.json" | head -n 1
}

# A stop signal is handled by granshear run (checkpoint, exit 128 + signal); this shell only
# waits for it instead of dying first.
trap 'echo "[run_one] stop signal: waiting for the run to write its checkpoint"' INT TERM

readonly continue_exit=75
job=${SLURM_JOB_ID:-local}

# Seconds in a Slurm time ("MM:SS", "HH:MM:SS", "D-HH:MM:SS", as squeue %L prints it); empty for
# anything else (UNLIMITED, NOT_SET).
slurm_seconds() {
  local t=$1 d=0 s=0 f
  [[ "$t" =~ ^([0-9]+-)?[0-9]+(:[0-9]+){0,2}$ ]] || return 0
  if [[ "$t" == *-* ]]; then
    d=${t%%-*} t=${t#*-}
    [[ "$t" == *:* ]] || t="$t:00:00"  # D-HH
    [[ "$t" =~ ^[0-9]+:[0-9]+$ ]] && t="$t:00"  # D-HH:MM
  fi
  IFS=: read -ra f <<<"$t"
  for x in "${f[@]}"; do s=$((s * 60 + 10#$x)); done
  ((${#f[@]} == 1)) && s=$((s * 60))  # MM
  echo $((d * 86400 + s))
}

# The seconds this attempt may run, or empty for no limit.
budget() {
  local left=${GRANSHEAR_JOB_SECONDS:-} margin
  if [[ -z "$left" && "$job" != local ]] && command -v squeue >/dev/null; then
    left=$(slurm_seconds "$(squeue -h -j "$job" -o %L 2>/dev/null | head -n 1)")
  fi
  [[ "$left" =~ ^[0-9]+$ ]] || return 0
  margin=${GRANSHEAR_STOP_MARGIN:-}
  if [[ ! "$margin" =~ ^[0-9]+$ ]]; then
    margin=$((left / 10))
    ((margin < 60)) && margin=60
    ((margin > 600)) && margin=600
  fi
  ((margin > left / 2)) && margin=$((left / 2))
  echo $((left - margin > 1 ? left - margin : 1))
}

# granshear run, stopped by SIGTERM after the budget (timeout --foreground: it stays in our
# process group, so a stop signal to the group still reaches the run directly).
run_granshear() {
  if [[ -n "$limit" ]]; then
    timeout --foreground "$limit" "$exe" run "$@"
  else
    "$exe" run "$@"
  fi
}

echo "[run_one] $(date '+%Y-%m-%d %H:%M:%S') on $(hostname) (job $job): $dir"
limit=$(budget)
[[ -n "$limit" ]] && echo "[run_one] job length: the run is stopped with a checkpoint after $limit s"
st=$(state)
rc=0
if [[ "$st" == finished ]]; then
  echo "[run_one] already finished; not run again"
elif [[ -f "$dir/checkpoint.bin" ]]; then
  echo "[run_one] resuming from $dir/checkpoint.bin (state: ${st:-unknown})"
  run_granshear --resume "$dir" --quiet || rc=$?
else
  if [[ -n "$(ls -A -- "$dir" 2>/dev/null)" ]]; then
    # A run that has not yet written its first checkpoint still holds DIR/run.lock (flock):
    # clearing its directory would destroy a live run, so refuse as granshear run itself does.
    if [[ -f "$dir/run.lock" ]] && ! flock -n "$dir/run.lock" true; then
      echo "[run_one] $dir is being written by another granshear run ($(tr -d '\n' < "$dir/run.lock")); not touched" >&2
      exit 2
    fi
    echo "[run_one] $dir holds no checkpoint (state: ${st:-none}); starting it again"
  fi
  rm -rf -- "$dir"
  echo "[run_one] starting $config"
  run_granshear "$config" --out "$dir" --quiet || rc=$?
fi
# CPU seconds (user + system) of this attempt's granshear process, appended to RUNDIR/cpu_seconds
# (one line per attempt; the aggregate sums them into the sweep's cost).
# (`times` itself, not in a pipeline or $(...): a subshell would report its own, empty, children.)
if [[ -d "$dir" ]]; then
  times > "$dir/.times"
  awk 'END { s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } printf "%.3f\n", s }' "$dir/.times" >> "$dir/cpu_seconds"
  rm -f -- "$dir/.times"
fi
record() {  # record EXIT_STATUS, then exit with it
  [[ -d "$dir" ]] && echo "$job $1" >>"$dir/exit_codes"
  exit "$1"
}
st=$(state)
if [[ "$st" == finished ]]; then
  mkdir -p -- "$(dirname -- "$done")"
  touch -- "$done"
  echo "[run_one] $(date '+%Y-%m-%d %H:%M:%S') finished: $dir"
  record 0
fi
if [[ $rc -eq 124 && -f "$dir/checkpoint.bin" ]]; then  # timeout's status: the budget ran out
  echo "[run_one] $(date '+%Y-%m-%d %H:%M:%S') job length used up; checkpoint written (state:" \
    "${st:-none}); to be continued in a new job (exit $continue_exit)"
  record $continue_exit
fi
echo "[run_one] the run did not finish (state: ${st:-none}, exit status $rc)" >&2
record $((rc == 0 || rc == 124 ? 1 : rc))
