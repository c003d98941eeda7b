#!/usr/bin/env python3
"""The Slurm profile's scripts (workflow/profiles/slurm) against a fake Slurm.

scontrol, sacct, sbatch and scancel are small scripts whose answers the test sets, so every
decision of slurm-status.py is checked without a cluster (scripts/test-slurm.sh runs a real one):
a live job is running whatever its files say; once a job ended or Slurm forgot it, the run
directory decides (done marker, status.json "finished", run_one.sh's exit status 75 = continue in
a new job with the same script and options); a continued run is followed through its chain of
jobs by status and cancel; a run that makes no progress between two jobs fails; a refused
submission says that the run never ran and has no log.

    test_slurm_profile.py
"""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PROFILE = REPO / "workflow" / "profiles" / "slurm"

FAKE = {
    # Job states live in $FAKE/jobs/<id>; a missing file is a job Slurm has forgotten.
    "scontrol": """#!/bin/sh
f="$FAKE/jobs/$4"
[ -f "$f" ] || { echo "slurm_load_jobs error: Invalid job id specified" >&2; exit 1; }
echo "JobId=$4 JobName=x JobState=$(cat "$f") Reason=None"
""",
    "sacct": """#!/bin/sh
echo "Slurm accounting storage is disabled" >&2
exit 1
""",
    # New jobs run; the arguments of every submission are kept, one line each.
    "sbatch": """#!/bin/sh
[ -f "$FAKE/refuse" ] && { echo "sbatch: error: invalid partition specified: nosuch" >&2; exit 1; }
n=$(($(cat "$FAKE/next" 2>/dev/null || echo 0) + 1))
echo $n >"$FAKE/next"
echo RUNNING >"$FAKE/jobs/$n"
echo "$*" >>"$FAKE/submitted"
echo "$n"
""",
    "scancel": """#!/bin/sh
echo "$*" >>"$FAKE/cancelled"
""",
}


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fake, sweep = tmp / "fake", tmp / "sweep"
        (fake / "jobs").mkdir(parents=True)
        (fake / "bin").mkdir()
        for name, text in FAKE.items():
            p = fake / "bin" / name
            p.write_text(text)
            p.chmod(0o755)
        run_dir = sweep / "runs" / "R1"
        run_dir.mkdir(parents=True)
        env = dict(os.environ, FAKE=str(fake), PATH=f"{fake / 'bin'}:{os.environ['PATH']}",
                   GRANSHEAR_SLURM_FS_WAIT="0")

        def script(name, *args, expect=0):
            out = subprocess.run([sys.executable, str(PROFILE / name), *args], cwd=sweep, env=env,
                                 capture_output=True, text=True, timeout=60)
            assert out.returncode == expect, (name, args, out.returncode, out.stdout, out.stderr)
            return out.stdout.strip(), out.stderr

        def status(jobid):
            return script("slurm-status.py", jobid)

        def slurm(jobid, state=None):  # state None: Slurm forgets the job
            p = fake / "jobs" / jobid
            if state is None:
                p.unlink(missing_ok=True)
            else:
                p.write_text(state)

        def run_status(state, collisions):
            (run_dir / "status.json").write_text(
                json.dumps({"state": state, "collisions": collisions}))

        props = {"rule": "run", "wildcards": {"id": "R1"}, "output": ["runs/R1/done"],
                 "params": {"rundir": "runs/R1"}}
        jobscript = tmp / "snakejob.run.1.sh"
        jobscript.write_text(f"#!/bin/sh\n# properties = {json.dumps(props)}\necho run\n")
        options = ["--job-name=gs-R1", "--time=10", "--partition=compute"]

        jobid, _ = script("slurm-submit.py", *options, str(jobscript))
        assert jobid == "1", jobid
        rec = json.loads((sweep / "logs/slurm/jobs/1.json").read_text())
        assert rec["marker"] == "runs/R1/done" and rec["rundir"] == "runs/R1", rec
        assert rec["sbatch"] == options, rec
        assert Path(sweep / rec["script"]).read_text() == jobscript.read_text()

        # Alive: running, whatever the files say.
        run_status("running", 100)
        assert status("1")[0] == "running"
        slurm("1", "PENDING")
        assert status("1")[0] == "running"

        # Forgotten after the job length was used up (exit 75): continued in job 2.
        run_status("interrupted", 1000)
        (run_dir / "exit_codes").write_text("1 75\n")
        slurm("1")
        out, err = status("1")
        assert out == "running" and "continues from its checkpoint in job 2" in err, (out, err)
        assert json.loads((sweep / "logs/slurm/jobs/1.json").read_text())["continued_as"] == "2"
        submitted = (fake / "submitted").read_text().splitlines()
        same_options = submitted[1].rsplit(" ", 1)[0] == submitted[0].rsplit(" ", 1)[0]
        assert len(submitted) == 2 and same_options, submitted
        assert submitted[1].startswith("--parsable --job-name=gs-R1 --time=10 --partition=compute")
        # Snakemake still asks about job 1: the answer is job 2's.
        assert status("1")[0] == "running"

        # Job 2 stops again without progress: failed, not resubmitted forever.
        with open(run_dir / "exit_codes", "a") as f:
            f.write("2 75\n")
        slurm("2", "FAILED")
        out, err = status("1")
        assert out == "failed" and "no progress" in err, (out, err)
        assert len((fake / "submitted").read_text().splitlines()) == 2

        # Cancelling job 1 cancels the job its run continues in.
        script("slurm-cancel.py", "1")
        assert (fake / "cancelled").read_text().split() == ["1", "2"]

        # Ended with no exit status recorded (killed): failed, naming the run and its logs.
        (run_dir / "exit_codes").write_text("")
        jobid, _ = script("slurm-submit.py", *options, str(jobscript))
        slurm(jobid, "CANCELLED")
        out, err = status(jobid)
        assert out == "failed" and "logs/R1.log" in err, (out, err)

        # Finished just past the time limit: TIMEOUT, yet the marker says finished.
        jobid, _ = script("slurm-submit.py", *options, str(jobscript))
        (run_dir / "done").touch()
        slurm(jobid, "TIMEOUT")
        assert status(jobid)[0] == "success"

        # Finished, killed before the marker was written, forgotten: success, marker written.
        (run_dir / "done").unlink()
        run_status("finished", 2000)
        jobid, _ = script("slurm-submit.py", *options, str(jobscript))
        slurm(jobid)
        assert status(jobid)[0] == "success"
        assert (run_dir / "done").exists()

        # Completed per Slurm: success (snakemake waits for the marker itself).
        slurm(jobid, "COMPLETED")
        assert status(jobid)[0] == "success"

        # A job submitted without slurm-submit.py (no record), forgotten: failed, not running
        # forever.
        slurm("99")
        assert status("99")[0] == "failed"

        # A refused submission: exit 1, saying the run never ran and has no log.
        (fake / "refuse").touch()
        _, err = script("slurm-submit.py", *options, str(jobscript), expect=1)
        assert "was not submitted" in err and "invalid partition" in err and "no log" in err, err
    print("slurm profile scripts: all cases passed")


if __name__ == "__main__":
    main()
