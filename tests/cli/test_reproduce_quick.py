#!/usr/bin/python3
"""`granshear reproduce --quick` end to end (issue 5): every figure a valid PNG with content,
reproduce.json with every field for every run, report.md present and saying it is quick; and a
second invocation reuses the finished runs.

Issue 9: every run of reproduce.json carries a "modes" block (the mode analysis of
`granshear modes`): the first mode to leave its noise floor, with its measured rate, the theory's
eigenvalue of its branch and the transient gains, and report.md shows them. Checked: the keys; the
first departure is the earliest of all departures; for a field of the shear branch (u_x, u_y) the
theory's eigenvalue is real and negative (-nu k^2) and the u_y -> u_x lift-up gain is the
analytic a / (e nu k^2) at t = 1 / (nu k^2), within 1 % (the gain is maximised numerically).
Its cost is measured, not asserted (a test must not fail on a loaded machine): the CPU seconds
of the children are printed, and docs/reproduction.md records the figure.

Issue 15: every run's log DIR/runs/<name>.log holds the command, the child's own stage line, the
parent's progress lines and the exit status; with stderr not a terminal (captured here) the
parent prints plain progress lines every --progress-every seconds (collisions, rate, ETA, T); on a
terminal (a pty) one compact line per update, erased before every ordinary line.

usage: test_reproduce_quick.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import json
import math
import os
import re
import resource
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

MODES_KEYS = ["window", "theory", "sampling", "first_departure", "first_departure_k1",
              "longitudinal", "departures", "branches", "shear", "notes"]
FIRST_KEYS = ["m", "k", "field", "departs", "departure_time", "departure_collisions", "rate",
              "rate_error", "growth_fit", "theory_branch", "theory_eigenvalue", "lift_up_gain",
              "lift_up_time", "gain_bounded", "max_gain", "heat_eigenvalue"]


class ReproduceQuick(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="granshear-repro-")
        cls.dir = Path(cls.tmp.name) / "quick"
        t0 = time.time()
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cls.result = subprocess.run([EXE, "reproduce", "--quick", "--out", str(cls.dir),
                                     "--jobs", "2", "--progress-every", "1"],
                                    capture_output=True, text=True)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cls.seconds = time.time() - t0
        cls.cpu_seconds = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_code(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr[-3000:])
        print(f"quick reproduction: {self.seconds:.0f} s wall, {self.cpu_seconds:.0f} CPU s")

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
            self.assertTrue(r["finished"])
        # The study's verdicts, which the quick reproduction (fixed seeds) must give too.
        expected = {"N500_alpha0.7": "stable", "N13500_alpha0.7": "unstable",
                    "N13500_alpha0.9": "stable", "N13500_alpha0.6": "unstable"}
        for r in d["runs"]:
            self.assertEqual(r["verdict"], expected[r["name"]], r["name"])
        self.assertIn("verdict_rule", d)
        self.assertIn("production_reason", d)

    def test_modes_block(self):
        d = json.loads((self.dir / "reproduce.json").read_text())
        for r in d["runs"]:
            with self.subTest(r["name"]):
                m = r["modes"]
                self.assertNotIn("error", m)
                for k in MODES_KEYS:
                    self.assertIn(k, m)
                self.assertTrue(m["window"]["ok"])
                self.assertEqual([e["m"] for e in m["longitudinal"]], [1, 2, 3])
                fd = m["first_departure"]
                if fd is None:
                    self.assertEqual(m["departures"], [])
                    continue
                for k in FIRST_KEYS:
                    self.assertIn(k, fd)
                self.assertIn(fd["field"], ("n", "T", "ux", "uy", "uz"))
                self.assertIn(fd["m"], (1, 2, 3))
                self.assertTrue(fd["departs"])
                self.assertGreaterEqual(fd["departure_time"], 0.0)
                self.assertAlmostEqual(fd["k"] * r["box"] / (2 * math.pi * fd["m"]), 1.0,
                                       places=9)
                # The first departure is the earliest of all.
                self.assertAlmostEqual(fd["departure_time"],
                                       min(e["departure_time"] for e in m["departures"]))
                lam = fd["theory_eigenvalue"]
                self.assertTrue(math.isfinite(lam["re"]) and math.isfinite(lam["im"]))
                if fd["rate"] is not None:
                    self.assertTrue(math.isfinite(fd["rate"]))
                a = m["theory"]["shear_rate"]
                self.assertAlmostEqual(a, r["shear_rate"], delta=1e-9 * abs(a))
                for e in m["departures"]:
                    if not e["theory_branch"].startswith("shear"):
                        continue
                    lam = e["theory_eigenvalue"]
                    self.assertEqual(lam["im"], 0.0)
                    self.assertLess(lam["re"], 0.0)
                    nuk2 = -lam["re"]
                    self.assertAlmostEqual(e["lift_up_gain"] / (a / (math.e * nuk2)), 1.0,
                                           delta=0.01)
                    self.assertAlmostEqual(e["lift_up_time"] * nuk2, 1.0, delta=0.01)
        text = (self.dir / "report.md").read_text()
        self.assertIn("## Which mode departs from noise first", text)
        table = text.split("## Which mode departs from noise first", 1)[1]
        for r in d["runs"]:
            self.assertIn("| " + r["name"] + " |", table)

    def test_productions_sample_by_time(self):
        # Issue 9: the productions sample at equal time intervals (the mode analysis needs them):
        # plan.json and reproduce.json give the intervals, every production's config uses
        # every_time, and its time series is equally spaced in time (to round-off: samples are
        # taken at the first event at or after each multiple of the interval, so within 1e-6 of
        # it in relative terms at these densities; 1 % allowed) apart from the stage's start.
        plan = json.loads((self.dir / "plan.json").read_text())
        d = json.loads((self.dir / "reproduce.json").read_text())
        for k in ("every_time", "every_time_N500", "production_collisions_N500"):
            self.assertIn(k, plan)
            self.assertIn(k, d)
        for r in d["runs"]:
            with self.subTest(r["name"]):
                dt = plan["every_time_N500"] if r["N"] == 500 else plan["every_time"]
                cfg = (self.dir / "configs" / (r["name"] + ".toml")).read_text()
                self.assertIn("every_time = ", cfg)
                self.assertNotIn("\nevery_collisions", cfg)
                ts = np.genfromtxt(self.dir / "runs" / r["name"] / "timeseries.csv",
                                   delimiter=",", names=True, usecols=("time",))
                t = np.atleast_1d(ts["time"])
                steps = np.diff(t[1:-1])  # the first and last samples are the stage's ends
                self.assertGreater(len(steps), 100)
                np.testing.assert_allclose(steps, dt, rtol=0.01)

    def test_report(self):
        text = (self.dir / "report.md").read_text()
        self.assertIn("quick", text.lower())
        for name in FIGURES:
            self.assertIn(name, text)

    PROGRESS = re.compile(r"\[reproduce\] (melt_N\d+|N\d+_alpha[\d.]+) +(\d+\.\d)%  (\S+) of (\S+) "
                          r"collisions  (\S+) coll/s  ETA (\S+)  T = (\S+)")

    def test_logs_are_written(self):
        names = ["melt_N500", "melt_N13500", "N500_alpha0.7", "N13500_alpha0.7", "N13500_alpha0.9",
                 "N13500_alpha0.6"]
        for name in names:
            with self.subTest(name):
                log = (self.dir / "runs" / (name + ".log")).read_text()
                lines = log.splitlines()
                self.assertTrue(lines, name + ".log is empty")
                self.assertTrue(lines[0].startswith("[reproduce] ") and " run " in lines[0],
                                lines[0])
                self.assertEqual(lines[-1], "[reproduce] exit status 0")
                stage = "melt" if name.startswith("melt") else "production"
                # the child's own stage line (granshear run, not --quiet)
                self.assertRegex(log, r"\[%s\] done: \S+ collisions, T = " % stage)
                # at least one progress line of the parent (periodic ones, and the last one
                # written when the run ends, however short it was)
                self.assertIn("[reproduce] progress: " + name, log)

    def test_progress_lines_on_stderr(self):
        # stderr is a pipe here: plain progress lines, no carriage returns or escape sequences
        err = self.result.stderr
        self.assertNotIn("\r", err)
        self.assertNotIn("\033[", err)
        found = {}
        for line in err.splitlines():
            m = self.PROGRESS.match(line)
            if m:
                found.setdefault(m.group(1), []).append(m.groups())
        self.assertIn("N13500_alpha0.7", found, err[-3000:])
        for name, rows in found.items():
            for (_, pct, done, total, rate, eta, T) in rows:
                self.assertTrue(0.0 <= float(pct) <= 100.0)
                self.assertLessEqual(float(done), float(total))
                self.assertGreater(float(T), 0.0)
        # the percentage of a run does not go down
        pcts = [float(r[1]) for r in found["N13500_alpha0.7"]]
        self.assertEqual(pcts, sorted(pcts))

    def test_second_invocation_reuses_runs(self):
        r = subprocess.run([EXE, "reproduce", "--quick", "--out", str(self.dir), "--jobs", "2"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertIn("already finished", r.stderr)
        self.assertNotIn("started", r.stderr)


class ReproduceOnATerminal(unittest.TestCase):
    """On a terminal (a pty here) `granshear reproduce` keeps one progress line up to date with
    every running run ("name P% R/s ETA E T=..."), erased before each ordinary line, so that
    lines never run into it. Short productions (--production-collisions) keep this cheap; the
    analysis of such short runs is not checked."""

    COMPACT = re.compile(r"(melt_N\d+|N\d+_alpha[\d.]+) (\d+)% (\S+)/s ETA (\S+) T=(\S+)")

    def test_progress_line(self):
        import pty

        with tempfile.TemporaryDirectory(prefix="granshear-repro-tty-") as tmp:
            master, slave = pty.openpty()
            p = subprocess.Popen([EXE, "reproduce", "--quick", "--production-collisions", "200000",
                                  "--out", str(Path(tmp) / "q"), "--jobs", "2"],
                                 stdin=subprocess.DEVNULL, stdout=slave, stderr=slave,
                                 close_fds=True)
            os.close(slave)
            out = b""
            while True:
                try:
                    chunk = os.read(master, 65536)
                except OSError:  # EIO: the child side is closed
                    break
                if not chunk:
                    break
                out += chunk
            p.wait(timeout=600)
            os.close(master)
            text = out.decode(errors="replace")
            self.assertIn("\r\033[K", text)
            updates = [u for u in text.split("\r\033[K") if u]
            seen = set()
            for u in updates:
                first = u.split("\r\n")[0].split("\n")[0]
                if first.startswith("[reproduce]") or not first.strip():
                    continue
                # a progress update: " | "-separated compact segments, nothing else
                for seg in first.split(" | "):
                    m = self.COMPACT.fullmatch(seg) or re.fullmatch(
                        r"(melt_N\d+|N\d+_alpha[\d.]+) starting", seg)
                    self.assertIsNotNone(m, repr(first))
                    seen.add(m.group(1))
            # some run was shown (which ones depends on the machine's speed: a quick melt can end
            # within one refresh of the line)
            self.assertTrue(seen, text[-3000:])
            # every ordinary line starts on a clean line: what a terminal shows of it (the text
            # after the last carriage return and erase) is the line alone, never progress text
            for line in re.split(r"\r?\n", text):
                if "[reproduce]" in line:
                    visible = line.split("\r")[-1].replace("\033[K", "")
                    self.assertTrue(visible.startswith("[reproduce]"), repr(line))
                    self.assertNotIn("\033[K", line.split("\r")[-1][3:], repr(line))
            for name in ("melt_N500", "melt_N13500"):
                log = (Path(tmp) / "q" / "runs" / (name + ".log")).read_text()
                self.assertIn("[melt] done: ", log)
                self.assertTrue(log.rstrip().endswith("[reproduce] exit status 0"), log)


if __name__ == "__main__":
    unittest.main(verbosity=2)
