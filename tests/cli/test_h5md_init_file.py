#!/usr/bin/python3
"""system.init_file may be an H5MD trajectory: a run starts from its last frame
(docs/configuration.md).

For smooth spheres, rough spheres, a binary mixture and hard disks: a run writes its trajectory
and XYZ snapshots at the same collision counts, so that its last frame and its last snapshot are
the same state; a run started from the trajectory then follows exactly the trajectory of the same
run started from the snapshot (time series and snapshots byte for byte). Bad files (the other
dimension's layout, an HDF5 file that is no trajectory, a mixture's file without radii) exit 2
naming system.init_file. A trajectory behind an HDF5 user block is read as any other.

usage: test_h5md_init_file.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import os
import subprocess
import unittest

from cli_support import BINARY_SPECIES, RunDirTestCase

import h5py
import numpy as np

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

SPHERES = """
[system]
N = 500
density = 0.3
seed = 9
{system}

[[stage]]
name = "melt"
alpha = 1.0
collisions = 20000
{stage}
"""

DISKS = """
[system]
dimension = 2
N = 224
area_fraction = 0.3
seed = 9

[[stage]]
name = "melt"
alpha = 1.0
collisions = 20000
"""

# The first run's stages: its last trajectory frame and last snapshot are at 40000 collisions.
SHEARED = """
[[stage]]
name = "sheared"
alpha = 0.8
shear_rate = 0.4
collisions = 20000
{stage}
"""

OUTPUT = """
[output]
every_collisions = 2000
snapshot_every_collisions = 10000
trajectory_every_collisions = 10000
h5md = true
"""

# The continuation, from a file.
CONTINUE = """
[system]
init_file = "{init}"
{system}

[[stage]]
name = "continued"
alpha = 0.8
shear_rate = 0.4
collisions = 20000
{stage}

[output]
every_collisions = 2000
snapshot_every_collisions = 10000
h5md = false
"""

MODELS = {
    "smooth": (SPHERES.format(system="", stage=""), "", ""),
    "rough": (SPHERES.format(system='model = "rough"', stage=""), 'model = "rough"',
              "beta = 0.3"),
    "mixture": (SPHERES.replace("density = 0.3", "packing_fraction = 0.15").format(
        system='model = "mixture"', stage="") + BINARY_SPECIES, 'model = "mixture"', ""),
    "disks": (DISKS, "dimension = 2", ""),
}


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True, timeout=300)


class H5mdInitFile(RunDirTestCase):
    prefix = "granshear-h5init-"

    def first_run(self, model):
        text, _, stage = MODELS[model]
        first = self.config(text + SHEARED.format(stage=stage) + OUTPUT, model + ".toml")
        out = self.dir / model
        r = run(["run", str(first), "--out", str(out), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return out

    def continue_from(self, model, init, name):
        _, system, stage = MODELS[model]
        cfg = self.config(CONTINUE.format(init=init, system=system, stage=stage), name + ".toml")
        out = self.dir / name
        r = run(["run", str(cfg), "--out", str(out), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return out

    def test_a_trajectory_continues_as_its_last_snapshot(self):
        for model in MODELS:
            with self.subTest(model=model):
                a = self.first_run(model)
                with h5py.File(a / "trajectory.h5", "r") as f:
                    steps = f["particles/all/position/step"][:]
                self.assertEqual(int(steps[-1]), 40000)
                snap = a / "snapshots" / "snapshot_000000040000.xyz"
                self.assertTrue(snap.exists())
                h = self.continue_from(model, a / "trajectory.h5", model + "_from_h5md")
                x = self.continue_from(model, snap, model + "_from_xyz")
                self.assertEqual((h / "timeseries.csv").read_bytes(),
                                 (x / "timeseries.csv").read_bytes())
                names = sorted(p.name for p in (h / "snapshots").iterdir())
                self.assertEqual(names, sorted(p.name for p in (x / "snapshots").iterdir()))
                self.assertGreaterEqual(len(names), 2)
                for n in names:
                    self.assertEqual((h / "snapshots" / n).read_bytes(),
                                     (x / "snapshots" / n).read_bytes(), n)

    def test_a_trajectory_behind_a_user_block_is_read(self):
        # HDF5 allows a user block before the signature (h5jam; here h5py's userblock_size):
        # such a file is still a trajectory, and the run starts from its last frame.
        a = self.first_run("smooth")
        blocked = self.dir / "blocked.h5"
        with h5py.File(a / "trajectory.h5", "r") as src, \
                h5py.File(blocked, "w", userblock_size=512) as dst:
            for name in src:
                src.copy(name, dst)
        self.assertNotEqual(blocked.read_bytes()[:4], b"\x89HDF")
        b = self.continue_from("smooth", blocked, "from_blocked")
        h = self.continue_from("smooth", a / "trajectory.h5", "from_h5md")
        self.assertEqual((b / "timeseries.csv").read_bytes(), (h / "timeseries.csv").read_bytes())

    def refused(self, text, *words):
        r = run(["run", str(self.config(text, "bad.toml")), "--out", str(self.dir / "bad")])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("system.init_file", r.stderr)
        for w in words:
            self.assertIn(w, r.stderr)
        self.assertFalse((self.dir / "bad" / "timeseries.csv").exists())

    def test_bad_trajectories_are_refused(self):
        spheres = self.first_run("smooth") / "trajectory.h5"
        # A 3-D trajectory for a run of disks.
        self.refused(CONTINUE.format(init=spheres, system="dimension = 2", stage=""),
                     "3-D frames", "system.dimension = 2")
        # An HDF5 file that holds no trajectory.
        other = self.dir / "other.h5"
        with h5py.File(other, "w") as f:
            f["data"] = np.zeros(3)
        self.refused(CONTINUE.format(init=other, system="", stage=""),
                     "/particles/all/position/value")
        # A mixture from a trajectory without per-grain radii.
        stripped = self.dir / "stripped.h5"
        with h5py.File(spheres, "r") as src, h5py.File(stripped, "w") as dst:
            for name in ("h5md", "particles", "observables"):
                src.copy(name, dst)
            del dst["particles/all/radius"]
        self.refused(CONTINUE.format(init=stripped, system='model = "mixture"', stage=""),
                     "radius")


if __name__ == "__main__":
    unittest.main()
