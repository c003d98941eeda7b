#!/usr/bin/env python3
"""Snakemake 7 --cluster-status script for Slurm: prints running, success or failed for a job id.

Without it snakemake notices only jobs that end by themselves; a job killed by Slurm (time limit,
node failure, scancel, out of memory) would be waited for forever. Standard library only.
"""
import subprocess
import sys
import time

RUNNING = {"PENDING", "CONFIGURING", "COMPLETING", "RUNNING", "SUSPENDED", "REQUEUED",
           "RESIZING", "REQUEUE_HOLD", "REQUEUE_FED", "SIGNALING", "STAGE_OUT", "STOPPED"}


def sacct_state(jobid):
    out = subprocess.run(["sacct", "-j", jobid, "--format=State", "--noheader", "--parsable2",
                          "--allocations"], capture_output=True, text=True, timeout=30)
    lines = [ln.strip() for ln in out.stdout.splitlines() if ln.strip()]
    return lines[0].split()[0] if lines else ""


def scontrol_state(jobid):
    out = subprocess.run(["scontrol", "show", "job", jobid], capture_output=True, text=True,
                         timeout=30)
    for token in out.stdout.split():
        if token.startswith("JobState="):
            return token.split("=", 1)[1]
    return ""


def main():
    jobid = sys.argv[1].split(";")[0].strip()
    state = ""
    for attempt in range(5):
        try:
            state = sacct_state(jobid) or scontrol_state(jobid)
        except (OSError, subprocess.SubprocessError):
            state = ""
        if state:
            break
        time.sleep(2 + 2 * attempt)
    state = state.rstrip("+")
    if not state or state in RUNNING:
        print("running")  # unknown yet (accounting lags behind): ask again later
    elif state == "COMPLETED":
        print("success")
    else:  # FAILED, TIMEOUT, CANCELLED, NODE_FAIL, OUT_OF_MEMORY, PREEMPTED, BOOT_FAIL, DEADLINE
        print("failed")


if __name__ == "__main__":
    main()
