#!/usr/bin/python3
"""Fault tests of `granshear run` (issue 8): nothing lost.

- Kills: a run with frequent checkpoints is killed with SIGKILL at random points many times
  (and a few times exactly while a checkpoint, snapshot or trajectory file is being written),
  resumed with --resume after every kill, and must end with the same time series, profiles,
  summary, snapshots and trajectory content as a run that was never interrupted; the same,
  with fewer kills, for a sheared run of hard disks (d = 2).
- Damaged checkpoints: truncated, corrupted, incompatible (format version, byte order, section
  layout, other configuration), empty, not a checkpoint, a directory: each refused with exit 2
  and a message naming the file and the problem, without touching the run; the intact
  checkpoint then still resumes to the uninterrupted result.
- A full disk: output writes fail mid-run (file size limit): exit 1, status "failed", the last
  good checkpoint kept; with space again the resumed run equals the uninterrupted one.
- Inelastic collapse: a dense, strongly inelastic cooling gas (alpha = 0.1, n = 0.5) stops with
  exit 1, status "failed", a checkpoint and a message naming the grains and a tc; rerun with
  that tc it finishes.

Environment (for the long, opt-in version used for RELIABILITY.md; see scripts/fault-soak.sh):
  GRANSHEAR_FAULT_KILLS   number of SIGKILLs (default 30)
  GRANSHEAR_FAULT_SCALE   multiplies the production stage length (default 1)
  GRANSHEAR_FAULT_SEED    seed of the kill schedule (default 2024)
  GRANSHEAR_FAULT_REPORT  write the kill statistics as JSON to this file

usage: test_faults.py [unittest args]   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import random
import re
import signal
import struct
import subprocess
import sys
import time
import unittest
from pathlib import Path

from cli_support import RunDirTestCase, disks_melt_and_shear, melt_and_shear

EXE = os.path.abspath(os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear"))
HERE = Path(__file__).resolve().parent
KILLS = int(os.environ.get("GRANSHEAR_FAULT_KILLS", "30"))
SCALE = float(os.environ.get("GRANSHEAR_FAULT_SCALE", "1"))
SEED = int(os.environ.get("GRANSHEAR_FAULT_SEED", "2024"))
REPORT = os.environ.get("GRANSHEAR_FAULT_REPORT")


def kill_config(prod):
    """Frequent checkpoints, samples, snapshots and frames, so that random kills land in every
    phase."""
    return melt_and_shear(200000, prod, seed=11, every_collisions=10000,
                          snapshot_every_collisions=100000, trajectory_every_collisions=50000,
                          checkpoint_every_collisions=20000)


def disks_kill_config(prod):
    """Hard disks (d = 2), sheared, with their 2-D H5MD trajectory."""
    return disks_melt_and_shear(20000, prod, seed=13, alpha=0.8, every_collisions=10000,
                                snapshot_every_collisions=500000,
                                trajectory_every_collisions=250000,
                                checkpoint_every_collisions=50000, h5md=True)


COLLAPSE_CONFIG = """
[system]
N = 500
density = 0.5
seed = 3

[[stage]]
name = "melt"
alpha = 1.0
collisions = 100000

[[stage]]
name = "cooling"
alpha = 0.1
collisions = 300000

