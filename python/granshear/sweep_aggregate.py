#!/usr/bin/python3
"""The aggregate of a granshear sweep, from DIR/analysis.json (written by
`granshear sweep --aggregate DIR`, which analyses every finished run with the reproduction's own
rule and adds the theory at its point). Usage:

    /usr/bin/python3 -m granshear.sweep_aggregate DIR [--report OUTDIR]

Writes, in DIR (docs/sweeps.md describes every column):
  sweep.csv          one row per run: parameters, state, cost, the verdict with its evidence
                     (T steadiness, u_x in thermal units, the density / temperature branch against
                     its noise floor, the u_z maximum), the growth fit, the theory at the point
  ensemble.csv       per (N, density, alpha): seeds analysed / unstable, means and standard errors
                     over the seeds, the theory's values
  theory_curves.csv  per density: N_c(alpha) and the Navier-Stokes rheology
  boundary.csv       per (density, alpha) line of N: the measured bracket of the boundary (largest
                     stable N, smallest unstable N, geometric mean) against the theory's N_c
  growth_rates.csv   unstable runs with a growth fit: measured rate +- error against the theory's
                     heat-mode eigenvalue at the run's own state
  stability.json     all of the above, and the cost
  report.md          the tables, the command, its cost and the machine
  stability_map.png  alpha against N per density: points by verdict and seed fraction, the theory
                     curve N_c(alpha), the measured brackets
  density_line.png   N against density per alpha: points, theory N_c(n), brackets
  stability_diagram.png, rheology.png   (granshear.sweep_plots)
With --report OUTDIR the docs-ready files (report.md, the PNGs, CSVs, stability.json) are copied
there too.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import shutil
import statistics
import sys
from collections import defaultdict
from pathlib import Path

from granshear.sweep_boundary import PointVerdict, boundary_bracket, compare_with_theory


class Geometry:
    """What the sweep's dimension changes in the tables and plots: spheres in a cubic cell with the
    theory's k along z (d = 3), or hard disks in a square with k along y (d = 2)."""

    def __init__(self, dimension: int = 3):
        self.dimension = 2 if int(dimension) == 2 else 3
        disks = self.dimension == 2
        self.direction = "y" if disks else "z"
        self.cell = "square" if disks else "cubic"
        self.density = "n sigma^2" if disks else "n sigma^3"
        self.density_tex = r"$n\sigma^2$" if disks else r"$n\sigma^3$"
        self.nc_formula = "N_c = n (2 pi / k_c)^2" if disks else "N_c = n (2 pi / k_c)^3"

    def density_text(self, n: float) -> str:
        """'n sigma^3 = 0.25', or for disks 'n sigma^2 = 0.6 (area fraction 0.471)'."""
        if self.dimension == 2:
            return f"{self.density} = {n:g} (area fraction {math.pi * n / 4:.3g})"
        return f"{self.density} = {n:g}"


def geometry_of(data: dict) -> Geometry:
    """The Geometry of an analysis.json (its `dimension`; 3 when absent)."""
    dim = data.get("dimension")
    if dim is None:
        dim = (data.get("plan") or {}).get("dimension", 3)
    return Geometry(dim or 3)


SWEEP_COLUMNS = [
    "id", "N", "density", "alpha", "replica", "seed", "state", "dir", "melt",
    "planned_production_time", "every_time", "cpu_seconds", "collisions",
    "production_collisions", "production_time", "shear_rate", "T_mean", "T_relative_std",
    "T_over_a2", "T_over_a2_err", "a_star", "a_star_err", "eta_star", "eta_star_err",
    "N1", "N1_err", "N2", "N2_err",
    "max_ux_thermal", "max_uy_thermal", "max_uz_thermal", "max_n_over_floor", "max_T_over_floor",
    "T_relative_std_bound", "unsteady_T", "ux_threshold", "ux_fraction_above", "flow_structure",
    "density_max", "density_threshold", "density_fraction_above", "density_structure",
    "temperature_max", "temperature_threshold", "temperature_fraction_above",
    "temperature_structure",
    "growing_mode", "departure_time", "measured_growth_rate", "measured_growth_rate_error",
    "T_growth_window", "heat_mode_rate_own_state", "predicted_growth_rate", "N_c", "alpha_c",
    "verdict", "verdict_detail",
]

ENSEMBLE_QUANTITIES = ["T_mean", "T_relative_std", "T_over_a2", "a_star", "eta_star", "N1", "N2",
                       "max_ux_thermal", "measured_growth_rate"]

THEORY_COLUMNS = ["theory_N_c", "theory_alpha_c", "theory_T_over_a2", "theory_eta_star",
                  "theory_a_star", "theory_growth_rate_T1"]


def fnum(x) -> float:
    try:
        return float(x) if x is not None and x != "" else math.nan
    except (TypeError, ValueError):
        return math.nan


