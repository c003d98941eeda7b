"""Hard disks (system.dimension = 2, docs/two-dimensions.md) through the command line: a melted,
then sheared 2-D run; its time series in d = 2 (Tzz, Pzz, pz exactly 0, T from two degrees of
freedom, the steady T near the d = 2 energy balance); the XYZ snapshots as ASE reads them (a cell
periodic in x and y only, every z = 0); profiles along y only; a stop and --resume that
continues bit for bit; the 2-D H5MD trajectory (box dimension 2, two columns, the XYZ snapshots'
x and y) and its resume.

usage: test_two_dimensions.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import signal
import subprocess
import unittest

from cli_support import RunDirTestCase, disks_melt_and_shear

import numpy as np

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

CONFIG = disks_melt_and_shear(20000, 120000, seed=5, every_collisions=2000,
                              snapshot_every_collisions=40000, checkpoint_every_collisions=30000)


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True, timeout=300)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


class TwoDimensions(RunDirTestCase):
    prefix = "granshear-2d-"

    def test_run_outputs_and_resume(self):
        cfg = self.config(CONFIG)
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("dimension = 2", (a / "config.toml").read_text())
        self.assertFalse((a / "trajectory.h5").exists())

        ts = read_csv(a / "timeseries.csv")
        for col in ("Tzz", "Txz", "Tyz", "Pzz", "Pxz", "Pyz", "pz"):
            v = ts[col][~np.isnan(ts[col])]  # (the pressure of a zero-length window is nan)
            self.assertGreater(len(v), 60, col)
            self.assertTrue(np.all(v == 0.0), col)
        # T has two degrees of freedom: T = (Txx + Tyy) / 2.
        np.testing.assert_allclose(ts["T"], (ts["Txx"] + ts["Tyy"]) / 2, rtol=1e-12)
        self.assertTrue(np.all(ts["T"][ts["stage"] == 0] > 0.99))  # elastic: T stays 1
        # The sheared stage settles near the d = 2 Navier-Stokes balance at the start's T.
        sheared = ts["stage"] == 1
        a_rate = ts["shear_rate"][sheared][0]
        self.assertGreater(a_rate, 0.0)
        late = ts["T"][sheared][-30:]
        self.assertGreater(late.mean(), 0.7)
        self.assertLess(late.mean(), 1.3)

        prof = read_csv(a / "profiles.csv")
        self.assertEqual(set(prof["axis"]), {"y"})

        summary = json.loads((a / "summary.json").read_text())
        self.assertEqual(summary["dimension"], 2)
        self.assertAlmostEqual(summary["density"], 4 * 0.236 / np.pi, places=12)

        snaps = sorted((a / "snapshots").iterdir())
        self.assertTrue(snaps)
        text = snaps[-1].read_text().splitlines()
        self.assertIn('pbc="T T F"', text[1])
        import ase.io
        atoms = ase.io.read(str(snaps[-1]))
        self.assertEqual(list(atoms.pbc), [True, True, False])
        self.assertEqual(len(atoms), 224)
        self.assertTrue(np.all(atoms.positions[:, 2] - atoms.positions[0, 2] == 0.0))
        self.assertTrue(np.all(atoms.arrays["velo"][:, 2] == 0.0))

        # granshear plot: the figures of a 2-D run, none along a z axis the disks do not have.
        r = run(["plot", str(a)])
        self.assertEqual(r.returncode, 0, r.stderr)
        figs = {p.name for p in (a / "figures").iterdir()}
        self.assertIn("vx_vs_y.png", figs)
        self.assertIn("temperature_vs_collisions.png", figs)
        self.assertFalse({"peculiar_vx_vs_z.png", "density_z.png"} & figs, figs)

        # Stop inside the sheared stage and resume: the same files, byte for byte.
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "70000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in ("timeseries.csv", "profiles.csv", "summary.json"):
            self.assertEqual((a / f).read_bytes(), (b / f).read_bytes(), f)
        sa = sorted(p.name for p in (a / "snapshots").iterdir())
        self.assertEqual(sa, sorted(p.name for p in (b / "snapshots").iterdir()))
        for name in sa:
            self.assertEqual((a / "snapshots" / name).read_bytes(),
                             (b / "snapshots" / name).read_bytes(), name)

    def test_h5md_trajectory_and_resume(self):
        import h5py
        text = disks_melt_and_shear(20000, 60000, seed=5, every_collisions=2000,
                                    snapshot_every_collisions=20000,
                                    checkpoint_every_collisions=30000,
                                    trajectory_every_collisions=10000, h5md=True)
        cfg = self.config(text)
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        N = 224
        with h5py.File(a / "trajectory.h5", "r") as f:
            p = f["particles/all"]
            box = p["box"]
            self.assertEqual(int(box.attrs["dimension"]), 2)
            self.assertEqual([x.decode() for x in box.attrs["boundary"]], ["periodic", "periodic"])
            steps = p["position/step"][:]
            F = len(steps)
            self.assertGreaterEqual(F, 8)
            self.assertEqual(p["position/value"].shape, (F, N, 2))
            self.assertEqual(p["velocity/value"].shape, (F, N, 2))
            self.assertEqual(p["image/value"].shape, (F, N, 2))
            self.assertEqual(p["box/edges/value"].shape, (F, 2, 2))
            self.assertNotIn("angular_velocity", p)
            L = np.sqrt(N / (4 * 0.236 / np.pi))
            edges = p["box/edges/value"][:]
            offset = p["lees_edwards/offset/value"][:, 0]
            np.testing.assert_allclose(edges[:, 0, 0], L, rtol=1e-14)
            np.testing.assert_array_equal(edges[:, 1, 1], edges[:, 0, 0])
            np.testing.assert_array_equal(edges[:, 0, 1], 0.0)
            np.testing.assert_array_equal(edges[:, 1, 0], offset)
            self.assertTrue(np.any(offset != 0))  # the sheared stage moves the boundary
            # Observables in two dimensions: (xx, yy, xy) tensors, (px, py), units per area.
            obs = f["observables"]
            self.assertEqual(obs["temperature_tensor/value"].shape[1], 3)
            self.assertEqual(obs["pressure_tensor/value"].shape[1], 3)
            self.assertEqual(obs["momentum/value"].shape[1], 2)
            self.assertEqual(obs["pressure_tensor/value"].attrs["unit"], "E sigma-2")
            self.assertEqual(obs["profile_y_density/value"].attrs["unit"], "sigma-2")
            self.assertNotIn("profile_z_density", obs)
            ts = read_csv(a / "timeseries.csv")
            tt = obs["temperature_tensor/value"][:]
            self.assertEqual(len(tt), len(ts))
            np.testing.assert_array_equal(tt[:, 0], ts["Txx"])
            np.testing.assert_array_equal(tt[:, 1], ts["Tyy"])
            np.testing.assert_array_equal(tt[:, 2], ts["Txy"])
            np.testing.assert_array_equal(obs["momentum/value"][:, 1], ts["py"])
            # The frames at the snapshots' collision counts hold the snapshots' x, y exactly.
            pos, vel = p["position/value"], p["velocity/value"]
            snaps = sorted((a / "snapshots").iterdir())
            matched = 0
            for snap in snaps:
                c = int(snap.stem.split("_")[-1])
                k = np.flatnonzero(steps == c)
                self.assertEqual(len(k), 1, snap.name)
                rows = [line.split() for line in snap.read_text().splitlines()[2:]]
                xyz = np.array([[float(x) for x in row[1:7]] for row in rows])
                self.assertEqual(len(xyz), N)
                np.testing.assert_array_equal(xyz[:, 2], 0.0)
                np.testing.assert_array_equal(pos[k[0]], xyz[:, 0:2])
                np.testing.assert_array_equal(vel[k[0]], xyz[:, 3:5])
                matched += 1
            self.assertGreaterEqual(matched, 3)

        # Stop inside the sheared stage (after the checkpoint at 30000) and resume: the same
        # outputs, the trajectory dataset by dataset.
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "50000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        with h5py.File(b / "trajectory.h5", "r") as f:
            self.assertLess(len(f["particles/all/position/step"]), F)
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)


if __name__ == "__main__":
    unittest.main()
