"""Size mixtures from Python (docs/python.md, docs/mixtures.md): a mixture Simulation runs, its
diameters, masses and species are those of the configuration, and its mass-weighted temperature,
species temperatures and kinetic stress equal what `granshear run` writes (timeseries.csv, the
observe() values); identical grains report unit diameters and masses."""
import csv
import tomllib

import numpy as np
import pytest

import granshear

MIXTURE = """
[system]
N = 300
model = "mixture"
packing_fraction = 0.15
seed = 11

[[species]]
diameter = 1.0
mass = 1.0
fraction = 0.4

[[species]]
diameter = 0.6
mass = 0.2
fraction = 0.6

[[stage]]
name = "sheared"
alpha = 0.9
shear_rate = 0.4
collisions = 6000

[output]
every_collisions = 1000
"""


def test_mixture_simulation_runs_and_exposes_its_grains(tmp_path):
    sim = granshear.Simulation(tomllib.loads(MIXTURE), out=tmp_path / "m")
    assert sim.is_mixture
    d, m, s = sim.diameters, sim.masses, sim.species
    assert d.shape == (300,) and m.shape == (300,) and s.dtype == np.int32
    assert sorted(set(zip(s.tolist(), d.tolist(), m.tolist()))) == [(0, 1.0, 1.0), (1, 0.6, 0.2)]
    assert np.count_nonzero(s == 0) == 120
    # The packing fraction of the box.
    assert np.pi / 6 * (d ** 3).sum() / sim.box ** 3 == pytest.approx(0.15, rel=1e-12)
    # The grown state is at T = 1 exactly (mass-weighted).
    assert sim.temperature() == pytest.approx(1.0, rel=1e-12)
    sim.run(collisions=3000)
    obs = sim.observe()["values"]
    assert obs["T"] == pytest.approx(sim.temperature(), rel=1e-12)
    ts = sim.species_temperatures()
    assert set(ts) == {"S0", "S1"}
    for k in ("S0", "S1"):
        assert obs["T_" + k] == pytest.approx(ts[k], rel=1e-12)
    # sum m V V^T / L^3 against the sampler's temperature tensor: P_kin = n T (N - 1) / N about
    # the centre-of-mass velocity (zero here).
    pk = sim.kinetic_pressure_tensor()
    assert np.trace(pk) / 3 == pytest.approx(
        299 * obs["T"] / sim.box ** 3, rel=1e-9)
    sim.run()
    sim.close()
    with open(tmp_path / "m" / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    assert "T_S0" in rows[0] and "T_S1" in rows[0]
    assert float(rows[-1]["T_S0"]) > float(rows[-1]["T_S1"])  # the heavier species is hotter


def test_identical_grains_have_unit_sizes(tmp_path):
    cfg = tomllib.loads("""
[system]
N = 256
density = 0.25
[[stage]]
collisions = 100
""")
    sim = granshear.Simulation(cfg, out=tmp_path / "s")
    assert not sim.is_mixture
    assert np.array_equal(sim.diameters, np.ones(256))
    assert np.array_equal(sim.masses, np.ones(256))
    assert sim.species_temperatures() == {}
    sim.close()


def test_continuous_distribution_from_a_dict_and_a_new_shear_rate(tmp_path):
    # A nested table ([system.diameter_distribution]) in the configuration dict.
    cfg = {
        "system": {"N": 200, "model": "mixture", "density": 0.3, "seed": 3,
                   "diameter_distribution": {"kind": "uniform", "min": 0.7, "max": 1.1}},
        "stage": [{"alpha": 0.9, "shear_rate": 0.0, "collisions": 8000}],
    }
    sim = granshear.Simulation(cfg, out=tmp_path / "c")
    d = sim.diameters
    assert d.min() >= 0.7 and d.max() <= 1.1 and len(set(d.tolist())) > 100
    assert np.allclose(sim.masses, d ** 3, rtol=1e-15)
    assert np.all(sim.species == -1)
    assert sim.species_temperatures() == {}
    assert sim.box == pytest.approx((200 / 0.3) ** (1 / 3), rel=1e-15)
    sim.run(collisions=2000)
    sim.set(shear_rate=0.5)  # from an unsheared start: the cell grid for the largest diameter
    sim.observe()  # the window starts
    sim.run(collisions=3000)
    assert sim.observe()["values"]["Pxy"] < 0
    with pytest.raises(ValueError, match="energy-balance.*mixture"):
        sim.set(shear_rate="energy-balance")
    sim.run()
    sim.close()
    with open(tmp_path / "c" / "timeseries.csv") as f:
        header = f.readline().strip().split(",")
    assert not [c for c in header if c.startswith("T_S")]