def cell(x) -> str:
    """CSV text: shortest round-trip numbers, whole numbers as integers, empty for NaN/None."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, (int, float)):
        x = float(x)
        if not math.isfinite(x):
            return ""
        if x == math.floor(x) and abs(x) < 9.0e15:
            return str(int(x))
        return repr(x)
    return str(x)


def write_csv(path: Path, columns: list[str], rows: list[dict]) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([cell(r.get(c)) for c in columns])
    os.replace(tmp, path)


def write_text(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def mean_sem(xs: list[float]) -> tuple[float, float]:
    xs = [x for x in xs if math.isfinite(x)]
    if not xs:
        return math.nan, math.nan
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, math.nan
    return m, statistics.stdev(xs) / math.sqrt(len(xs))


# ------------------------------------------------------------------------------------------------
# Tables


def sweep_rows(data: dict) -> list[dict]:
    rows = []
    for r in data["runs"]:
        a = r.get("analysis") or {}
        ev = a.get("evidence") or {}
        row = {c: None for c in SWEEP_COLUMNS}
        row.update({k: r.get(k) for k in ("id", "N", "density", "alpha", "replica", "seed",
                                          "state", "dir", "melt", "every_time", "cpu_seconds",
                                          "collisions")})
        row["planned_production_time"] = r.get("production_time")
        row["analysed"] = bool(a)
        for k in ("production_collisions", "production_time", "shear_rate", "T_mean",
                  "T_relative_std", "max_uy_thermal", "max_uz_thermal", "max_n_over_floor",
                  "max_T_over_floor", "growing_mode", "departure_time", "measured_growth_rate",
                  "measured_growth_rate_error", "T_growth_window", "heat_mode_rate_own_state",
                  "predicted_growth_rate", "N_c", "alpha_c", "verdict", "verdict_detail"):
            if k in a:
                row[k] = a[k]
        row["max_ux_thermal"] = a.get("max_mode_ux")
        for q in ("T_over_a2", "a_star", "eta_star", "N1", "N2"):
            st = a.get(q + "_stat") or {}
            row[q] = st.get("mean")
            row[q + "_err"] = st.get("error")
        for k in ("T_relative_std_bound", "unsteady_T", "ux_threshold", "ux_fraction_above",
                  "flow_structure", "density_max", "density_threshold", "density_fraction_above",
                  "density_structure", "temperature_max", "temperature_threshold",
                  "temperature_fraction_above", "temperature_structure"):
            row[k] = ev.get(k)
        row["theory"] = r.get("theory") or {}
        rows.append(row)
    return rows


def point_key(r: dict) -> tuple[float, float, float]:
    return (fnum(r["density"]), fnum(r["N"]), fnum(r["alpha"]))


def ensemble_rows(runs: list[dict]) -> list[dict]:
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in runs:
        groups[point_key(r)].append(r)
    out = []
    for (density, N, alpha), members in sorted(groups.items()):
        analysed = [m for m in members if m["analysed"]]
        unstable = sum(1 for m in analysed if m.get("verdict") == "unstable")
        pv = PointVerdict(N=N, analysed=len(analysed), unstable=unstable)
        row = {"N": N, "density": density, "alpha": alpha, "runs": len(members),
               "analysed": len(analysed), "unstable": unstable,
               "unstable_fraction": pv.fraction, "verdict": pv.verdict}
        for q in ENSEMBLE_QUANTITIES:
            xs = [fnum(m.get(q)) for m in analysed]
            row[q + "_mean"], row[q + "_sem"] = mean_sem(xs)
            if q == "measured_growth_rate":
                row[q + "_n"] = sum(1 for x in xs if math.isfinite(x))
        th = members[0]["theory"]
        for c in THEORY_COLUMNS:
            row[c] = th.get(c[len("theory_"):])
        row["cpu_seconds"] = sum(fnum(m.get("cpu_seconds")) for m in members
                                 if math.isfinite(fnum(m.get("cpu_seconds"))))
        out.append(row)
    return out


def ensemble_columns() -> list[str]:
    cols = ["N", "density", "alpha", "runs", "analysed", "unstable", "unstable_fraction",
            "verdict"]
    for q in ENSEMBLE_QUANTITIES:
        cols += [q + "_mean", q + "_sem"]
        if q == "measured_growth_rate":
            cols.append(q + "_n")
    return cols + THEORY_COLUMNS + ["cpu_seconds"]


BOUNDARY_COLUMNS = ["density", "alpha", "points", "N_values", "kind", "N_stable", "N_unstable",
                    "lower", "upper", "estimate", "monotone", "mixed_N", "theory_N_c",
                    "comparison", "comparison_text"]


def boundary_rows(ensemble: list[dict], theory_nc, geo: Geometry | None = None) -> list[dict]:
    geo = geo or Geometry()
    lines: dict[tuple, list[dict]] = defaultdict(list)
    for e in ensemble:
        lines[(e["density"], e["alpha"])].append(e)
    out = []
    for (density, alpha), pts in sorted(lines.items()):
        pts = sorted(pts, key=lambda e: e["N"])
        b = boundary_bracket([PointVerdict(N=e["N"], analysed=e["analysed"],
                                           unstable=e["unstable"]) for e in pts])
        nc = theory_nc(density, alpha)
        code, text = compare_with_theory(b, nc, geo.direction)
        out.append({"density": density, "alpha": alpha, "points": b.points,
                    "N_values": " ".join(cell(e["N"]) for e in pts), "kind": b.kind,
                    "N_stable": b.N_stable, "N_unstable": b.N_unstable, "lower": b.lower,
                    "upper": b.upper, "estimate": b.estimate, "monotone": b.monotone,
                    "mixed_N": " ".join(cell(m) for m in b.mixed_N), "theory_N_c": nc,
                    "comparison": code, "comparison_text": text})
    return out


GROWTH_COLUMNS = ["id", "N", "density", "alpha", "growing_mode", "heat_mode_branch",
                  "measured_growth_rate", "measured_growth_rate_error", "T_growth_window",
                  "shear_rate", "heat_mode_rate_own_state", "ratio", "deviation_in_errors",
                  "heat_fit", "heat_rate", "heat_rate_error", "heat_rate_theory", "heat_ratio",
                  "heat_deviation_in_errors", "heat_T_window", "heat_shear_rate",
                  "heat_window_time", "heat_window_samples", "heat_max_over_floor",
                  "heat_left_noise", "heat_theory_growth_factor", "heat_measured_growth_factor"]

# The modes of the longitudinal (heat-mode) branch; a u_x (or u_y) that leaves its floor first is
# the shear's transient lift-up, not the eigen-instability (docs/reproduction.md). In d = 2 (k along
# y) the shear couples n, T, u_x and u_y into one block, and u_x is part of the unstable mode.
HEAT_MODE_FIELDS = ("n", "T", "uz")
HEAT_MODE_FIELDS_2D = ("n", "T", "ux", "uy")

# Why a 2-D run has no heat-mode projection fit.
NO_PROJECTION_2D = ("not fitted: the heat-mode projection is that of the longitudinal (n, T, u_z) "
                    "block for k along z (d = 3); for disks (k along y) see the first departing "
                    "mode")


def heat_fit(sweep_dir: Path, r: dict, geo: Geometry | None = None) -> dict:
    """The heat-mode projection growth fit of one run (granshear.heat_mode_growth), or why not."""
    if geo is not None and geo.dimension == 2:
        return {"heat_fit": NO_PROJECTION_2D}
    from granshear import heat_mode_growth
    run_dir = Path(r.get("dir") or "")
    if not run_dir.is_absolute():
        run_dir = sweep_dir / run_dir
    try:
        return heat_mode_growth.run_heat_growth(run_dir, int(fnum(r["N"])), fnum(r["density"]),
                                                fnum(r["alpha"]))
    except (OSError, ValueError, ImportError) as e:
        return {"heat_fit": f"not fitted: {e}"}


def growth_rows(runs: list[dict], sweep_dir: Path, geo: Geometry | None = None) -> list[dict]:
    """Per unstable run: the first departing mode's growth fit (from the run analysis) and the
    heat-mode projection's growth fit, each against the theory's heat-mode eigenvalue at the run's
    own state."""
    out = []
    for r in runs:
        if r.get("verdict") != "unstable":
            continue
        m, e = fnum(r.get("measured_growth_rate")), fnum(r.get("measured_growth_rate_error"))
        th = fnum(r.get("heat_mode_rate_own_state"))
        row = {k: r.get(k) for k in GROWTH_COLUMNS if k in r}
        fields = HEAT_MODE_FIELDS_2D if geo is not None and geo.dimension == 2 else \
            HEAT_MODE_FIELDS
        row["heat_mode_branch"] = r.get("growing_mode") in fields
        row["ratio"] = m / th if th != 0.0 and math.isfinite(th) else math.nan
        row["deviation_in_errors"] = (m - th) / e if e > 0 and math.isfinite(th) else math.nan
        row.update(heat_fit(sweep_dir, r, geo))
        hr, ht = fnum(row.get("heat_rate")), fnum(row.get("heat_rate_theory"))
        row["heat_ratio"] = hr / ht if ht != 0.0 and math.isfinite(ht) else math.nan
        out.append(row)

    # nearest to the boundary (smallest theory rate) first
    def nearness(r):
        x = fnum(r.get("heat_rate_theory"))
        return abs(x if math.isfinite(x) else fnum(r.get("heat_mode_rate_own_state")))
    out.sort(key=lambda r: (not math.isfinite(nearness(r)), nearness(r)))
    return out


# The k1 modes along y of a 2-D run whose power the mode trend follows.
TREND_FIELDS_2D = ("n", "T", "ux", "uy")
TREND_BLOCKS = 10
TREND_COLUMNS = ["id", "N", "density", "alpha", "box_length", "verdict", "trend", "T_mean",
                 "window_time", "mode_power_rate", "mode_power_rate_error", "theory_rate",
                 "deviation_in_errors", "theory_growth_factor", "measured_growth_factor",
                 "power_first_block", "power_last_block"]


def mode_trend(run_dir: Path, theory_rate_T1: float) -> dict:
    """The growth of the k1 = 2 pi / L modes along y of a 2-D run over its whole production: the
    total normalised power P = sum_f |A_f|^2 / floor_f^2 over n, T, u_x, u_y (each field in units
    of its noise floor, so P ~ 4 for noise), averaged over TREND_BLOCKS contiguous blocks; rate =
    half the least-squares slope of ln <P> against the blocks' mean times, with the slope's
    standard error (residual scatter), so that a mode growing as exp(rate t) gives rate. Against
    the theory's growth rate at k1, taken at the run's mean temperature (rates scale as sqrt(T)):
    theory_rate = growth_rate_T1 sqrt(T_mean)."""
    with open(run_dir / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {"trend": "no samples"}
    last = max(int(float(r["stage"])) for r in rows)
    rows = [r for r in rows if int(float(r["stage"])) == last]
    if len(rows) < 4 * TREND_BLOCKS:
        return {"trend": f"too few samples ({len(rows)})"}
    t = [float(r["time"]) for r in rows]
    P = []
    for r in rows:
        x = 0.0
        for fld in TREND_FIELDS_2D:
            fl = float(r[f"mode_{fld}_floor"])
            x += (float(r[f"mode_{fld}_amp"]) / fl) ** 2 if fl > 0 else 0.0
        P.append(x)
    T = [float(r["T"]) for r in rows]
    n = len(rows)
    edges = [round(i * n / TREND_BLOCKS) for i in range(TREND_BLOCKS + 1)]
    bt = [statistics.fmean(t[a:b]) for a, b in zip(edges, edges[1:])]
    by = [math.log(statistics.fmean(P[a:b])) for a, b in zip(edges, edges[1:])]
    mt, my = statistics.fmean(bt), statistics.fmean(by)
    sxx = sum((x - mt) ** 2 for x in bt)
    slope = sum((x - mt) * (y - my) for x, y in zip(bt, by)) / sxx
    res = [y - my - slope * (x - mt) for x, y in zip(bt, by)]
    err = math.sqrt(sum(e * e for e in res) / (len(bt) - 2) / sxx)
    Tm = statistics.fmean(T)
    rate, rate_err = slope / 2, err / 2
    theory = theory_rate_T1 * math.sqrt(Tm) if math.isfinite(theory_rate_T1) else math.nan
    window = t[-1] - t[0]
    return {"trend": "ok", "T_mean": Tm, "window_time": window, "mode_power_rate": rate,
            "mode_power_rate_error": rate_err, "theory_rate": theory,
            "deviation_in_errors": (rate - theory) / rate_err if rate_err > 0 else math.nan,
            "theory_growth_factor": math.exp(min(700.0, theory * window)),
            "measured_growth_factor": math.exp(min(700.0, rate * window)),
            "power_first_block": math.exp(by[0]), "power_last_block": math.exp(by[-1])}


def trend_rows(data: dict, runs: list[dict], sweep_dir: Path) -> list[dict]:
    """mode_trend of every analysed run of a 2-D sweep (size_scan_growth.csv)."""
    theory = {r["id"]: fnum((r.get("theory") or {}).get("growth_rate_T1")) for r in data["runs"]}
    out = []
    for r in runs:
        if not r["analysed"]:
            continue
        run_dir = Path(r.get("dir") or "")
        if not run_dir.is_absolute():
            run_dir = sweep_dir / run_dir
        row = {k: r.get(k) for k in ("id", "N", "density", "alpha", "verdict")}
        row["box_length"] = math.sqrt(fnum(r["N"]) / fnum(r["density"]))
        try:
            row.update(mode_trend(run_dir, theory.get(r["id"], math.nan)))
        except (OSError, ValueError, KeyError, ZeroDivisionError) as e:
            row["trend"] = f"not fitted: {e}"
        out.append(row)
    return out


def make_theory_nc(data: dict):
    """N_c(density, alpha) from the per-run theory values (exact at the sweep's points)."""
    table = {}
    for r in data["runs"]:
        th = r.get("theory") or {}
        table[(fnum(r["density"]), fnum(r["alpha"]))] = fnum(th.get("N_c"))

    def nc(density, alpha):
        v = table.get((density, alpha), math.nan)
        return v if math.isfinite(v) else math.inf
    return nc


# ------------------------------------------------------------------------------------------------
# Plots


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _verdict_marker(frac: float):
    if frac == 0:
        return dict(marker="o", mfc="white", mec="tab:blue")
    if frac == 1:
        return dict(marker="s", mfc="tab:red", mec="tab:red")
    return dict(marker="D", mfc="tab:orange", mec="tab:orange")


def stability_map_png(ensemble, boundary, curves, out: Path, geo: Geometry | None = None) -> None:
    geo = geo or Geometry()
    plt = _plt()
    densities = sorted({e["density"] for e in ensemble})
    # the map's densities: those with more than one alpha
    densities = [d for d in densities if len({e["alpha"] for e in ensemble if e["density"] == d})
                 > 1] or densities
    fig, axes = plt.subplots(1, len(densities), figsize=(6.4 * len(densities), 4.8),
                             squeeze=False)
    for ax, d in zip(axes[0], densities):
        cv = sorted((c for c in curves if c["density"] == d and c["N_c"] is not None),
                    key=lambda c: c["alpha"])
        if cv:
            ax.plot([c["alpha"] for c in cv], [c["N_c"] for c in cv], "k-", lw=1.5,
                    label=r"theory $N_c(\alpha)$"
                    + (" (d = 2, k along y)" if geo.dimension == 2 else ""))
        for e in ensemble:
            if e["density"] != d or e["analysed"] == 0:
                continue
            f = e["unstable_fraction"]
            ax.plot(e["alpha"], e["N"], ls="none", ms=7, **_verdict_marker(f))
            if 0 < f < 1 or e["analysed"] > 1:
                ax.annotate(f"{e['unstable']}/{e['analysed']}", (e["alpha"], e["N"]),
                            textcoords="offset points", xytext=(5, 3), fontsize=6)
        Ns = [e["N"] for e in ensemble if e["density"] == d]
        ylo, yhi = min(Ns) / 1.6, max(Ns) * 2.5
        for b in boundary:
            if b["density"] != d:
                continue
            lo = b["lower"] if math.isfinite(b["lower"]) else None
            hi = b["upper"] if math.isfinite(b["upper"]) else None
            if lo is None and hi is None:
                continue
            # an open side (all stable / all unstable) is drawn to the plot's edge, arrowed
            y0 = lo if lo is not None else ylo
            y1 = hi if hi is not None else yhi
            x = b["alpha"] + 0.008
            ax.plot([x, x], [y0, y1], color="tab:green", lw=3, alpha=0.6)
            if hi is None:
                ax.plot(x, y1, marker="^", color="tab:green", ms=6)
            if lo is None:
                ax.plot(x, y0, marker="v", color="tab:green", ms=6)
            if math.isfinite(b["estimate"]):
                ax.plot(x, b["estimate"], marker="_", color="darkgreen", ms=12, mew=2)
        ax.set_yscale("log")
        ax.set_ylim(ylo, yhi)
        ax.set_xlabel(r"$\alpha$")
        ax.set_ylabel("N")
        ax.set_title(geo.density_text(d))
        ax.plot([], [], ls="none", **_verdict_marker(0), label="stable (all seeds)")
        ax.plot([], [], ls="none", **_verdict_marker(1), label="unstable (all seeds)")
        ax.plot([], [], ls="none", **_verdict_marker(0.5), label="mixed (k/n unstable)")
        ax.plot([], [], color="tab:green", lw=3, alpha=0.6, label="measured bracket")
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def density_line_png(ensemble, boundary, lines, out: Path, geo: Geometry | None = None) -> None:
    geo = geo or Geometry()
    plt = _plt()
    alphas = sorted({e["alpha"] for e in ensemble
                     if len({x["density"] for x in ensemble if x["alpha"] == e["alpha"]}) > 1})
    if not alphas:
        alphas = sorted({e["alpha"] for e in ensemble})[:1]
    fig, axes = plt.subplots(1, len(alphas), figsize=(6.4 * len(alphas), 4.8), squeeze=False)
    for ax, a in zip(axes[0], alphas):
        th = sorted((t for t in lines if t["alpha"] == a), key=lambda t: t["density"])
        xs = [t["density"] for t in th if t["N_c"] is not None and t["N_c"] < 1e12]
        ys = [t["N_c"] for t in th if t["N_c"] is not None and t["N_c"] < 1e12]
        if xs:
            ax.plot(xs, ys, "k-", lw=1.5, label=r"theory $N_c(n)$")
        none = [t["density"] for t in th if t["N_c"] is None or t["N_c"] >= 1e12]
        if none:
            ax.axvspan(min(none), max(none), color="0.9",
                       label=f"theory: no instability along {geo.direction}")
        for e in ensemble:
            if e["alpha"] != a or e["analysed"] == 0:
                continue
            ax.plot(e["density"], e["N"], ls="none", ms=7,
                    **_verdict_marker(e["unstable_fraction"]))
            ax.annotate(f"{e['unstable']}/{e['analysed']}", (e["density"], e["N"]),
                        textcoords="offset points", xytext=(5, 3), fontsize=6)
        for b in boundary:
            if b["alpha"] != a:
                continue
            if math.isfinite(b["lower"]) and math.isfinite(b["upper"]):
                ax.plot([b["density"] + 0.006] * 2, [b["lower"], b["upper"]], color="tab:green",
                        lw=3, alpha=0.6)
        Ns = [e["N"] for e in ensemble if e["alpha"] == a]
        ax.set_yscale("log")
        ax.set_ylim(min(Ns) / 1.6, max(Ns) * 2.5)
        dens = [e["density"] for e in ensemble if e["alpha"] == a]
        ax.set_xlim(max(0.0, min(dens) - 0.05), max(dens) + 0.05)
        ax.set_xlabel(geo.density_tex)
        ax.set_ylabel("N" + (" (disks, square box)" if geo.dimension == 2 else ""))
        ax.set_title(f"alpha = {a:g}")
        ax.plot([], [], ls="none", **_verdict_marker(0), label="stable (all seeds)")
        ax.plot([], [], ls="none", **_verdict_marker(1), label="unstable (all seeds)")
        ax.plot([], [], ls="none", **_verdict_marker(0.5), label="mixed")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------
# The report


def g(x, fmt=".3g") -> str:
    x = fnum(x) if not isinstance(x, str) else x
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "-"
    return format(x, fmt)


def machine() -> str:
    model = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.node()}: {model or platform.processor()}, {os.cpu_count()} cores, " \
           f"{platform.system()} {platform.release()}"


