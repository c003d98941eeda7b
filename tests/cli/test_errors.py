#!/usr/bin/python3
"""The errors a user of `granshear run` can meet (docs/errors.md, issue 8): each bad input by
kind, its exit code (2 for bad input, 1 for a failure during the run) and the words its message
must contain (the key or file, the value, what is allowed); nothing is written for bad input.

usage: test_errors.py                 the test (label "cli")
       test_errors.py --catalogue     print every case and its actual message (Markdown), the
                                      source of the examples in docs/errors.md
"""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

EXE = os.path.abspath(os.environ.get("GRANSHEAR_EXECUTABLE", "build/apps/granshear"))

GOOD_SYSTEM = "[system]\nN = 500\ndensity = 0.25\n"
GOOD_STAGE = "\n[[stage]]\nname = \"s\"\nalpha = 0.9\ncollisions = 1000\n"
GOOD = GOOD_SYSTEM + GOOD_STAGE


def xyz(n, L, rows, extra=""):
    head = '%d\nLattice="%g 0 0 0 %g 0 0 0 %g" Origin="%g %g %g" ' \
           'Properties=species:S:1:pos:R:3:velo:R:3 pbc="T T T"%s\n' % (
               n, L, L, L, -L / 2, -L / 2, -L / 2, extra)
    return head + "".join("Ar %s\n" % r for r in rows)


GOOD_XYZ = xyz(2, 6, ["0 0 0 1 0 0", "2 0 0 -1 0 0"])
INIT = "[system]\ninit_file = \"state.xyz\"\n" + GOOD_STAGE

