#!/usr/bin/python3
"""End-to-end tests of `granshear run` as a user runs it (issue 3).

- Bad input: one case per kind; exit code 2, a message naming the key, the value and what is
  allowed, and nothing written.
- Resume equality: 2e6 collisions straight vs stopped at 1e6 and resumed: identical time series,
  profiles, summary, snapshots and trajectory content.
- Signals: SIGINT and SIGTERM mid-run stop with 128 + signal, status "interrupted", a checkpoint,
  and the resumed run equals the straight one.
- H5MD read back with h5py and XYZ read back: datasets, shapes and values as documented.
- Summary of a short elastic run agrees with the engine tests (T = 1 exactly, Z near
  Carnahan-Starling).

usage: test_run.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import math
import os
import signal
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

from cli_support import RunDirTestCase, melt_and_shear

import h5py
import numpy as np

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")
HERE = Path(__file__).resolve().parent


def base(melt, prod):
    """The run most tests here make: N = 500, seed 5, every output on."""
    return melt_and_shear(melt, prod, seed=5, every_collisions=20000,
                          snapshot_every_collisions=500000, trajectory_every_collisions=250000,
                          checkpoint_every_collisions=300000)


def run(args, **kw):
    return subprocess.run([EXE] + args, capture_output=True, text=True, **kw)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


class Base(RunDirTestCase):
    prefix = "granshear-cli-"


class BadInput(Base):
    """Each kind of bad input: exit 2, the key and the allowed range named, nothing written."""

    SYSTEM = "[system]\nN = 500\ndensity = 0.25\n\n"
    STAGE = "[[stage]]\nname = \"s\"\nalpha = {alpha}\ncollisions = {coll}\n"
    CASES = [
        ("unknown key", "[system]\nNn = 500\ndensity = 0.25\n\n" + STAGE.format(alpha=1, coll=1000),
         "system.Nn"),
        ("wrong type", "[system]\nN = 'abc'\ndensity = 0.25\n\n" + STAGE.format(alpha=1, coll=1000),
         "system.N"),
        ("alpha out of range", SYSTEM + STAGE.format(alpha=1.3, coll=1000), "alpha"),
        ("alpha zero", SYSTEM + STAGE.format(alpha=0, coll=1000), "alpha"),
        ("density beyond random close packing",
         "[system]\nN = 500\ndensity = 1.5\n\n" + STAGE.format(alpha=1, coll=1000), "density"),
        ("N not 4 M^3", "[system]\nN = 1000\ndensity = 0.25\n\n" + STAGE.format(alpha=1, coll=1000),
         "system.N"),
        ("zero collisions", SYSTEM + STAGE.format(alpha=1, coll=0), "collisions"),
        ("negative collisions", SYSTEM + STAGE.format(alpha=1, coll=-5), "collisions"),
        ("no stage", SYSTEM, "stage"),
        ("box too small for the cells", "[system]\nN = 32\ndensity = 0.9\n\n" +
         STAGE.format(alpha=0.9, coll=1000).replace("collisions", "shear_rate = 1.0\ncollisions"),
         "system"),
    ]

    def test_each_kind(self):
        for label, text, key in self.CASES:
            with self.subTest(label):
                cfg = self.config(text, "bad.toml")
                out = self.dir / "out"
                r = run(["run", str(cfg), "--out", str(out), "--quiet"])
                self.assertEqual(r.returncode, 2, label + ": " + r.stderr)
                self.assertIn(key, r.stderr, label)
                self.assertFalse(out.exists(), label + ": output directory was created")

    def test_unwritable_directory(self):
        cfg = self.config(base(1000, 1000))
        blocker = self.dir / "file"
        blocker.write_text("not a directory")
        r = run(["run", str(cfg), "--out", str(blocker / "sub"), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(str(blocker), r.stderr)

    def test_existing_run_is_not_overwritten(self):
        cfg = self.config(base(20000, 20000))
        out = self.dir / "out"
        self.assertEqual(run(["run", str(cfg), "--out", str(out), "--quiet"]).returncode, 0)
        before = (out / "timeseries.csv").read_bytes()
        r = run(["run", str(cfg), "--out", str(out), "--quiet"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--resume", r.stderr)
        self.assertEqual((out / "timeseries.csv").read_bytes(), before)

    def test_bad_override(self):
        cfg = self.config(base(1000, 1000))
        r = run(["run", str(cfg), "--out", str(self.dir / "o"),
                 "--set", "stage.production.alpha=2"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("alpha", r.stderr)
        self.assertIn("(0, 1]", r.stderr)


class Resume(Base):
    def test_stop_and_resume_equals_straight_run(self):
        # 2e6 collisions straight vs 1e6 + resume 1e6 (the stop is inside the production stage).
        cfg = self.config(base(400000, 1600000))
        a, b = self.dir / "a", self.dir / "b"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "1000000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        self.assertEqual(json.loads((b / "status.json").read_text())["state"], "interrupted")
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads((b / "status.json").read_text())["state"], "finished")
        ts = read_csv(a / "timeseries.csv")
        self.assertEqual(int(ts["collisions"][-1]), 2000000)
        self.assert_same_run(a, b)

    def test_resume_with_other_config_is_refused(self):
        cfg = self.config(base(100000, 100000))
        other = self.config(base(100000, 200000), "other.toml")
        b = self.dir / "b"
        run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "60000"])
        r = run(["run", str(other), "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("differs", r.stderr)


class TimeSampling(Base):
    def test_every_time_and_time_stages(self):
        # Stages by time and samples by time: every sample on the grid k * dt (to round-off),
        # the stage ends at its time, and an interrupted run resumes to identical outputs.
        text = """
