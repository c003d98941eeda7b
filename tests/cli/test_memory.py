#!/usr/bin/python3
"""The run's own report of its peak resident memory (issue 20): status.json's peak_resident_bytes
and peak_resident_bytes_per_particle agree with what the operating system measured for the
process (getrusage of the finished child), and the per-particle figure falls towards the
engine's cost as N grows (the fixed cost of the program spread over more grains).

usage: test_memory.py   with GRANSHEAR_EXECUTABLE=path/to/granshear

Opt-in (GRANSHEAR_MEMORY_1E6=1; ~2 CPU minutes, 1.3 GB of disk): the target of issue 20 at
N = 1000188 (the configuration of BENCHMARKS.md, "Memory of a running granshear run"): at most
250 B a grain, measured by the kernel, for a fresh run and for a run resumed from its checkpoint.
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

    def measured(self, args):
        """The kernel's peak resident bytes of `granshear args`, which must succeed."""
        r = subprocess.run([sys.executable, "-c", MEASURE, EXE] + args, capture_output=True,
                           text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        return float(r.stdout.strip())

    def run_one(self, n, melt, every):
        cfg = self.dir / ("n%d.toml" % n)
        cfg.write_text(config(n, melt, every))
        out = self.dir / ("n%d" % n)
        kernel = self.measured(["run", str(cfg), "--out", str(out), "--quiet"])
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

    @unittest.skipUnless(os.environ.get("GRANSHEAR_MEMORY_1E6") == "1",
                         "opt-in: GRANSHEAR_MEMORY_1E6=1 (N = 10^6, ~2 CPU minutes)")
    def test_a_million_grains_within_250_bytes_each(self):
        n = 1000188  # fcc, M = 63
        cfg = self.dir / "n1e6.toml"
        cfg.write_text(melt_and_shear(3000000, 3000000, seed=1, n=n, alpha=0.7, melt_name="melt",
                                      every_collisions=1000000,
                                      snapshot_every_collisions=2000000,
                                      trajectory_every_collisions=2000000,
                                      checkpoint_every_collisions=2000000))
        fresh = self.measured(["run", str(cfg), "--out", str(self.dir / "fresh"), "--quiet"])
        self.assertLessEqual(fresh / n, 250, "fresh run: %.1f B a grain" % (fresh / n))
        stopped = self.dir / "resumed"
        r = subprocess.run([EXE, "run", str(cfg), "--out", str(stopped), "--quiet",
                            "--stop-at-collisions", "4500000"], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)  # interrupted, checkpoint written
        resumed = self.measured(["run", "--resume", str(stopped), "--quiet"])
        self.assertLessEqual(resumed / n, 250, "resumed run: %.1f B a grain" % (resumed / n))
        self.assertEqual(json.loads((stopped / "status.json").read_text())["state"], "finished")


if __name__ == "__main__":
    unittest.main()
