#!/usr/bin/python3
"""Size-polydisperse mixtures through `granshear run` (docs/mixtures.md):
- a binary mixture (N = 500, diameters 1 / 0.7, masses 1 / 0.35) is placed at random, grown to
  its packing fraction and runs a melting and a sheared stage; the species temperatures T_S0,
  T_S1 are in timeseries.csv, summary.json and the H5MD observables, the grains' radii, masses
  and species in the XYZ snapshots (read by ASE) and the H5MD trajectory; a stopped and resumed
  run equals the straight one byte for byte;
- an elastic unsheared mixture shares its energy equally (T_S0 = T_S1 within 4 standard errors
  of its own run), while a freely cooling inelastic one does not: the heavier species is hotter,
  T_S0 / T_S1 > 1 as Garzo & Dufty (1999) predict, and close to their Maxwellian value;
- a snapshot read back as system.init_file continues the run exactly (the same trajectory);
- bad input (init_file without a radius column, [[species]] beside init_file, an energy-balance
  shear rate) exits 2 naming the key.
About 10 s on one core.

usage: test_mixture_run.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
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
from cli_support import BINARY_SPECIES, RunDirTestCase

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

BASE = """
[system]
N = 500
model = "mixture"
packing_fraction = {phi}
seed = 5
{extra_system}
{species}
[[stage]]
name = "melt"
alpha = 1.0
shear_rate = 0.0
collisions = {melt}

[[stage]]
name = "{second}"
alpha = {alpha}
shear_rate = {rate}
collisions = {collisions}

[output]
every_collisions = {every}
snapshot_every_collisions = 25000
trajectory_every_collisions = 25000
checkpoint_every_collisions = 10000
"""


def config_text(phi=0.2, melt=20000, second="sheared", alpha=0.9, rate=0.5, collisions=30000,
                every=1000, extra_system=""):
    return BASE.format(species=BINARY_SPECIES, phi=phi, melt=melt, second=second, alpha=alpha,
                       rate=rate, collisions=collisions, every=every, extra_system=extra_system)


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] not in ("", "nan") else math.nan for r in rows]
            for k in rows[0]}


def stage_window(ts, stage, skip=0.2):
    """Row indices of one stage's samples after its first `skip` fraction."""
    rows = [i for i, s in enumerate(ts["stage"]) if s == stage]
    return rows[int(skip * len(rows)):]


def mean_and_error(x, blocks=8):
    """Mean and standard error from `blocks` block means (the samples are correlated)."""
    x = np.asarray(x, dtype=float)
    n = len(x) // blocks * blocks
    b = x[:n].reshape(blocks, -1).mean(axis=1)
    return float(x.mean()), float(b.std(ddof=1) / math.sqrt(blocks))


