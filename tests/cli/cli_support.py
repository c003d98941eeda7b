"""What the command-line tests share: the configuration most of them run (a melt, then a sheared
production), a scratch directory per test and the comparison of two run directories (the checks
that a resumed run equals the run that never stopped)."""
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
COMPARE_H5 = HERE.parent / "unit" / "data" / "compare_h5.py"

# The binary mixture the tests run (docs/mixtures.md): diameters 1 and 0.7, masses 1 and 0.35
# (the same material), half of the grains each.
BINARY_SPECIES = """
[[species]]
diameter = 1.0
mass = 1.0
fraction = 0.5

[[species]]
diameter = 0.7
mass = 0.35
fraction = 0.5
"""


def toml_value(v):
    """A Python value as a TOML literal (strings quoted, booleans lower case)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"%s"' % v
    return str(v)


def run_config(system, stages, output=None):
    """The TOML text of a run: the [system] keys, one [[stage]] table per dict of `stages`, the
    [output] keys (dicts of key -> value, written in their order)."""
    def table(header, keys):
        return header + "\n" + "".join("%s = %s\n" % (k, toml_value(v)) for k, v in keys.items())
    parts = [table("[system]", system)] + [table("[[stage]]", st) for st in stages]
    if output:
        parts.append(table("[output]", output))
    return "\n".join(parts)


def shear_stage(collisions, alpha=0.7, shear_rate="energy-balance", name="production"):
    """A sheared stage (`shear_rate` a number or "energy-balance")."""
    return {"name": name, "alpha": alpha, "shear_rate": shear_rate, "collisions": collisions}


def melt_stage(collisions, name="melt"):
    """An elastic stage without shear."""
    return {"name": name, "alpha": 1.0, "collisions": collisions}


def melt_and_shear(melt, prod, seed, n=500, alpha=0.7, melt_name="equilibrate", **output):
    """The text of a two-stage run: an elastic melt of `melt` collisions, then `prod` collisions at
    `alpha` and the energy-balance shear rate, N = n at density 0.25; `output` gives the [output]
    keys (e.g. every_collisions=10000)."""
    return run_config({"N": n, "density": 0.25, "seed": seed},
                      [melt_stage(melt, melt_name), shear_stage(prod, alpha)], output)


def disks_melt_and_shear(melt, prod, seed, alpha=0.9, shear_rate="energy-balance", n=224,
                         area_fraction=0.236, **output):
    """The same for hard disks (docs/two-dimensions.md): N = n (224 is a 14 x 16 hexagonal start)
    at `area_fraction` (0.236: n sigma^2 = 0.3), a melt named "melt", then a stage "sheared"."""
    return run_config({"dimension": 2, "N": n, "area_fraction": area_fraction, "seed": seed},
                      [melt_stage(melt), shear_stage(prod, alpha, shear_rate, "sheared")], output)


class RunDirTestCase(unittest.TestCase):
    prefix = "granshear-cli-"  # scratch directory name prefix

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix=self.prefix)
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def config(self, text, name="c.toml"):
        p = self.dir / name
        p.write_text(text)
        return p

    def assert_same_run(self, a, b):
        """Time series, profiles, summary and snapshots byte for byte; the trajectory dataset by
        dataset."""
        for f in ("timeseries.csv", "profiles.csv", "summary.json"):
            self.assertEqual((a / f).read_bytes(), (b / f).read_bytes(), f)
        sa = sorted(p.name for p in (a / "snapshots").iterdir())
        sb = sorted(p.name for p in (b / "snapshots").iterdir())
        self.assertEqual(sa, sb)
        for name in sa:
            self.assertEqual((a / "snapshots" / name).read_bytes(),
                             (b / "snapshots" / name).read_bytes(), name)
        r = subprocess.run([sys.executable, str(COMPARE_H5), str(a / "trajectory.h5"),
                            str(b / "trajectory.h5")], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
