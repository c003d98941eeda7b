"""Shared set-up of the Python-interface tests (label "python"; run by ctest as
`python3 -m pytest tests/python` with PYTHONPATH=<build>/python, see python/CMakeLists.txt)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("GRANSHEAR_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("GRANSHEAR_BUILD_DIR", SOURCE / "build"))
EXE = Path(os.environ.get("GRANSHEAR_EXECUTABLE", BUILD / "apps" / "granshear"))
COMPARE_H5 = SOURCE / "tests" / "unit" / "data" / "compare_h5.py"

# N = 256 at n = 0.25 (L = 10.08): small enough for seconds, big enough for a sheared cell grid.
SMALL = """\
[system]
N = 256
density = 0.25
seed = 7

[[stage]]
name = "melt"
alpha = 1.0
collisions = 20000

[[stage]]
name = "shear"
alpha = 0.8
shear_rate = "energy-balance"
collisions = 30000

[output]
every_collisions = 5000
snapshot_every_collisions = 10000
trajectory_every_collisions = 10000
checkpoint_every_collisions = 20000
profile_bins = 8
local_flow_bins = 4
"""


def cli(*args, check=True):
    r = subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"granshear {' '.join(map(str, args))}: exit {r.returncode}\n"
                             f"{r.stdout}\n{r.stderr}")
    return r


def assert_same_run(a: Path, b: Path):
    """Time series, profiles, summary and snapshots byte for byte; trajectory.h5 dataset by
    dataset (tests/unit/data/compare_h5.py)."""
    for f in ("config.toml", "timeseries.csv", "profiles.csv", "summary.json"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    sa = sorted(p.name for p in (a / "snapshots").iterdir())
    sb = sorted(p.name for p in (b / "snapshots").iterdir())
    assert sa == sb
    for name in sa:
        assert (a / "snapshots" / name).read_bytes() == (b / "snapshots" / name).read_bytes(), name
    r = subprocess.run([sys.executable, str(COMPARE_H5), str(a / "trajectory.h5"),
                        str(b / "trajectory.h5")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.fixture
def small_toml(tmp_path):
    p = tmp_path / "small.toml"
    p.write_text(SMALL)
    return p


@pytest.fixture(scope="session")
def small_cli_run(tmp_path_factory):
    """The reference: `granshear run small.toml` (uninterrupted)."""
    d = tmp_path_factory.mktemp("cli")
    cfg = d / "small.toml"
    cfg.write_text(SMALL)
    cli("run", cfg, "--out", d / "run", "--quiet")
    return d / "run"
