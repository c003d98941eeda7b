#!/usr/bin/env python3
"""workflow/scripts/run_one.sh never clears a run directory that a live granshear run holds:
a directory without a checkpoint is normally cleared and started again, but while another
process holds its run.lock (flock) the script exits 2 naming the holder and leaves every file in
place; once the lock is free the directory is cleared as before.

    test_run_one.py
"""
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RUN_ONE = REPO / "workflow" / "scripts" / "run_one.sh"


def run_one(d: Path) -> subprocess.CompletedProcess:
    # /bin/false as the granshear executable: only the guard is under test here
    return subprocess.run(["bash", str(RUN_ONE), "/bin/false", "/dev/null", str(d / "run"),
                           str(d / "done")], capture_output=True, text=True)


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        run = d / "run"
        run.mkdir()
        (run / "run.lock").write_text('{"host": "testhost", "pid": 4242}\n')
        (run / "timeseries.csv").write_text("collisions\n1\n")
        # its own session, so that the sleep holding the inherited lock dies with it
        holder = subprocess.Popen(["flock", str(run / "run.lock"), "sleep", "30"],
                                  start_new_session=True)
        try:
            time.sleep(0.5)
            p = run_one(d)
            assert p.returncode == 2, (p.returncode, p.stderr)
            assert "being written by another granshear run" in p.stderr, p.stderr
            assert "testhost" in p.stderr and "4242" in p.stderr, p.stderr
            assert (run / "timeseries.csv").exists(), "a live run's files were removed"
        finally:
            os.killpg(holder.pid, signal.SIGKILL)
            holder.wait()
        p = run_one(d)  # the lock is free: cleared and started (and /bin/false fails)
        assert p.returncode != 2, (p.returncode, p.stderr)
        assert not (run / "timeseries.csv").exists()
    print("test_run_one: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
