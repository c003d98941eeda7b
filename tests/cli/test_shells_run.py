#!/usr/bin/python3
"""`granshear run` with the neighbour-shell engine (docs/engine.md, engine.neighbour_shells).

- Resume equality: a dense fluid (n = 0.85) with shells, an elastic stage then a sheared
  inelastic one, stopped once in each stage and resumed: time series, profiles, summary,
  snapshots and trajectory identical to the run that never stopped.
- The same physics: "on" and "off" give the same compressibility factor Z and collision rate
  within 4 combined standard errors (different trajectories, the same fluid).
- The automatic choice: shells at a dense density, cells at a dilute one and for rough spheres,
  recorded in status.json, summary.json and the effective config.toml.
- Bad values of engine.neighbour_shells and engine.shell_skin: exit 2 naming the key, the value
  and what is allowed; "on" refused for rough spheres and hard disks.

usage: test_shells_run.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import math
import os
import signal
import subprocess
import unittest

from cli_support import RunDirTestCase

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")


def dense(shells, melt=40000, prod=40000, density=0.85, n=864, seed=7, extra="",
          shear='"energy-balance"', **output):
    """A dense run: an elastic stage, then alpha = 0.9 at the energy-balance shear rate."""
    out = {"every_collisions": 4000}
    out.update(output)
    lines = "".join("%s = %s\n" % kv for kv in out.items())
    engine = "" if shells is None else f'[engine]\nneighbour_shells = "{shells}"\n'
    return f"""
[system]
N = {n}
density = {density}
seed = {seed}
{extra}
[[stage]]
name = "melt"
alpha = 1.0
collisions = {melt}

[[stage]]
name = "sheared"
alpha = 0.9
shear_rate = {shear}
collisions = {prod}

