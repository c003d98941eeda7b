#!/usr/bin/env python3
"""Check a granshear H5MD file against the values the writer was given.

usage: check_h5md.py FILE.h5 EXPECTED.json

EXPECTED.json (written by io_h5md_test): {"N", "radius", "author", "config", "seed",
"parameters": {name: value}, "frames": [{"step", "time", "L", "offset", "r", "v", "image",
"shear_rate", "stage", "alpha"}] (the last three optional),
"observables": {name: {"step": [...], "time": [...], "value": [...]}}}.
Exits non-zero with a message on the first mismatch.
"""
import json
import sys

import h5py
import numpy as np


def fail(msg):
    print("check_h5md: " + msg, file=sys.stderr)
    sys.exit(1)


def expect(cond, msg):
    if not cond:
        fail(msg)


def text(a):
    return a.decode() if isinstance(a, bytes) else str(a)


def same_object(f, a, b):
    return h5py.h5o.get_info(f[a].id).addr == h5py.h5o.get_info(f[b].id).addr


def main():
    path, expected_path = sys.argv[1], sys.argv[2]
    with open(expected_path) as fh:
        exp = json.load(fh)
    N = exp["N"]
    frames = exp["frames"]
    F = len(frames)
    with h5py.File(path, "r") as f:
        # /h5md
        expect(list(f["h5md"].attrs["version"]) == [1, 1], "h5md version is not [1, 1]")
        expect(text(f["h5md/author"].attrs["name"]) == exp["author"], "author name")
        expect(text(f["h5md/creator"].attrs["name"]) == "granshear", "creator name")
        # H5MD 1.1 units module and `unit` attributes (issue 15)
        units = f["h5md/modules/units"]
        expect(list(units.attrs["version"]) == [1, 0], "units module version")
        expect(text(units.attrs["system"]) == "reduced", "units system")
        for attr in ("sigma", "m", "E", "tau"):
            expect(attr in units.attrs, "units module attribute " + attr)
        want_units = {"particles/all/position/value": "sigma",
                      "particles/all/position/time": "tau",
                      "particles/all/velocity/value": "sigma tau-1",
                      "particles/all/box/edges/value": "sigma",
                      "particles/all/radius": "sigma",
                      "particles/all/lees_edwards/offset/value": "sigma",
                      "particles/all/lees_edwards/shear_rate/value": "tau-1"}
        for name in exp["observables"]:
            expect(text(f["observables/%s/time" % name].attrs["unit"]) == "tau",
                   "observable %s time unit" % name)
        if "T" in exp["observables"]:
            want_units["observables/T/value"] = "E"
        if "pressure_tensor" in exp["observables"]:
            want_units["observables/pressure_tensor/value"] = "E sigma-3"
        for ds, unit in want_units.items():
            expect("unit" in f[ds].attrs, ds + " has no unit attribute")
            expect(text(f[ds].attrs["unit"]) == unit,
                   "%s unit %r, expected %r" % (ds, text(f[ds].attrs["unit"]), unit))
        for ds in ("particles/all/image/value", "particles/all/stage/value",
                   "particles/all/alpha/value"):
            expect("unit" not in f[ds].attrs, ds + " is dimensionless but has a unit")
        expect(len(text(f["h5md/creator"].attrs["version"])) > 0, "creator version empty")

        p = f["particles/all"]
        for name in ("position", "velocity", "image"):
            for ds in ("step", "time", "value"):
                expect(ds in p[name], "missing particles/all/%s/%s" % (name, ds))
            expect(p[name + "/value"].shape == (F, N, 3),
                   "%s/value shape %s, expected %s" % (name, p[name + "/value"].shape, (F, N, 3)))
            expect(p[name + "/step"].shape == (F,), name + "/step shape")
            expect(p[name + "/time"].shape == (F,), name + "/time shape")
        expect(p["position/value"].dtype == np.float64, "position dtype")
        expect(p["image/value"].dtype == np.int32, "image dtype")
        expect(p["position/step"].dtype == np.int64, "step dtype")
        # step/time shared through hard links
        for other in ("velocity", "image", "box/edges", "lees_edwards/offset",
                      "lees_edwards/direction", "lees_edwards/normal", "lees_edwards/shear_rate",
                      "stage", "alpha"):
            for ds in ("step", "time"):
                expect(same_object(f, "particles/all/position/" + ds,
                                   "particles/all/%s/%s" % (other, ds)),
                       "particles/all/%s/%s is not a hard link to position/%s" % (other, ds, ds))

        expect(p["species"].shape == (N,) and np.all(p["species"][()] == 0), "species")
        expect(p["radius"].shape == (N,) and np.all(p["radius"][()] == exp["radius"]), "radius")

        box = p["box"]
        expect(int(box.attrs["dimension"]) == 3, "box dimension")
        expect([text(b) for b in box.attrs["boundary"]] == ["periodic"] * 3, "box boundary")
        edges = box["edges/value"]
        expect(edges.shape == (F, 3, 3), "box/edges/value shape %s" % (edges.shape,))

        le = p["lees_edwards"]
        for name in ("offset", "direction", "normal"):
            for ds in ("step", "time", "value"):
                expect(ds in le[name], "missing lees_edwards/%s/%s" % (name, ds))
            expect(le[name + "/value"].shape == (F, 1), "lees_edwards/%s/value shape" % name)
        expect(le["direction/value"].dtype.kind == "i", "lees_edwards direction dtype")
        expect(le["shear_rate/value"].shape == (F, 1), "lees_edwards/shear_rate/value shape")
        expect(le["shear_rate/value"].dtype == np.float64, "lees_edwards shear_rate dtype")
        expect(p["stage/value"].shape == (F,) and p["stage/value"].dtype == np.int32,
               "stage/value shape %s dtype %s" % (p["stage/value"].shape, p["stage/value"].dtype))
        expect(p["alpha/value"].shape == (F,) and p["alpha/value"].dtype == np.float64,
               "alpha/value shape or dtype")

        for k, fr in enumerate(frames):
            expect(p["position/step"][k] == fr["step"], "frame %d step" % k)
            expect(p["position/time"][k] == fr["time"], "frame %d time" % k)
            expect(np.array_equal(p["position/value"][k], np.array(fr["r"])),
                   "frame %d positions" % k)
            expect(np.array_equal(p["velocity/value"][k], np.array(fr["v"])),
                   "frame %d velocities" % k)
            expect(np.array_equal(p["image/value"][k], np.array(fr["image"])),
                   "frame %d images" % k)
            L, off = fr["L"], fr["offset"]
            want = np.array([[L, 0, 0], [off, L, 0], [0, 0, L]], dtype=np.float64)
            expect(np.array_equal(edges[k], want), "frame %d box edges %s" % (k, edges[k]))
            expect(le["offset/value"][k, 0] == off, "frame %d lees_edwards offset" % k)
            expect(le["direction/value"][k, 0] == 0, "frame %d lees_edwards direction" % k)
            expect(le["normal/value"][k, 0] == 1, "frame %d lees_edwards normal" % k)
            if "stage" in fr:
                expect(le["shear_rate/value"][k, 0] == fr["shear_rate"], "frame %d shear rate" % k)
                expect(p["stage/value"][k] == fr["stage"], "frame %d stage" % k)
                expect(p["alpha/value"][k] == fr["alpha"], "frame %d alpha" % k)

        obs = f["observables"]
        expect(sorted(obs.keys()) == sorted(exp["observables"].keys()),
               "observables %s, expected %s" % (sorted(obs.keys()), sorted(exp["observables"])))
        for name, o in exp["observables"].items():
            g = obs[name]
            value = np.array(o["value"], dtype=np.float64)
            expect(g["value"].shape == value.shape,
                   "observable %s shape %s, expected %s" % (name, g["value"].shape, value.shape))
            expect(np.array_equal(g["value"][()], value), "observable %s values" % name)
            expect(np.array_equal(g["step"][()], np.array(o["step"], dtype=np.int64)),
                   "observable %s steps" % name)
            expect(np.array_equal(g["time"][()], np.array(o["time"])), "observable %s times" % name)

        par = f["parameters"]
        expect(text(par.attrs["config"]) == exp["config"], "parameters config")
        expect(int(par.attrs["seed"]) == exp["seed"], "parameters seed")
        for k, v in exp.get("parameters", {}).items():
            expect(text(par.attrs[k]) == v, "parameters " + k)
    print("check_h5md: OK (%d frames, %d observables)" % (F, len(exp["observables"])))


if __name__ == "__main__":
    main()
