#!/usr/bin/env python3
"""Snakemake 7 --cluster-status script for Slurm: prints running, success or failed for a job id.

Slurm is asked only whether the job is still alive (scontrol, else sacct). Once it has ended, or
Slurm no longer knows it (scontrol forgets ended jobs after MinJobAge, and sites without
accounting have no sacct), the run directory decides, not Slurm's end state:

- its done marker exists, or its status.json says "finished" (the marker is then written):
  success, even when Slurm recorded TIMEOUT because the run finished just past the time limit;
- run_one.sh recorded exit status 75 for this job in RUNDIR/exit_codes (the job length was used
  up and the run wrote a checkpoint): the same job script is submitted again, the run resumes
  there, and the answer is running; the job record names the new job (slurm_jobs.py), so a run
  continues across any number of job lengths without spending a retry (restart-times);
- anything else: failed (snakemake then retries up to restart-times; the retry resumes from the
  checkpoint).

Jobs without a record (submitted without slurm-submit.py) are judged by Slurm's state alone.
GRANSHEAR_SLURM_FS_WAIT (seconds, default 10): how long to wait for an ended job's exit status to
show on a shared file system before calling it failed. Standard library only.
"""
import fcntl
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import slurm_jobs  # noqa: E402

GONE = "GONE"  # Slurm does not know the job (any more)


def scontrol_state(jobid):
    out = subprocess.run(["scontrol", "show", "job", "-o", jobid], capture_output=True,
                         text=True, timeout=30)
    if out.returncode != 0:
        if "Invalid job id" in out.stderr:
            return GONE
        return ""
    for token in out.stdout.split():
        if token.startswith("JobState="):
            return token.split("=", 1)[1]
    return ""


def sacct_state(jobid):
    out = subprocess.run(["sacct", "-j", jobid, "--format=State", "--noheader", "--parsable2",
                          "--allocations"], capture_output=True, text=True, timeout=30)
    if out.returncode != 0:
        return ""
    lines = [ln.strip() for ln in out.stdout.splitlines() if ln.strip()]
    return lines[0].split()[0] if lines else ""


def slurm_state(jobid):
    """Slurm's state of the job, GONE, or "" when Slurm cannot be asked right now."""
    for attempt in range(3):
        gone = False
        for query in (scontrol_state, sacct_state):
            try:
                state = query(jobid)
            except (OSError, subprocess.SubprocessError):
                state = ""
            if state == GONE:
                gone = True  # sacct may still remember it (and tell how it ended)
            elif state:
                return state.rstrip("+")
        if gone:
            return GONE
        time.sleep(1 + 2 * attempt)
    return ""


def continue_run(rec, collisions):
    """Submit the job script of rec again; returns the new job's record."""
    if rec.get("collisions") is not None and collisions is not None \
            and collisions <= rec["collisions"]:
        raise RuntimeError(f"it made no progress in job {rec['jobid']} (still {collisions} "
                           "collisions): give its jobs more time")
    jobid = slurm_jobs.sbatch(rec["sbatch"], rec["script"])
    new = dict(rec, jobid=jobid, continued_as=None, collisions=collisions)
    slurm_jobs.save(new)
    rec["continued_as"] = jobid
    slurm_jobs.save(rec)
    return new


def decide(rec, state):
    """success / failed / running for an ended (or forgotten) job with a record."""
    marker, rundir, jobid = rec.get("marker", ""), rec.get("rundir", ""), rec["jobid"]
    if marker and os.path.exists(marker):
        return "success"
    run, collisions = slurm_jobs.run_state(rundir) if rundir else (None, None)
    if run == "finished":
        # Finished, but the job ended before run_one.sh wrote the marker (time limit).
        os.makedirs(os.path.dirname(marker) or ".", exist_ok=True)
        with open(marker, "a"):
            pass
        return "success"
    code = slurm_jobs.exit_code(rundir, jobid) if rundir else None
    # A shared file system may show the job's last writes late: wait for them a little.
    deadline = time.monotonic() + float(os.environ.get("GRANSHEAR_SLURM_FS_WAIT", "10"))
    while code is None and rundir and time.monotonic() < deadline:
        time.sleep(2)
        code = slurm_jobs.exit_code(rundir, jobid)
    if code == slurm_jobs.CONTINUE_EXIT:
        try:
            new = continue_run(rec, collisions)
        except RuntimeError as e:
            slurm_jobs.say(f"run {rec.get('id')}: cannot continue after job {jobid}: {e}")
            return "failed"
        slurm_jobs.say(f"run {rec.get('id')}: job {jobid} used its time; the run continues from "
                       f"its checkpoint in job {new['jobid']}")
        return "running"
    how = state if state != GONE else "no longer known to Slurm"
    slurm_jobs.say(f"run {rec.get('id')}: job {jobid} ended ({how}, run_one.sh exit status "
                   f"{code if code is not None else 'not recorded'}, run state "
                   f"{run or 'unknown'}); see logs/{rec.get('id')}.log and "
                   f"logs/slurm/{rec.get('id')}-{jobid}.out")
    return "failed"


def status(jobid):
    ids = slurm_jobs.chain(jobid)
    rec = slurm_jobs.load(ids[-1])
    state = slurm_state(ids[-1])
    if not state or state in slurm_jobs.LIVE_STATES:
        return "running"  # alive, or Slurm unreachable for now: ask again later
    if state == "COMPLETED":
        return "success"  # snakemake itself waits (latency-wait) for the marker to show
    if rec is None:
        return "failed"
    # One decision at a time per job (a continuation must be submitted once).
    with open(slurm_jobs.record_path(rec["jobid"]) + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        rec = slurm_jobs.load(rec["jobid"])
        if rec.get("continued_as"):
            return status(rec["continued_as"])
        return decide(rec, state)


def main():
    if len(sys.argv) != 2:
        print("usage: slurm-status.py JOBID", file=sys.stderr)
        return 2
    print(status(sys.argv[1].split(";")[0].strip()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
