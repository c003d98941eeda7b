#!/usr/bin/python3
"""Issue 15: what a single run says about itself (points 3, 4, 13, 16).

- An unsteady sheared stage (heating under too strong a shear) is flagged: `steady: false` with
  reasons in summary.json, `rheology_valid: false`, a warning on stderr at the stage's end; a
  steady elastic stage is steady and has no rheology (no shear).
- A lattice at n sigma^3 = 1.2 (above hard-sphere freezing) does not melt: the FCC Bragg
  amplitude in summary.json stays near 1 and a warning says so; at n = 0.25 the melt is a fluid.
- `granshear theory --density 1.2` warns (stderr, and "warnings" in --json); the run and the
  theory accept the same densities.
- The H5MD trajectory records per frame the stage, alpha and shear rate, has unit attributes and a
  person as author ([meta] author, else $GRANSHEAR_AUTHOR).
- Integers are integers in summary.json; the XYZ Alpha is written at round-trip precision.

usage: test_steady.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import subprocess
import sys
import unittest
from pathlib import Path

import h5py
import numpy as np

from cli_support import RunDirTestCase

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")
HERE = Path(__file__).resolve().parent

HEATING = """
[meta]
author = "A. Person"

[system]
N = 500
density = 0.25
seed = 3

[[stage]]
name = "melt"
alpha = 1.0
collisions = 1e5

[[stage]]
name = "heating"
alpha = 0.999
shear_rate = 1.5
collisions = 2e5

[output]
every_collisions = 2000
snapshot_every_collisions = 100000
trajectory_every_collisions = 50000
"""

FROZEN = """
[system]
N = 500
density = 1.2
seed = 3

[[stage]]
name = "melt"
alpha = 1.0
collisions = 5e4

