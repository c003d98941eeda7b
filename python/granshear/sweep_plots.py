#!/usr/bin/python3
"""Plots of a granshear sweep (`granshear sweep --aggregate DIR` runs this as
`python3 -m granshear.sweep_plots DIR`).

Reads, in DIR,
  sweep.csv          one row per run (parameters, state, T/a^2, a*, eta*, N1, N2, mode maxima,
                     growth rate, verdict)
  ensemble.csv       per (N, density, alpha): means and standard errors over the seeds, verdict
                     counts, the theory's values
  theory_curves.csv  per density: alpha, k_c, N_c(alpha), and the Navier-Stokes
                     T/a^2 = 1 / a(T=1)^2, eta* and a* of the energy-balance state
and writes
  stability_diagram.png  the (alpha, N) plane, one panel per density: the theory's N_c(alpha)
                         (cells with N > N_c are linearly unstable: shaded) over the measured
                         points (stable, unstable, or mixed over the seeds; "k/n" = unstable seeds)
  rheology.png           T/a^2, eta* and the normal stress differences N1, N2 versus alpha (every
                         run, and the mean with its standard error over seeds per N), with the
                         theory's Navier-Stokes curves (N1 = N2 = 0 for a Newtonian fluid)

Usage: /usr/bin/python3 -m granshear.sweep_plots DIR
"""
from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

VERDICT_STYLE = {
    "stable": dict(marker="o", mfc="white", mec="tab:blue", label="stable (all seeds)"),
    "unstable": dict(marker="s", mfc="tab:red", mec="tab:red", label="unstable (all seeds)"),
    "mixed": dict(marker="D", mfc="tab:orange", mec="tab:orange",
                  label="mixed verdicts over seeds"),
}


