#!/usr/bin/env bash
# One run of a granshear sweep, called by workflow/Snakefile (rule run):
#   run_one.sh GRANSHEAR CONFIG RUNDIR DONE
# - RUNDIR/status.json says "finished": nothing is run, only the DONE marker is written
#   (a finished run is never redone, whatever snakemake decided);
# - RUNDIR/checkpoint.bin exists: `granshear run --resume RUNDIR` continues bit-exactly from it
#   (after SIGINT/SIGTERM, a Slurm time limit, or SIGKILL / node failure at the last periodic
#   checkpoint);
# - otherwise the run starts fresh (a directory left without a checkpoint is cleared first).
# DONE is written only when status.json says "finished". The CPU seconds of each attempt are
# appended to RUNDIR/cpu_seconds. Exit status: the run's (130 / 143 when it
# was stopped by a signal and wrote a checkpoint).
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

echo "[run_one] $(date '+%Y-%m-%d %H:%M:%S') on $(hostname): $dir"
st=$(state)
if [[ "$st" == finished ]]; then
  echo "[run_one] already finished; not run again"
elif [[ -f "$dir/checkpoint.bin" ]]; then
  echo "[run_one] resuming from $dir/checkpoint.bin (state: ${st:-unknown})"
  "$exe" run --resume "$dir" --quiet
else
  if [[ -n "$(ls -A -- "$dir" 2>/dev/null)" ]]; then
    echo "[run_one] $dir holds no checkpoint (state: ${st:-none}); starting it again"
  fi
  rm -rf -- "$dir"
  echo "[run_one] starting $config"
  "$exe" run "$config" --out "$dir" --quiet
fi
# CPU seconds (user + system) of this attempt's granshear process, appended to RUNDIR/cpu_seconds
# (one line per attempt; the aggregate sums them into the sweep's cost).
# (`times` itself, not in a pipeline or $(...): a subshell would report its own, empty, children.)
if [[ -d "$dir" ]]; then
  times > "$dir/.times"
  awk 'END { s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } printf "%.3f\n", s }' "$dir/.times" >> "$dir/cpu_seconds"
  rm -f -- "$dir/.times"
fi
st=$(state)
if [[ "$st" != finished ]]; then
  echo "[run_one] the run did not finish (state: ${st:-none})" >&2
  exit 1
fi
mkdir -p -- "$(dirname -- "$done")"
touch -- "$done"
echo "[run_one] $(date '+%Y-%m-%d %H:%M:%S') finished: $dir"
