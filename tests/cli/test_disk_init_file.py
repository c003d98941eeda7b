#!/usr/bin/python3
"""Hard disks (system.dimension = 2, docs/two-dimensions.md) started from an XYZ file: a 2-D
run's snapshot read back as system.init_file continues that run exactly (the same samples, the
same final snapshot); N and the density are optional and must agree with the file; a file with
a grain off the plane z = 0, or a density that disagrees, exits 2.

usage: test_disk_init_file.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import os
import subprocess
import unittest

import numpy as np
from cli_support import RunDirTestCase, melt_stage, run_config, shear_stage

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

SHEARED = shear_stage(10000, alpha=0.9, shear_rate=0.2, name="sheared")
OUTPUT = {"every_collisions": 1000}
CONFIG = run_config({"dimension": 2, "N": 224, "area_fraction": 0.236, "seed": 5},
                    [melt_stage(10000), SHEARED], OUTPUT)


def from_file(path, **system):
    """The sheared stage of CONFIG, started from the state in `path` (more [system] keys in
    `system`)."""
    return run_config({"dimension": 2, "init_file": str(path), **system}, [SHEARED], OUTPUT)


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True, timeout=300)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


class DiskInitFile(RunDirTestCase):
    prefix = "granshear-2d-init-"

    def test_snapshot_continues_the_same_trajectory(self):
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(self.config(CONFIG)), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        melt_end = a / "snapshots" / "snapshot_000000010000.xyz"
        self.assertIn('pbc="T T F"', melt_end.read_text().splitlines()[1])
        cfg = self.config(from_file(melt_end), "b.toml")
        r = run(["run", str(cfg), "--out", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ta, tb = read_csv(a / "timeseries.csv"), read_csv(b / "timeseries.csv")
        rows = ta[ta["stage"] == 1]
        self.assertEqual(len(rows), len(tb))
        for col in ("T", "Txx", "Tyy", "Txy", "mode_ux_amp", "pec_px"):
            self.assertTrue(np.array_equal(rows[col], tb[col]), col)
        self.assertTrue(np.all(tb["Tzz"] == 0))
        last_a = (a / "snapshots" / "snapshot_000000020000.xyz").read_text().splitlines()[2:]
        last_b = (b / "snapshots" / "snapshot_000000010000.xyz").read_text().splitlines()[2:]
        self.assertEqual(last_a, last_b)
        eff = (b / "config.toml").read_text()
        self.assertIn("dimension = 2", eff)
        self.assertIn("N = 224", eff)

    def test_bad_files_exit_2(self):
        a = self.dir / "a"
        r = run(["run", str(self.config(CONFIG)), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        snap = a / "snapshots" / "snapshot_000000010000.xyz"
        lines = snap.read_text().splitlines()
        parts = lines[5].split()
        parts[3] = "0.25"  # z of grain 3
        off_plane = self.dir / "off.xyz"
        off_plane.write_text("\n".join(lines[:5] + [" ".join(parts)] + lines[6:]) + "\n")
        cases = [
            (from_file(off_plane), ["particle 3 has z = 0.25", "plane z = 0"]),
            (from_file(snap, density=0.5),
             ["system.density = 0.5", "N / L^2", "remove density or make them agree"]),
            (from_file(snap, N=100), ["system.N = 100", "holds 224"]),
        ]
        for k, (text, needles) in enumerate(cases):
            out = self.dir / ("bad%d" % k)
            r = run(["run", str(self.config(text, "bad%d.toml" % k)), "--out", str(out),
                     "--quiet"])
            self.assertEqual(r.returncode, 2, (k, r.stderr))
            for s in needles:
                self.assertIn(s, r.stderr, k)


if __name__ == "__main__":
    unittest.main()
