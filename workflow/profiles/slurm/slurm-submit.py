#!/usr/bin/env python3
"""Snakemake 7 `cluster` command for Slurm: slurm-submit.py [sbatch options] JOBSCRIPT.

Submits JOBSCRIPT with `sbatch --parsable` and the options, prints the job id (what snakemake
passes to slurm-status.py and slurm-cancel.py) and keeps what those need to know about the job
after Slurm has forgotten it in logs/slurm/jobs/<jobid>.json, with a copy of the job script (to
continue a long run in a new job; slurm_jobs.py). Standard library only.
"""
import json
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import slurm_jobs  # noqa: E402


def properties(jobscript):
    """The job's properties, which snakemake writes into the job script's second line."""
    with open(jobscript) as f:
        for line in f:
            if line.startswith("# properties = "):
                return json.loads(line[len("# properties = "):])
    return {}


def main():
    if len(sys.argv) < 2:
        print("usage: slurm-submit.py [sbatch options] JOBSCRIPT", file=sys.stderr)
        return 2
    options, jobscript = sys.argv[1:-1], sys.argv[-1]
    props = properties(jobscript)
    run_id = props.get("wildcards", {}).get("id", "")
    outputs = props.get("output", [])
    rundir = props.get("params", {}).get("rundir", "")
    os.makedirs(slurm_jobs.JOBS_DIR, exist_ok=True)
    # The job script lives in snakemake's temporary directory, gone when snakemake ends: keep a
    # copy for a continuation.
    fd, script = tempfile.mkstemp(prefix="submit-", suffix=".sh", dir=slurm_jobs.JOBS_DIR)
    os.close(fd)
    shutil.copyfile(jobscript, script)
    os.chmod(script, 0o755)
    try:
        jobid = slurm_jobs.sbatch(options, script)
    except RuntimeError as e:
        os.unlink(script)
        slurm_jobs.say(f"the job of {props.get('rule', 'rule ?')} {run_id} was not submitted: {e}"
                       " (it never ran, so it has no log; fix the sbatch options in the profile or"
                       " the sweep file's [resources] and run the sweep again)")
        return 1
    kept = os.path.join(slurm_jobs.JOBS_DIR, f"{jobid}.sh")
    os.replace(script, kept)
    slurm_jobs.save({"jobid": jobid, "rule": props.get("rule", ""), "id": run_id,
                     "marker": outputs[0] if outputs else "", "rundir": rundir,
                     "sbatch": options, "script": kept, "continued_as": None,
                     "collisions": None})
    print(jobid)
    return 0


if __name__ == "__main__":
    sys.exit(main())
