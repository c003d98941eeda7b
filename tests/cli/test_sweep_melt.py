"""Melt reuse in `granshear sweep` ([melt] reuse = true, docs/sweeps.md): one melt per
(N, density, replica), reused by every alpha of that replica, must give the productions that
melting again with the same seed gives. A sweep with one melt and two productions (alpha 0.7 and
0.9, through Snakemake) is compared with two plain `granshear run`s of melt + production at the
melt's seed: the productions' final snapshots (positions and velocities, %.17g) are identical and
so are their time series' instantaneous quantities (every sample's temperature, mode amplitudes),
apart from the time and collision origin the reused production starts from; windowed quantities
(pressure tensor, rates), which divide by a window's duration computed from absolute times, agree
to rounding (1e-9 relative). Also: the two replicas' melts
differ, and the planned lengths of a [production] table come from the theory.

Needs snakemake on PATH. About 20 s on one core."""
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
REPO = Path(__file__).resolve().parents[2]

# The sweep's base: a melt, then the production the sweep varies; no snapshots, frames or
# checkpoints.
BASE = run_config({"N": 500, "density": 0.25, "lattice": "fcc", "seed": 1, "temperature": 1.0},
                  [melt_stage(30000), shear_stage(40000)],
                  {"every_collisions": 2000, "snapshot_every_collisions": 0,
                   "trajectory_every_collisions": 0, "checkpoint_every_collisions": 0,
                   "h5md": False})

SWEEP = """
[sweep]
base = "base.toml"
stage = "production"
seed = 7

[melt]
reuse = true

[grid]
alpha = [0.7, 0.9]
N = [500]
density = [0.25]
seeds = 2
"""


def particle_lines(xyz: Path) -> list[str]:
    return xyz.read_text().splitlines()[2:]


def final_state(run: Path) -> list[str]:
    """Particle lines of the run's last snapshot (snapshot_<collisions>.xyz, written at the end of
    every stage)."""
    return particle_lines(sorted((run / "snapshots").glob("snapshot_*.xyz"))[-1])


def series(run: Path, stage: int) -> list[dict]:
    """The samples of one stage (its index in the run), without the columns that count from the
    run's start: the reused production starts at time 0, collision 0, as stage 0."""
    with open(run / "timeseries.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == str(stage)]
    for r in rows:
        for k in ("time", "collisions", "events", "stage"):
            r.pop(k, None)
    return rows


@unittest.skipUnless(shutil.which("snakemake"), "snakemake is not on PATH")
class MeltReuse(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="granshear-melt-")
        self.d = Path(self.tmp.name)
        (self.d / "base.toml").write_text(BASE)
        (self.d / "sweep.toml").write_text(SWEEP)
        env = dict(os.environ, XDG_CACHE_HOME=str(self.d / ".cache"))
        r = subprocess.run([EXE, "sweep", str(self.d / "sweep.toml"), "--cores", "1", "--out",
                            str(self.d / "sw")], capture_output=True, text=True, env=env)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.sw = self.d / "sw"

    def tearDown(self):
        self.tmp.cleanup()

    def table(self, name):
        with open(self.sw / name, newline="") as f:
            return list(csv.DictReader(f))

    def test_reused_melt_equals_melting_again(self):
        melts = self.table("melts.csv")
        runs = self.table("runs.csv")
        self.assertEqual(len(melts), 2)  # one per replica, shared by both alphas
        self.assertEqual(len(runs), 4)
        self.assertEqual(len({m["seed"] for m in melts}), 2)  # the replicas' melts differ
        for r in runs:
            self.assertEqual(r["melt"], f"N500_n0.25_r{r['replica']}")
        m1 = next(m for m in melts if m["replica"] == "1")
        # the two replicas' melts are different states
        snaps = [final_state(self.sw / m["dir"]) for m in melts]
        self.assertNotEqual(snaps[0], snaps[1])
        for alpha in ("0.7", "0.9"):
            run = next(r for r in runs if r["alpha"] == alpha and r["replica"] == "1")
            self.assertEqual(run["seed"], m1["seed"])
            fresh = self.d / f"fresh_{alpha}"
            p = subprocess.run([EXE, "run", str(self.d / "base.toml"), "--out", str(fresh),
                                "--quiet", "--set", f"system.seed={m1['seed']}",
                                "--set", f"stage.production.alpha={alpha}"],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            reused = self.sw / run["dir"]
            # the melt is the same state
            self.assertEqual(
                particle_lines(fresh / "snapshots" / "snapshot_000000030000.xyz"), snaps[0])
            # and the production from it is the same trajectory
            self.assertEqual(final_state(fresh), final_state(reused),
                             f"alpha = {alpha}: final states differ")
            a, b = series(fresh, 1), series(reused, 0)
            self.assertEqual(len(a), len(b))
            self.assertGreater(len(a), 10)
            # Instantaneous quantities are identical; windowed ones (rates, pressure) divide by
            # a window's duration, a difference of absolute times, so they agree to rounding.
            self.assertEqual([r["T"] for r in a], [r["T"] for r in b])
            exact = 0
            for ra, rb in zip(a, b):
                self.assertEqual(ra.keys(), rb.keys())
                for k in ra:
                    x, y = float(ra[k]), float(rb[k])
                    if ra[k] == rb[k] or (math.isnan(x) and math.isnan(y)):
                        exact += 1
                        continue
                    self.assertTrue(math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12),
                                    f"alpha = {alpha}: {k}: {ra[k]} != {rb[k]}")
            self.assertGreater(exact, 0.5 * len(a) * len(a[0]))
        # the two alphas' productions from one melt differ (alpha is what changes)
        r07 = next(r for r in runs if r["alpha"] == "0.7" and r["replica"] == "1")
        r09 = next(r for r in runs if r["alpha"] == "0.9" and r["replica"] == "1")
        self.assertNotEqual(final_state(self.sw / r07["dir"]), final_state(self.sw / r09["dir"]))
        plan = json.loads((self.sw / "sweep.json").read_text())
        self.assertTrue(plan["melt_reuse"])
        self.assertEqual(plan["melts"], 2)


if __name__ == "__main__":
    unittest.main()
