"""`granshear sweep` with a base configuration of hard disks (`[system] dimension = 2`,
docs/sweeps.md, docs/two-dimensions.md): the plan takes the production lengths from the d = 2
theory for k along y (N_c = n (2 pi / k_c)^2, the growth rate at k1 = 2 pi / L of the square box),
the sweep's density replaces the base's area_fraction, [melt] reuse hands each replica's melt to
its productions through a 2-D init_file, and a tiny sweep of two disk runs plans, runs (through
Snakemake) and aggregates with the d = 2 verdict floors, the d = 2 theory and the 2-D labels and
size-scan figure.

Needs snakemake on PATH for the run part. A few CPU seconds."""
import csv
import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest
from pathlib import Path

from cli_support import melt_stage, run_config, shear_stage

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "granshear")

# The sweep's base: a melt, then the production the sweep varies; no snapshots, frames or
# checkpoints.
BASE = run_config({"dimension": 2, "N": 224, "area_fraction": 0.4, "lattice": "hexagonal",
                   "seed": 1, "temperature": 1.0},
                  [melt_stage(20000), shear_stage(40000)],
                  {"every_collisions": 1000, "snapshot_every_collisions": 0,
                   "trajectory_every_collisions": 0, "checkpoint_every_collisions": 0})

SWEEP = """
[sweep]
base = "base.toml"
stage = "production"
seed = 5

[production]
growth_times = 5
liftup_times = 2
min_time = 20
max_time = 40
min_samples = 100
max_samples = 400

[[point]]
density = 0.6
alpha = 0.7
N = [224, 1020]
"""


