"""The measured stability boundary of a sweep: per point the seeds that went unstable, per line
(fixed alpha and density, N varying) the bracket between the largest stable and the smallest
unstable N, with its geometric mean, set against the theory's N_c.

Pure functions on plain data (no files), so that the estimate can be tested on synthetic verdict
tables (tests/python/test_sweep_boundary.py). The rules (docs/sweeps.md):

- a point (N, density, alpha) is *stable* when every analysed seed is stable, *unstable* when every
  analysed seed is unstable, *mixed* otherwise (its unstable fraction is reported);
- along a line of N (fixed density and alpha), N_stable = the largest stable N and N_unstable =
  the smallest unstable N. Mixed points lie at the boundary: the bracket is [N_stable,
  N_unstable], its estimate the geometric mean sqrt(N_stable N_unstable);
- all points stable (no unstable N): the boundary is above the largest N (a lower bound); all
  unstable: below the smallest N (an upper bound); both bounds missing only when no point was
  analysed, or only mixed points (then the bracket is the range of the mixed N);
- non-monotone (a stable point above an unstable one, N_stable > N_unstable): the bracket is
  reported as [N_unstable, N_stable], flagged `monotone = False`; nothing is dropped or moved.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field


@dataclass
class PointVerdict:
    N: float
    analysed: int
    unstable: int

    @property
    def fraction(self) -> float:
        return self.unstable / self.analysed if self.analysed else math.nan

    @property
    def verdict(self) -> str:
        if self.analysed == 0:
            return ""
        if self.unstable == 0:
            return "stable"
        if self.unstable == self.analysed:
            return "unstable"
        return "mixed"


@dataclass
class Bracket:
    """The measured boundary along one line of N."""

    N_stable: float = math.nan     # largest N whose seeds were all stable
    N_unstable: float = math.nan   # smallest N whose seeds were all unstable
    lower: float = math.nan        # the bracket [lower, upper] (NaN: unbounded on that side)
    upper: float = math.nan
    estimate: float = math.nan     # geometric mean of the bracket (NaN if a side is open)
    monotone: bool = True          # False: a stable point lies above an unstable one
    mixed_N: list = field(default_factory=list)  # points with seeds of both verdicts
    points: int = 0                # analysed points on the line
    kind: str = ""                 # "bracket", "above" (all stable), "below" (all unstable),
    #                                "mixed-only", "none"

    def as_dict(self) -> dict:
        return asdict(self)


def boundary_bracket(points: list[PointVerdict]) -> Bracket:
    """The bracket of the boundary along one line of N (see the module's rules)."""
    pts = [p for p in points if p.analysed > 0]
    b = Bracket(points=len(pts))
    if not pts:
        b.kind = "none"
        return b
    stable = [p.N for p in pts if p.verdict == "stable"]
    unstable = [p.N for p in pts if p.verdict == "unstable"]
    b.mixed_N = sorted(p.N for p in pts if p.verdict == "mixed")
    if stable:
        b.N_stable = max(stable)
    if unstable:
        b.N_unstable = min(unstable)
    if stable and unstable:
        b.kind = "bracket"
        b.monotone = b.N_stable < b.N_unstable and all(
            b.N_stable <= m <= b.N_unstable for m in b.mixed_N)
        lo = min(b.N_stable, b.N_unstable)
        hi = max(b.N_stable, b.N_unstable)
        b.lower, b.upper = lo, hi
    elif stable:
        b.kind = "above"
        b.lower = b.N_stable
        # mixed points above every stable one bound the boundary from above
        above = [m for m in b.mixed_N if m > b.N_stable]
        if above:
            b.upper = max(above)
            b.kind = "bracket"
        b.monotone = all(m > b.N_stable for m in b.mixed_N)
    elif unstable:
        b.kind = "below"
        b.upper = b.N_unstable
        below = [m for m in b.mixed_N if m < b.N_unstable]
        if below:
            b.lower = min(below)
            b.kind = "bracket"
        b.monotone = all(m < b.N_unstable for m in b.mixed_N)
    else:
        b.kind = "mixed-only"
        b.lower, b.upper = b.mixed_N[0], b.mixed_N[-1]
    if math.isfinite(b.lower) and math.isfinite(b.upper):
        b.estimate = math.sqrt(b.lower * b.upper)
    return b


def compare_with_theory(b: Bracket, N_c: float, direction: str = "z") -> tuple[str, str]:
    """(code, sentence): where the theory's N_c lies against the measured bracket. `direction`
    names the wavevector the theory's N_c is for: "z" (spheres, d = 3) or "y" (disks, d = 2)."""
    if not math.isfinite(N_c) or N_c <= 0:
        return ("no-theory-boundary",
                f"the theory predicts no instability along {direction} at any N")
    lo = b.lower if math.isfinite(b.lower) else 0.0
    hi = b.upper if math.isfinite(b.upper) else math.inf
    if b.kind == "none":
        return "no-data", "no analysed runs"
    if lo <= N_c <= hi:
        if b.kind == "above" or not math.isfinite(b.upper):
            return "agrees", (f"consistent: every N up to {lo:.4g} stable, and the theory's "
                              f"N_c = {N_c:.4g} is above that (not bracketed)")
        if b.kind == "below" or not math.isfinite(b.lower):
            return "agrees", (f"consistent: unstable from N = {hi:.4g}, and the theory's "
                              f"N_c = {N_c:.4g} is below that (not bracketed)")
        return "agrees", f"N_c = {N_c:.4g} lies inside the measured bracket"
    if N_c < lo:
        return ("theory-below", f"N_c = {N_c:.4g} is below the measured bracket "
                f"(the simulations stay stable up to N = {lo:.4g}, {lo / N_c:.2g} x N_c)")
    return ("theory-above", f"N_c = {N_c:.4g} is above the measured bracket "
            f"(the simulations go unstable already at N = {hi:.4g}, {hi / N_c:.2g} x N_c)")
