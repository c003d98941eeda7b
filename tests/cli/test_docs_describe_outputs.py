#!/usr/bin/python3
"""The user guide describes everything a run writes and every key a configuration takes.

- Outputs: short runs of smooth spheres, a binary mixture, rough spheres and hard disks; every
  column of timeseries.csv and profiles.csv, every key of summary.json and status.json, every
  group, dataset and attribute name of trajectory.h5, and every XYZ property and comment key must
  be named in docs/output-formats.md (in backticks or in one of its indented layouts; a name there
  may be a pattern, `mode_<f>_y_*`, with <...> standing for one word and * for anything).
- Keys: every key that the configuration reader allows (it lists them when it refuses an
  unknown key, so the list is the reader's own) must have its row or its dotted name in
  docs/configuration.md.

A name the program writes that the guide does not mention fails the test with that name.

usage: test_docs_describe_outputs.py   with GRANSHEAR_EXECUTABLE=path/to/granshear
"""
import csv
import json
import os
import re
import subprocess
import unittest
from pathlib import Path

from cli_support import BINARY_SPECIES, RunDirTestCase, disks_melt_and_shear

import h5py

EXE = os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear")
DOCS = Path(__file__).resolve().parents[2] / "docs"

SPHERES = """
[system]
N = 500
density = 0.25
seed = 3
{model}

[[stage]]
name = "melt"
alpha = 1.0
collisions = 20000

[[stage]]
name = "sheared"
alpha = 0.8
{stage}
collisions = 20000

[output]
every_collisions = 5000
"""

DISKS = disks_melt_and_shear(20000, 20000, seed=1, n=780, area_fraction=0.4,
                             every_collisions=5000, h5md=True)

MIXTURE_RUN = SPHERES.replace("density = 0.25", "packing_fraction = 0.15").format(
    model='model = "mixture"', stage="shear_rate = 0.5") + BINARY_SPECIES

RUNS = {
    "smooth": SPHERES.format(model="", stage='shear_rate = "energy-balance"'),
    "mixture": MIXTURE_RUN,
    "rough": SPHERES.format(model='model = "rough"', stage="beta = 0.5\nshear_rate = 0.5"),
    "disks": DISKS,
}

# An unknown key in each section, to make the reader list the section's allowed keys.
MINIMAL = ("[system]\nN = 500\ndensity = 0.25\n"
           "[[stage]]\nname = 'a'\nalpha = 1.0\ncollisions = 100\n")
MIXTURE = ("[system]\nN = 500\nmodel = 'mixture'\npacking_fraction = 0.1\n{extra}"
           "[[stage]]\nname = 'a'\nalpha = 1.0\ncollisions = 100\n")
PROBES = {
    "top-level": "bogus = 1\n" + MINIMAL,
    "system": MINIMAL.replace("density = 0.25\n", "density = 0.25\nbogus = 1\n"),
    "stage": MINIMAL + "bogus = 1\n",
    "output": MINIMAL + "[output]\nbogus = 1\n",
    "engine": MINIMAL + "[engine]\nbogus = 1\n",
    "species": MIXTURE.format(extra="[[species]]\ndiameter = 1\nbogus = 1\n"),
    "system.diameter_distribution": MIXTURE.format(
        extra="[system.diameter_distribution]\nbogus = 1\n"),
}


def documented_names(page):
    """Patterns of every name the page mentions: backticked text and indented layout lines."""
    text = (DOCS / page).read_text()
    words = set()
    for quoted in re.findall(r"`([^`\n]+)`", text):
        words.update(re.split(r"[\s,/=]+", quoted))
    for line in text.split("\n"):
        if line.startswith("    "):
            words.update(re.split(r"[\s,/=]+", line))
    patterns = []
    for w in words:
        w = w.strip("\"'.:;()[]{}")
        if w:
            rx = re.sub(r"<[^>]*>", "\0", w)
            rx = re.escape(rx).replace(r"\*", ".*").replace("\0", "[A-Za-z0-9.+-]+")
            patterns.append(re.compile(rx + "$"))
    return patterns


def json_keys(x, out):
    if isinstance(x, dict):
        for k, v in x.items():
            out.add(k)
            json_keys(v, out)
    elif isinstance(x, list):
        for v in x:
            json_keys(v, out)
    return out


def written_names(run):
    names = set()
    for f in ("timeseries.csv", "profiles.csv"):
        with open(run / f) as fh:
            names.update(next(csv.reader(fh)))
    for f in ("summary.json", "status.json"):
        json_keys(json.loads((run / f).read_text()), names)
    with h5py.File(run / "trajectory.h5", "r") as f:
        names.update(f.attrs.keys())
        f.visititems(lambda name, obj: (names.update(name.split("/")),
                                        names.update(obj.attrs.keys())))
    comment = sorted((run / "snapshots").glob("*.xyz"))[0].read_text().split("\n")[1]
    names.update(re.search(r"Properties=(\S+)", comment).group(1).split(":")[0::3])
    names.update(re.findall(r"(\w+)=", comment))
    return names


def documented_key(key, text):
    """A table row of the key, its dotted name (`system.key`), or its table (`[key]`)."""
    return (f"| `{key}`" in text or re.search(rf"`[\w.\[\]]*\b{key}`", text) is not None
            or f"`[{key}]`" in text or f"`[[{key}]]`" in text)


class DocsDescribeOutputs(RunDirTestCase):
    prefix = "granshear-docs-"

    def test_every_output_name_is_in_output_formats(self):
        patterns = documented_names("output-formats.md")
        for model, text in RUNS.items():
            with self.subTest(model=model):
                out = self.dir / model
                r = subprocess.run([EXE, "run", str(self.config(text, model + ".toml")),
                                    "--out", str(out), "--quiet"],
                                   capture_output=True, text=True, timeout=300)
                self.assertEqual(r.returncode, 0, r.stderr)
                names = written_names(out)
                self.assertGreater(len(names), 150)
                missing = sorted(n for n in names if not any(p.match(n) for p in patterns))
                self.assertEqual(missing, [], "written but not in docs/output-formats.md")

    def test_every_configuration_key_is_in_configuration(self):
        text = (DOCS / "configuration.md").read_text()
        for section, probe in PROBES.items():
            with self.subTest(section=section):
                r = subprocess.run([EXE, "run", str(self.config(probe)), "--out",
                                    str(self.dir / "out")], capture_output=True, text=True)
                self.assertEqual(r.returncode, 2, r.stderr)
                m = re.search(r"allowed (?:top-level )?keys(?: in \S+)?: (.*?) \(at ", r.stderr)
                self.assertIsNotNone(m, r.stderr)
                keys = m.group(1).split(", ")
                self.assertGreater(len(keys), 1)
                missing = [k for k in keys if not documented_key(k, text)]
                self.assertEqual(missing, [], f"[{section}] keys not in docs/configuration.md")


if __name__ == "__main__":
    unittest.main()
