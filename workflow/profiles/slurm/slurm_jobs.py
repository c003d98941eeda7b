"""The job records shared by slurm-submit.py, slurm-status.py and slurm-cancel.py.

Snakemake 7 runs the three scripts in the sweep directory and gives the status and cancel scripts
only a Slurm job id. What they need to know about a job beyond Slurm's memory (which forgets an
ended job after MinJobAge) is kept in logs/slurm/jobs/<jobid>.json, written at submission:

    {"jobid": "123", "rule": "run", "id": "<run id>", "marker": "runs/<id>/done",
     "rundir": "runs/<id>", "sbatch": [<sbatch options>], "script": "logs/slurm/jobs/<..>.sh",
     "continued_as": null, "collisions": null}

A run that used up its job length checkpoints and continues in a new job with the same job
script; the record of the old job then names the new one (continued_as), so the job id snakemake
holds stays valid for status and cancel however many job lengths the run takes (docs/cluster.md).
Standard library only: these scripts run with whatever python3 is on PATH.
"""
import json
import os
import subprocess
import sys

JOBS_DIR = os.path.join("logs", "slurm", "jobs")
# Exit status of workflow/scripts/run_one.sh when the job length is used up and the run wrote a
# checkpoint to continue from (EX_TEMPFAIL): the job is continued, not failed.
CONTINUE_EXIT = 75
# Slurm states of a job that has not ended yet.
LIVE_STATES = {"PENDING", "CONFIGURING", "COMPLETING", "RUNNING", "SUSPENDED", "REQUEUED",
               "RESIZING", "REQUEUE_HOLD", "REQUEUE_FED", "SIGNALING", "STAGE_OUT", "STOPPED",
               "RESV_DEL_HOLD", "POWER_UP_NODE"}


def say(message):
    print(f"[{os.path.basename(sys.argv[0])}] {message}", file=sys.stderr, flush=True)


def record_path(jobid):
    return os.path.join(JOBS_DIR, f"{jobid}.json")


def load(jobid):
    """The record of a job, or None for a job submitted some other way."""
    try:
        with open(record_path(jobid)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def save(rec):
    os.makedirs(JOBS_DIR, exist_ok=True)
    path = record_path(rec["jobid"])
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(rec, f, indent=1)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)  # readers never see half a record


def chain(jobid):
    """The job ids from jobid to the job the run continues in now (at least [jobid])."""
    ids = [jobid]
    rec = load(jobid)
    while rec and rec.get("continued_as") and rec["continued_as"] not in ids:
        ids.append(rec["continued_as"])
        rec = load(rec["continued_as"])
    return ids


def sbatch(options, script):
    """Submit script; returns the job id. Raises RuntimeError with sbatch's message."""
    cmd = ["sbatch", "--parsable", *options, script]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as e:
        raise RuntimeError(f"cannot run sbatch: {e}") from e
    jobid = out.stdout.strip().split(";")[0]  # "<id>" or "<id>;<cluster>"
    if out.returncode != 0 or not jobid.isdigit():
        raise RuntimeError(f"sbatch exited {out.returncode}: "
                           f"{(out.stderr or out.stdout).strip()}")
    return jobid


def run_state(rundir):
    """status.json's state and collisions of a run directory (None where unknown)."""
    try:
        with open(os.path.join(rundir, "status.json")) as f:
            s = json.load(f)
        return s.get("state"), s.get("collisions")
    except (OSError, ValueError, AttributeError):
        return None, None


def exit_code(rundir, jobid):
    """The exit status run_one.sh recorded for this job in RUNDIR/exit_codes, or None."""
    code = None
    try:
        with open(os.path.join(rundir, "exit_codes")) as f:
            for line in f:
                parts = line.split()
                if len(parts) >= 2 and parts[0] == jobid and parts[1].lstrip("-").isdigit():
                    code = int(parts[1])
    except OSError:
        pass
    return code