def hcs_temperature_ratio(n, d, m, alpha):
    """T_1 / T_2 of a binary mixture's homogeneous cooling state, Garzo & Dufty (1999) in the
    Maxwellian approximation with BMCSL contact values (docs/mixtures.md section 4)."""
    xi = [math.pi / 6 * sum(n[s] * d[s] ** k for s in range(2)) for k in range(4)]
    e = 1 - xi[3]

    def chi(i, j):
        D = d[i] * d[j] / (d[i] + d[j])
        return 1 / e + 3 * D * xi[2] / e ** 2 + 2 * D * D * xi[2] ** 2 / e ** 3

    def zeta(T, i):
        z = 0.0
        for j in range(2):
            M = m[i] + m[j]
            sig = 0.5 * (d[i] + d[j])
            s2 = T[i] / m[i] + T[j] / m[j]
            z += (8 / 3 * math.sqrt(2 * math.pi) * n[j] * chi(i, j) * sig * sig * (1 + alpha)
                  * m[i] * m[j] / M * s2 ** 1.5
                  * (m[j] / M * (1 - alpha) / 2 + (T[i] - T[j]) / (M * s2)) / T[i])
        return z

    lo, hi = 1e-3, 1e3
    f = lambda g: zeta((g, 1.0), 0) - zeta((g, 1.0), 1)  # noqa: E731
    flo = f(lo)
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        fm = f(mid)
        if (fm < 0) == (flo < 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return math.sqrt(lo * hi)


class MixtureRun(RunDirTestCase):
    prefix = "granshear-mixture-"

    def test_binary_mixture_runs_melt_and_sheared_stage_and_resumes_exactly(self):
        cfg = self.config(config_text())
        a, b = self.dir / "a", self.dir / "b"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ts = read_csv(a / "timeseries.csv")
        for col in ("T", "T_S0", "T_S1", "Pxy", "Z"):
            self.assertIn(col, ts)
        n = 500
        # The first sample: the grown state at T = 1 exactly (mass-weighted, N - 1 degrees of
        # freedom), and the mass-weighted T is the count-weighted mean of the species' (which
        # have N_s degrees of freedom each): (N - 1) T = 250 (T_S0 + T_S1).
        self.assertAlmostEqual(ts["T"][0], 1.0, places=12)
        for i in range(len(ts["T"])):
            self.assertAlmostEqual((n - 1) * ts["T"][i], 250 * (ts["T_S0"][i] + ts["T_S1"][i]),
                                   delta=1e-9 * n * ts["T"][i])
        # Sheared stage: negative shear stress, the heavier species hotter.
        sh = stage_window(ts, 1)
        self.assertLess(np.mean([ts["Pxy"][i] for i in sh]), 0)
        summary = json.loads((a / "summary.json").read_text())
        self.assertEqual(summary["model"], "mixture")
        mix = summary["mixture"]
        self.assertAlmostEqual(mix["packing_fraction"], 0.2, places=12)
        got = [(s["name"], s["count"], s["diameter"], s["mass"]) for s in mix["species"]]
        self.assertEqual(got, [("S0", 250, 1.0, 1.0), ("S1", 250, 0.7, 0.35)])
        st = summary["stages"][1]
        for key in ("T", "T_S0", "T_S1", "T_S0_over_T", "T_S1_over_T", "Pxy"):
            self.assertIsNotNone(st[key]["mean"], key)
        self.assertGreater(st["T_S0"]["mean"], st["T_S1"]["mean"])
        self.assertIsNone(st["eta_star"])  # identical-sphere reference scales: not given
        # The box of the packing fraction: pi/6 (250 + 250 * 0.343) / L^3 = 0.2.
        L = (math.pi / 6 * (250 + 250 * 0.7 ** 3) / 0.2) ** (1 / 3)
        self.assertAlmostEqual(summary["box"] / L, 1.0, places=12)
        # XYZ: radius, mass and species per grain; ASE reads it (chemical symbols, masses).
        snap = sorted((a / "snapshots").iterdir())[-1]
        lines = snap.read_text().splitlines()
        self.assertIn("radius:R:1:masses:R:1:species_index:I:1", lines[1])
        rows = [ln.split() for ln in lines[2:2 + n]]
        radius = np.array([float(x[7]) for x in rows])
        mass = np.array([float(x[8]) for x in rows])
        label = np.array([int(x[9]) for x in rows])
        self.assertEqual(sorted(set(zip(label, radius, mass))), [(0, 0.5, 1.0), (1, 0.35, 0.35)])
        V = np.array([[float(v) for v in x[4:7]] for x in rows])
        pos = np.array([[float(v) for v in x[1:4]] for x in rows])
        V[:, 0] -= ts["shear_rate"][-1] * pos[:, 1]
        for k in (0, 1):
            sel = label == k
            t_k = (mass[sel, None] * V[sel] ** 2).sum() / (3 * sel.sum())
            self.assertAlmostEqual(t_k / ts["T_S%d" % k][-1], 1.0, places=9)
        try:
            import ase.io
        except ImportError:  # pragma: no cover - ase is installed where the tests run
            ase = None
        if ase is not None:
            atoms = ase.io.read(str(snap))
            self.assertTrue(np.array_equal(atoms.get_masses(), mass))
            self.assertTrue(np.array_equal(atoms.arrays["radius"], radius))
            self.assertEqual(set(atoms.get_chemical_symbols()), {"H", "He"})
        # H5MD: per-grain species, mass and diameter (time independent), T_S<k> observables.
        with h5py.File(a / "trajectory.h5", "r") as f:
            part = f["particles/all"]
            self.assertTrue(np.array_equal(part["species"][()], label))
            self.assertTrue(np.array_equal(part["mass"][()], mass))
            self.assertTrue(np.array_equal(part["diameter"][()], 2 * radius))
            self.assertTrue(np.array_equal(part["radius"][()], radius))
            unit = part["mass"].attrs["unit"]
            self.assertEqual(unit.decode() if isinstance(unit, bytes) else unit, "m")
            for name in ("T_S0", "T_S1"):
                v = f["observables/%s/value" % name][()]
                self.assertEqual(len(v), len(ts["T"]))
                self.assertEqual(v[-1], ts[name][-1])
        # Checkpoint: stopped and resumed equals the straight run.
        r = run(["run", str(cfg), "--out", str(b), "--quiet", "--stop-at-collisions", "35000"])
        self.assertEqual(r.returncode, 128 + signal.SIGTERM, r.stderr)
        r = run(["run", "--resume", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_same_run(a, b)

    def test_equipartition_when_elastic_and_its_breaking_when_cooling(self):
        # Stage 0 elastic and unsheared: T_S0 = T_S1. Stage 1 inelastic and unsheared (free
        # cooling): the homogeneous cooling state keeps the heavier (and larger) species hotter.
        phi, alpha = 0.1, 0.8
        cfg = self.config(config_text(phi=phi, melt=40000, second="cooling", alpha=alpha, rate=0.0,
                                      collisions=80000, every=250))
        a = self.dir / "a"
        r = run(["run", str(cfg), "--out", str(a), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ts = read_csv(a / "timeseries.csv")
        eq = stage_window(ts, 0)
        diff, err = mean_and_error([ts["T_S0"][i] - ts["T_S1"][i] for i in eq])
        self.assertLess(abs(diff), 4 * err + 1e-12, (diff, err))
        self.assertGreater(err, 0)
        # Cooling: skip the first half (the ratio relaxes to its HCS value within ~10
        # collisions per grain).
        cool = stage_window(ts, 1, skip=0.5)
        ratio, rerr = mean_and_error([ts["T_S0"][i] / ts["T_S1"][i] for i in cool])
        L = (math.pi / 6 * (250 + 250 * 0.7 ** 3) / phi) ** (1 / 3)
        n = 250 / L ** 3
        theory = hcs_temperature_ratio((n, n), (1.0, 0.7), (1.0, 0.35), alpha)
        # Tolerance: 4 standard errors, plus 2 % for the Maxwellian approximation (it neglects
        # the fourth cumulants, which move T_1/T_2 by about 1 % at alpha = 0.9, a little more at
        # 0.8; docs/mixtures.md section 5) and the small system. Measured: 1.127 +- 0.012
        # against 1.1056.
        tol = 4 * rerr + 0.02 * theory
        print("T_S0/T_S1 = %.4f +- %.4f, Garzo-Dufty %.4f, tolerance %.4f" %
              (ratio, rerr, theory, tol))
        self.assertGreater(theory - 1, tol)  # equipartition (a ratio of 1) would fail the test
        self.assertLess(abs(ratio - theory), tol)

    def test_snapshot_as_init_file_continues_the_same_trajectory(self):
        cfg = self.config(config_text(collisions=10000))
        a = self.dir / "a"
        self.assertEqual(run(["run", str(cfg), "--out", str(a), "--quiet"]).returncode, 0)
        first = self.dir / "a" / "snapshots" / "snapshot_000000020000.xyz"  # end of the melt
        text = """
[system]
init_file = "%s"
model = "mixture"

[[stage]]
name = "sheared"
alpha = 0.9
shear_rate = 0.5
collisions = 10000

[output]
every_collisions = 1000
""" % first
        b = self.dir / "b"
        r = run(["run", str(self.config(text, "c2.toml")), "--out", str(b), "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        ts_a, ts_b = read_csv(a / "timeseries.csv"), read_csv(b / "timeseries.csv")
        rows_a = [i for i, s in enumerate(ts_a["stage"]) if s == 1]
        self.assertEqual(len(rows_a), len(ts_b["T"]))
        # The same trajectory: every sample's temperatures and modes identical (the clock and
        # the collision count restart at 0 from a file); the stresses, divided by the window's
        # duration (a difference of absolute times), to round-off.
        for col in ("T", "T_S0", "T_S1", "Txx", "Txy", "mode_ux_amp", "mode_T_amp"):
            got = [ts_b[col][k] for k in range(len(rows_a))]
            want = [ts_a[col][i] for i in rows_a]
            self.assertEqual(got, want, col)
        for col in ("Pxy", "Pyy", "collision_rate"):
            for k, i in enumerate(rows_a[1:], start=1):
                self.assertAlmostEqual(ts_b[col][k] / ts_a[col][i], 1.0, places=11)
        self.assertEqual(ts_b["T"][0], ts_a["T"][rows_a[0]])
        last_a = (a / "snapshots" / "snapshot_000000030000.xyz").read_text().splitlines()[2:]
        last_b = sorted((b / "snapshots").iterdir())[-1].read_text().splitlines()[2:]
        self.assertEqual(last_a, last_b)  # positions, velocities, radii, masses, species
        summary = json.loads((b / "summary.json").read_text())
        self.assertEqual([s["count"] for s in summary["mixture"]["species"]], [250, 250])

    def test_bad_mixture_input_exits_2_naming_the_key(self):
        plain = self.dir / "plain.xyz"
        plain.write_text('2\nLattice="5 0 0 0 5 0 0 0 5" Properties=species:S:1:pos:R:3:velo:R:3 '
                         'pbc="T T T"\nAr 0 0 0 0 0 0\nAr 1.5 0 0 0 0 0\n')
        overlap = self.dir / "overlap.xyz"
        overlap.write_text('2\nLattice="5 0 0 0 5 0 0 0 5" '
                           'Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 pbc="T T T"\n'
                           'Ar 0 0 0 0 0 0 0.5\nAr 0.8 0 0 0 0 0 0.4\n')
        from_file = """
[system]
init_file = "%s"
model = "mixture"
%s
[[stage]]
collisions = 10
"""
        cases = [
            (from_file % (plain, ""), ["system.init_file", "radius column", "radius:R:1"]),
            (from_file % (overlap, ""), ["system.init_file", "overlap", "contact distance 0.9"]),
            (from_file % (plain, "\n[[species]]\ndiameter = 1.0\nfraction = 1.0\n"),
             ["species", "init_file"]),
            (from_file % (plain, "packing_fraction = 0.3"), ["system.packing_fraction"]),
            (config_text(rate='"energy-balance"'),
             ["stage[1] ('sheared').shear_rate = 'energy-balance'", "mixture"]),
            (config_text(phi=0.7), ["system.packing_fraction = 0.7", "(0, 0.6]"]),
        ]
        for k, (text, needles) in enumerate(cases):
            cfg = self.config(text, "bad%d.toml" % k)
            out = self.dir / ("bad%d" % k)
            r = run(["run", str(cfg), "--out", str(out), "--quiet"])
            self.assertEqual(r.returncode, 2, (k, r.stderr))
            for s in needles:
                self.assertIn(s, r.stderr, k)
            self.assertFalse((out / "timeseries.csv").exists())


if __name__ == "__main__":
    unittest.main()