def growth_section(growth: list[dict], geo: Geometry | None = None) -> list[str]:
    """The report's growth-rate section: the heat-mode projection fit of every unstable run
    against the theory at the run's own state, and the first departing mode for reference."""
    geo = geo or Geometry()
    if geo.dimension == 2:
        return growth_section_2d(growth)
    L = ["## Growth rates of unstable runs against the theory\n"]
    L.append("Measured: the growth rate of the heat-mode branch, the projection p = l . (A_n, "
             "A_T, A_uz) of the k = 2 pi / L modes on the theory's left eigenvector, fitted to "
             "ln |p|^2 over the first growth episode with a block-jackknife error "
             "(granshear/heat_mode_growth.py, docs/sweeps.md). Theory: the heat-mode "
             "eigenvalue of the longitudinal (n, T, u_z) block at the run's own state (mean "
             "measured T over the fit window, the imposed shear rate). 'max |p| / floor' says "
             "whether the mode left its noise (a rate fitted to a mode within 3 floors measures "
             "noise); 'theory factor' is exp(theory rate x window), the growth of |p| the theory "
             "predicts over the window. The last column is the first mode to leave its noise "
             "floor in the run analysis and its fitted rate (a u_x is the shear's lift-up, not "
             "an eigenvalue; not compared).\n")
    if not growth:
        L.append("No unstable run.")
        L.append("")
        return L
    L.append("| run | heat-mode rate | theory (own state) | ratio | (measured - theory) / error "
             "| T in window | window | max \\|p\\| / floor | theory factor | first departing "
             "mode: rate |")
    L.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in growth:
        first = (f"{r.get('growing_mode') or '-'}: {g(r.get('measured_growth_rate'), '.3g')} "
                 f"+- {g(r.get('measured_growth_rate_error'), '.2g')}")
        if r.get("heat_fit") != "ok":
            L.append(f"| {r['id']} | {r.get('heat_fit')} | | | | | | | | {first} |")
            continue
        L.append(f"| {r['id']} | {g(r['heat_rate'], '.3g')} +- {g(r['heat_rate_error'], '.2g')} "
                 f"| {g(r['heat_rate_theory'], '.3g')} | {g(r['heat_ratio'], '.3g')} | "
                 f"{g(r['heat_deviation_in_errors'], '.3g')} | {g(r['heat_T_window'])} | "
                 f"{g(r['heat_window_time'], '.4g')} | {g(r['heat_max_over_floor'])} | "
                 f"{g(r['heat_theory_growth_factor'], '.3g')} | {first} |")
    L.append("")
    ok = [r for r in growth if r.get("heat_fit") == "ok"]
    grow = [r for r in ok if fnum(r["heat_rate_theory"]) > 0]
    if grow:
        agree = [r for r in grow if abs(fnum(r["heat_deviation_in_errors"])) <= 3]
        slower = [r for r in grow if fnum(r["heat_deviation_in_errors"]) < -3]
        L.append(f"**Against the theory:** of {len(grow)} unstable runs whose heat mode the theory "
                 f"predicts to grow at the run's own state, {len(agree)} agree within 3 errors "
                 f"and {len(slower)} grow more slowly than predicted by more than 3 errors "
                 f"(median measured / predicted rate "
                 f"{g(statistics.median(fnum(r['heat_ratio']) for r in grow), '.2g')}).")
    decay = [r for r in ok if fnum(r["heat_rate_theory"]) <= 0]
    if decay:
        L.append(f"In {len(decay)} unstable runs the theory's heat mode decays at the run's own "
                 f"state ({', '.join(r['id'] for r in decay)}): their instability is not the "
                 f"heat mode along z.")
    L.append("")
    return L


