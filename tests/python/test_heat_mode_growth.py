"""The heat-mode growth fit (python/granshear/heat_mode_growth.py) on synthetic productions
whose projection grows at a known rate over a Rayleigh noise floor: the fitted rate agrees with
the true one within 4 of its own jackknife errors, pure noise gives a rate consistent with zero
and is flagged as never leaving its noise, and the fit stops at the end of the first growth
episode. Run by ctest (sweep_boundary_py) through pytest; needs numpy only."""
import math
import sys
from pathlib import Path

import numpy as np

sys.path.append(str(Path(__file__).resolve().parents[2] / "python"))  # after PYTHONPATH

from granshear import heat_mode_growth as hg  # noqa: E402

# A heat branch in the run's mode variables: p = left . A, and A = right * p for a pure mode.
LEFT = np.array([-0.95, 0.57, -0.93j])
RIGHT = np.array([-0.49, 0.63, 0.19j])
RIGHT = RIGHT / (LEFT @ RIGHT)  # left . right = 1


def production(rate, samples=400, dt=1.0, p0=0.01, floor=0.01, saturate_at=None, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(samples) * dt
    amp = p0 * np.exp(rate * t)
    if saturate_at is not None:  # grows, then decays: the first episode ends at saturate_at
        amp = np.where(t <= saturate_at, amp, p0 * np.exp(rate * (2 * saturate_at - t)))
    phase = np.exp(1j * rng.uniform(0, 2 * np.pi))
    A = np.outer(amp * phase, RIGHT)
    noise = (rng.normal(size=(samples, 3)) + 1j * rng.normal(size=(samples, 3))) * floor / 2
    A = A + noise
    prod = {"time": 100.0 + t, "T": np.full(samples, 0.8), "shear_rate": np.full(samples, 0.8)}
    for c, f in enumerate(hg.FIELDS):
        prod[f"mode_{f}_re"] = A[:, c].real
        prod[f"mode_{f}_im"] = A[:, c].imag
        prod[f"mode_{f}_floor"] = np.full(samples, floor / math.sqrt(2))
    return prod


def projector(rate):
    return lambda T, shear_rate: {"branch": "heat", "rate": complex(rate), "left": LEFT,
                                  "right": RIGHT}


def test_growing_mode_rate_within_errors():
    for seed, rate in ((1, 0.02), (2, 0.05), (3, 0.01)):
        m = hg.measure(production(rate, seed=seed, p0=0.05), projector(rate))
        assert m["heat_fit"] == "ok"
        assert m["heat_left_noise"]
        assert abs(m["heat_rate"] - rate) < 4 * m["heat_rate_error"], m
        assert abs(m["heat_deviation_in_errors"]) < 4


def test_noise_only_is_consistent_with_zero_and_flagged():
    m = hg.measure(production(0.0, p0=0.0, seed=4), projector(0.03))
    assert abs(m["heat_rate"]) < 4 * m["heat_rate_error"]
    assert not m["heat_left_noise"]
    assert m["heat_deviation_in_errors"] < -4  # the theory's 0.03 is far outside


def test_fit_ends_at_the_first_episode():
    m = hg.measure(production(0.03, p0=0.05, saturate_at=150.0, seed=5), projector(0.03))
    assert 120 <= m["heat_window_time"] <= 180
    assert abs(m["heat_rate"] - 0.03) < 4 * m["heat_rate_error"]


def test_too_short_production_is_not_fitted():
    m = hg.measure(production(0.03, samples=10), projector(0.03))
    assert m["heat_fit"].startswith("only 10 production samples")
