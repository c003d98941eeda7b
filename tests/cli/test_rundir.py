#!/usr/bin/python3
"""The run directory as a unit (issue 15): one writer, a status that tells a live run from a dead
one, two checkpoints, and what --resume says.

- One writer: while a run is live, a second `run --resume` or `run --out` on its directory is
  refused with exit 2 naming the holder (host, PID) before anything is written; the live run
  finishes with the outputs of a run that was never disturbed. The lock (DIR/run.lock) of a run
  killed with SIGKILL is free and taken over by --resume, which says so; a lock file naming a
  run on another host whose status.json is fresh is refused, a stale one taken over.
- status.json: progress (stage, collisions, time, T, rate), host, PID, last update and the
  command, rewritten at every checkpoint: after SIGKILL it shows the checkpoint's progress;
  after a resume it names the resume command and the command that started the run.
- Two checkpoints: with checkpoint.bin damaged, --resume continues from checkpoint.prev.bin,
  says so, and ends with outputs identical to an uninterrupted run; both damaged: refused.
- Messages: where a resume starts, a finished run is complete (exit 0, nothing touched), a
  missing directory, a configuration inside a run directory run without --out.

usage: test_rundir.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import time
import unittest

from cli_support import RunDirTestCase, melt_and_shear

EXE = os.path.abspath(os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear"))


def config(prod, ckpt):
    return melt_and_shear(200000, prod, seed=17, every_collisions=10000,
                          snapshot_every_collisions=100000, trajectory_every_collisions=50000,
                          checkpoint_every_collisions=ckpt)


def run(args, **kw):
    return subprocess.run([EXE] + args, capture_output=True, text=True, timeout=600, **kw)


def status(d):
    try:
        return json.loads((d / "status.json").read_text())
    except (OSError, ValueError):
        return {}


def lock_content(d):
    try:
        return json.loads((d / "run.lock").read_text())
    except (OSError, ValueError):
        return {}


def wait_for(p, condition, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout and p.poll() is None and not condition():
        time.sleep(0.005)
    return condition()


def lock_is_free(d):
    """What a batch script can ask: `flock -n DIR/run.lock true` succeeds iff no run holds it."""
    return subprocess.run(["flock", "-n", str(d / "run.lock"), "true"]).returncode == 0


def csv_field_counts(path):
    lines = path.read_text().splitlines()
    return {len(line.split(",")) for line in lines}


class Base(RunDirTestCase):
    prefix = "granshear-rundir-"

    def straight(self, prod, ckpt, name="a"):
        cfg = self.config(config(prod, ckpt))
        a = self.dir / name
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return cfg, a


class OneWriter(Base):
    def test_second_writer_is_refused_while_a_run_is_live(self):
        cfg, a = self.straight(prod=2000000, ckpt=100000)
        b = self.dir / "b"
        p = subprocess.Popen([EXE, "run", str(cfg), "--out", str(b), "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            self.assertTrue(wait_for(p, lambda: status(b).get("pid") == p.pid and
                                     status(b).get("state") == "running"), "no status")
            # The lock file names this run.
            held = lock_content(b)
            self.assertEqual(held.get("pid"), p.pid, held)
            self.assertEqual(held.get("host"), socket.gethostname(), held)
            self.assertIn("started", held)
            self.assertIn("--out", held.get("command", ""))
            st = status(b)
            for key in ("host", "pid", "started", "last_update", "last_update_unix", "command",
                        "stage_name", "collisions", "time", "T", "collisions_per_second"):
                self.assertIn(key, st, key)
            self.assertEqual(st["host"], socket.gethostname())
            # Second writers, refused before they write anything.
            for label, args in (("resume", ["run", "--resume", str(b), "--quiet"]),
                                ("resume with config", ["run", str(cfg), "--resume", str(b)]),
                                ("fresh run", ["run", str(cfg), "--out", str(b), "--quiet"])):
                with self.subTest(label):
                    before = (b / "timeseries.csv").read_bytes()
                    r = run(args)
                    after = (b / "timeseries.csv").read_bytes()
                    self.assertEqual(r.returncode, 2, label + ": " + r.stderr)
                    self.assertIn("in use", r.stderr)
                    self.assertIn("PID %d" % p.pid, r.stderr)
                    self.assertIn("host " + socket.gethostname(), r.stderr)
                    self.assertIn(str(b / "run.lock"), r.stderr)
                    self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
                    # Not cut back: the live run only appended meanwhile.
                    self.assertTrue(after.startswith(before), label + ": timeseries.csv rewritten")
                    self.assertEqual(lock_content(b).get("pid"), p.pid, "lock file rewritten")
                    self.assertEqual(status(b).get("pid"), p.pid, "status.json rewritten")
            if shutil.which("flock"):
                self.assertFalse(lock_is_free(b))
            self.assertIsNone(p.poll(), "the live run ended before the second writers were tried: "
                              "make the run longer")
            _, err = p.communicate(timeout=600)
        finally:
            if p.poll() is None:
                p.kill()
                p.communicate()
        self.assertEqual(p.returncode, 0, err)
        self.assertEqual(csv_field_counts(b / "timeseries.csv"),
                         csv_field_counts(a / "timeseries.csv"))
        self.assert_same_run(a, b)
        self.assertEqual(status(b)["state"], "finished")
        # Released at the end: empty, and free.
        self.assertEqual((b / "run.lock").read_text(), "")
        if shutil.which("flock"):
            self.assertTrue(lock_is_free(b))

    def test_lock_of_a_killed_run_is_taken_over(self):
        cfg, a = self.straight(prod=600000, ckpt=50000)
        b = self.dir / "b"
        p = subprocess.Popen([EXE, "run", str(cfg), "--out", str(b), "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Killed once a checkpoint of the production stage is written.
        ok = wait_for(p, lambda: status(b).get("checkpoint", {}).get("stage") == 1)
        p.kill()
        p.communicate()
        self.assertTrue(ok, "no checkpoint in production before the run ended")
        self.assertEqual(p.returncode, -signal.SIGKILL)
        # What the dead run left: its lock file and a status at its last checkpoint.
        self.assertEqual(lock_content(b).get("pid"), p.pid)
        if shutil.which("flock"):
            self.assertTrue(lock_is_free(b), "the kernel keeps the lock of a dead process")
        st = status(b)
        self.assertEqual(st["state"], "running")
        self.assertEqual(st["pid"], p.pid)
        self.assertEqual(st["stage"], 1)
        self.assertEqual(st["stage_name"], "production")
        ck = st["checkpoint"]
        self.assertEqual(ck["file"], "checkpoint.bin")
        self.assertGreater(ck["collisions"], 200000)
        self.assertGreaterEqual(st["collisions"], ck["collisions"])
        self.assertTrue(st["T"] > 0)
        # Resumed: the lock is taken over, and the resume says from where.
        r = run(["run", "--resume", str(b)])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("taking over %s" % (b / "run.lock"), r.stderr)
        self.assertIn("PID %d" % p.pid, r.stderr)
        m = re.search(r"resuming (\S+) from (\S+): stage '(\w+)' \((\d) of 2\) at (\d+) "
                      r"collisions, t = ", r.stderr)
        self.assertIsNotNone(m, r.stderr)
        self.assertEqual(m.group(2), str(b / "checkpoint.bin"))
        self.assertEqual(m.group(3), "production")
        # The checkpoint status.json named (or the next one, if the kill came between the
        # checkpoint's rename and the status update that follows it).
        self.assertIn(int(m.group(5)), (ck["collisions"], ck["collisions"] + 50000))
        self.assert_same_run(a, b)
        st = status(b)
        self.assertEqual(st["state"], "finished")
        self.assertIn("--resume " + str(b), st["command"])
        self.assertIn("--out " + str(b), st["started_with"])
        self.assertEqual(st["resumed_from"]["collisions"], int(m.group(5)))
        self.assertNotEqual(st["pid"], p.pid)

    def test_lock_file_of_another_host(self):
        cfg = self.config(config(100000, 50000))
        b = self.dir / "b"
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        other = {"host": "node-elsewhere-17", "pid": 4242, "started": "2026-01-01T00:00:00Z",
                 "command": "granshear run c.toml --out b"}
        (b / "run.lock").write_text(json.dumps(other) + "\n")
        st = status(b)
        st.update({"state": "running", "host": other["host"], "pid": other["pid"],
                   "last_update_unix": time.time()})
        (b / "status.json").write_text(json.dumps(st))
        before = (b / "timeseries.csv").read_bytes()
        # Its flock is free here, but its status is fresh: perhaps alive on a file system whose
        # locks do not reach across hosts. Refused, naming it, the lock file left as it was.
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("node-elsewhere-17", r.stderr)
        self.assertIn("PID 4242", r.stderr)
        self.assertIn("squeue", r.stderr)
        self.assertEqual(lock_content(b), other)
        self.assertEqual((b / "timeseries.csv").read_bytes(), before)
        # Stale (last update long ago): taken over.
        st["last_update_unix"] = time.time() - 3600
        (b / "status.json").write_text(json.dumps(st))
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("taking over", r.stderr)
        self.assertIn("node-elsewhere-17", r.stderr)
        self.assertEqual(status(b)["state"], "finished")


class Status(Base):
    def test_status_is_updated_within_a_stage_and_shows_a_dead_run(self):
        # No periodic checkpoint: only the updates every --status-every seconds show progress.
        cfg = self.config(config(100000, 0).replace(
            "collisions = 200000", "collisions = 200000000"))
        b = self.dir / "b"
        p = subprocess.Popen([EXE, "run", str(cfg), "--out", str(b), "--quiet",
                              "--status-every", "0.3"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            seen = []

            def progressed():
                st = status(b)
                if st.get("state") == "running":
                    seen.append(st)
                return len({s["collisions"] for s in seen}) >= 4

            self.assertTrue(wait_for(p, progressed), seen[-1:])
            st = seen[-1]
            self.assertEqual(st["stage"], 0)
            self.assertEqual(st["stage_name"], "equilibrate")
            self.assertGreater(st["collisions"], 0)
            self.assertNotIn("checkpoint", st)  # none written yet
            self.assertEqual(st["update_every_seconds"], 0.3)
            self.assertLess(abs(time.time() - st["last_update_unix"]), 60)
            self.assertGreater(st["collisions_per_second"], 0)
            self.assertEqual(st["pid"], p.pid)
            times = [s["last_update_unix"] for s in seen]
            self.assertEqual(times, sorted(times))
            # About every 0.3 s, not at every chunk of collisions.
            times = sorted(set(times))
            self.assertGreater(min(b - a for a, b in zip(times, times[1:])), 0.2)
            self.assertIsNone(p.poll())
        finally:
            p.kill()
            p.communicate()
        # Dead: the status still says running, with the progress it had, and the lock is free.
        st = status(b)
        self.assertEqual(st["state"], "running")
        self.assertGreater(st["collisions"], 0)
        if shutil.which("flock"):
            self.assertTrue(lock_is_free(b))


class TwoCheckpoints(Base):
    def test_damaged_newest_checkpoint_resumes_from_the_previous(self):
        cfg, a = self.straight(prod=200000, ckpt=20000)
        b = self.dir / "b"
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        newest, prev = b / "checkpoint.bin", b / "checkpoint.prev.bin"
        self.assertTrue(prev.exists())
        self.assertNotEqual(newest.read_bytes(), prev.read_bytes())
        good_newest = newest.read_bytes()
        self.assertEqual(status(b)["checkpoint"]["collisions"], 250000)
        # A damaged newest checkpoint (one byte of the payload flipped).
        data = bytearray(good_newest)
        data[len(data) // 2] ^= 0xFF
        newest.write_bytes(bytes(data))
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("warning: checkpoint %s: checksum mismatch" % newest, r.stderr)
        self.assertIn("resuming from the previous checkpoint %s" % prev, r.stderr)
        self.assertIn("stage 'production' (2 of 2) at 240000 collisions", r.stderr)
        self.assertIn(str(b / "checkpoint.damaged.bin"), r.stderr)
        self.assertEqual((b / "checkpoint.damaged.bin").read_bytes(), bytes(data))
        # The outputs written after the previous checkpoint were cut back: identical results.
        self.assert_same_run(a, b)
        st = status(b)
        self.assertEqual(st["state"], "finished")
        self.assertEqual(st["resumed_from"]["file"], "checkpoint.prev.bin")
        self.assertEqual(st["resumed_from"]["collisions"], 240000)
        self.assertIn("checksum mismatch", st["resumed_from"]["newest_unusable"])
        self.assertEqual(st["checkpoint"]["collisions"], 400000)
        # checkpoint.bin is a good checkpoint again: the run's last one.
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("is complete", r.stderr)

        # Newest missing (a fallback killed at the wrong moment): the previous one is used.
        c = self.dir / "c"
        r = run(["run", str(cfg), "--out", str(c), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        (c / "checkpoint.bin").unlink()
        r = run(["run", "--resume", str(c), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("no %s" % (c / "checkpoint.bin"), r.stderr)
        self.assert_same_run(a, c)

    def test_both_checkpoints_damaged_is_refused(self):
        cfg = self.config(config(200000, 20000))
        b = self.dir / "b"
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        (b / "checkpoint.bin").write_bytes(b"GRANSHEAR")
        (b / "checkpoint.prev.bin").write_bytes(b"")
        before = {f: (b / f).read_bytes() for f in ("timeseries.csv", "profiles.csv",
                                                    "trajectory.h5", "status.json",
                                                    "checkpoint.bin", "checkpoint.prev.bin")}
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
        self.assertIn(str(b / "checkpoint.bin"), r.stderr)
        self.assertIn("the previous checkpoint cannot be used either", r.stderr)
        self.assertIn(str(b / "checkpoint.prev.bin") + ": empty file", r.stderr)
        for f, content in before.items():
            self.assertEqual((b / f).read_bytes(), content, f + " touched")


class Messages(Base):
    def test_resume_of_a_finished_run_says_it_is_complete(self):
        cfg, a = self.straight(prod=100000, ckpt=50000)
        before = {p.name: p.read_bytes() for p in a.iterdir() if p.is_file()}
        r = run(["run", "--resume", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("is complete", r.stderr)
        self.assertIn("nothing to do", r.stderr)
        self.assertIn("stage 'production' (2 of 2) at 300000 collisions", r.stderr)
        self.assertNotIn("CPU s", r.stderr)
        self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
        after = {p.name: p.read_bytes() for p in a.iterdir() if p.is_file()}
        self.assertEqual(before, after)

    def test_killed_after_the_end_is_finalised(self):
        cfg, a = self.straight(prod=100000, ckpt=50000)
        # What a SIGKILL just before the final status leaves: the last checkpoint, status
        # "running".
        st = status(a)
        st["state"] = "running"
        (a / "status.json").write_text(json.dumps(st))
        r = run(["run", "--resume", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("had ended", r.stderr)
        self.assertNotIn("CPU s", r.stderr)
        self.assertEqual(status(a)["state"], "finished")

    def test_resume_of_a_missing_directory(self):
        r = run(["run", "--resume", str(self.dir / "nowhere"), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("'%s' does not exist" % (self.dir / "nowhere"), r.stderr)
        self.assertFalse((self.dir / "nowhere").exists())

    def test_empty_configuration(self):
        for text in ("", "\n  \n", "# nothing yet\n"):
            with self.subTest(repr(text)):
                cfg = self.config(text, "empty.toml")
                r = run(["run", str(cfg), "--out", str(self.dir / "o"), "--quiet"])
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn("%s is empty" % cfg, r.stderr)
                self.assertFalse((self.dir / "o").exists())

    def test_config_toml_inside_its_run_directory(self):
        cfg, a = self.straight(prod=100000, ckpt=50000)
        header = (a / "config.toml").read_text().split("[meta]")[0]
        self.assertIn("--out ../NEWDIR", header)
        self.assertIn("granshear run --resume .", header)
        # As the old header suggested: refused instead of a run nested in a/config/.
        r = run(["run", "config.toml", "--quiet"], cwd=a)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--out", r.stderr)
        self.assertIn("--resume", r.stderr)
        self.assertFalse((a / "config").exists())
        # The header's commands work where it is read.
        r = run(["run", "config.toml", "--out", "../NEWDIR", "--quiet"], cwd=a)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, self.dir / "NEWDIR")
        r = run(["run", "--resume", ".", "--quiet"], cwd=a)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("is complete", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
