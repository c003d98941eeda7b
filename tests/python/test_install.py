"""Installation (docs/python.md): `cmake --install` (component python) and
`pip install --no-build-isolation` of the built package, then used from a clean directory."""
import os
import subprocess
import sys

from conftest import BUILD, SMALL

USE = ("import granshear, tomllib; s = granshear.Simulation(tomllib.loads(open('c.toml').read()));"
       " s.run(collisions=1000); print(granshear.__file__, s.collisions, s.positions.shape)")


def clean_env(pythonpath):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(pythonpath)
    return env


def check_use(tmp_path, site):
    (tmp_path / "c.toml").write_text(SMALL)
    r = subprocess.run([sys.executable, "-c", USE], cwd=tmp_path, env=clean_env(site),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    where, coll, shape = r.stdout.split(" ", 2)
    assert where.startswith(str(site)) and coll == "1000" and shape.strip() == "(256, 3)"


def test_cmake_install(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix), "--component",
                    "python"], check=True, capture_output=True)
    v = sys.version_info
    site = prefix / "lib" / f"python{v.major}.{v.minor}" / "dist-packages"
    assert (site / "granshear" / "simulation.py").is_file()
    check_use(tmp_path, site)


def test_pip_install_no_build_isolation(tmp_path):
    target = tmp_path / "site"
    work = tmp_path / "src"
    # pip builds in a copy (setuptools writes build/ and *.egg-info next to pyproject.toml)
    import shutil
    skip = shutil.ignore_patterns("CMakeFiles", "*.cmake", "Makefile")
    shutil.copytree(BUILD / "python", work, ignore=skip)
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                        "--no-deps", "--no-index", "--target", str(target), str(work)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert list((target / "granshear").glob("_core*.so"))
    check_use(tmp_path, target)