[output]
every_collisions = 1000
h5md = false
"""


def run(args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([EXE] + args, capture_output=True, text=True, env=e)


class Steady(RunDirTestCase):
    prefix = "granshear-steady-"

    def test_unsteady_shear_is_flagged_and_trajectory_records_the_stages(self):
        out = self.dir / "heat"
        r = run(["run", str(self.config(HEATING)), "--out", str(out), "--quiet"],
                env={"GRANSHEAR_AUTHOR": "Not Used"})
        self.assertEqual(r.returncode, 0, r.stderr)
        s = json.loads((out / "summary.json").read_text())
        melt, heat = s["stages"]
        # The elastic melt: steady, a fluid, no rheology.
        self.assertTrue(melt["steady"], melt["reasons"])
        self.assertEqual(melt["reasons"], [])
        self.assertFalse(melt["rheology_valid"])
        self.assertIn("no shear", melt["rheology_note"])
        self.assertFalse(melt["order_parameter"]["crystalline"])
        self.assertLess(melt["order_parameter"]["amplitude"], 0.3)
        self.assertEqual(melt["order_parameter"]["collisions"], 100000)
        # The heating stage: T climbs, so not steady, and its means are not rheology.
        self.assertFalse(heat["steady"])
        self.assertTrue(any(x.startswith("T drifts: T = ") for x in heat["reasons"]),
                        heat["reasons"])
        self.assertFalse(heat["rheology_valid"])
        self.assertIn("not a steady uniform shear", heat["rheology_note"])
        self.assertIn("warning: stage 1 'heating' is not a steady uniform shear: T fluctuates",
                      r.stderr)
        self.assertIn("; T drifts: T = ", r.stderr)
        self.assertIn('"rheology_valid": false', r.stderr)
        self.assertNotIn("stage 0 'melt' is not", r.stderr)
        self.assertNotIn("ended as a crystal", r.stderr)
        # error_converged: false comes with its explanation.
        for key in ("T", "eta_star", "N1"):
            st = heat[key]
            if not st["error_converged"]:
                self.assertIn("lower bound", st["error_note"])
        # Integers as integers.
        self.assertIsInstance(heat["first_collisions"], int)
        self.assertIsInstance(heat["last_collisions"], int)
        self.assertEqual(heat["last_collisions"], 300000)

        with h5py.File(out / "trajectory.h5", "r") as f:
            p = f["particles/all"]
            steps = p["position/step"][:]
            stage = p["stage/value"][:]
            alpha = p["alpha/value"][:]
            a = p["lees_edwards/shear_rate/value"][:, 0]
            offset = p["lees_edwards/offset/value"][:, 0]
            L = p["box/edges/value"][0, 0, 0]
            t = p["position/time"][:]
            self.assertEqual(list(steps), [50000, 100000, 150000, 200000, 250000, 300000])
            # The frame at 1e5 collisions is the melt's last (written at its end); shearing
            # starts there.
            self.assertEqual(list(stage), [0, 0, 1, 1, 1, 1])
            self.assertEqual(list(alpha), [1.0, 1.0, 0.999, 0.999, 0.999, 0.999])
            self.assertEqual(list(a), [0, 0, 1.5, 1.5, 1.5, 1.5])
            # What an outside checker can now do: recompute the offset from a L (t - t_start).
            t0 = t[1]
            self.assertTrue(np.all(offset[:2] == 0))
            want = np.mod(1.5 * L * (t[2:] - t0), L)
            self.assertTrue(np.allclose(offset[2:], want, atol=1e-9 * L), (offset, want))
            self.assertEqual(f["h5md/author"].attrs["name"], "A. Person")  # [meta] author wins
            self.assertEqual(p["position/value"].attrs["unit"], "sigma")
            self.assertEqual(p["position/time"].attrs["unit"], "tau")
            self.assertEqual(p["lees_edwards/shear_rate/value"].attrs["unit"], "tau-1")
            self.assertEqual(f["observables/T/value"].attrs["unit"], "E")
            self.assertEqual(list(f["h5md/modules/units"].attrs["version"]), [1, 0])
        # The Python reader sees the same (python/granshear/rundir.py).
        sys.path.insert(0, os.environ.get("GRANSHEAR_PYTHON_DIR", str(HERE.parents[1] / "python")))
        from granshear import rundir
        fi = rundir.read_frame_info(out)
        self.assertEqual(list(fi["stage"]), [0, 0, 1, 1, 1, 1])
        self.assertEqual(list(fi["shear_rate"]), [0, 0, 1.5, 1.5, 1.5, 1.5])
        self.assertEqual(list(fi["alpha"]), [1.0, 1.0, 0.999, 0.999, 0.999, 0.999])
        self.assertEqual(list(fi["step"]), list(steps))
        self.assertIsNone(rundir.read_frame_info(self.dir / "nowhere"))
        snaps = sorted((out / "snapshots").iterdir())
        header = snaps[-1].read_text().splitlines()[1]
        self.assertIn(" Alpha=0.999 ", header + " ")  # round-trip %.17g, not 0.999000

    def test_author_from_environment(self):
        cfg = HEATING.replace('[meta]\nauthor = "A. Person"\n', "").replace("2e5", "2e4")
        out = self.dir / "env"
        r = run(["run", str(self.config(cfg)), "--out", str(out), "--quiet"],
                env={"GRANSHEAR_AUTHOR": "B. Person"})
        self.assertEqual(r.returncode, 0, r.stderr)
        with h5py.File(out / "trajectory.h5", "r") as f:
            self.assertEqual(f["h5md/author"].attrs["name"], "B. Person")

    def test_frozen_lattice_is_reported(self):
        out = self.dir / "frozen"
        r = run(["run", str(self.config(FROZEN)), "--out", str(out), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        s = json.loads((out / "summary.json").read_text())
        o = s["stages"][0]["order_parameter"]
        self.assertTrue(o["crystalline"], o)
        self.assertGreater(o["amplitude"], 0.5)
        self.assertEqual(o["cells"], 5)
        self.assertAlmostEqual(o["fluid_level"], 500 ** -0.5)
        self.assertIn("warning: stage 0 'melt' ended as a crystal: FCC Bragg amplitude", r.stderr)
        self.assertIn("did not melt", r.stderr)
        self.assertIn("above the hard-sphere freezing density", r.stderr)

    def test_theory_warns_above_freezing_and_shares_the_density_range(self):
        r = run(["theory", "--density", "1.2", "--alpha", "0.9", "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        self.assertEqual(len(j["warnings"]), 1)
        self.assertIn("freezing density", j["warnings"][0])
        self.assertIn("granshear theory: warning: density n sigma^3 = 1.2", r.stderr)
        self.assertIsInstance(j["particles"], int)  # 13500, not 13500.0
        r = run(["theory", "--density", "0.25", "--alpha", "0.9", "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["warnings"], [])
        self.assertNotIn("warning", r.stderr)
        r = run(["theory", "--density", "0.25", "--alpha", "0.9"])
        self.assertNotIn("warning", r.stderr)
        # One limit: 1.2 accepted by both, 1.21 refused by both (exit 2).
        r = run(["theory", "--density", "1.21", "--alpha", "0.9"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("0 < n <= 1.2 ", r.stderr)
        cfg = FROZEN.replace("density = 1.2", "density = 1.21")
        r = run(["run", str(self.config(cfg)), "--out", str(self.dir / "x"), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("(0, 1.2]", r.stderr)


if __name__ == "__main__":
    unittest.main()