# (kind, config text or None, extra files, extra arguments, exit code, phrases)
CASES = [
    # --- the configuration file ---
    ("file missing", None, {}, ["missing.toml"], 2, ["missing.toml"]),
    ("file empty", "", {}, [], 2, ["c.toml is empty", "[[stage]]"]),
    ("file of comments only", "# to do\n\n", {}, [], 2, ["c.toml is empty"]),
    ("TOML syntax error", "[system\nN = 500", {}, [], 2, ["c.toml:1", "syntax"]),
    ("unknown key (with suggestion)", "[system]\nNn = 500\ndensity = 0.25\n" + GOOD_STAGE, {}, [],
     2, ["unknown key 'system.Nn'", "allowed keys"]),
    ("unknown section", GOOD + "[outptu]\nxyz = false\n", {}, [], 2, ["outptu"]),
    ("wrong type", "[system]\nN = 'abc'\ndensity = 0.25\n" + GOOD_STAGE, {}, [], 2,
     ["system.N", "integer", "abc"]),
    ("not a finite number", GOOD_SYSTEM + GOOD_STAGE.replace("0.9", "nan"), {}, [], 2,
     ["alpha", "finite"]),
    ("N missing", "[system]\ndensity = 0.25\n" + GOOD_STAGE, {}, [], 2, ["system.N is required"]),
    ("N not 4 M^3", "[system]\nN = 1000\ndensity = 0.25\n" + GOOD_STAGE, {}, [], 2,
     ["system.N = 1000", "4 M^3"]),
    ("N <= 0", "[system]\nN = -4\ndensity = 0.25\n" + GOOD_STAGE, {}, [], 2, ["system.N", "> 0"]),
    ("density and box both", GOOD_SYSTEM + "box = 10\n" + GOOD_STAGE, {}, [], 2,
     ["density", "box", "exactly one"]),
    ("neither density nor box", "[system]\nN = 500\n" + GOOD_STAGE, {}, [], 2,
     ["neither system.density nor system.box"]),
    ("density beyond random close packing", "[system]\nN = 500\ndensity = 1.5\n" + GOOD_STAGE, {},
     [], 2, ["system.density = 1.5", "(0, 1.2]"]),
    ("box too small for the cell grid", "[system]\nN = 32\ndensity = 0.9\n" +
     GOOD_STAGE.replace("collisions", "shear_rate = 1.0\ncollisions"), {}, [], 2, ["system"]),
    ("lattice not supported", GOOD_SYSTEM + "lattice = 'bcc'\n" + GOOD_STAGE, {}, [], 2,
     ["lattice", "fcc"]),
    # --- hard disks (system.dimension = 2, docs/two-dimensions.md) ---
    ("dimension not 2 or 3", GOOD_SYSTEM + "dimension = 4\n" + GOOD_STAGE, {}, [], 2,
     ["system.dimension = 4", "allowed values: 2 (hard disks), 3"]),
    ("3-D lattice in 2-D", "[system]\ndimension = 2\nN = 780\narea_fraction = 0.4\n"
     "lattice = 'fcc'\n" + GOOD_STAGE, {}, [], 2,
     ["system.lattice = 'fcc'", "hexagonal, square"]),
    ("2-D lattice in 3-D", GOOD_SYSTEM + "lattice = 'square'\n" + GOOD_STAGE, {}, [], 2,
     ["system.lattice = 'square'", "2-D lattice", "dimension = 2"]),
    ("rough-sphere key in 2-D", "[system]\ndimension = 2\nN = 780\narea_fraction = 0.4\n"
     "inertia_q = 0.4\n" + GOOD_STAGE, {}, [], 2,
     ["system.inertia_q = 0.4", "not available in 2-D"]),
    ("rough model in 2-D", "[system]\ndimension = 2\nN = 780\narea_fraction = 0.4\n"
     "model = 'rough'\n" + GOOD_STAGE, {}, [], 2, ["system.model = 'rough'", "2-D"]),
    ("N not a hexagonal lattice", "[system]\ndimension = 2\nN = 781\narea_fraction = 0.4\n" +
     GOOD_STAGE, {}, [], 2, ["system.N = 781", "hexagonal"]),
    ("negative seed", GOOD_SYSTEM + "seed = -1\n" + GOOD_STAGE, {}, [], 2, ["seed", ">= 0"]),
    ("temperature <= 0", GOOD_SYSTEM + "temperature = 0\n" + GOOD_STAGE, {}, [], 2,
     ["temperature", "> 0"]),
    ("no stage", GOOD_SYSTEM, {}, [], 2, ["[[stage]]"]),
    ("stage written [stage]", GOOD_SYSTEM + "[stage]\nalpha = 1\ncollisions = 10\n", {}, [], 2,
     ["[[stage]]", "array of tables"]),
    ("alpha out of range", GOOD_SYSTEM + GOOD_STAGE.replace("0.9", "1.3"), {}, [], 2,
     ["alpha = 1.3", "(0, 1]"]),
    ("alpha zero", GOOD_SYSTEM + GOOD_STAGE.replace("0.9", "0"), {}, [], 2, ["alpha", "(0, 1]"]),
    ("stage length missing", GOOD_SYSTEM + "[[stage]]\nalpha = 1\n", {}, [], 2,
     ["neither collisions nor time"]),
    ("stage length twice", GOOD_SYSTEM + GOOD_STAGE + "time = 5\n", {}, [], 2,
     ["both collisions and time"]),
    ("zero collisions", GOOD_SYSTEM + GOOD_STAGE.replace("1000", "0"), {}, [], 2,
     ["collisions", "> 0"]),
    ("fractional collisions", GOOD_SYSTEM + GOOD_STAGE.replace("1000", "10.5"), {}, [], 2,
     ["collisions", "whole number"]),
    ("negative tc", GOOD + "tc = -1\n", {}, [], 2, ["tc", ">= 0"]),
    ("bad shear_rate word", GOOD + "shear_rate = 'balance'\n", {}, [], 2,
     ["shear_rate", "energy-balance"]),
    ("duplicate stage names", GOOD + GOOD_STAGE, {}, [], 2, ["duplicate stage name 's'"]),
    ("bad stage name", GOOD_SYSTEM + GOOD_STAGE.replace('"s"', '"a b"'), {}, [], 2,
     ["name", "letters"]),
    ("sampling twice", GOOD + "[output]\nevery_collisions = 10\nevery_time = 1\n", {}, [], 2,
     ["every_collisions", "every_time"]),
    ("modes empty", GOOD + "[output]\nmodes = []\n", {}, [], 2, ["modes"]),
    ("modes repeated", GOOD + "[output]\nmodes = [1, 1]\n", {}, [], 2, ["repeats a mode"]),
    ("profile bins out of range", GOOD + "[output]\nprofile_bins = 0\n", {}, [], 2,
     ["profile_bins"]),
    ("cell scheme not supported", GOOD + "[engine]\ncell_scheme = 'lists'\n", {}, [], 2,
     ["cell_scheme", "cells"]),
    # --- --set overrides ---
    ("override without '='", GOOD, {}, ["--set", "system.N"], 2, ["bad override"]),
    ("override of an unknown section", GOOD, {}, ["--set", "sytem.N=500"], 2,
     ["bad override", "sytem"]),
    ("override of an unknown stage", GOOD, {}, ["--set", "stage.prod.alpha=0.5"], 2,
     ["prod"]),
    ("override out of range", GOOD, {}, ["--set", "stage.s.alpha=2"], 2, ["alpha", "(0, 1]"]),
    # --- the initial state file (system.init_file) ---
    ("init_file missing", INIT, {}, [], 2, ["state.xyz"]),
    ("init_file empty", INIT, {"state.xyz": ""}, [], 2, ["state.xyz", "empty file"]),
    ("init_file bad count line", INIT, {"state.xyz": "two\n\n"}, [], 2,
     ["state.xyz:1", "number of particles"]),
    ("init_file without Lattice", INIT, {"state.xyz": "2\nProperties=species:S:1:pos:R:3\n"}, [],
     2, ["state.xyz", "Lattice"]),
    ("init_file not cubic", INIT,
     {"state.xyz": GOOD_XYZ.replace('Lattice="6 0 0 0 6 0 0 0 6"', 'Lattice="6 0 0 0 7 0 0 0 6"')},
     [], 2, ["state.xyz", "Lattice"]),
    ("init_file without velocities", INIT,
     {"state.xyz": '2\nLattice="6 0 0 0 6 0 0 0 6" Properties=species:S:1:pos:R:3\nAr 0 0 0\n'
                   'Ar 2 0 0\n'}, [], 2, ["state.xyz", "veloc"]),
    ("init_file short line", INIT, {"state.xyz": xyz(2, 6, ["0 0 0 1 0 0", "2 0 0"])}, [], 2,
     ["state.xyz:4", "particle 1"]),
    ("init_file not a number", INIT, {"state.xyz": xyz(2, 6, ["0 0 0 1 0 0", "2 x 0 -1 0 0"])},
     [], 2, ["state.xyz:4"]),
    ("init_file truncated", INIT, {"state.xyz": xyz(3, 6, ["0 0 0 1 0 0", "2 0 0 -1 0 0"])}, [],
     2, ["state.xyz", "file ends"]),
    ("init_file N disagrees", "[system]\nN = 500\ninit_file = \"state.xyz\"\n" + GOOD_STAGE,
     {"state.xyz": GOOD_XYZ}, [], 2, ["system.N = 500", "state.xyz"]),
    ("init_file one grain", INIT, {"state.xyz": xyz(1, 6, ["0 0 0 1 0 0"])}, [], 2,
     ["state.xyz", "at least 2"]),
    ("init_file overlapping grains", INIT,
     {"state.xyz": xyz(3, 6, ["0 0 0 1 0 0", "2 0 0 -1 0 0", "2.5 0.1 0 0 0 0"])}, [], 2,
     ["state.xyz", "grains 1 and 2 overlap"]),
    ("init_file overlap across the sheared boundary", INIT,
     {"state.xyz": '2\nLattice="6 0 0 1.5 6 0 0 0 6" Origin="-3 -3 -3" '
                   'Properties=species:S:1:pos:R:3:velo:R:3 pbc="T T T"\n'
                   'Ar 0 2.8 0 0 0 0\nAr -1.5 -2.9 0 0 0 0\n'}, [], 2,
     ["grains 0 and 1 overlap"]),
    # --- the output directory and resume ---
    ("output directory not creatable", GOOD, {"blocker": "x"}, ["--out", "{dir}/blocker/sub"], 2,
     ["blocker"]),
    ("resume of a missing directory", None, {}, ["--resume", "{dir}/nowhere"], 2,
     ["nowhere' does not exist"]),
    ("resume of a directory that is no run", None, {"empty/.keep": ""},
     ["--resume", "{dir}/empty"], 2, ["no checkpoint.bin", "empty"]),
    ("--set with --resume", None, {"empty/.keep": ""},
     ["--resume", "{dir}/empty", "--set", "system.N=4"], 2, ["--set cannot be combined"]),
    ("no configuration", None, {}, [], 2, ["CONFIG.toml is required"]),
]


