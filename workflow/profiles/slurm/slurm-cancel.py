#!/usr/bin/env python3
"""Snakemake 7 --cluster-cancel script for Slurm: slurm-cancel.py JOBID...

scancel for each job and for the jobs its run continues in (slurm_jobs.py): snakemake knows only
the first job of a run that took several job lengths. The cancelled runs write checkpoints
(SIGTERM) and resume on the next invocation. Standard library only.
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import slurm_jobs  # noqa: E402


def main():
    ids = []
    for arg in sys.argv[1:]:
        for jobid in slurm_jobs.chain(arg.split(";")[0].strip()):
            if jobid not in ids:
                ids.append(jobid)
    if not ids:
        return 0
    # Ended jobs of a chain make scancel complain; that is fine.
    subprocess.run(["scancel", *ids], stderr=subprocess.DEVNULL)
    return 0


if __name__ == "__main__":
    sys.exit(main())
