"""The growth rate of the heat-mode branch in one run, measured against the linear theory.

The linear theory's instability of uniform shear along z is its heat mode: a real root of the
longitudinal (n, T, u_z) block at k = 2 pi / L (docs/theory.md section 3). Its amplitude is the
projection

    p(t) = l . (A_n(t), A_T(t), A_uz(t))

of the run's k1 Fourier modes (the timeseries columns mode_n_*, mode_T_*, mode_uz_*;
docs/observables.md section 3) on the heat mode's left eigenvector l, taken at the run's own
state (the mean measured T over the fit window, the imposed shear rate). In the linear regime p
follows exp(rate t), whatever the other two longitudinal roots do, so ln |p|^2 rises with slope
2 rate once the mode stands above its noise.

The fit (docs/stability.md, "Growth rates"): least squares of ln |p|^2 against t over the first
growth episode, from the production's start to the maximum of ln |p|^2 smoothed over
SMOOTH_SAMPLES samples (at least MIN_FIT_SAMPLES samples); the error is the delete-one-block
jackknife over JACKKNIFE_BLOCKS contiguous blocks, which carries the samples' correlation. The
projection's noise floor is sqrt(sum_c |l_c|^2 floor_c^2) from the fields' floors, and the
largest |p| / floor says whether the mode left its noise at all: a rate fitted to a mode that
stays within a few floors measures noise and is reported as such, not as a growth rate.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

SMOOTH_SAMPLES = 11
MIN_FIT_SAMPLES = 30
JACKKNIFE_BLOCKS = 10
# |p| must exceed this many noise floors for the mode to count as having left its noise.
DEPARTURE_FLOORS = 3.0

FIELDS = ("n", "T", "uz")


def read_production(timeseries: Path) -> dict[str, np.ndarray]:
    """The last stage's rows of a run's timeseries.csv (the production), as float columns."""
    with open(timeseries, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{timeseries}: no samples")
    last = max(int(float(r["stage"])) for r in rows)
    rows = [r for r in rows if int(float(r["stage"])) == last]
    cols = ["time", "T", "shear_rate"]
    for f in FIELDS:
        cols += [f"mode_{f}_re", f"mode_{f}_im", f"mode_{f}_floor"]
    missing = [c for c in cols if c not in rows[0]]
    if missing:
        raise ValueError(f"{timeseries}: missing columns {', '.join(missing)}")
    return {c: np.array([float(r[c]) for r in rows]) for c in cols}


def projection(prod: dict[str, np.ndarray], left: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p(t) = left . (A_n, A_T, A_uz) and its noise floor per sample."""
    A = np.stack([prod[f"mode_{f}_re"] + 1j * prod[f"mode_{f}_im"] for f in FIELDS], axis=1)
    F = np.stack([prod[f"mode_{f}_floor"] for f in FIELDS], axis=1)
    p = A @ left
    floor = np.sqrt((np.abs(left) ** 2 * F ** 2).sum(axis=1))
    return p, floor


def episode_end(y: np.ndarray) -> int:
    """Index one past the maximum of y smoothed by a running mean (the first growth episode's
    end), at least MIN_FIT_SAMPLES."""
    w = min(SMOOTH_SAMPLES, len(y))
    smooth = np.convolve(y, np.ones(w) / w, mode="valid")
    peak = int(np.argmax(smooth)) + w // 2
    return min(len(y), max(MIN_FIT_SAMPLES, peak + 1))


def fit_log_growth(t: np.ndarray, y: np.ndarray,
                   blocks: int = JACKKNIFE_BLOCKS) -> tuple[float, float]:
    """Slope of y against t (least squares) and its delete-one-block jackknife error."""
    slope = float(np.polyfit(t, y, 1)[0])
    edges = np.linspace(0, len(t), blocks + 1).astype(int)
    partial = []
    for b in range(blocks):
        keep = np.ones(len(t), dtype=bool)
        keep[edges[b]:edges[b + 1]] = False
        partial.append(float(np.polyfit(t[keep], y[keep], 1)[0]))
    partial = np.array(partial)
    err = math.sqrt((blocks - 1) / blocks * float(((partial - partial.mean()) ** 2).sum()))
    return slope, err


def measure(prod: dict[str, np.ndarray], projector) -> dict:
    """The heat-mode growth fit of one production. `projector(T, shear_rate)` returns the heat
    branch of granshear.theory.longitudinal_projectors at the run's state."""
    t = prod["time"] - prod["time"][0]
    if len(t) < MIN_FIT_SAMPLES:
        return {"heat_fit": f"only {len(t)} production samples (need {MIN_FIT_SAMPLES})"}
    a = float(prod["shear_rate"][-1])
    # The state: mean T over the window, found with the window (two passes suffice: the window
    # depends on the eigenvector only through the projection's shape).
    end = len(t)
    for _ in range(2):
        T = float(prod["T"][:end].mean())
        heat = projector(T, a)
        p, floor = projection(prod, heat["left"])
        ok = np.abs(p) > 0
        y = np.log(np.abs(np.where(ok, p, 1.0)) ** 2)
        end = episode_end(y)
    sel = np.arange(end)
    sel = sel[ok[:end]]
    slope, err = fit_log_growth(t[sel], y[sel])
    over = np.abs(p) / floor
    theory = float(heat["rate"].real)
    duration = float(t[end - 1])
    rate, rate_err = slope / 2, err / 2
    left_noise = bool(over[:end].max() > DEPARTURE_FLOORS)
    return {
        "heat_fit": "ok",
        "heat_rate": rate,
        "heat_rate_error": rate_err,
        "heat_rate_theory": theory,
        "heat_T_window": T,
        "heat_shear_rate": a,
        "heat_window_time": duration,
        "heat_window_samples": int(len(sel)),
        "heat_max_over_floor": float(over[:end].max()),
        "heat_left_noise": left_noise,
        # What the theory predicts for |p| over the window: exp(rate * duration).
        "heat_theory_growth_factor": math.exp(theory * duration) if theory * duration < 700
        else math.inf,
        "heat_measured_growth_factor": math.exp(rate * duration) if rate * duration < 700
        else math.inf,
        "heat_deviation_in_errors": (rate - theory) / rate_err if rate_err > 0 else math.nan,
    }


def theory_projector(density: float, alpha: float, box: float):
    """The heat branch at k = 2 pi / box as a function of (T, shear_rate)."""
    from granshear import theory
    k = 2 * math.pi / box

    def heat(T: float, shear_rate: float) -> dict:
        for b in theory.longitudinal_projectors(density, alpha, k, temperature=T,
                                                shear_rate=shear_rate):
            if b["branch"] == "heat":
                return b
        raise ValueError("no heat branch in the theory's longitudinal spectrum")
    return heat


def run_heat_growth(run_dir: Path, N: int, density: float, alpha: float) -> dict:
    """The heat-mode growth fit of a finished run directory (cubic box of N grains at density)."""
    prod = read_production(Path(run_dir) / "timeseries.csv")
    return measure(prod, theory_projector(density, alpha, (N / density) ** (1 / 3)))