def growth_section_2d(growth: list[dict]) -> list[str]:
    """The growth-rate section of a sweep of hard disks: the first mode to leave its noise floor
    and its fitted rate, against the largest real part of the d = 2 spectrum for k along y at the
    run's own state (n, T, u_x and u_y are one coupled block there; no projection fit)."""
    L = ["## Growth rates of unstable runs against the theory\n"]
    L.append("Measured: the growth rate of the first k = 2 pi / L mode (along y) to leave its "
             "noise floor, fitted by the run analysis (docs/reproduction.md). Theory: the largest "
             "real part of the d = 2 spectrum for k along y (n, T, u_x, u_y coupled by the "
             "shear) at the run's own state: the mean measured T over the fit window and the "
             "imposed shear rate.\n")
    if not growth:
        L.append("No unstable run.")
        L.append("")
        return L
    L.append("| run | first departing mode | measured rate | theory (own state) | ratio | "
             "(measured - theory) / error | T in window |")
    L.append("| --- | --- | --- | --- | --- | --- | --- |")
    for r in growth:
        L.append(f"| {r['id']} | {r.get('growing_mode') or '-'} | "
                 f"{g(r.get('measured_growth_rate'), '.3g')} +- "
                 f"{g(r.get('measured_growth_rate_error'), '.2g')} | "
                 f"{g(r.get('heat_mode_rate_own_state'), '.3g')} | {g(r.get('ratio'), '.3g')} | "
                 f"{g(r.get('deviation_in_errors'), '.3g')} | {g(r.get('T_growth_window'))} |")
    L.append("")
    return L