def read_table(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file as dicts of strings (empty list if the file has no rows)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(row: dict[str, str], key: str) -> float:
    v = row.get(key, "")
    try:
        return float(v) if v not in ("", None) else math.nan
    except ValueError:
        return math.nan


def densities_of(*tables) -> list[float]:
    ds = set()
    for t in tables:
        for r in t:
            d = num(r, "density")
            if math.isfinite(d):
                ds.add(d)
    return sorted(ds)


def curve(theory, density, key):
    rows = [r for r in theory if num(r, "density") == density]
    a = np.array([num(r, "alpha") for r in rows])
    y = np.array([num(r, key) for r in rows])
    return a, y


def stability_diagram(runs, ensemble, theory, out: Path):
    densities = densities_of(ensemble, theory) or [math.nan]
    fig, axes = plt.subplots(1, len(densities), figsize=(8.6 * len(densities), 5.0), squeeze=False)
    for ax, density in zip(axes[0], densities):
        a, nc = curve(theory, density, "N_c")
        points = [r for r in ensemble if num(r, "density") == density]
        ns = [num(r, "N") for r in points if math.isfinite(num(r, "N"))]
        alphas = [num(r, "alpha") for r in points if math.isfinite(num(r, "alpha"))]
        a_lo = max(0.0, min(alphas) - 0.05) if alphas else 0.5
        a_hi = min(1.0, max(alphas) + 0.05) if alphas else 1.0
        n_lo = min(ns) / 2 if ns else 100.0
        n_hi = max(ns) * 2 if ns else 1e5
        # Show the theory's line where it crosses the measured range, even if it lies above it.
        in_view = nc[(a >= a_lo) & (a <= a_hi) & np.isfinite(nc) & (nc > 0)] if a.size else nc
        if in_view.size:
            n_hi = min(max(n_hi, 2 * float(in_view.min())), 1e3 * n_hi)
        if a.size:
            ok = np.isfinite(nc) & (nc > 0)
            ax.plot(a[ok], nc[ok], "k-", lw=2,
                    label=r"theory $N_c(\alpha)$ (Enskog, Navier-Stokes)")
            top = np.full_like(nc, n_hi * 10)
            shade = np.where(ok, np.minimum(nc, n_hi * 10), n_hi * 10)
            ax.fill_between(a, shade, top, color="tab:red", alpha=0.08, lw=0,
                            label=r"$N > N_c$: linearly unstable")
        used = set()
        for r in points:
            verdict = r.get("verdict", "")
            if verdict not in VERDICT_STYLE:
                continue
            st = dict(VERDICT_STYLE[verdict])
            label = st.pop("label")
            ax.plot(num(r, "alpha"), num(r, "N"), ls="none", ms=9, mew=1.8,
                    label=label if verdict not in used else None, **st)
            used.add(verdict)
            k, n = r.get("unstable", ""), r.get("analysed", "")
            if n and n != "0":
                ax.annotate(f"{k}/{n}", (num(r, "alpha"), num(r, "N")), textcoords="offset points",
                            xytext=(6, 5), fontsize=7, color="0.3")
        pending = [r for r in points if r.get("verdict", "") == ""]
        if pending:
            ax.plot([num(r, "alpha") for r in pending], [num(r, "N") for r in pending], ls="none",
                    marker="x", color="0.5", ms=7, label="not finished")
        ax.set_yscale("log")
        ax.set_ylim(n_lo, n_hi)
        ax.set_xlim(a_lo, a_hi)
        ax.set_xlabel(r"restitution coefficient $\alpha$")
        ax.set_ylabel("particles N (cubic cell)")
        title = f"n$\\sigma^3$ = {density:g}" if math.isfinite(density) else "no data"
        ax.set_title(f"Stability of uniform shear, {title}")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    fig.text(0.01, 0.01, "verdict per run: the reproduction's rule (aggregate.json); "
             "k/n = unstable seeds / analysed seeds", fontsize=7, color="0.4")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(out, dpi=130)
    plt.close(fig)


def rheology(runs, ensemble, theory, out: Path):
    densities = densities_of(ensemble, theory)
    ns = sorted({num(r, "N") for r in ensemble if math.isfinite(num(r, "N"))})
    cmap = plt.get_cmap("viridis")
    colour = {n: cmap(i / max(1, len(ns) - 1) * 0.85) for i, n in enumerate(ns)}
    line_styles = ["-", "--", ":", "-."]
    alphas = [num(r, "alpha") for r in ensemble if math.isfinite(num(r, "alpha"))]
    a_lo = max(0.0, min(alphas) - 0.05) if alphas else 0.5
    a_hi = min(1.0, max(alphas) + 0.05) if alphas else 0.99
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    panels = [("T_over_a2", r"$T / (m a^2 \sigma^2)$", "T_over_a2"),
              ("eta_star", r"$\eta^* = -P_{xy} / (\eta_0 a)$", "eta_star")]
    for ax, (key, label, theory_key) in zip(axes[:2], panels):
        for i, density in enumerate(densities):
            a, y = curve(theory, density, theory_key)
            ok = np.isfinite(y) & (a >= a_lo) & (a <= a_hi)
            if ok.any():
                ax.plot(a[ok], y[ok], "k", ls=line_styles[i % 4], lw=1.5,
                        label=f"Navier-Stokes (Enskog), n = {density:g}")
        for n in ns:
            for density in densities:
                pts = [r for r in ensemble if num(r, "N") == n and num(r, "density") == density]
                x = np.array([num(r, "alpha") for r in pts])
                y = np.array([num(r, key + "_mean") for r in pts])
                e = np.array([num(r, key + "_sem") for r in pts])
                ok = np.isfinite(y)
                if ok.any():
                    lab = (f"N = {n:g}" + (f", n = {density:g}" if len(densities) > 1 else "")
                           + " (mean, s.e.)")
                    ax.errorbar(x[ok], y[ok], yerr=np.where(np.isfinite(e[ok]), e[ok], 0), fmt="o",
                                color=colour[n], ms=6, capsize=3, label=lab)
            single = [r for r in runs if num(r, "N") == n and r.get("state") == "finished"]
            ax.plot([num(r, "alpha") for r in single], [num(r, key) for r in single], ".",
                    color=colour[n], alpha=0.4, ms=4,
                    label=f"N = {n:g}: single runs" if single else None)
        ax.set_xlim(a_lo, a_hi)
        ax.set_xlabel(r"$\alpha$")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.25)
        # below the panel: the legend hides no point
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2,
                  frameon=False)
    axes[0].set_yscale("log")
    axes[0].set_title(r"Steady temperature in units of $a^2$ (theory: $1/a(T{=}1)^2$)", fontsize=10)
    axes[1].set_title(r"Shear viscosity (theory: $\eta/\eta_0$ of Garzo-Dufty)", fontsize=10)
    ax = axes[2]
    ax.axhline(0.0, color="k", lw=1.2, label="Navier-Stokes: 0")
    for n in ns:
        for key, marker in (("N1", "o"), ("N2", "^")):
            pts = [r for r in ensemble if num(r, "N") == n]
            x = np.array([num(r, "alpha") for r in pts])
            y = np.array([num(r, key + "_mean") for r in pts])
            e = np.array([num(r, key + "_sem") for r in pts])
            ok = np.isfinite(y)
            if ok.any():
                ax.errorbar(x[ok], y[ok], yerr=np.where(np.isfinite(e[ok]), e[ok], 0), fmt=marker,
                            color=colour[n], ms=6, capsize=3, mfc="white" if key == "N2" else None,
                            label=f"{key}, N = {n:g}")
    ax.set_xlim(a_lo, a_hi)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$(P_{xx}-P_{yy})/nT$,  $(P_{yy}-P_{zz})/nT$")
    ax.set_title("Normal stress differences (o: N1, open triangles: N2)", fontsize=10)
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    if not any(r.get("state") == "finished" for r in runs):
        for a in axes:
            a.text(0.5, 0.5, "no finished runs yet", transform=a.transAxes, ha="center",
                   color="0.5")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    d = Path(argv[1])
    try:
        runs = read_table(d / "sweep.csv")
        ensemble = read_table(d / "ensemble.csv")
        theory = read_table(d / "theory_curves.csv")
    except OSError as e:
        print(f"sweep_plots: {e}", file=sys.stderr)
        return 2
    stability_diagram(runs, ensemble, theory, d / "stability_diagram.png")
    rheology(runs, ensemble, theory, d / "rheology.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
