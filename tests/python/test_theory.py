"""granshear.theory gives the numbers of `granshear theory --json` (the same C++ code)."""
import json
import math

import numpy as np
import pytest

from granshear import theory
from conftest import cli


@pytest.mark.parametrize("args,kw", [
    (["--density", "0.25", "--alpha", "0.7", "--particles", "500"],
     dict(density=0.25, alpha=0.7, particles=500)),
    (["--density", "0.25", "--alpha", "0.9"], dict(density=0.25, alpha=0.9)),
    (["--density", "0.5", "--alpha", "0.6", "--box", "20", "--temperature", "2"],
     dict(density=0.5, alpha=0.6, box=20, temperature=2)),
])
def test_summary_equals_cli_json(args, kw):
    ref = json.loads(cli("theory", "--json", *args).stdout)
    got = theory.summary(**kw)
    assert got == ref


def test_functions_agree_with_the_summary():
    s = theory.summary(density=0.25, alpha=0.7, particles=500)
    assert theory.energy_balance_shear_rate(0.25, 0.7) == s["shear_rate"]
    assert theory.critical_wavevector(0.25, 0.7) == s["k_c"]
    Nc = theory.critical_particle_number(0.25, 0.7)
    assert (Nc if math.isfinite(Nc) else None) == s["N_c"]
    ac = theory.critical_alpha(0.25, particles=500)
    assert (None if math.isnan(ac) else ac) == s["alpha_c"]
    assert theory.coefficients(0.25, 0.7) == s["coefficients"]
    assert theory.spectrum(0.25, 0.7, s["k_box"]) == s["eigenvalues"]
    ev = theory.eigenvalues(0.25, 0.7, s["k_box"])
    assert ev.dtype == np.complex128 and ev.real.max() == pytest.approx(s["growth_rate"])
    assert theory.transient_gain(0.25, 0.7, s["k_box"]) == s["transient"]


@pytest.mark.parametrize("kw,cli_args,words", [
    (dict(density=0.25, alpha=1.3), ["--density", "0.25", "--alpha", "1.3"],
     "is out of range: the coefficient of restitution must be in (0, 1]"),
    (dict(density=1.5, alpha=0.7), ["--density", "1.5", "--alpha", "0.7"],
     "is beyond random close packing: allowed 0 < n <= 1.2 ("),
    (dict(density=0.25, alpha=0.7, particles=10.5),
     ["--density", "0.25", "--alpha", "0.7", "--particles", "10.5"],
     "is not allowed: the particle number N must be a positive integer"),
])
def test_bad_input_like_the_cli(kw, cli_args, words):
    r = cli("theory", "--json", *cli_args, check=False)
    assert r.returncode == 2 and words in r.stderr
    with pytest.raises(ValueError) as e:
        theory.summary(**kw)
    assert words in str(e.value)


def test_longitudinal_projectors_are_biorthogonal_and_carry_the_spectrum():
    k, T, a = 0.166, 0.75, 0.82
    P = theory.longitudinal_projectors(0.25, 0.7, k, temperature=T, shear_rate=a)
    assert [p["branch"] for p in P] == ["heat", "sound+", "sound-"]
    L = np.array([p["left"] for p in P])
    R = np.array([p["right"] for p in P]).T
    assert np.allclose(L @ R, np.eye(3), atol=1e-10)
    # the simulation's exponent is conj(lambda) of the same branch
    lam = {e["branch"]: complex(e["re"], e["im"])
           for e in theory.spectrum(0.25, 0.7, k, temperature=T, shear_rate=a)}
    for p in P:
        assert abs(p["rate"] - lam[p["branch"]].conjugate()) < 1e-12
    with pytest.raises(ValueError, match="k = 0"):
        theory.longitudinal_projectors(0.25, 0.7, 0.0)