def report_md(data, runs, ensemble, boundary, growth, cost, geo: Geometry | None = None,
              report_name: str = "stability") -> str:
    geo = geo or Geometry()
    plan = data.get("plan") or {}
    L = []
    L.append("# Measured stability map of uniform shear" +
             (" of hard disks (d = 2)" if geo.dimension == 2 else "") + "\n")
    L.append("Written by `granshear sweep --aggregate` (python/granshear/sweep_aggregate.py) from "
             "the sweep directory's analysis.json; the rules are in docs/sweeps.md.\n")
    L.append("## Command and cost\n")
    sweep_file = plan.get("sweep_file", "?")
    rel = ("examples/" + Path(sweep_file).name if "/examples/" in sweep_file
           else sweep_file)
    L.append(f"- sweep file: `{rel}`")
    L.append(f"- command: `nice -n 19 granshear sweep {rel} --cores 1 --out DIR`, then "
             f"`granshear sweep --aggregate DIR --report docs/{report_name}`")
    L.append(f"- granshear: {data.get('version', '?')}")
    L.append(f"- runs: {data['finished']} of {data['runs_total']} finished; "
             f"melts: {cost['melts_finished']} of {cost['melts']}")
    L.append(f"- CPU seconds (user + system, summed over runs and melts): "
             f"**{cost['cpu_seconds']:.0f}** ({cost['cpu_seconds'] / 3600:.2f} core-hours; "
             f"melts {cost['melt_cpu_seconds']:.0f}, productions {cost['run_cpu_seconds']:.0f}); "
             f"{cost['collisions']:.3g} collisions" +
             (f", {cost['collisions'] / cost['cpu_seconds']:.3g} collisions per CPU second"
              if cost['cpu_seconds'] > 0 else ""))
    L.append(f"- machine: {machine()}")
    if data.get("unfinished"):
        L.append(f"- not finished (left out): {', '.join(data['unfinished'])}")
    prod = plan.get("production")
    if prod:
        L.append(f"- production lengths ([production]): {json.dumps(prod)}; melt reuse: "
                 f"{plan.get('melt_reuse', False)}")
    L.append("")
    L.append("## The verdict rule\n")
    L.append(data.get("verdict_rule", "") + "\n")
    L.append("## Boundary per line (measured bracket against the theory)\n")
    if geo.dimension == 2:
        L.append("Hard disks (d = 2) in a square box of side L = sqrt(N / n); the theory's "
                 f"{geo.nc_formula} for k along y (the gradient direction), the only direction "
                 "uniform shear leaves stationary in 2-D.\n")
    L.append(f"| {geo.density} | alpha | points | largest stable N | smallest unstable N | bracket "
             "| geometric mean | monotone | theory N_c | theory against bracket |")
    L.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for b in boundary:
        br = f"[{g(b['lower'], '.5g')}, {g(b['upper'], '.5g')}]"
        L.append(f"| {g(b['density'])} | {g(b['alpha'])} | {b['points']} | "
                 f"{g(b['N_stable'], '.5g')} | {g(b['N_unstable'], '.5g')} | {br} | "
                 f"{g(b['estimate'], '.4g')} | {'yes' if b['monotone'] else '**no**'} | "
                 f"{g(b['theory_N_c'], '.4g')} | {b['comparison_text']} |")
    disagree = [b for b in boundary if b["comparison"] in ("theory-below", "theory-above")]
    L.append("")
    if disagree:
        L.append("**Where the measured and predicted boundaries differ beyond the bracket:** " +
                 "; ".join(f"n = {g(b['density'])}, alpha = {g(b['alpha'])}: "
                           f"{b['comparison_text']}" for b in disagree) + ".\n")
    else:
        L.append("No line's theory N_c lies outside its measured bracket (an open bracket, "
                 "all stable or all unstable, only bounds the boundary).\n")
    # The density line(s): alphas with more than one density.
    by_alpha = defaultdict(set)
    for e in ensemble:
        by_alpha[e["alpha"]].add(e["density"])
    for a in sorted(x for x, ds in by_alpha.items() if len(ds) > 1):
        L.append(f"## Density line at alpha = {g(a)}\n")
        L.append(f"| {geo.density} | theory N_c(n) | measured: N (unstable / analysed) | bracket | "
                 "theory against bracket |")
        L.append("| --- | --- | --- | --- | --- |")
        for b in (b for b in boundary if b["alpha"] == a):
            pts = [e for e in ensemble if e["alpha"] == a and e["density"] == b["density"]]
            meas = ", ".join(f"{g(e['N'], '.6g')} ({e['unstable']}/{e['analysed']})"
                             for e in sorted(pts, key=lambda e: e["N"]))
            nc = b["theory_N_c"]
            nc_text = (g(nc, ".4g") if math.isfinite(nc)
                       else f"none (k_c = 0: no instability along {geo.direction})")
            L.append(f"| {g(b['density'])} | {nc_text} | {meas} | "
                     f"[{g(b['lower'], '.5g')}, {g(b['upper'], '.5g')}] | {b['comparison_text']} |")
        L.append("")
    L.append("## Points (seeds unstable)\n")
    L.append(f"| {geo.density} | N | alpha | unstable / analysed | verdict | T/a^2 "
             "| max u_x / sqrt(T) | theory N_c | CPU s |")
    L.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for e in ensemble:
        L.append(f"| {g(e['density'])} | {g(e['N'], '.6g')} | {g(e['alpha'])} | "
                 f"{e['unstable']} / {e['analysed']} | {e['verdict'] or 'not analysed'} | "
                 f"{g(e['T_over_a2_mean'])} | {g(e['max_ux_thermal_mean'])} | "
                 f"{g(e['theory_N_c'], '.4g')} | {g(e['cpu_seconds'], '.0f')} |")
    L.append("")
    L.extend(growth_section(growth, geo))
    L.append("## Runs (verdict and evidence)\n")
    L.append("| run | verdict | T rel. std (bound) | max u_x / sqrt(T) (thr.) | n-mode max / thr. "
             "| T-mode max / thr. | max u_z / sqrt(T) | production time | CPU s | reason |")
    L.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in runs:
        if not r["analysed"]:
            L.append(f"| {r['id']} | {r['state']} | | | | | | | | |")
            continue
        L.append(f"| {r['id']} | {r['verdict']} | {g(r['T_relative_std'])} "
                 f"({g(r['T_relative_std_bound'])}) | {g(r['max_ux_thermal'])} "
                 f"({g(r['ux_threshold'])}) | {g(r['density_max'])} / "
                 f"{g(r['density_threshold'])} | {g(r['temperature_max'])} / "
                 f"{g(r['temperature_threshold'])} | {g(r['max_uz_thermal'])} | "
                 f"{g(r['production_time'], '.4g')} | {g(r['cpu_seconds'], '.0f')} | "
                 f"{(r.get('verdict_detail') or '').replace('|', '/')} |")
    L.append("")
    L.append("## Files\n")
    L.append(("size_scan.png, " if geo.dimension == 2 else "") +
             "stability_map.png, density_line.png, sweep.csv (every run), ensemble.csv (every "
             "point), boundary.csv (brackets), growth_rates.csv, theory_curves.csv, "
             "stability.json (all of it).\n")
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------------------------------------