def run_case(tmp, case):
    kind, text, files, extra, _, _ = case
    d = Path(tmp)
    for name, content in files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(content)
    args = ["run"]
    if text is not None:
        (d / "c.toml").write_text(text)
        args.append(str(d / "c.toml"))
    extra = [a.replace("{dir}", str(d)) for a in extra]
    if "--out" not in extra and "--resume" not in extra:
        extra += ["--out", str(d / "out")]
    if text is None and extra and extra[0].endswith(".toml"):
        extra[0] = str(d / extra[0])
    r = subprocess.run([EXE] + args + extra + ["--quiet"], capture_output=True, text=True,
                       cwd=tmp, timeout=120)
    return r


class Errors(unittest.TestCase):
    def test_every_kind(self):
        for case in CASES:
            kind, _, _, _, code, phrases = case
            with self.subTest(kind):
                with tempfile.TemporaryDirectory(prefix="granshear-err-") as tmp:
                    r = run_case(tmp, case)
                    self.assertEqual(r.returncode, code, kind + ": " + r.stderr)
                    for p in phrases:
                        self.assertIn(p, r.stderr, kind)
                    if code == 2:
                        self.assertFalse((Path(tmp) / "out").exists(),
                                         kind + ": output directory was created")
        print("\nbad-input kinds tried: %d" % len(CASES), file=sys.stderr)


def catalogue():
    print("| kind | exit | message |\n| --- | --- | --- |")
    for case in CASES:
        with tempfile.TemporaryDirectory(prefix="granshear-err-") as tmp:
            r = run_case(tmp, case)
            msg = r.stderr.strip().replace(tmp, "DIR").replace("\n", " ").replace("|", "\\|")
            print("| %s | %d | `%s` |" % (case[0], r.returncode, msg))


if __name__ == "__main__":
    if "--catalogue" in sys.argv:
        catalogue()
    else:
        unittest.main(verbosity=2)
