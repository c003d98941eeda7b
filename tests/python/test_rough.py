"""Rough spheres from Python (docs/python.md, docs/rough-spheres.md): angular velocities and the
rotational temperature equal what `granshear run` writes (the H5MD frame, the T_rot column);
smooth simulations have none."""
import tomllib

import h5py
import numpy as np
import pytest

import granshear

ROUGH = """
[system]
N = 256
density = 0.3
seed = 4
model = "rough"
inertia_q = 0.25
rotational_temperature = 2.0

[[stage]]
alpha = 0.9
beta = 0.6
shear_rate = 0.4
collisions = 6000

[output]
every_collisions = 1000
snapshot_every_collisions = 3000
trajectory_every_collisions = 3000
"""


def test_rough_state_and_rotational_temperature(tmp_path):
    sim = granshear.Simulation(tomllib.loads(ROUGH), out=tmp_path / "r")
    w0 = sim.angular_velocities
    assert w0.shape == (256, 3) and w0.dtype == np.float64
    # Maxwell spins at T_rot = 2 exactly: I sum |w|^2 = 3 N T_rot.
    assert sim.rotational_temperature() == pytest.approx(2.0, rel=1e-12)
    sim.run(collisions=3000)
    w = sim.angular_velocities
    assert not np.array_equal(w, w0)
    obs = sim.observe()["values"]
    assert obs["T_rot"] == pytest.approx(sim.rotational_temperature(), rel=1e-12)
    assert obs["beta"] == 0.6
    snap = sim.snapshot()
    assert snap["inertia"] == pytest.approx(0.25 / 4)
    sim.run()
    w_end = sim.angular_velocities
    sim.close()
    with h5py.File(tmp_path / "r" / "trajectory.h5", "r") as f:
        av = f["particles/all/angular_velocity/value"]
        steps = list(f["particles/all/position/step"][:])
        assert np.array_equal(av[steps.index(3000)], w)
        assert np.array_equal(av[-1], w_end)


def test_smooth_has_no_spins(tmp_path):
    cfg = tomllib.loads(ROUGH)
    for k in ("model", "inertia_q", "rotational_temperature"):
        del cfg["system"][k]
    del cfg["stage"][0]["beta"]
    sim = granshear.Simulation(cfg, out=tmp_path / "s")
    assert "angular_velocities" not in sim.snapshot()
    with pytest.raises(ValueError):
        sim.angular_velocities
    with pytest.raises(ValueError):
        sim.rotational_temperature()
    assert "T_rot" not in sim.observe()["values"]
    sim.close()