[output]
every_collisions = 10000
"""


def run(args, **kw):
    return subprocess.run([EXE] + args, capture_output=True, text=True, **kw)


def temporaries(d):
    return sorted(str(p.relative_to(d)) for p in d.rglob("*.tmp"))


def inode(p):
    try:
        return os.stat(p).st_ino
    except OSError:
        return None


def wait_until(p, deadline, condition, poll=0.002):
    """Sleep until `deadline`, `condition()` or the end of process `p`, whichever is first."""
    while time.time() < deadline and p.poll() is None and not condition():
        time.sleep(poll)


def status(d):
    try:
        return json.loads((d / "status.json").read_text())
    except (OSError, ValueError):
        return {}


class Base(RunDirTestCase):
    prefix = "granshear-faults-"


class Kills(Base):
    """SIGKILL at random points, resume each time, compare with the uninterrupted run."""

    def test_random_sigkills_then_resume_equals_straight_run(self):
        prod = int(1000000 * SCALE) // 20000 * 20000
        self.kill_resume_and_compare(kill_config(prod), 200000 + prod, KILLS, REPORT)

    def test_random_sigkills_of_a_run_of_hard_disks(self):
        """The same for hard disks (d = 2), their 2-D H5MD trajectory included."""
        prod = int(3000000 * SCALE) // 50000 * 50000
        # The delays between kills add up to about the straight run (below), so the run ends
        # after some 8 of the 12 kills: at least 5 must land, as 10 of 30 above.
        self.kill_resume_and_compare(disks_kill_config(prod), 20000 + prod,
                                     min(KILLS, 12), at_least=5)

    def kill_resume_and_compare(self, text, total, kills, report=None, at_least=10):
        rng = random.Random(SEED)
        cfg = self.config(text)
        a, b = self.dir / "a", self.dir / "b"
        t0 = time.time()
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        straight = time.time() - t0
        self.assertEqual(r.returncode, 0, r.stderr)

        stats = {"kills": 0, "resumes": 0, "restarted_without_checkpoint": 0,
                 "kills_by_phase": {"startup": 0, "running": 0, "writing": 0},
                 "kills_with_temporary_present": 0, "temporaries_seen": {},
                 "checkpoint_collisions": [], "straight_seconds": straight,
                 "total_collisions": total, "seed": SEED}
        # Random delays after the run is under way add up to about the whole run.
        mean_delay = max(straight / (0.7 * max(kills, 1)), 0.02)
        while True:
            # As a user would: killed before config.toml was written, the run is started again
            # with its configuration; otherwise it is resumed.
            first = not (b / "config.toml").exists()
            args = (["run", str(cfg), "--out", str(b), "--quiet"] if first
                    else ["run", "--resume", str(b), "--quiet"])
            if first:
                stats["fresh_starts"] = stats.get("fresh_starts", 0) + 1
            else:
                stats["resumes"] += 1
                if not (b / "checkpoint.bin").exists():
                    stats["restarted_without_checkpoint"] += 1
            ino = inode(b / "status.json")
            p = subprocess.Popen([EXE] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
            if stats["kills"] >= kills:
                _, err = p.communicate(timeout=600)
                self.assertEqual(p.returncode, 0, err)
                break
            # Where to strike: during start-up (configuration, checkpoint read, the resume's
            # trajectory copy), at a random point of the running simulation, or exactly while
            # a checkpoint, snapshot or other file is being written (a *.tmp exists).
            phase = rng.choices(["startup", "running", "writing"], weights=[2, 6, 2])[0]
            if phase == "startup":
                wait_until(p, time.time() + rng.uniform(0, 0.3), lambda: False)
            else:
                # status.json is rewritten (new inode) when the simulation itself starts.
                wait_until(p, time.time() + 60, lambda: inode(b / "status.json") != ino)
                if phase == "running":
                    wait_until(p, time.time() + rng.uniform(0, 2 * mean_delay), lambda: False)
                else:
                    wait_until(p, time.time() + 4 * mean_delay, lambda: bool(temporaries(b)),
                               poll=0.0002)
            if p.poll() is not None:  # finished before the kill
                _, err = p.communicate()
                self.assertEqual(p.returncode, 0, err)
                break
            p.send_signal(signal.SIGKILL)
            _, err = p.communicate()
            if p.returncode != -signal.SIGKILL:  # it ended on its own just before
                self.assertEqual(p.returncode, 0, err)
                break
            stats["kills"] += 1
            stats["kills_by_phase"][phase] += 1
            tmps = temporaries(b) if b.exists() else []
            if tmps:
                stats["kills_with_temporary_present"] += 1
                for t in tmps:
                    kind = re.sub(r"snapshot_\d+", "snapshot_N", t)
                    stats["temporaries_seen"][kind] = stats["temporaries_seen"].get(kind, 0) + 1
            c = status(b).get("collisions")
            if c is not None:
                stats["checkpoint_collisions"].append(c)

        self.assertEqual(status(b).get("state"), "finished")
        self.assertEqual(temporaries(b), [])
        # Progress never went backwards (status.json records where each attempt started).
        cc = stats["checkpoint_collisions"]
        self.assertEqual(cc, sorted(cc))
        self.assert_same_run(a, b)
        stats["identical"] = True
        if report:
            Path(report).write_text(json.dumps(stats, indent=2) + "\n")
        print("\nkills: %(kills)d %(kills_by_phase)s, with a temporary file present: "
              "%(kills_with_temporary_present)d %(temporaries_seen)s, resumes: %(resumes)d, "
              "restarts before the first checkpoint: %(restarted_without_checkpoint)d"
              % stats, file=sys.stderr)
        self.assertGreaterEqual(stats["kills"], min(kills, at_least))


# --- damaged checkpoints ------------------------------------------------------------------------

CRC64_POLY = 0xC96C5795D7870F42


def _crc_table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ CRC64_POLY if c & 1 else c >> 1
        t.append(c)
    return t


CRC_TABLE = _crc_table()


def crc64(data):
    """CRC-64/XZ as src/io/checkpoint_file.cpp computes it."""
    crc = 0xFFFFFFFFFFFFFFFF
    for b in data:
        crc = CRC_TABLE[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFFFFFFFFFF


def sections(payload):
    out, pos = [], 0
    while pos < len(payload):
        (n,) = struct.unpack_from("<I", payload, pos)
        name = payload[pos + 4:pos + 4 + n].decode()
        kind, size, count = struct.unpack_from("<IQQ", payload, pos + 4 + n)
        start = pos + 4 + n + 20
        out.append([name, kind, size, count, payload[start:start + size * count]])
        pos = start + size * count
    return out


def assemble(header, secs, version=None):
    payload = b"".join(struct.pack("<I", len(s[0].encode())) + s[0].encode() +
                       struct.pack("<IQQ", s[1], s[2], s[3]) + s[4] for s in secs)
    h = bytearray(header[:40])
    if version is not None:
        struct.pack_into("<I", h, 16, version)
    struct.pack_into("<QQ", h, 24, len(payload), crc64(payload))
    h += struct.pack("<Q", crc64(bytes(h)))
    return bytes(h) + payload


def damage_cases(good, other_config_ckpt):
    """(label, bytes or callable(path), expected phrase in the message)."""
    header, payload = good[:48], good[48:]
    secs = sections(payload)
    names = [s[0] for s in secs]
    assert "particles" in names and "driver" in names, names

    def without(name):
        return assemble(header, [s for s in secs if s[0] != name])

    def resized(name):  # same bytes, half the element size: a struct layout change
        out = []
        for s in secs:
            s = list(s)
            if s[0] == name:
                s[2] //= 2
                s[3] *= 2
            out.append(s)
        return assemble(header, out)

    def flipped(at):
        d = bytearray(good)
        d[at] ^= 0x5A
        return bytes(d)

    def driver_format(v):
        out = []
        for s in secs:
            s = list(s)
            if s[0] == "driver":
                s[4] = struct.pack("<I", v) + s[4][4:]
            out.append(s)
        return assemble(header, out)

    bom = bytearray(good)
    bom[20:24] = bom[20:24][::-1]
    struct.pack_into("<Q", bom, 40, crc64(bytes(bom[:40])))

    cases = [
        ("empty file", b"", "empty file"),
        ("truncated inside the header", good[:30], "truncated"),
        ("truncated to the header", good[:48], "truncated"),
        ("truncated to half", good[:len(good) // 2], "truncated"),
        ("last byte missing", good[:-1], "truncated"),
        ("trailing garbage", good + b"\0" * 100, "trailing data"),
        ("not a checkpoint", b"# hello\n" * 20, "not a granshear checkpoint"),
        ("bit flip in the payload", flipped(len(good) // 2), "checksum mismatch"),
        ("bit flip in the last byte", flipped(len(good) - 1), "checksum mismatch"),
        ("bit flip in the header size", flipped(25), "header checksum mismatch"),
        ("other format version", assemble(header, secs, version=7), "format version 7"),
        ("other byte order", bytes(bom), "other byte order"),
        ("missing section", without("particles"), "missing section 'particles'"),
        ("section layout changed", resized("events"), "section 'events' has element size"),
        ("driver format changed", driver_format(99), "driver format 99"),
        ("written for another configuration", other_config_ckpt, "another configuration"),
        ("a directory", "directory", "checkpoint.bin"),
    ]
    return cases


class StoppedOnTheLastCollision(Base):
    def test_stop_after_the_final_periodic_checkpoint_then_resume_equals_straight_run(self):
        """Stopped right after a periodic checkpoint on the last stage's final collision, before
        the stage's end (its last sample, snapshot, frame and crystalline-order record): the
        resume must end the stage, not only write the summary. It once did the latter, and
        summary.json then said "order_parameter": null for the last stage (found by the random
        kills above, in one CI run in many)."""
        cfg = self.config(kill_config(200000))  # 2 x 200000 collisions, checkpoints every 20000
        a, b = self.dir / "a", self.dir / "b"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "400000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        last = json.loads((b / "summary.json").read_text())["stages"][-1]
        self.assertIsNotNone(last["order_parameter"])
        self.assert_same_run(a, b)


class DamagedCheckpoints(Base):
    def test_each_damage_is_refused_and_the_run_survives(self):
        cfg = self.config(kill_config(200000))
        a, b, o = self.dir / "a", self.dir / "b", self.dir / "other"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        other = self.config(kill_config(220000), "other.toml")
        r = run(["run", str(other), "--out", str(o), "--quiet", "--stop-at-collisions", "250000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        ckpt = b / "checkpoint.bin"
        good = ckpt.read_bytes()
        before = {f: (b / f).read_bytes() for f in ("timeseries.csv", "profiles.csv",
                                                    "trajectory.h5", "status.json")}
        cases = damage_cases(good, (o / "checkpoint.bin").read_bytes())
        # Without a previous checkpoint to fall back on (test_rundir.py tests the fall-back).
        prev = b / "checkpoint.prev.bin"
        good_prev = prev.read_bytes()
        prev.unlink()
        for label, data, phrase in cases:
            with self.subTest(label):
                if data == "directory":
                    ckpt.unlink()
                    ckpt.mkdir()
                else:
                    ckpt.write_bytes(data)
                r = run(["run", "--resume", str(b), "--quiet"])
                self.assertEqual(r.returncode, 2, label + ": " + r.stderr)
                self.assertIn(str(ckpt), r.stderr, label)
                self.assertIn(phrase, r.stderr, label)
                self.assertEqual(r.stderr.count("\n"), 1, label + ": one line: " + r.stderr)
                for f, content in before.items():
                    self.assertEqual((b / f).read_bytes(), content, label + ": " + f + " touched")
                if data == "directory":
                    ckpt.rmdir()
                else:
                    self.assertEqual(ckpt.read_bytes(), data, label + ": checkpoint rewritten")
        # Damaged outputs the checkpoint relies on are refused too, naming the file.
        ckpt.write_bytes(good)
        prev.write_bytes(good_prev)
        for f, phrase in (("timeseries.csv", "timeseries.csv"), ("trajectory.h5", "trajectory.h5"),
                          ("config.toml", "config.toml")):
            with self.subTest("damaged " + f):
                keep = (b / f).read_bytes()
                (b / f).write_bytes(keep[:len(keep) // 3] if f != "config.toml" else
                                    keep.replace(b"alpha = 0.7", b"alpha = 0.75"))
                r = run(["run", "--resume", str(b), "--quiet"])
                self.assertEqual(r.returncode, 2, f + ": " + r.stderr)
                self.assertIn(phrase, r.stderr, f)
                (b / f).write_bytes(keep)
        # The intact checkpoint still gives the uninterrupted run.
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)
        print("\ndamaged checkpoints refused: %d kinds, damaged outputs: 3" % len(cases),
              file=sys.stderr)

    def test_resume_of_a_directory_that_is_no_run(self):
        d = self.dir / "empty"
        d.mkdir()
        r = run(["run", "--resume", str(d), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(str(d), r.stderr)
        self.assertIn("no checkpoint.bin", r.stderr)

    def test_killed_before_the_first_checkpoint_restarts_in_place(self):
        cfg = self.config(kill_config(100000))
        a, b = self.dir / "a", self.dir / "b"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        self.assertEqual(run(["run", str(cfg), "--out", str(b), "--quiet",
                              "--stop-at-collisions", "30000"]).returncode, 128 + signal.SIGTERM)
        # What a SIGKILL before the first checkpoint leaves: config.toml and partial outputs.
        (b / "checkpoint.bin").unlink()
        (b / "checkpoint.prev.bin").unlink()
        (b / "timeseries.csv").write_text("collisions,ev")
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)


def file_size_limit(limit):
    """preexec_fn: files may not grow beyond `limit` bytes (writes fail with EFBIG, as on a
    full disk; SIGXFSZ ignored so that the process sees the error instead of dying)."""
    def apply():
        import resource
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


class DiskFull(Base):
    def test_write_failure_mid_run_then_resume_equals_straight_run(self):
        cfg = self.config(kill_config(600000))
        a, b = self.dir / "a", self.dir / "b"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        size = (a / "trajectory.h5").stat().st_size
        # Where the limit falls: trajectory.h5 does not grow evenly (its observables are chunked
        # by 256 samples, allocated at the first sample: about half of the final size is there
        # at the first checkpoint), but each trajectory frame adds N * 3 * (8 + 8 + 4) bytes
        # (position, velocity, image). 17 frames (every 50000 of 800000 collisions); the file
        # may grow to 8 frames short of its final size, so a write fails in mid production,
        # after many checkpoints (every 20000 collisions).
        frame_bytes = 500 * 3 * (8 + 8 + 4)
        limit = size - 8 * frame_bytes
        r = subprocess.run([EXE, "run", str(cfg), "--out", str(b), "--quiet"],
                           capture_output=True, text=True, preexec_fn=file_size_limit(limit))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("granshear run: error:", r.stderr)
        self.assertIn("trajectory.h5", r.stderr)
        st = status(b)
        self.assertEqual(st["state"], "failed")
        self.assertIn("trajectory.h5", st["message"])
        # The write failed in mid production (stage 1), not at the first sample or at the end.
        self.assertEqual(st["stage"], 1, st)
        self.assertGreater(st["collisions"], 200000 + 100000, st)
        self.assertLess(st["collisions"], 800000 - 100000, st)
        self.assertTrue((b / "checkpoint.bin").exists(), "no good checkpoint before the failure")
        # Space again: the run continues from its last good checkpoint to the same result.
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)


class CollapseAndTc(Base):
    def test_collapse_is_detected_and_the_suggested_tc_runs(self):
        cfg = self.config(COLLAPSE_CONFIG)
        out = self.dir / "collapse"
        r = run(["run", str(cfg), "--out", str(out), "--quiet"], timeout=300)
        self.assertEqual(r.returncode, 1, r.stderr)
        msg = r.stderr
        self.assertIn("inelastic collapse in stage 'cooling'", msg)
        grains = re.findall(r"grain (\d+) \((\d+) collisions\)", msg)
        self.assertTrue(grains, msg)
        self.assertIn("TC model", msg)
        m = re.search(r"--set (stage\.cooling\.tc=([0-9.e+-]+))`", msg)
        self.assertTrue(m, msg)
        st = status(out)
        self.assertEqual(st["state"], "failed")
        self.assertIn("inelastic collapse", st["message"])
        self.assertLess(st["collisions"], 100000 + 60000)  # stopped soon after it began
        self.assertTrue((out / "checkpoint.bin").exists())
        self.assertTrue((out / "summary.json").exists())
        # The state at the collapse is saved: the snapshot named in the message exists.
        snap = re.search(r"(snapshot_\d+\.xyz)", msg)
        self.assertTrue(snap and (out / "snapshots" / snap.group(1)).exists(), msg)
        # The checkpoint is valid: a resume continues (and collapses again, exit 1, not 2).
        r2 = run(["run", "--resume", str(out), "--quiet"], timeout=300)
        self.assertEqual(r2.returncode, 1, r2.stderr)
        self.assertIn("inelastic collapse", r2.stderr)
        # The suggestion works: the same configuration with that tc runs to the end.
        ok = self.dir / "with_tc"
        r3 = run(["run", str(cfg), "--out", str(ok), "--quiet", "--set", m.group(1)], timeout=300)
        self.assertEqual(r3.returncode, 0, r3.stderr)
        self.assertEqual(status(ok)["state"], "finished")
        self.assertEqual(status(ok)["collisions"], 400000)
        self.assertGreater(status(ok)["time"], 10 * st["time"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