def theory(*args) -> dict:
    r = subprocess.run([EXE, "theory", "--json", *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads(r.stdout)


def find(j, key):
    """The first value of `key` anywhere in a nested JSON object."""
    if isinstance(j, dict):
        if key in j and not isinstance(j[key], (dict, list)):
            return j[key]
        for v in j.values():
            x = find(v, key)
            if x is not None:
                return x
    return None


class Sweep2D(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="granshear-sweep2d-")
        self.d = Path(self.tmp.name)
        (self.d / "base.toml").write_text(BASE)
        self.env = dict(os.environ, XDG_CACHE_HOME=str(self.d / ".cache"))

    def tearDown(self):
        self.tmp.cleanup()

    def sweep(self, text, *args):
        (self.d / "sweep.toml").write_text(text)
        return subprocess.run([EXE, "sweep", str(self.d / "sweep.toml"), "--out",
                               str(self.d / "sw"), *args], capture_output=True, text=True,
                              env=self.env)

    def table(self, name):
        with open(self.d / "sw" / name, newline="") as f:
            return list(csv.DictReader(f))

    def test_plan_uses_the_d2_theory(self):
        r = self.sweep(SWEEP, "--dry-run")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        plan = json.loads((self.d / "sw" / "sweep.json").read_text())
        self.assertEqual(plan["dimension"], 2)
        runs = {row["N"]: row for row in self.table("runs.csv")}
        nc2 = find(theory("--dimension", "2", "--alpha", "0.7", "--density", "0.6"), "N_c")
        nc3 = find(theory("--alpha", "0.7", "--density", "0.6"), "N_c")
        self.assertTrue(500 < nc2 < 1200, nc2)  # 828: the d = 2 value, not the 3-D one
        # (in d = 3 at n sigma^3 = 0.6 the theory has no N_c at all: k_c = 0)
        self.assertTrue(nc3 is None or abs(nc3 - nc2) > 0.1 * nc2, nc3)
        for N, row in runs.items():
            self.assertAlmostEqual(float(row["theory_N_c"]), nc2, delta=1e-6 * nc2)
            th = theory("--dimension", "2", "--alpha", "0.7", "--density", "0.6",
                        "--particles", N)
            rate = find(th, "growth_rate")
            self.assertAlmostEqual(float(row["growth_rate"]), rate, delta=1e-9 * abs(rate))
            self.assertAlmostEqual(float(row["growth_time"]), 1 / abs(rate),
                                   delta=1e-6 / abs(rate))
            # the square box: k1 = 2 pi / sqrt(N / n) enters the lift-up time 1 / (nu k1^2)
            nu = find(th, "eta") / 0.6
            k1 = 2 * math.pi / math.sqrt(int(N) / 0.6)
            self.assertAlmostEqual(float(row["liftup_time"]), 1 / (nu * k1 * k1), delta=1e-6)
            self.assertEqual(float(row["production_time"]), 40.0)  # capped by max_time
            # Enskog collisions of disks: N / 2 * 2 sqrt(pi) n chi sqrt(T) x time, Henderson chi
            phi = math.pi * 0.6 / 4
            chi = (1 - 7 * phi / 16) / (1 - phi) ** 2
            est = int(N) / 2 * 2 * math.sqrt(math.pi) * 0.6 * chi * 40.0
            self.assertAlmostEqual(float(row["est_collisions"]), est, delta=1.0)
            cfg = (self.d / "sw" / row["config"]).read_text()
            self.assertIn("dimension = 2", cfg)
            self.assertIn("density = 0.6", cfg)
            self.assertNotIn("area_fraction", cfg)
        self.assertLess(float(runs["224"]["growth_rate"]), 0)     # below N_c: stable
        self.assertGreater(float(runs["1020"]["growth_rate"]), 0)  # above N_c: grows

    @unittest.skipUnless(shutil.which("snakemake"), "snakemake is not on PATH")
    def test_melt_reuse_in_2d(self):
        """Two replicas share nothing; each production starts from its replica's melt, read back
        from the melt's final 2-D snapshot (system.init_file in 2-D)."""
        text = (SWEEP.replace("N = [224, 1020]", "N = [224]\nseeds = 2")
                + "\n[melt]\nreuse = true\n")
        r = self.sweep(text, "--cores", "1")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        sw = self.d / "sw"
        runs = self.table("runs.csv")
        self.assertEqual(len(runs), 2)
        for row in runs:
            cfg = (sw / row["config"]).read_text()
            self.assertIn("dimension = 2", cfg)
            self.assertIn("init_file", cfg)
            init = cfg.split("init_file = ")[1].split("\n")[0].strip().strip("'\"")
            self.assertIn(str(sw / "melts"), init)
            self.assertTrue(Path(init).exists(), init)
            # The production's first sample is the melt's final state: the same T (d = 2).
            with open(Path(init).parent.parent / "timeseries.csv", newline="") as f:
                melt_T = list(csv.DictReader(f))[-1]["T"]
            out = sw / row["dir"]
            with open(out / "timeseries.csv", newline="") as f:
                first = next(csv.DictReader(f))
            self.assertEqual(first["T"], melt_T)
        a = json.loads((sw / "analysis.json").read_text())
        self.assertEqual(a["finished"], 2)

    @unittest.skipUnless(shutil.which("snakemake"), "snakemake is not on PATH")
    def test_tiny_sweep_runs_and_aggregates(self):
        text = SWEEP.replace("N = [224, 1020]", "N = [224]\nseeds = 2")
        r = self.sweep(text, "--cores", "1")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        sw = self.d / "sw"
        a = json.loads((sw / "analysis.json").read_text())
        self.assertEqual(a["dimension"], 2)
        self.assertIn("k along y", a["theory_note"])
        self.assertEqual(a["finished"], 2)
        nc2 = find(theory("--dimension", "2", "--alpha", "0.7", "--density", "0.6"), "N_c")
        for run in a["runs"]:
            an = run["analysis"]
            self.assertEqual(an["dimension"], 2)
            self.assertAlmostEqual(an["N_c"], nc2, delta=1e-6 * nc2)
            self.assertAlmostEqual(run["theory"]["N_c"], nc2, delta=1e-6 * nc2)
            ev = an["evidence"]
            # d = 2 floors: temperature mode 2 sqrt(2/2) / sqrt(N), T noise sqrt(2 / (2 N))
            self.assertAlmostEqual(ev["temperature_floor"], 2 / math.sqrt(224), delta=1e-12)
            self.assertAlmostEqual(ev["T_relative_std_bound"],
                                   max(0.05, 5 * math.sqrt(1 / 224)), delta=1e-12)
            self.assertEqual(an["max_uz_thermal"], 0.0)  # disks have no u_z
            self.assertGreater(an["production_time"], 39.0)
        lines = a["theory_size_lines"]
        self.assertTrue(lines)
        self.assertTrue(all(abs(x["box_length"] - math.sqrt(x["N"] / 0.6)) < 1e-9 for x in lines))
        report = (sw / "report.md").read_text()
        self.assertIn("hard disks (d = 2)", report)
        self.assertIn("| n sigma^2 |", report)
        self.assertIn("N_c = n (2 pi / k_c)^2 for k along y", report)
        self.assertTrue((sw / "size_scan.png").stat().st_size > 10000)
        with open(sw / "boundary.csv", newline="") as f:
            (b,) = list(csv.DictReader(f))
        self.assertAlmostEqual(float(b["theory_N_c"]), nc2, delta=1e-6 * nc2)
        stab = json.loads((sw / "stability.json").read_text())
        self.assertEqual(stab["dimension"], 2)


if __name__ == "__main__":
    unittest.main()
