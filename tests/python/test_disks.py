"""Hard disks (system.dimension = 2, docs/two-dimensions.md) through the Python interface: the
dimension, the temperature with two degrees of freedom (the T column of timeseries.csv), the
pressure per area, and the state in the plane."""
import numpy as np

import granshear


def test_disks_in_python(tmp_path):
    cfg = {"system": {"dimension": 2, "N": 224, "area_fraction": 0.236, "seed": 3},
           "stage": [{"name": "sheared", "alpha": 0.9, "shear_rate": "energy-balance",
                      "collisions": 30000}]}
    sim = granshear.Simulation(cfg, out=tmp_path / "run")
    sim.run()
    assert sim.dimension == 2
    T = sim.temperature()
    assert abs(T - sim.observe(False)["values"]["T"]) < 1e-12 * T
    V = sim.peculiar_velocities
    assert np.all(V[:, 2] == 0.0)
    K = sim.kinetic_pressure_tensor()
    n = 224 / sim.box ** 2
    assert abs(np.trace(K) / 2 - n * T * (223 / 224)) < 1e-9 * n * T
    assert np.all(K[2] == 0.0)