def aggregate(d: Path, report_dir: Path | None = None) -> int:
    data = json.loads((d / "analysis.json").read_text())
    geo = geometry_of(data)
    runs = sweep_rows(data)
    ensemble = ensemble_rows(runs)
    boundary = boundary_rows(ensemble, make_theory_nc(data), geo)
    growth = growth_rows(runs, d, geo)
    curves = data.get("theory_curves", [])
    lines = data.get("theory_density_lines", [])

    write_csv(d / "sweep.csv", SWEEP_COLUMNS, runs)
    write_csv(d / "ensemble.csv", ensemble_columns(), ensemble)
    write_csv(d / "theory_curves.csv",
              ["density", "alpha", "k_c", "N_c", "T_over_a2", "eta_star", "a_star"], curves)
    write_csv(d / "boundary.csv", BOUNDARY_COLUMNS, boundary)
    write_csv(d / "growth_rates.csv", GROWTH_COLUMNS, growth)

    def total(items, key):
        return sum(fnum(x.get(key)) for x in items if math.isfinite(fnum(x.get(key))))
    melts = data.get("melts", [])
    cost = {"run_cpu_seconds": total(data["runs"], "cpu_seconds"),
            "melt_cpu_seconds": total(melts, "cpu_seconds"),
            "collisions": total(data["runs"], "collisions") + total(melts, "collisions"),
            "melts": len(melts),
            "melts_finished": sum(1 for m in melts if m.get("state") == "finished")}
    cost["cpu_seconds"] = cost["run_cpu_seconds"] + cost["melt_cpu_seconds"]

    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x
    stab = {"version": data.get("version"), "dimension": geo.dimension,
            "plan": data.get("plan"), "cost": cost,
            "machine": machine(), "verdict_rule": data.get("verdict_rule"),
            "boundary": boundary, "points": ensemble, "growth_rates": growth,
            "runs": [{k: v for k, v in r.items()} for r in runs]}
    write_text(d / "stability.json", json.dumps(clean(stab), indent=1) + "\n")
    write_text(d / "report.md", report_md(data, runs, ensemble, boundary, growth, cost, geo,
                                          report_dir.name if report_dir else "stability"))
    stability_map_png(ensemble, boundary, curves, d / "stability_map.png", geo)
    density_line_png(ensemble, boundary, lines, d / "density_line.png", geo)
    files = ["report.md", "stability_map.png", "density_line.png", "sweep.csv", "ensemble.csv",
             "boundary.csv", "growth_rates.csv", "theory_curves.csv", "stability.json"]
    if geo.dimension == 2:
        from granshear import sweep_plots
        trends = trend_rows(data, runs, d)
        write_csv(d / "size_scan_growth.csv", TREND_COLUMNS, trends)
        sweep_plots.size_scan(runs, ensemble, boundary, data.get("theory_size_lines", []),
                              d / "size_scan.png", trends)
        write_csv(d / "size_scan_theory.csv",
                  ["density", "alpha", "N", "box_length", "growth_rate_T1", "N_c"],
                  data.get("theory_size_lines", []))
        files += ["size_scan.png", "size_scan_theory.csv", "size_scan_growth.csv"]

    from granshear import sweep_plots
    rc = sweep_plots.main(["sweep_plots", str(d)])
    if report_dir is not None:
        report_dir.mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copyfile(d / f, report_dir / f)
    print(f"[aggregate] {d}: sweep.csv ({len(runs)} runs), ensemble.csv ({len(ensemble)} points), "
          f"boundary.csv ({len(boundary)} lines), report.md, stability_map.png, "
          f"density_line.png" + (f"; copied to {report_dir}" if report_dir else ""),
          file=sys.stderr)
    return rc


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="granshear.sweep_aggregate")
    ap.add_argument("dir")
    ap.add_argument("--report", default=None)
    a = ap.parse_args(argv)
    return aggregate(Path(a.dir), Path(a.report) if a.report else None)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
