"""`granshear theory` end to end (issue 19 points 2 and 3): the JSON keys of d = 3 are unchanged and
the new ones (dimension, directions, box_modes, first_unstable) are present; --dimension 2 gives the
disk theory with k along y; bad --dimension values exit 2 naming the option; --out writes the
directional tables and plots."""
import json
import math
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")

OLD_KEYS = ["density", "alpha", "temperature", "particles", "box_length", "k_box", "k_c",
            "k_c_crossing", "N_c", "alpha_c", "shear_rate", "growth_rate", "unstable",
            "eigenvalues", "coefficients", "transient"]


def theory(*args):
    return subprocess.run([EXE, "theory", *args], capture_output=True, text=True)


class TheoryCli(unittest.TestCase):
    def test_three_dimensions_keys_and_directions(self):
        r = theory("--density", "0.25", "--alpha", "0.7", "--json")
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        self.assertEqual(list(j)[:len(OLD_KEYS)], OLD_KEYS)
        self.assertEqual(j["dimension"], 3)
        self.assertAlmostEqual(j["k_c"], 0.237814, places=6)
        self.assertAlmostEqual(j["growth_rate"], 0.028962, places=6)
        dirs = j["directions"]
        self.assertEqual(len(dirs), 7)
        self.assertEqual(dirs[0]["theta"], 0.0)
        self.assertAlmostEqual(dirs[-1]["theta"], math.pi / 2)
        self.assertAlmostEqual(dirs[0]["k_c"], j["k_c"], places=12)
        self.assertEqual(dirs[-1]["k_c"], 0.0)   # stable along y at this state
        self.assertIsNone(dirs[-1]["L_c"])       # infinite
        modes = j["box_modes"]
        self.assertEqual(len(modes), 15)
        self.assertEqual((modes[0]["m"], modes[0]["l"]), (0, 1))
        self.assertTrue(modes[0]["unstable"])
        self.assertFalse(any(m["unstable"] for m in modes[1:]))
        self.assertEqual((j["first_unstable"]["m"], j["first_unstable"]["l"]), (0, 1))
        text = theory("--density", "0.25", "--alpha", "0.7")
        self.assertEqual(text.returncode, 0, text.stderr)
        self.assertIn("stationary wavevectors k = k (0, sin theta, cos theta)", text.stdout)
        self.assertIn("first to turn unstable as the box grows: (m, l) = (0, 1)", text.stdout)

    def test_two_dimensions(self):
        r = theory("--dimension", "2", "--density", "0.05", "--alpha", "0.7", "--particles",
                   "20000", "--json")
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        self.assertEqual(j["dimension"], 2)
        self.assertAlmostEqual(j["box_length"], math.sqrt(20000 / 0.05), places=9)
        self.assertEqual(len(j["eigenvalues"]), 4)
        self.assertIsNone(j["transient"])
        self.assertEqual(len(j["directions"]), 1)
        self.assertAlmostEqual(j["directions"][0]["theta"], math.pi / 2)
        self.assertTrue(all(m["l"] == 0 for m in j["box_modes"]))
        # eta a^2 = n zeta0 T (d/2 = 1)
        c = j["coefficients"]
        self.assertAlmostEqual(c["eta"] * j["shear_rate"] ** 2, 0.05 * c["zeta0"], places=12)
        if j["k_c"] is not None and j["k_c"] > 0:
            self.assertAlmostEqual(j["N_c"], 0.05 * (2 * math.pi / j["k_c"]) ** 2,
                                   delta=1e-9 * j["N_c"])
        text = theory("--dimension", "2", "--density", "0.05", "--alpha", "0.7")
        self.assertEqual(text.returncode, 0, text.stderr)
        self.assertIn("hard disks (d = 2)", text.stdout)
        self.assertIn("Henderson", text.stdout)

    def test_bad_dimension_and_density(self):
        for bad in ("4", "1", "2.5", "three", ""):
            r = theory("--dimension", bad, "--density", "0.25", "--alpha", "0.7")
            self.assertEqual(r.returncode, 2, (bad, r.stderr))
            self.assertIn("--dimension", r.stderr)
            self.assertIn("2 (hard disks) or 3", r.stderr)
        r = theory("--dimension", "2", "--density", "1.1", "--alpha", "0.7")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--density 1.1", r.stderr)
        self.assertIn("disks", r.stderr)

    def test_out_writes_directional_tables_and_plots(self):
        with tempfile.TemporaryDirectory(prefix="granshear-theory-") as tmp:
            for dim in ("3", "2"):
                out = Path(tmp) / dim
                r = theory("--dimension", dim, "--density", "0.25", "--alpha", "0.7", "--out",
                           str(out))
                self.assertEqual(r.returncode, 0, r.stderr)
                for f in ("directions.csv", "growth_vs_k.csv", "directions.png",
                          "kc_vs_alpha.png", "stability_diagram.png", "theory.json"):
                    self.assertTrue((out / f).exists(), (dim, f))
                self.assertEqual((out / "dispersion.png").exists(), dim == "3")
                header = (out / "growth_vs_k.csv").read_text().splitlines()[0]
                self.assertEqual(header, "k,growth_0,growth_30,growth_45,growth_60,growth_90"
                                 if dim == "3" else "k,growth_90")


if __name__ == "__main__":
    unittest.main()
