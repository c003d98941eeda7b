"""granshear.theory: the kinetic theory of uniform shear from Python (docs/theory.md).

The same numbers as ``granshear theory --json`` (the same C++ code): Enskog coefficients, the
energy-balance shear rate, the spectrum at a wavevector k, k_c, N_c, alpha_c and the transient
gains. Inputs are checked like the command's options (ValueError naming the value and what is
allowed). Reduced units: m = sigma = k_B = 1.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["summary", "coefficients", "energy_balance_shear_rate", "spectrum", "eigenvalues",
           "critical_wavevector", "critical_particle_number", "critical_alpha",
           "transient_gain", "DEFAULT_PARTICLES"]

DEFAULT_PARTICLES = 13500  # the study's large system (the command's default)


def _core():
    from . import _core as c
    return c


def _num(name, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
        raise ValueError(f"{name} = {v!r} is not a finite number")
    return float(v)


def _check(density, alpha, temperature=1.0):
    n_max = _core().max_density()
    n = _num("density", density)
    a = _num("alpha", alpha)
    T = _num("temperature", temperature)
    if not (0.0 < a <= 1.0):
        raise ValueError(f"alpha = {alpha!r} is out of range: the coefficient of restitution "
                         "must be in (0, 1]")
    if not n > 0.0:
        raise ValueError(f"density = {density!r} is out of range: the density must be > 0 (and "
                         f"<= {n_max:.5g}, just below random close packing)")
    if n > n_max:
        raise ValueError(f"density = {density!r} is beyond random close packing: allowed "
                         f"0 < n <= {n_max:.5g} (packing fraction pi n / 6 <= "
                         f"{math.pi * n_max / 6:.4g})")
    if not T > 0.0:
        raise ValueError(f"temperature = {temperature!r} is out of range: T must be > 0")
    return n, a, T


def _particles(density, particles, box):
    if particles is not None and box is not None:
        raise ValueError(f"particles = {particles!r} and box = {box!r} were both given: give one "
                         "of them (the cell is a cube, L = (N / n)^(1/3))")
    if box is not None:
        L = _num("box", box)
        if not L > 0:
            raise ValueError(f"box = {box!r} is not allowed: the box side L must be > 0")
        return density * L ** 3
    if particles is None:
        return float(DEFAULT_PARTICLES)
    N = _num("particles", particles)
    if not (N >= 1 and N == math.floor(N)):
        raise ValueError(f"particles = {particles!r} is not allowed: the particle number N must "
                         "be a positive integer")
    return N


def summary(density, alpha, particles=None, box=None, temperature=1.0) -> dict:
    """The object ``granshear theory --json`` prints: k_c, N_c, alpha_c, shear_rate,
    growth_rate, eigenvalues at k = 2 pi / L, coefficients, transient gains and the context
    (None where the JSON has null: alpha_c "none", N_c "infinite")."""
    n, a, T = _check(density, alpha, temperature)
    return _core().theory_json(n, a, _particles(n, particles, box), T)


def coefficients(density, alpha, temperature=1.0) -> dict:
    """Enskog transport coefficients at (n, T): chi, cstar, p, eta, gamma, kappa, mu, zeta0,
    zeta_U (Garzo & Dufty 1999)."""
    n, a, T = _check(density, alpha, temperature)
    return _core().coefficients(n, a, T)


def energy_balance_shear_rate(density, alpha, temperature=1.0) -> float:
    """The steady shear rate at T: eta a^2 = (3/2) n zeta0 T."""
    n, a, T = _check(density, alpha, temperature)
    return _core().energy_balance_shear_rate(n, T, a)


def spectrum(density, alpha, k, temperature=1.0, shear_rate=None) -> list[dict]:
    """Eigenvalues of the linearised hydrodynamics at wavevector k along z, one dict per branch
    ({"re", "im", "branch"}), about the energy-balance state (or the given shear rate)."""
    n, a, T = _check(density, alpha, temperature)
    kk = _num("k", k)
    if not kk >= 0:
        raise ValueError(f"k = {k!r} is out of range: must be >= 0")
    sr = None if shear_rate is None else _num("shear_rate", shear_rate)
    return _core().spectrum(n, a, T, kk, sr)


def eigenvalues(density, alpha, k, temperature=1.0, shear_rate=None) -> np.ndarray:
    """The spectrum at k as a complex array in branch order."""
    return np.array([complex(e["re"], e["im"])
                     for e in spectrum(density, alpha, k, temperature, shear_rate)])


def longitudinal_projectors(density, alpha, k, temperature=1.0, shear_rate=None) -> list[dict]:
    """The (n, T, u_z) branches at k along z, one dict per branch ("heat", "sound+", "sound-"):
    "rate" (conj(lambda), the exponent the simulation's amplitudes follow), "left" and "right"
    eigenvectors in the variables of the run's mode columns (A_n, A_T, A_uz;
    docs/observables.md section 3), "condition" and "valid". The projection
    p(t) = sum(left * A(t)) follows exp(rate t) in the linear regime (docs/stability.md)."""
    n, a, T = _check(density, alpha, temperature)
    kk = _num("k", k)
    if not kk > 0:
        raise ValueError(f"k = {k!r} is out of range: must be > 0")
    sr = None if shear_rate is None else _num("shear_rate", shear_rate)
    out = _core().longitudinal_projectors(n, a, T, kk, sr)
    for d in out:
        d["left"] = np.array(d["left"], dtype=complex)
        d["right"] = np.array(d["right"], dtype=complex)
    return out


def critical_wavevector(density, alpha, temperature=1.0) -> float:
    """k_c (closed form): modes along z with k < k_c grow."""
    n, a, T = _check(density, alpha, temperature)
    return _core().critical_wavevector(n, a, T)


def critical_particle_number(density, alpha, temperature=1.0) -> float:
    """N_c = n (2 pi / k_c)^3 (inf if no mode grows)."""
    n, a, T = _check(density, alpha, temperature)
    return _core().critical_particle_number(n, _core().critical_wavevector(n, a, T))


def critical_alpha(density, particles=None, box=None) -> float:
    """alpha_c for N particles at density n: uniform shear is unstable for alpha < alpha_c
    (NaN: stable for every alpha >= 0.005)."""
    n, _, _ = _check(density, 1.0)
    return _core().critical_alpha(n, _particles(n, particles, box))


def transient_gain(density, alpha, k, temperature=1.0) -> dict:
    """Non-modal amplification at k (thermal units): lift_up_gain, lift_up_time, bounded,
    max_gain, time_of_max (as in the command's "transient" object)."""
    n, a, T = _check(density, alpha, temperature)
    return _core().transient_gain(n, a, T, _num("k", k))
