#!/usr/bin/python3
"""The run's own report of its peak resident memory (issue 20): status.json's peak_resident_bytes
and peak_resident_bytes_per_particle agree with what the operating system measured for the
process (getrusage of the finished child), and the per-particle figure falls towards the
engine's cost as N grows (the fixed cost of the program spread over more grains).

usage: test_memory.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

from cli_support import melt_and_shear

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")


def config(n, melt, every):
    return melt_and_shear(melt, melt, seed=3, n=n, alpha=0.8, melt_name="melt",
                          every_collisions=every, snapshot_every_collisions=every,
                          checkpoint_every_collisions=every)


# Run granshear in a child of a fresh interpreter, which then prints the largest peak resident
# memory of its children (Linux: KiB): that of the one run, measured by the kernel.
MEASURE = """
import resource, subprocess, sys
r = subprocess.run(sys.argv[1:], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit("granshear failed: " + r.stderr)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024)
"""


class PeakResidentMemory(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def run_one(self, n, melt, every):
        cfg = self.dir / ("n%d.toml" % n)
        cfg.write_text(config(n, melt, every))
        out = self.dir / ("n%d" % n)
        r = subprocess.run([sys.executable, "-c", MEASURE, EXE, "run", str(cfg), "--out",
                            str(out), "--quiet"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        kernel = float(r.stdout.strip())
        st = json.loads((out / "status.json").read_text())
        self.assertEqual(st["state"], "finished")
        return st, kernel

    def test_status_reports_the_process_peak(self):
        per_particle = {}
        for n, melt, every in ((500, 20000, 10000), (32000, 400000, 200000)):
            with self.subTest(N=n):
                st, kernel = self.run_one(n, melt, every)
                peak = st["peak_resident_bytes"]
                self.assertIsInstance(peak, float)
                self.assertAlmostEqual(st["peak_resident_bytes_per_particle"], peak / n,
                                       delta=1e-9 * peak)
                # The last status is written just before the process ends: its peak is the
                # kernel's (at most what closing the files adds afterwards).
                self.assertLessEqual(peak, kernel)
                self.assertGreater(peak, 0.9 * kernel)
                # A program with the HDF5 library loaded: megabytes at least, and not absurd.
                self.assertGreater(peak, 2e6)
                self.assertLess(peak, 2e9)
                per_particle[n] = st["peak_resident_bytes_per_particle"]
        # The engine's state (~180 B a grain) is all that grows with N.
        self.assertGreater(per_particle[500], 3 * per_particle[32000])
        self.assertGreater(per_particle[32000], 150)


if __name__ == "__main__":
    unittest.main()
