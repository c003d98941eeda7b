#!/usr/bin/python3
"""Tests of the Python figures: granshear.plot_run (one run directory) and
granshear.reproduce_figures (a reproduction directory).

Self-contained: builds small synthetic run directories (timeseries.csv, profiles.csv, two or more
extended-XYZ snapshots, config.toml, summary.json) in a temporary directory, with the column
layout that `granshear run` writes, and a synthetic reproduction directory with reproduce.json in
which one run is missing and one is unfinished. Checks that every PNG exists, is a valid PNG, is
not trivially small and is not blank, and that report.md / figures.json are written.

Run:  /usr/bin/python3 tests/cli/test_plots.py      (finds python/ relative to this file, or
      GRANSHEAR_PYTHON_DIR; GRANSHEAR_PYTHON_EXECUTABLE selects the interpreter of the
      subprocess runs, default this one; with GRANSHEAR_EXECUTABLE=path/to/granshear the
      `granshear plot` command is tested too)
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
PYDIR = Path(os.environ.get("GRANSHEAR_PYTHON_DIR", HERE.parent.parent / "python"))
PYEXE = os.environ.get("GRANSHEAR_PYTHON_EXECUTABLE", sys.executable)
sys.path.insert(0, str(PYDIR))

import numpy as np  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIELDS = ("n", "T", "ux", "uy", "uz")
BASE_COLUMNS = ["collisions", "events", "time", "stage", "T", "T_local", "Txx", "Tyy", "Tzz",
                "Txy", "Txz", "Tyz", "Pxx", "Pyy", "Pzz", "Pxy", "Pxz", "Pyz", "Z",
                "collision_rate", "dissipation_rate", "px", "py", "pz", "pec_px", "shear_rate",
                "alpha", "strain_offset"]


def mode_columns(ms=(1, 2, 3)):
    cols = []
    for f in FIELDS:
        for m in ms:
            stem = f"mode_{f}" if m == 1 else f"mode_{f}_m{m}"
            cols += [stem + s for s in ("_re", "_im", "_amp", "_phase", "_floor")]
    return cols


def g17(x):
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if math.isnan(x):
        return "nan"
    return "%.17g" % x


def make_run_dir(d, N=1000, alpha=0.7, stages=(("equilibrate", 1.0, 0.0, 40), ("production", None,
                 None, 160)), every=5000, unstable=False, snapshot_every=8, seed=1,
                 truncate_last_line=False, nan_rows=True, haff=None, lattice_first=False):
    """A synthetic run directory. stages: (name, alpha, shear_rate, samples); alpha/shear None ->
    the run's alpha and an energy-balance-like shear rate. unstable: T oscillates with a period of
    40 samples in the last stage, the u_x mode grows to ~ sqrt(T) and grains cluster at its
    extrema. haff = (T_s, tau0): a stage with alpha < 1 and no shear cools by Haff's law
    T_s / (1 + tau / tau0)^2 (tau: time since the stage started). lattice_first: the first sample
    is a perfect lattice (mode amplitudes 1e-15)."""
    rng = np.random.default_rng(seed)
    d = Path(d)
    (d / "snapshots").mkdir(parents=True, exist_ok=True)
    density = 0.25
    L = (N / density) ** (1 / 3)
    k = 2 * math.pi / L
    a_prod = 0.82
    rows, prows = [], []
    cols = BASE_COLUMNS + mode_columns()
    c = 0
    t = 0.0
    n_total = sum(s[3] for s in stages)
    sample = 0
    snaps = []
    for si, (name, st_alpha, st_a, ns) in enumerate(stages):
        st_alpha = alpha if st_alpha is None else st_alpha
        st_a = a_prod if st_a is None else st_a
        last = si == len(stages) - 1
        t_stage = t
        for j in range(ns):
            c += every
            sample += 1
            if last and unstable:
                T = 1.0 + 0.5 * (1 - math.cos(2 * math.pi * j / 40.0)) * min(1.0, j / 20) \
                    + 0.02 * rng.normal()
                grow = min(1.0, 0.02 * math.exp(0.25 * j))
            else:
                T = (0.75 if st_a > 0 else 1.0) * (1 + 0.01 * rng.normal())
                grow = 0.0
            t += every / (N * 1.25 * math.sqrt(T))
            if haff and st_alpha < 1 and st_a == 0:
                T = haff[0] / (1 + (t - t_stage) / haff[1]) ** 2
            r = dict.fromkeys(cols, 0.0)
            r.update(collisions=c, events=3 * c, time=t, stage=si, T=T, T_local=T * 0.97,
                     Txx=T * 1.3, Tyy=T * 0.85, Tzz=T * 0.85, Txy=-0.2 * T * (st_a > 0),
                     Pxx=0.4 * T, Pyy=0.27 * T, Pzz=0.27 * T, Pxy=-0.13 * T * (st_a > 0),
                     Z=1.74, collision_rate=2.5 * math.sqrt(T), dissipation_rate=0.1,
                     shear_rate=st_a, alpha=st_alpha, strain_offset=(st_a * L * t) % L)
            for f in FIELDS:
                scale = math.sqrt(T) if f.startswith("u") else (T if f == "T" else 1.0)
                fl = {"n": 2 / math.sqrt(N), "T": 2 * math.sqrt(2 / 3) * T / math.sqrt(N)}.get(
                    f, 2 * math.sqrt(T / N))
                for m in (1, 2, 3):
                    stem = f"mode_{f}" if m == 1 else f"mode_{f}_m{m}"
                    amp = fl * abs(rng.normal()) * 0.9
                    if lattice_first and sample == 1:
                        amp = 1e-15
                    if m == 1 and f == "ux":
                        amp = max(amp, grow * scale)
                    if m == 1 and f == "n":
                        amp = max(amp, 0.3 * grow)
                    ph = rng.uniform(-math.pi, math.pi)
                    r.update({stem + "_re": amp * math.cos(ph), stem + "_im": amp * math.sin(ph),
                              stem + "_amp": amp, stem + "_phase": ph, stem + "_floor": fl})
            if nan_rows and j == 0 and si == 0:
                r["T_local"] = math.nan
            rows.append(r)
            # profiles every 4 samples
            if sample % 4 == 0:
                for axis in ("y", "z"):
                    for b in range(16):
                        ctr = -L / 2 + (b + 0.5) * L / 16
                        dens = density * (1 + 0.1 * rng.normal())
                        if axis == "z" and unstable and last:
                            dens *= 1 + 0.4 * grow * math.cos(2 * (k * ctr + 0.3) + math.pi)
                        prows.append([c, t, si, axis, b, ctr, int(dens * L ** 3 / 16), dens,
                                      st_a * ctr if axis == "y" else 0.0, 0.0, 0.0, 0.0, T])
            if sample % snapshot_every == 0 or sample == n_total:
                snaps.append((c, t, name, st_a, st_alpha, T, grow if (unstable and last) else 0))
    with open(d / "timeseries.csv", "w") as fh:
        fh.write(",".join(cols) + "\n")
        for r in rows:
            fh.write(",".join(g17(r[cn]) for cn in cols) + "\n")
        if truncate_last_line:
            fh.write("123,45,0.5,1,0.8")  # a row being written
    with open(d / "profiles.csv", "w") as fh:
        fh.write("collisions,time,stage,axis,bin,center,count,density,ux_lab,ux,uy,uz,T\n")
        for p in prows:
            fh.write(",".join(g17(x) for x in p) + "\n")
    for (c, t, name, a, al, T, grow) in snaps:
        z = rng.uniform(-L / 2, L / 2, N)
        if grow > 0:  # cluster near the extrema of sin(kz + 0.3): accept with 1 + 0.5 cos(2..)
            keep = rng.uniform(0, 1.6, N) < 1 + 0.5 * grow * np.cos(2 * (k * z + 0.3) + math.pi)
            z = np.where(keep, z, rng.uniform(-L / 2, L / 2, N))
        x = rng.uniform(-L / 2, L / 2, N)
        y = rng.uniform(-L / 2, L / 2, N)
        V = rng.normal(0, math.sqrt(T), (N, 3))
        V[:, 0] += grow * math.sqrt(T) * np.sin(k * z + 0.3)
        vx = V[:, 0] + a * y
        off = (a * L * t) % L
        with open(d / "snapshots" / ("snapshot_%012d.xyz" % c), "w") as fh:
            fh.write(f"{N}\n")
            fh.write(f'Lattice="{g17(L)} 0 0 {g17(off)} {g17(L)} 0 0 0 {g17(L)}" '
                     f'Origin="{g17(-L / 2 - off / 2)} {g17(-L / 2)} {g17(-L / 2)}" '
                     "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 "
                     f'Time={g17(t)} Collisions={c} ShearRate={g17(a)} '
                     f'LeesEdwardsOffset={g17(off)} pbc="T T T" Stage={name} Alpha={al:.6f} '
                     "Seed=1 Version=0.1.0\n")
            for i in range(N):
                fh.write("Ar %s %s %s %s %s %s 0.5\n" % tuple(
                    g17(v) for v in (x[i], y[i], z[i], vx[i], V[i, 1], V[i, 2])))
    with open(d / "config.toml", "w") as fh:
        fh.write(f'[system]\nN = {N}\ndensity = 0.25\nseed = {seed}\n\n')
        for (name, st_alpha, st_a, ns) in stages:
            st_alpha = alpha if st_alpha is None else st_alpha
            sr = '"energy-balance"' if st_a is None else g17(float(st_a))
            fh.write(f'[[stage]]\nname = "{name}"\nalpha = {float(st_alpha)}\n'
                     f'shear_rate = {sr}\ncollisions = {ns * every}\n\n')
        fh.write(f"[output]\nevery_collisions = {every}\nmodes = [1, 2, 3]\n")
    (d / "summary.json").write_text(json.dumps({"N": N, "density": density, "box": L,
                                                "stages": []}, indent=2))
    return d


def make_reproduction_dir(d, quick=True):
    """Synthetic reproduction: N500_alpha0.7 (stable), N13500_alpha0.7 (unstable, cycling),
    N13500_alpha0.9 missing (no run directory), N13500_alpha0.6 unfinished."""
    d = Path(d)
    (d / "runs").mkdir(parents=True, exist_ok=True)
    single = (("production", None, None, 160),)
    make_run_dir(d / "runs" / "N500_alpha0.7", N=500, alpha=0.7, stages=single, seed=2)
    make_run_dir(d / "runs" / "N13500_alpha0.7", N=1500, alpha=0.7, stages=single, unstable=True,
                 snapshot_every=4, seed=3)
    make_run_dir(d / "runs" / "N13500_alpha0.6", N=1500, alpha=0.6,
                 stages=(("production", None, None, 60),), unstable=True, seed=4,
                 truncate_last_line=True)

    def run(name, N, alpha, verdict, growing, dep, meas, pred):
        return {"name": name, "dir": f"runs/{name}", "N": N, "alpha": alpha, "density": 0.25,
                "shear_rate": 0.82, "T_mean": 1.2 if verdict == "unstable" else 0.75,
                "T_relative_std": 0.2 if verdict == "unstable" else 0.01,
                "max_mode_ux": 1.1 if verdict == "unstable" else 0.2,
                "growing_mode": growing, "departure_collisions": dep,
                "measured_growth_rate": meas, "predicted_growth_rate": pred,
                "predicted_growth_rate_T1": pred, "k_c": 0.3, "N_c": 3000.0,
                "alpha_c": 0.8, "verdict": verdict, "verdict_detail": "synthetic",
                "initial_thermal_velocity": 0.87}

    rj = {"quick": quick, "version": "0.1.0 (test)", "machine": "test machine",
          "command": "granshear reproduce --quick --out X", "density": 0.25,
          "production_collisions": 800000,
          "production_reason": "synthetic: long enough for **several** cycles",
          "verdict_rule": "unstable iff FLOW and (DENSITY or TEMPERATURE_MODE or UNSTEADY_T)",
          "theory": {"alpha": 0.7, "N": 13500, "k_c": 0.3, "N_c": 2900.0, "alpha_c": 0.82,
                     "shear_rate": 0.82, "growth_rate": 0.004},
          "runs": [run("N500_alpha0.7", 500, 0.7, "stable", None, None, None, -0.01),
                   run("N13500_alpha0.7", 1500, 0.7, "unstable", "ux", 10000.0, 0.2, 0.15),
                   run("N13500_alpha0.9", 13500, 0.9, "stable", None, None, None, -0.002),
                   run("N13500_alpha0.6", 1500, 0.6, "unstable", "n", 15000.0, None, 0.1)]}
    (d / "reproduce.json").write_text(json.dumps(rj, indent=2))
    return d


class PngChecks:
    def assertGoodPng(self, path):
        import matplotlib.image as mpimg

        path = Path(path)
        self.assertTrue(path.is_file(), f"{path} missing")
        data = path.read_bytes()
        self.assertEqual(data[:8], PNG_SIGNATURE, f"{path}: not a PNG")
        self.assertGreater(len(data), 5000, f"{path}: suspiciously small ({len(data)} bytes)")
        self.assertLess(len(data), 600_000, f"{path}: too large to commit ({len(data)} bytes)")
        img = mpimg.imread(str(path))
        self.assertGreaterEqual(img.ndim, 2)
        self.assertGreater(img.shape[0], 100)
        self.assertGreater(img.shape[1], 100)
        rgb = img[..., :3] if img.ndim == 3 else img
        self.assertGreater(float(np.var(rgb)), 1e-4, f"{path}: image is blank")


def run_module(module, *args):
    env = dict(os.environ, PYTHONPATH=str(PYDIR), MPLBACKEND="Agg")
    return subprocess.run([PYEXE, "-m", module, *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=600)


class PlotRunTest(unittest.TestCase, PngChecks):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear_plot_test_")
        cls.run_dir = make_run_dir(Path(cls.tmp.name) / "run", truncate_last_line=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_readers(self):
        from granshear import rundir

        ts = rundir.read_timeseries(self.run_dir)
        self.assertEqual(rundir.n_rows(ts), 200)  # the incomplete last line is dropped
        self.assertTrue(math.isnan(ts["T_local"][0]))
        self.assertEqual(rundir.mode_numbers(ts), [1, 2, 3])
        self.assertEqual([s[2] for s in rundir.stage_segments(ts)], [0, 1])
        amp, floor = rundir.mode_series(ts, "ux", thermal_units=True)
        self.assertAlmostEqual(float(floor[-1]), 2 / math.sqrt(1000), places=12)
        prof = rundir.read_profiles(self.run_dir)
        self.assertEqual(set(prof["axis"]), {"y", "z"})
        p = rundir.profile_at(prof, 1e9, "z")
        self.assertEqual(len(p["density"]), 16)
        snaps = rundir.list_snapshots(self.run_dir)
        self.assertGreaterEqual(len(snaps), 2)
        s = rundir.read_xyz(snaps[-1].path)
        self.assertEqual(s.N, 1000)
        self.assertEqual(s.pos.shape, (1000, 3))
        self.assertTrue(np.all(np.abs(s.pos) <= s.L / 2 + 1e-9))
        self.assertEqual(s.stage, "production")
        cfg = rundir.read_config(self.run_dir)
        self.assertEqual(cfg["system"]["N"], 1000)
        self.assertEqual(rundir.stage_names(self.run_dir), ["equilibrate", "production"])

    def test_sine_fit_recovers_amplitude_and_phase(self):
        from granshear import rundir

        rng = np.random.default_rng(5)
        L = 20.0
        z = rng.uniform(-L / 2, L / 2, 20000)
        f = 0.7 * np.sin(2 * math.pi * z / L + 1.1) + 0.05 + rng.normal(0, 0.5, z.size)
        fit = rundir.fit_sine(z, f, L)
        self.assertAlmostEqual(fit["A"], 0.7, delta=0.03)
        self.assertAlmostEqual(fit["phi"], 1.1, delta=0.05)
        self.assertAlmostEqual(fit["c"], 0.05, delta=0.02)

    def test_plot_run_makes_every_figure(self):
        out = Path(self.tmp.name) / "figs"
        r = run_module("granshear.plot_run", self.run_dir, "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("temperature_vs_collisions.png", "modes.png", "vx_vs_y.png",
                     "peculiar_vx_vs_z.png", "density_z.png", "stress.png"):
            self.assertGoodPng(out / name)

    def test_plot_run_default_out_and_no_snapshots(self):
        d = make_run_dir(Path(self.tmp.name) / "nosnap", N=300,
                         stages=(("production", None, None, 30),), seed=9)
        for p in (d / "snapshots").glob("*.xyz"):
            p.unlink()
        (d / "profiles.csv").unlink()
        r = run_module("granshear.plot_run", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("temperature_vs_collisions.png", "modes.png", "stress.png"):
            self.assertGoodPng(d / "figures" / name)

    def test_plot_run_rejects_non_run_dir(self):
        r = run_module("granshear.plot_run", Path(self.tmp.name) / "does-not-exist")
        self.assertEqual(r.returncode, 2)
        self.assertIn("no such directory", r.stderr)
        empty = Path(self.tmp.name) / "empty"
        empty.mkdir(exist_ok=True)
        r = run_module("granshear.plot_run", empty)
        self.assertEqual(r.returncode, 2)
        self.assertIn("timeseries.csv", r.stderr)


GRANSHEAR_EXE = os.environ.get("GRANSHEAR_EXECUTABLE")


@unittest.skipUnless(GRANSHEAR_EXE, "set GRANSHEAR_EXECUTABLE to test the `granshear plot` command")
class GranshearPlotCommandTest(unittest.TestCase, PngChecks):
    """`granshear plot` (apps/cmd_plot.cpp) around plot_run: arguments and exit statuses."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear_plot_cmd_")
        cls.run_dir = make_run_dir(Path(cls.tmp.name) / "run", N=300,
                                   stages=(("production", None, None, 40),), seed=11)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def run_exe(self, *args):
        return subprocess.run([GRANSHEAR_EXE, "plot", *map(str, args)], capture_output=True,
                              text=True, timeout=600)

    def test_plot(self):
        out = Path(self.tmp.name) / "out"
        r = self.run_exe(self.run_dir, "--out", out, "--snapshots", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("temperature_vs_collisions.png", "modes.png", "vx_vs_y.png",
                     "peculiar_vx_vs_z.png", "density_z.png", "stress.png"):
            self.assertGoodPng(out / name)

    def test_missing_dir(self):
        r = self.run_exe(Path(self.tmp.name) / "nope")
        self.assertEqual(r.returncode, 2)
        self.assertIn("no such directory", r.stderr)

    def test_not_a_run_dir(self):
        d = Path(self.tmp.name) / "notrun"
        d.mkdir(exist_ok=True)
        r = self.run_exe(d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("timeseries.csv", r.stderr)


class ReproduceFiguresTest(unittest.TestCase, PngChecks):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear_repro_test_")
        cls.dir = make_reproduction_dir(Path(cls.tmp.name) / "repro")
        cls.result = run_module("granshear.reproduce_figures", cls.dir)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_status(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)

    def test_figures(self):
        for name in ("fig1_temperature.png", "fig2_vx_vs_y.png", "fig3_peculiar_vx_vs_z.png",
                     "modes.png", "density_z.png"):
            self.assertGoodPng(self.dir / name)

    def test_figures_json(self):
        fj = json.loads((self.dir / "figures.json").read_text())
        self.assertEqual(fj["reference_run"], "N13500_alpha0.7")
        self.assertTrue(fj["cycle"]["found"], fj["cycle"])
        self.assertEqual(fj["cycle"]["selection"], "cycle")
        self.assertEqual(len(fj["snapshots"]), 4)
        self.assertEqual([s["label"] for s in fj["snapshots"]], ["a", "b", "c", "d"])
        cs = [s["collisions"] for s in fj["snapshots"]]
        self.assertEqual(cs, sorted(cs))
        self.assertEqual(len(set(cs)), 4)
        # The synthetic cycle has a period of 40 samples x 5000 collisions.
        self.assertAlmostEqual(fj["cycle"]["period_collisions"], 200000, delta=30000)
        skipped = {s["name"] for s in fj["runs_skipped"]}
        self.assertIn("N13500_alpha0.9", skipped)
        for f in fj["figures"]:
            self.assertTrue((self.dir / f["file"]).is_file())
        fit = fj["snapshots"][2]["fit"]
        self.assertGreater(fit["A_over_vth0"], 0.3)

    def test_report(self):
        rep = (self.dir / "report.md").read_text()
        self.assertIn("quick", rep.lower())
        self.assertIn("granshear reproduce --quick --out X", rep)
        self.assertIn("N13500_alpha0.9", rep)
        self.assertIn("missing", rep.lower())
        self.assertIn("unfinished", rep.lower())
        self.assertIn("N_c", rep)
        for name in ("fig1_temperature.png", "fig2_vx_vs_y.png", "fig3_peculiar_vx_vs_z.png",
                     "modes.png", "density_z.png"):
            self.assertIn(f"]({name})", rep)
        self.assertIn("unstable iff FLOW", rep)

    def test_no_cycle_falls_back_to_spread(self):
        d = Path(self.tmp.name) / "stable"
        (d / "runs").mkdir(parents=True)
        make_run_dir(d / "runs" / "N13500_alpha0.7", N=800, stages=(("production", None, None,
                     80),), seed=7)
        rj = json.loads((self.dir / "reproduce.json").read_text())
        rj["runs"] = [r for r in rj["runs"] if r["name"] == "N13500_alpha0.7"]
        rj["runs"][0]["departure_collisions"] = None
        rj["runs"][0]["growing_mode"] = None
        rj["runs"][0]["verdict"] = "stable"
        (d / "reproduce.json").write_text(json.dumps(rj))
        r = run_module("granshear.reproduce_figures", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        fj = json.loads((d / "figures.json").read_text())
        self.assertFalse(fj["cycle"]["found"])
        self.assertEqual(len(fj["snapshots"]), 4)
        self.assertIn("no temperature cycle", (d / "report.md").read_text().lower())
        for name in ("fig1_temperature.png", "fig2_vx_vs_y.png", "fig3_peculiar_vx_vs_z.png",
                     "modes.png", "density_z.png"):
            self.assertGoodPng(d / name)

    def test_sparse_snapshots_are_phase_folded(self):
        # Snapshots every 23 samples, T period 40 samples: no single cycle holds four snapshots
        # near its quarter phases, so the snapshots are taken from different cycles by phase.
        d = Path(self.tmp.name) / "folded"
        (d / "runs").mkdir(parents=True)
        make_run_dir(d / "runs" / "N13500_alpha0.7", N=600, stages=(("production", None, None,
                     400),), unstable=True, snapshot_every=23, seed=8)
        rj = json.loads((self.dir / "reproduce.json").read_text())
        rj["runs"] = [r for r in rj["runs"] if r["name"] == "N13500_alpha0.7"]
        (d / "reproduce.json").write_text(json.dumps(rj))
        r = run_module("granshear.reproduce_figures", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        fj = json.loads((d / "figures.json").read_text())
        self.assertEqual(fj["cycle"]["selection"], "folded", fj["cycle"])
        phases = [s["phase"] for s in fj["snapshots"]]
        for ph, target in zip(phases, (0.0, 0.25, 0.5, 0.75)):
            dist = abs(ph - target) % 1.0
            self.assertLess(min(dist, 1 - dist), 0.125, phases)
        self.assertIn("phase-folded", (d / "report.md").read_text())
        self.assertGoodPng(d / "fig1_temperature.png")

    def test_missing_reproduce_json(self):
        d = Path(self.tmp.name) / "nothing"
        d.mkdir()
        r = run_module("granshear.reproduce_figures", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("reproduce.json", r.stderr)


class FigureContentTest(unittest.TestCase):
    """What a reader needs in the figures, checked on the matplotlib Figure objects: units on
    every axis, legends that cover no axes, distinguishable lines, explained marks (issue 15)."""

    UNIT_MARKS = ("T_0", r"\sigma", r"\bar n", r"\sqrt{T}", "/T", "/ T", "(C", ", C", "2C/N",
                  "v_0", "floor", "phase")

    @classmethod
    def setUpClass(cls):
        import matplotlib
        matplotlib.use("Agg")
        from granshear import plot_run, rundir

        cls.plot_run, cls.rundir = plot_run, rundir
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear_figcontent_")
        root = Path(cls.tmp.name)
        cls.run_dir = make_run_dir(root / "run", unstable=True, lattice_first=True)
        cls.out = root / "figs"
        cls.out.mkdir()
        plot_run.style()
        ts = rundir.read_timeseries(cls.run_dir)
        names = rundir.stage_names(cls.run_dir)
        snaps = [plot_run.load_snapshot(i) for i in plot_run.pick_run_snapshots(cls.run_dir, ts)]
        cls.ts = ts
        cls.figs = {
            "temperature": plot_run.fig_temperature(ts, names, snaps, cls.out, 1000),
            "modes": plot_run.fig_modes(ts, names, cls.out, 1000),
            "stress": plot_run.fig_stress(ts, names, cls.out, 1000),
        }
        plot_run.fig_snapshots(snaps, rundir.read_profiles(cls.run_dir), None, cls.out, cls.figs)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def visible_axes(self, fig):
        return [ax for ax in fig.axes if ax.get_visible()]

    def test_every_axis_label_has_a_unit(self):
        for name, fig in self.figs.items():
            fig.canvas.draw()
            for ax in self.visible_axes(fig):
                for label in (ax.get_xlabel(), ax.get_ylabel()):
                    if not label:
                        continue  # label_outer() removes inner labels
                    with self.subTest(figure=name, label=label):
                        self.assertTrue(any(u in label for u in self.UNIT_MARKS),
                                        f"{name}: axis label {label!r} names no unit")
        # at least the main labels are there
        ax = self.figs["temperature"].axes[0]
        self.assertIn("T_0", ax.get_ylabel())
        self.assertIn("collisions", ax.get_xlabel())
        self.assertIn(r"\sigma", self.figs["vx_vs_y.png"].axes[2].get_xlabel())
        self.assertIn(r"\sqrt{T_0/m}", self.figs["vx_vs_y.png"].axes[0].get_ylabel())
        self.assertIn(r"T_0/\sigma^3", self.figs["stress"].axes[0].get_ylabel())

    def test_collisions_per_grain_axis(self):
        fig = self.figs["temperature"]
        labels = [c.get_xlabel() for ax in fig.axes for c in ax.child_axes] + \
            [ax.get_xlabel() for ax in fig.axes]
        self.assertTrue(any("2C/N" in lab for lab in labels), labels)
        # the secondary axis maps C to 2C/N: the top limit is 2 C_max / N
        sec = [c for ax in fig.axes for c in ax.child_axes]
        self.assertTrue(sec)
        c_max = float(np.nanmax(self.ts["collisions"]))
        scale, _ = self.plot_run.collisions_scale(c_max)
        lo, hi = fig.axes[0].get_xlim()
        self.assertAlmostEqual(sec[0].get_xlim()[1], hi * scale * 2 / 1000, delta=1e-6 * hi)

    def test_legends_cover_no_axes(self):
        for name, fig in self.figs.items():
            fig.canvas.draw()
            r = fig.canvas.get_renderer()
            legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes
                                           if ax.get_legend() is not None]
            self.assertTrue(legends, f"{name}: no legend")
            for lg in legends:
                lb = lg.get_window_extent(r)
                for ax in self.visible_axes(fig):
                    if ax.get_legend() is lg:
                        continue
                    with self.subTest(figure=name):
                        self.assertFalse(lb.overlaps(ax.get_window_extent(r)),
                                         f"{name}: a legend lies over an axes")
                for ax in self.visible_axes(fig):
                    if ax.get_legend() is lg:
                        self.assertFalse(lb.overlaps(ax.get_window_extent(r)),
                                         f"{name}: a legend lies over its own axes")

    def test_stage_labels_are_inside_their_axes_and_named(self):
        fig = self.figs["temperature"]
        texts = [t.get_text() for t in fig.axes[0].texts]
        self.assertTrue(any("production" in t for t in texts), texts)

    def test_pyy_and_pzz_are_drawn_differently(self):
        lines = {ln.get_label(): ln for ln in self.figs["stress"].axes[0].get_lines()}
        yy, zz = lines["$P_{yy}$"], lines["$P_{zz}$"]
        self.assertNotEqual((yy.get_linestyle(), yy.get_linewidth()),
                            (zz.get_linestyle(), zz.get_linewidth()))
        self.assertGreater(yy.get_zorder(), zz.get_zorder(), "P_yy must be drawn over P_zz")

    def test_snapshot_triangles_are_explained(self):
        fig = self.figs["temperature"]
        texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
        self.assertTrue(any("snapshots" in t and "(a)" in t for t in texts), texts)
        marks = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "v"]
        self.assertGreaterEqual(len(marks), 2)

    def test_lattice_sample_does_not_stretch_the_mode_axis(self):
        ax = self.figs["modes"].axes[0]  # density
        floor = 2 / math.sqrt(1000)
        self.assertGreaterEqual(ax.get_ylim()[0], floor * 1e-3 * 0.999)
        self.assertTrue(any("not shown" in t.get_text() for t in ax.texts))

    def test_cooling_stage_on_log_log_with_haff_fit(self):
        d = make_run_dir(Path(self.tmp.name) / "hcs", N=2000,
                         stages=(("equilibrate", 1.0, 0.0, 20), ("cooling", 0.8, 0.0, 200)),
                         haff=(1.0, 40.0), seed=11)
        ts = self.rundir.read_timeseries(d)
        stages = self.plot_run.cooling_stages(d, ts)
        self.assertEqual([s[1] for s in stages], ["cooling"])
        path = self.plot_run.fig_cooling(d, ts, self.out)
        self.assertTrue(path is not None and path.is_file())
        rows = stages[0][0]
        t0 = ts["time"][rows.start - 1]
        fit = self.plot_run.haff_fit(ts["time"][rows] - t0, ts["T"][rows])
        self.assertIsNotNone(fit)
        self.assertAlmostEqual(fit[1] / 40.0, 1.0, delta=0.02)
        # a sheared run has no cooling figure
        self.assertEqual(self.plot_run.cooling_stages(self.run_dir, self.ts), [])
        r = run_module("granshear.plot_run", d, "--out", Path(self.tmp.name) / "hcs_figs")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("cooling.png", r.stdout)

    def test_cooling_figure_axes_are_log_log(self):
        import matplotlib.pyplot as plt
        from unittest import mock

        d = make_run_dir(Path(self.tmp.name) / "hcs2", N=1000,
                         stages=(("cooling", 0.9, 0.0, 100),), haff=(1.0, 20.0), seed=12)
        ts = self.rundir.read_timeseries(d)
        seen = {}
        real = plt.Figure.savefig

        def spy(fig, *a, **k):
            seen["axes"] = [(ax.get_xscale(), ax.get_yscale(), ax.get_xlabel())
                            for ax in fig.axes]
            return real(fig, *a, **k)

        with mock.patch.object(plt.Figure, "savefig", spy):
            self.plot_run.fig_cooling(d, ts, self.out)
        self.assertEqual(seen["axes"][0][:2], ("log", "log"))
        self.assertIn(r"\sigma\sqrt{m/T_0}", seen["axes"][0][2])


class ReproductionFigureContentTest(unittest.TestCase):
    """modes.png of a reproduction: each run's growth lines in its own colour; fig1 explains the
    snapshot triangles and has units."""

    @classmethod
    def setUpClass(cls):
        import matplotlib
        matplotlib.use("Agg")
        from granshear import reproduce_figures as rf

        cls.rf = rf
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear_reprofig_")
        cls.dir = make_reproduction_dir(Path(cls.tmp.name) / "repro")
        cls.rj, cls.runs = rf.load(cls.dir)
        cls.figs = {}
        cls.lines = rf.fig_modes(cls.runs, cls.dir, cls.figs)
        ref, _ = rf.reference_run(cls.runs)
        rf.fig1(cls.runs, ref, rf.pick_snapshots(ref), cls.dir, cls.figs)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_growth_lines_have_their_runs_colour(self):
        from matplotlib.colors import to_rgba

        self.assertTrue(self.lines)
        run_colours = {to_rgba(r.color) for r in self.runs if r.ok}
        thick = [ln for ax in self.figs["modes"].axes for ln in ax.get_lines()
                 if ln.get_linewidth() >= 2.0 and len(ln.get_xdata()) > 1]
        self.assertGreaterEqual(len(thick), len(self.lines))
        for ln in thick:
            self.assertIn(to_rgba(ln.get_color()), run_colours)
        # two runs grow (ux and n): their lines differ in colour
        self.assertGreaterEqual(len({to_rgba(ln.get_color()) for ln in thick}), 2)

    def test_legends_cover_no_axes(self):
        for name, fig in self.figs.items():
            fig.canvas.draw()
            r = fig.canvas.get_renderer()
            legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes
                                           if ax.get_legend() is not None]
            self.assertTrue(legends, name)
            for lg in legends:
                for ax in fig.axes:
                    if ax.get_visible():
                        with self.subTest(figure=name):
                            self.assertFalse(lg.get_window_extent(r).overlaps(
                                ax.get_window_extent(r)), f"{name}: a legend lies over an axes")

    def test_fig1_units_and_triangles(self):
        fig = self.figs["fig1"]
        self.assertIn("T_0", fig.axes[0].get_ylabel())
        texts = [t.get_text() for ax in fig.axes if ax.get_legend() is not None
                 for t in ax.get_legend().get_texts()]
        self.assertTrue(any("(a)-(d)" in t for t in texts), texts)
        tops = [c.get_xlabel() for ax in fig.axes for c in ax.child_axes]
        self.assertTrue(any("2C/N" in t for t in tops), tops)


class ModesPlotsNotMadeTest(unittest.TestCase):
    """`python -m granshear.modes_plots DIR` names on stdout each plot it does not make."""

    def test_reasons_on_stdout(self):
        with tempfile.TemporaryDirectory() as d:
            note = "window too short for correlations (12 samples, at most 2 lags)"
            (Path(d) / "modes.json").write_text(json.dumps(
                {"modes": [{"m": 1, "k": 0.3, "correlations": False, "correlation_note": note}]}))
            r = run_module("granshear.modes_plots", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            for name in ("correlation_m1.png", "branches.png", "lift_up.png", "growth.png"):
                self.assertIn(f"not made: {name}: ", r.stdout)
            # the analysis' own reason is quoted
            self.assertIn(f"not made: correlation_m1.png: modes.json has no correlation matrix for "
                          f"m = 1 ({note})", r.stdout)
            self.assertFalse(list(Path(d).glob("*.png")))


if __name__ == "__main__":
    unittest.main(verbosity=2)