[output]
{lines}
{engine}"""


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True)


def engine_of(d):
    """The engine a run directory says it used, in each of the three places."""
    status = json.loads((d / "status.json").read_text())["engine"]
    summary = json.loads((d / "summary.json").read_text())["engine"]
    config = [line for line in (d / "config.toml").read_text().splitlines()
              if line.startswith("engine = ")]
    return status, summary, config


class Base(RunDirTestCase):
    prefix = "granshear-shells-"


class Resume(Base):
    def test_stop_in_each_stage_and_resume_equals_straight_run(self):
        # engine.neighbour_shells not given: "auto", which takes shells at n = 0.85.
        cfg = self.config(dense(None, snapshot_every_collisions=30000,
                                trajectory_every_collisions=20000,
                                checkpoint_every_collisions=25000))
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(engine_of(a), ("shells", "shells", ['engine = "shells"']))
        # Stopped in the unsheared stage, resumed and stopped in the sheared one, resumed.
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "17001"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        r = run(["run", "--resume", str(b), "--quiet", "--stop-at-collisions", "61234"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        self.assertEqual(json.loads((b / "status.json").read_text())["engine"], "shells")
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)

    def test_off_at_a_dense_density_resumes_with_cells(self):
        # "off" where "auto" would take shells: the cell engine writes the checkpoint and
        # continues it.
        cfg = self.config(dense("off"))
        b = self.dir / "b"
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "10000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        self.assertEqual(json.loads((b / "status.json").read_text())["engine"], "cells")
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(engine_of(b), ("cells", "cells", ['engine = "cells"']))


class SamePhysics(Base):
    def test_on_and_off_agree_within_errors(self):
        # Elastic, n = 0.85: Z and the collision rate of the two engines' runs (long enough for
        # errors of ~1 %); their difference within 4 combined standard errors, and the errors
        # small enough that the check means something.
        stats = {}
        for mode in ("on", "off"):
            cfg = self.config(dense(mode, melt=100000, prod=300000, n=864, seed=11)
                              .replace("alpha = 0.9\nshear_rate = \"energy-balance\"",
                                       "alpha = 1.0"), f"{mode}.toml")
            d = self.dir / mode
            r = run(["run", str(cfg), "--out", str(d), "--quiet"])
            self.assertEqual(r.returncode, 0, r.stderr)
            stats[mode] = json.loads((d / "summary.json").read_text())["stages"][1]
        self.assertEqual(engine_of(self.dir / "on")[0], "shells")
        self.assertEqual(engine_of(self.dir / "off")[0], "cells")
        for key in ("Z", "collision_rate"):
            on, off = stats["on"][key], stats["off"][key]
            err = math.hypot(on["error"], off["error"])
            self.assertLess(err, 0.03 * abs(off["mean"]), key)
            self.assertLess(abs(on["mean"] - off["mean"]), 4 * err,
                            f"{key}: on {on['mean']} +- {on['error']}, "
                            f"off {off['mean']} +- {off['error']}")
        # T of an elastic fluid is 1 (up to the centre-of-mass correction) in both.
        for mode in ("on", "off"):
            self.assertAlmostEqual(stats[mode]["T"]["mean"], 1.0, delta=0.02)


class AutomaticChoice(Base):
    def test_dense_dilute_and_rough(self):
        cases = [
            ("dense", dense(None, melt=2000, prod=2000, density=0.85), "shells"),
            ("threshold", dense(None, melt=2000, prod=2000, density=0.8), "shells"),
            ("below", dense(None, melt=2000, prod=2000, density=0.75), "cells"),
            ("dilute", dense(None, melt=2000, prod=2000, density=0.25), "cells"),
            ("rough", dense(None, melt=2000, prod=2000, extra='model = "rough"\n', shear=0.5),
             "cells"),
            ("off", dense("off", melt=2000, prod=2000), "cells"),
            ("on dilute", dense("on", melt=2000, prod=2000, density=0.25), "shells"),
            # N = 108 at n = 0.85: L = 5.0, too small a box for the shells' cells of 1.5.
            ("small box", dense(None, melt=2000, prod=2000, n=108), "cells"),
        ]
        for label, text, want in cases:
            with self.subTest(label):
                d = self.dir / label.replace(" ", "_")
                r = run(["run", str(self.config(text)), "--out", str(d), "--quiet"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(engine_of(d), (want, want, [f'engine = "{want}"']))
                self.assertIn('neighbour_shells = "', (d / "config.toml").read_text())


class BadValues(Base):
    def test_bad_values_exit_2_naming_key_value_and_allowed(self):
        cases = [
            ("bad word", dense("sometimes"), ["engine.neighbour_shells", "sometimes",
                                              "'auto', 'on', 'off'"]),
            ("wrong type", dense(None) + "[engine]\nneighbour_shells = true\n",
             ["engine.neighbour_shells", "string"]),
            ("rough on", dense("on", extra='model = "rough"\n', shear=0.5),
             ["engine.neighbour_shells", "on", "rough spheres", "'auto', 'off'"]),
            ("disks on", """
[system]
dimension = 2
N = 780
area_fraction = 0.4
[[stage]]
name = "s"
alpha = 1.0
collisions = 1000
[engine]
neighbour_shells = "on"
""", ["engine.neighbour_shells", "on", "hard disks", "'auto', 'off'"]),
            ("box too small for shells", dense("on", n=108),
             ["engine.neighbour_shells", "on", "too small", "'off' or 'auto'"]),
            ("skin zero", dense(None) + "[engine]\nshell_skin = 0\n",
             ["engine.shell_skin", "0", "(0, 0.5]"]),
            ("skin large", dense(None) + "[engine]\nshell_skin = 0.7\n",
             ["engine.shell_skin", "0.7", "(0, 0.5]"]),
        ]
        for label, text, words in cases:
            with self.subTest(label):
                d = self.dir / "out"
                r = run(["run", str(self.config(text)), "--out", str(d), "--quiet"])
                self.assertEqual(r.returncode, 2, r.stderr)
                for w in words:
                    self.assertIn(w, r.stderr)
                self.assertFalse(d.exists())


if __name__ == "__main__":
    unittest.main()
