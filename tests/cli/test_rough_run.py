#!/usr/bin/python3
"""Rough spheres through `granshear run` (docs/rough-spheres.md):
- a sheared rough-sphere run reports both temperatures (T, T_rot) and the stresses in
  timeseries.csv and summary.json; the spins are in the XYZ snapshots (omega:R:3), the H5MD
  trajectory (/particles/all/angular_velocity) and the checkpoint (a stopped and resumed run
  equals the straight one, byte for byte);
- an equilibrating elastic (alpha = 1, beta = 1) stage holds the total energy and approaches
  equipartition;
- bad rough-sphere keys exit 2 with a message naming the key, the value and what is allowed.
About 15 s on one core.

usage: test_rough_run.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import csv
import json
import math
import os
import signal
import subprocess
import unittest

import h5py
import numpy as np
from cli_support import RunDirTestCase

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

BASE = """
[system]
N = 500
density = 0.25
seed = 3
model = "rough"
inertia_q = 0.4
rotational_temperature = 0.5
{extra_system}

[[stage]]
name = "equilibrate"
alpha = 1.0
beta = 1.0
shear_rate = 0.0
collisions = 40000

[[stage]]
name = "sheared"
alpha = 0.8
beta = 0.5
shear_rate = 0.5
collisions = 60000

[output]
every_collisions = 2000
snapshot_every_collisions = 50000
trajectory_every_collisions = 50000
checkpoint_every_collisions = 20000
"""


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] not in ("", "nan") else math.nan for r in rows]
            for k in rows[0]}


class RoughRun(RunDirTestCase):
    prefix = "granshear-rough-"

    def test_sheared_rough_run_reports_both_temperatures_and_stresses(self):
        cfg = self.config(BASE.format(extra_system=""))
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ts = read_csv(a / "timeseries.csv")
        for col in ("T", "T_rot", "beta", "Pxy", "Pxx"):
            self.assertIn(col, ts)
        stage = ts["stage"]
        eq = [i for i, s in enumerate(stage) if s == 0]
        sh = [i for i, s in enumerate(stage) if s == 1]
        # Equilibration (alpha = beta = 1): spins start at T_rot = 0.5, translation at T = 1;
        # the total (3/2)(T + T_rot) per grain is conserved (T has N - 1 degrees of freedom per
        # direction, T_rot N: the total is 3/2 ((N - 1) T + N T_rot) / N, exact to round-off),
        # and the two approach each other.
        n = 500
        total = [((n - 1) * ts["T"][i] + n * ts["T_rot"][i]) for i in eq]
        self.assertLess(max(abs(t - total[0]) for t in total), 1e-9 * total[0])
        self.assertAlmostEqual(ts["T_rot"][eq[0]], 0.5, places=12)
        self.assertLess(abs(ts["T_rot"][eq[-1]] - ts["T"][eq[-1]]), 0.1)
        self.assertTrue(all(ts["beta"][i] == 1.0 for i in eq))
        self.assertTrue(all(ts["beta"][i] == 0.5 for i in sh))
        # Sheared stage: both temperatures finite and positive, shear stress negative.
        self.assertTrue(all(ts["T_rot"][i] > 0 and ts["T"][i] > 0 for i in sh))
        pxy = [ts["Pxy"][i] for i in sh[1:]]
        self.assertLess(sum(pxy) / len(pxy), 0)
        summary = json.loads((a / "summary.json").read_text())
        st = summary["stages"][1]
        self.assertEqual(st["beta"], 0.5)
        for key in ("T", "T_rot", "T_rot_over_T", "Pxy", "Pyy"):
            self.assertIsNotNone(st[key]["mean"], key)
        self.assertGreater(st["T_rot"]["mean"], 0)
        self.assertLess(st["Pxy"]["mean"], 0)
        ratio = st["T_rot"]["mean"] / st["T"]["mean"]
        self.assertLess(abs(st["T_rot_over_T"]["mean"] - ratio), 0.05 * ratio)
        # The effective configuration names the model and beta.
        eff = (a / "config.toml").read_text()
        self.assertIn('model = "rough"', eff)
        self.assertIn("inertia_q = 0.4", eff)
        self.assertIn("beta = 0.5", eff)
        # XYZ: an omega column per grain, consistent with T_rot of the last sample.
        snap = sorted((a / "snapshots").iterdir())[-1]
        lines = snap.read_text().splitlines()
        self.assertIn("radius:R:1:omega:R:3", lines[1])
        w = np.array([[float(x) for x in ln.split()[8:11]] for ln in lines[2:2 + n]])
        t_rot = 0.1 * (w * w).sum() / (3 * n)
        self.assertAlmostEqual(t_rot / ts["T_rot"][-1], 1.0, places=9)
        # H5MD: angular velocities per frame.
        with h5py.File(a / "trajectory.h5", "r") as f:
            av = f["particles/all/angular_velocity/value"]
            self.assertEqual(av.shape[1:], (n, 3))
            self.assertEqual(av.shape[0], f["particles/all/position/value"].shape[0])
            self.assertTrue(np.allclose(av[-1], w, rtol=0, atol=1e-15 * np.abs(w).max()))
            self.assertIn("T_rot", f["observables"])
        # Checkpoint: stopped and resumed equals the straight run.
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "70000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)

    def test_init_file_with_spins(self):
        # A rough run's snapshot is a starting state with its spins (omega column read back).
        cfg = self.config(BASE.format(extra_system=""))
        a = self.dir / "a"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        snap = sorted((a / "snapshots").iterdir())[-1]
        text = """
