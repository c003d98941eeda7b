"""What the command-line tests share: a scratch directory per test and the comparison of two
run directories (the checks that a resumed run equals the run that never stopped)."""
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
COMPARE_H5 = HERE.parent / "unit" / "data" / "compare_h5.py"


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
