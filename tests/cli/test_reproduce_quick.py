#!/usr/bin/python3
"""`granshear reproduce --quick` end to end (issue 5): every figure a valid PNG with content,
reproduce.json with every field for every run, report.md present and saying it is quick; and a
second invocation reuses the finished runs.

usage: test_reproduce_quick.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")
FIGURES = ["fig1_temperature.png", "fig2_vx_vs_y.png", "fig3_peculiar_vx_vs_z.png", "modes.png",
           "density_z.png"]
RUN_KEYS = ["N", "alpha", "density", "shear_rate", "T_mean", "T_relative_std", "max_mode_ux",
            "measured_growth_rate", "predicted_growth_rate", "verdict"]


class ReproduceQuick(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear-repro-")
        cls.dir = Path(cls.tmp.name) / "quick"
        t0 = time.time()
        cls.result = subprocess.run([EXE, "reproduce", "--quick", "--out", str(cls.dir), "--jobs", "2"],
                                    capture_output=True, text=True)
        cls.seconds = time.time() - t0

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_code_and_time(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr[-3000:])
        self.assertLess(self.seconds, 600, "quick reproduction should take a few minutes")

    def test_figures_are_valid_pngs(self):
        for name in FIGURES:
            with self.subTest(name):
                p = self.dir / name
                self.assertTrue(p.exists(), name)
                self.assertEqual(p.read_bytes()[:8], b"\x89PNG\r\n\x1a\n")
                self.assertGreater(p.stat().st_size, 10000)
                img = mpimg.imread(str(p))
                self.assertGreater(float(np.std(img[..., :3])), 0.01, name + " looks blank")

    def test_reproduce_json(self):
        d = json.loads((self.dir / "reproduce.json").read_text())
        self.assertTrue(d["quick"])
        for k in ("k_c", "N_c", "alpha_c"):
            self.assertIsInstance(d["theory"][k], float)
        names = [r["name"] for r in d["runs"]]
        self.assertEqual(names, ["N500_alpha0.7", "N13500_alpha0.7", "N13500_alpha0.9",
                                 "N13500_alpha0.6"])
        for r in d["runs"]:
            for k in RUN_KEYS:
                self.assertIn(k, r, r["name"] + ": " + k)
            self.assertIn(r["verdict"], ("stable", "unstable"))
            self.assertTrue(r["finished"])
        self.assertIn("verdict_rule", d)
        self.assertIn("production_reason", d)

    def test_report(self):
        text = (self.dir / "report.md").read_text()
        self.assertIn("quick", text.lower())
        for name in FIGURES:
            self.assertIn(name, text)

    def test_second_invocation_reuses_runs(self):
        r = subprocess.run([EXE, "reproduce", "--quick", "--out", str(self.dir), "--jobs", "2"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertIn("already finished", r.stderr)
        self.assertNotIn("started", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