[system]
init_file = "%s"
model = "rough"

[[stage]]
alpha = 1.0
beta = 1.0
collisions = 10
[output]
every_collisions = 10
""" % snap
        c2 = self.config(text, "c2.toml")
        b = self.dir / "b"
        r = run(["run", str(c2), "--out", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ts_a, ts_b = read_csv(a / "timeseries.csv"), read_csv(b / "timeseries.csv")
        self.assertAlmostEqual(ts_b["T_rot"][0] / ts_a["T_rot"][-1], 1.0, places=12)

    def test_bad_rough_keys_exit_2(self):
        cases = [
            (BASE.format(extra_system="").replace("beta = 0.5", "beta = 1.5"),
             ["stage[1] ('sheared').beta = 1.5", "[-1, 1]"]),
            (BASE.format(extra_system="").replace("inertia_q = 0.4", "inertia_q = 0.9"),
             ["system.inertia_q = 0.9", "(0, 2/3]"]),
            (BASE.format(extra_system="").replace('model = "rough"', 'model = "rugged"'),
             ["system.model = 'rugged'", "smooth, rough"]),
            (BASE.format(extra_system="").replace('model = "rough"\ninertia_q = 0.4\n'
                                                  'rotational_temperature = 0.5\n', ""),
             ["stage[0] ('equilibrate').beta = 1", "system.model = 'smooth'"]),
            (BASE.format(extra_system="").replace("shear_rate = 0.5",
                                                  'shear_rate = "energy-balance"'),
             ["stage[1] ('sheared').shear_rate = 'energy-balance'", "rough"]),
            (BASE.format(extra_system="").replace("rotational_temperature = 0.5",
                                                  "rotational_temperature = -1"),
             ["system.rotational_temperature = -1", ">= 0"]),
        ]
        for k, (text, needles) in enumerate(cases):
            cfg = self.config(text, "bad%d.toml" % k)
            out = self.dir / ("bad%d" % k)
            r = run(["run", str(cfg), "--out", str(out), "--quiet"])
            self.assertEqual(r.returncode, 2, r.stderr)
            for s in needles:
                self.assertIn(s, r.stderr)
            self.assertFalse((out / "timeseries.csv").exists())


if __name__ == "__main__":
    unittest.main()
