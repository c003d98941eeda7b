#!/usr/bin/python3
"""End-to-end tests of `granshear modes` as a user runs it (issue 9, docs/modes.md).

- A short sheared run sampled by time (N = 500, alpha = 0.7, 600 time units, every_time = 0.5):
  `granshear modes` writes modes.json, modes_report.md and the PNG plots; the JSON has the
  documented keys; the window is stationary; K_n,uz = i k (mass conservation) within 5 %; the
  lift-up coupling K_ux,uy has the sign of -a.
- The same run analysed with --m 1 --window-start/--window-end: the window is the one given.
- A run sampled by collisions: analysed on an interpolated grid, and the report says so.
- Bad arguments: exit code 2 and a message, for each kind.

usage: test_modes.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

CONFIG = """
[system]
N = 500
density = 0.25
seed = 11

[[stage]]
name = "melt"
alpha = 1.0
collisions = 20000

[[stage]]
name = "production"
alpha = 0.7
shear_rate = "energy-balance"
time = {time}

[output]
{sampling}
checkpoint_every_collisions = 0
xyz = false
h5md = false
"""


def run(args, **kw):
    return subprocess.run([EXE] + args, capture_output=True, text=True, **kw)


class ModesCommand(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = Path(cls.tmp.name)
        cls.run_dir = root / "timed"
        (root / "timed.toml").write_text(CONFIG.format(time=600, sampling="every_time = 0.5"))
        r = run(["run", str(root / "timed.toml"), "--out", str(cls.run_dir), "--quiet"])
        assert r.returncode == 0, r.stderr
        cls.coll_dir = root / "by_collisions"
        (root / "coll.toml").write_text(
            CONFIG.format(time=300, sampling="every_collisions = 1000"))
        r = run(["run", str(root / "coll.toml"), "--out", str(cls.coll_dir), "--quiet"])
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_outputs_and_physics(self):
        out = Path(self.tmp.name) / "modes_out"
        r = run(["modes", str(self.run_dir), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in ["modes.json", "modes_report.md", "correlation_m1.png", "correlation_m2.png",
                  "correlation_m3.png", "branches.png", "lift_up.png", "growth.png"]:
            self.assertTrue((out / f).exists(), f)
        d = json.loads((out / "modes.json").read_text())
        for key in ["window", "theory", "modes", "first_departure", "series", "sampling"]:
            self.assertIn(key, d)
        self.assertTrue(d["window"]["stationary"], d["window"]["stationarity"])
        self.assertFalse(d["resampled"])
        m1 = d["modes"][0]
        self.assertEqual(m1["m"], 1)
        self.assertTrue(m1["correlations"], m1["correlation_note"])
        self.assertEqual(len(m1["correlation"]["elements"]), 25)
        # Mass conservation: dA_n/dt = i k A_uz exactly (relative density).
        K = {(e["a"], e["b"]): e for e in m1["longitudinal_generator"]["K"]}
        knuz = K[("n", "uz")]["measured"]["im"]
        self.assertAlmostEqual(knuz / m1["k"], 1.0, delta=0.05)
        # Lift-up: the coupling has the sign of -a (a > 0).
        Ks = {(e["a"], e["b"]): e for e in m1["shear_generator"]["K"]}
        self.assertLess(Ks[("ux", "uy")]["measured"]["re"], 0.0)
        report = (out / "modes_report.md").read_text()
        self.assertIn("## Stationary window", report)
        self.assertIn("heating_imbalance", report)

    def test_window_and_modes_options(self):
        out = Path(self.tmp.name) / "modes_win"
        r = run(["modes", str(self.run_dir), "--m", "1", "--window-start", "200",
                 "--window-end", "500", "--out", str(out), "--no-plots"])
        self.assertEqual(r.returncode, 0, r.stderr)
        d = json.loads((out / "modes.json").read_text())
        self.assertEqual([m["m"] for m in d["modes"]], [1])
        self.assertGreaterEqual(d["window"]["t_start"], 200 - 1e-9)
        self.assertLessEqual(d["window"]["t_end"], 500 + 1e-9)
        self.assertFalse(list(out.glob("*.png")))

    def test_collision_sampled_run_is_interpolated(self):
        out = Path(self.tmp.name) / "modes_coll"
        r = run(["modes", str(self.coll_dir), "--out", str(out), "--no-plots"])
        self.assertEqual(r.returncode, 0, r.stderr)
        d = json.loads((out / "modes.json").read_text())
        self.assertTrue(d["resampled"])
        self.assertIn("interpolated", (out / "modes_report.md").read_text())

    def test_bad_arguments(self):
        rd = str(self.run_dir)
        cases = [
            ([], "RUN_DIR is required"),
            (["/nonexistent/dir"], "not a directory"),
            ([self.tmp.name], "not a run directory"),
            ([rd, "--m", "0"], "--m entry '0'"),
            ([rd, "--m", "1,1"], "repeated"),
            ([rd, "--m", "7"], "not in the run"),
            ([rd, "--m"], "--m needs a value"),
            ([rd, "--window-start", "x"], "not a finite number"),
            ([rd, "--window-start", "400", "--window-end", "100"], "must be before"),
            ([rd, "--window-start", "1e9"], "window given holds"),
            ([rd, "--stage", "9"], "no samples of stage 9"),
            ([rd, "--bogus"], "unexpected argument"),
        ]
        for args, msg in cases:
            r = run(["modes"] + args + ["--no-plots"] if args else ["modes"])
            self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
            self.assertIn(msg, r.stderr, f"{args}")


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]] + sys.argv[1:], verbosity=2)