[system]
N = 500
density = 0.25
seed = 2

[[stage]]
name = "melt"
alpha = 1.0
time = 5.0

[[stage]]
name = "sheared"
alpha = 0.8
shear_rate = 0.5
time = 7.5

[output]
every_time = 0.25
snapshot_every_collisions = 0
checkpoint_every_collisions = 2000
"""
        cfg = self.config(text)
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"], timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        ts = read_csv(a / "timeseries.csv")
        t = ts["time"]
        k = np.round(t / 0.25)
        np.testing.assert_allclose(t, k * 0.25, atol=1e-9)
        self.assertAlmostEqual(t[-1], 12.5, places=9)
        # 0..12.5 in steps of 0.25 plus the repeated start row of the second stage.
        self.assertEqual(len(t), 51 + 1)
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "4000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        self.assertEqual(run(["run", "--resume", str(b), "--quiet"]).returncode, 0)
        self.assert_same_run(a, b)


class Signals(Base):
    def interrupt_and_resume(self, sig):
        cfg = self.config(base(1000000, 3000000))
        a, b = self.dir / "a", self.dir / "b"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        p = subprocess.Popen([EXE, "run", str(cfg), "--out", str(b), "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Wait until the run is well under way, then stop it.
        deadline = time.time() + 60
        while time.time() < deadline:
            ts = b / "timeseries.csv"
            if ts.exists() and ts.stat().st_size > 20000:
                break
            time.sleep(0.05)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
        if p.returncode == 0:
            self.skipTest("the run finished before the signal arrived (machine too fast)")
        self.assertEqual(p.returncode, 128 + sig, err)
        self.assertTrue((b / "checkpoint.bin").exists())
        self.assertEqual(json.loads((b / "status.json").read_text())["state"], "interrupted")
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)

    def test_sigint(self):
        self.interrupt_and_resume(signal.SIGINT)

    def test_sigterm(self):
        self.interrupt_and_resume(signal.SIGTERM)


class Outputs(Base):
    @classmethod
    def setUpClass(cls):
        cls.tmpc = tempfile.TemporaryDirectory(prefix="granshear-out-")
        d = Path(cls.tmpc.name)
        cfg = d / "c.toml"
        cfg.write_text(base(300000, 300000))
        cls.out = d / "out"
        r = run(["run", str(cfg), "--out", str(cls.out), "--quiet"])
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        cls.tmpc.cleanup()

    def test_h5md_with_h5py(self):
        with h5py.File(self.out / "trajectory.h5", "r") as f:
            self.assertEqual(list(f["h5md"].attrs["version"]), [1, 1])
            part = f["particles/all"]
            pos = part["position/value"]
            frames = pos.shape[0]
            self.assertEqual(pos.shape[1:], (500, 3))
            self.assertEqual(part["velocity/value"].shape, pos.shape)
            self.assertEqual(part["image/value"].shape, pos.shape)
            steps = part["position/step"][()]
            # Frames every 250000 collisions plus every stage end: 250k, 300k, 500k, 600k.
            self.assertEqual(list(steps), [250000, 300000, 500000, 600000])
            self.assertEqual(frames, 4)
            L = (500 / 0.25) ** (1 / 3)
            edges = part["box/edges/value"][()]
            self.assertEqual(edges.shape, (frames, 3, 3))
            np.testing.assert_allclose(edges[:, 0, 0], L)
            offset = part["box/lees_edwards/offset/value"][()][:, 0] if "box/lees_edwards" in part \
                else part["lees_edwards/offset/value"][()][:, 0]
            np.testing.assert_array_equal(edges[:, 1, 0], offset)
            self.assertTrue(np.all((offset >= 0) & (offset < L)))
            self.assertTrue(np.all(np.abs(pos[()]) <= L / 2 + 1e-9))
            # The production frames carry the shear offset; the melt frame has none.
            self.assertEqual(edges[0, 1, 0], 0.0)
            T = f["observables/T/value"][()]
            ts = read_csv(self.out / "timeseries.csv")
            np.testing.assert_array_equal(T.ravel(), ts["T"])
            self.assertIn("config", f["parameters"].attrs)

    def test_xyz_snapshots(self):
        snaps = sorted((self.out / "snapshots").iterdir())
        self.assertEqual([s.name for s in snaps],
                         ["snapshot_000000300000.xyz", "snapshot_000000500000.xyz",
                          "snapshot_000000600000.xyz"])
        lines = snaps[-1].read_text().splitlines()
        self.assertEqual(int(lines[0]), 500)
        self.assertIn("Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1", lines[1])
        self.assertIn("Lattice=", lines[1])
        self.assertIn("Collisions=600000", lines[1])
        self.assertIn("ShearRate=", lines[1])
        data = np.array([[float(x) for x in line.split()[1:]] for line in lines[2:]])
        self.assertEqual(data.shape, (500, 7))
        np.testing.assert_array_equal(data[:, 6], 0.5)
        # Positions and velocities equal the last H5MD frame exactly (17 significant digits).
        with h5py.File(self.out / "trajectory.h5", "r") as f:
            np.testing.assert_array_equal(data[:, 0:3], f["particles/all/position/value"][-1])
            np.testing.assert_array_equal(data[:, 3:6], f["particles/all/velocity/value"][-1])

    def test_summary_of_elastic_melt(self):
        s = json.loads((self.out / "summary.json").read_text())
        melt = s["stages"][0]
        self.assertEqual(melt["name"], "equilibrate")
        # Elastic: the temperature is exactly the initial one.
        self.assertAlmostEqual(melt["T"]["mean"], 1.0, places=10)
        # Z near Carnahan-Starling (1.7454 at n = 0.25); 3e5 collisions give ~0.3 % statistics.
        self.assertAlmostEqual(melt["Z"]["mean"], 1.7454, delta=0.02)
        prod = s["stages"][1]
        self.assertEqual(prod["shear_rate_from"], "energy-balance")
        self.assertAlmostEqual(prod["shear_rate"], 0.820898, places=5)
        for key in ("T", "T_local", "Z", "Pxy", "a_star", "eta_star", "N1", "N2",
                    "max_mode_amplitudes_k1"):
            self.assertIn(key, prod)
        self.assertGreater(prod["eta_star"]["mean"], 0)

    def test_timeseries_columns(self):
        ts = read_csv(self.out / "timeseries.csv")
        for c in ("collisions", "events", "time", "stage", "T", "T_local", "Txx", "Pxy",
                  "collision_rate", "dissipation_rate", "px", "mode_ux_amp", "mode_ux_phase",
                  "mode_n_amp", "mode_ux_floor", "mode_uz_m3_re"):
            self.assertIn(c, ts.dtype.names)
        # Momentum: zero total peculiar momentum throughout.
        self.assertLess(np.max(np.abs(ts["pec_px"])), 1e-9)
        # Stage start rows have empty windows (NaN), all others finite pressure.
        prod = ts["stage"] == 1
        self.assertTrue(math.isnan(ts["Pxy"][prod][0]))
        self.assertTrue(np.all(np.isfinite(ts["Pxy"][prod][1:])))


if __name__ == "__main__":
    unittest.main(verbosity=2)
