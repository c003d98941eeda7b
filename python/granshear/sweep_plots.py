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


def _f(x) -> float:
    try:
        return float(x) if x not in (None, "") else math.nan
    except (TypeError, ValueError):
        return math.nan


def size_scan(runs, ensemble, boundary, theory_lines, out: Path, trends=None):
    """The size scan of hard disks (d = 2): one row per (density, alpha) line, against the box
    side L = sqrt(N / n). Left: the fraction of seeds judged unstable per size, the measured
    bracket and the theory's L_c for k along y, with the theory's growth rate at k1 = 2 pi / L (at
    T = 1) on the right axis. Middle: each run's evidence for the verdict, the fractions of samples
    with |u_x(k1)| > 0.5 sqrt(T), the density mode above 10 floors and the temperature mode above
    10 floors (the rule needs 10 % of the flow one and of one of the others, or an unsteady T).
    Third: each run's max |u_x(k1)| / sqrt(T) and T's relative std over its bound. Right (with
    `trends`, granshear.sweep_aggregate.trend_rows): each run's measured growth rate of the k1
    modes' power against the theory's growth rate at its mean temperature.
    `runs`, `ensemble`, `boundary` are the aggregate's rows (dicts), `theory_lines` its
    theory_size_lines."""
    lines = sorted({(_f(e["density"]), _f(e["alpha"])) for e in ensemble})
    if not lines:
        lines = [(math.nan, math.nan)]
    ncol = 4 if trends is not None else 3
    fig, axes = plt.subplots(len(lines), ncol, figsize=(5.8 * ncol, 4.6 * len(lines)),
                             squeeze=False)
    for row, (density, alpha) in zip(axes, lines):
        def box(N):
            return math.sqrt(N / density)
        pts = sorted((e for e in ensemble if _f(e["density"]) == density
                      and _f(e["alpha"]) == alpha), key=lambda e: _f(e["N"]))
        rs = [r for r in runs if _f(r["density"]) == density and _f(r["alpha"]) == alpha
              and r.get("analysed")]
        b = next((b for b in boundary if _f(b["density"]) == density
                  and _f(b["alpha"]) == alpha), None)
        th = sorted((t for t in theory_lines if _f(t["density"]) == density
                     and _f(t["alpha"]) == alpha), key=lambda t: _f(t["N"]))
        nc = _f(b["theory_N_c"]) if b else math.nan
        planned = [box(_f(e["N"])) for e in pts]
        if math.isfinite(nc) and nc > 0:
            planned.append(box(nc))
        xlim = (min(planned) * 0.92, max(planned) * 1.05) if planned else None
        # Left: unstable fraction, bracket, theory.
        ax = row[0]
        xs = [box(_f(e["N"])) for e in pts if e["analysed"]]
        fr = [_f(e["unstable_fraction"]) for e in pts if e["analysed"]]
        ax.plot(xs, fr, "o-", color="tab:red", ms=7,
                label="measured: fraction of seeds unstable")
        for e in pts:
            if e["analysed"]:
                ax.annotate(f"{e['unstable']}/{e['analysed']}", (box(_f(e["N"])),
                            _f(e["unstable_fraction"])), textcoords="offset points",
                            xytext=(4, 6), fontsize=7, color="0.3")
        if b and math.isfinite(_f(b["lower"])) and math.isfinite(_f(b["upper"])):
            ax.axvspan(box(_f(b["lower"])), box(_f(b["upper"])), color="tab:green", alpha=0.15,
                       label=f"measured bracket: L in [{box(_f(b['lower'])):.3g}, "
                             f"{box(_f(b['upper'])):.3g}]")
        elif b and math.isfinite(_f(b["lower"])):
            ax.axvspan(min(xs), box(_f(b["lower"])), color="tab:blue", alpha=0.06,
                       label=f"measured: every seed stable up to L = {box(_f(b['lower'])):.3g}")
        elif b and math.isfinite(_f(b["upper"])):
            ax.axvspan(box(_f(b["upper"])), max(xs), color="tab:red", alpha=0.06,
                       label=f"measured: every seed unstable from L = {box(_f(b['upper'])):.3g}")
        if math.isfinite(nc) and nc > 0:
            ax.axvline(box(nc), color="k", ls="--", lw=1.5,
                       label=f"theory $L_c$ = {box(nc):.3g} ($N_c$ = {nc:.0f}), k along y")
        ax.set_ylim(-0.05, 1.12)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_xlabel(r"box side $L/\sigma$ (square, $L = \sqrt{N/n}$)")
        ax.set_ylabel("fraction of seeds unstable")
        title = (f"n$\\sigma^2$ = {density:g} (area fraction {math.pi * density / 4:.3g}), "
                 f"$\\alpha$ = {alpha:g}")
        ax.set_title(title, fontsize=10)
        if th:
            tw = ax.twinx()
            keep = [t for t in th if xlim is None or xlim[0] <= _f(t["box_length"]) <= xlim[1]]
            tl = [_f(t["box_length"]) for t in keep]
            tg = [_f(t["growth_rate_T1"]) for t in keep]
            tw.plot(tl, tg, color="0.4", lw=1.2,
                    label=r"theory: largest Re $\lambda(k_1)$ at T = 1 (right axis)")
            tw.axhline(0, color="0.6", lw=0.8, ls=":")
            gmax = max((g for g in tg if math.isfinite(g)), default=math.nan)
            if gmax > 0:  # the growing side in view; the fast decay of small boxes clipped
                tw.set_ylim(-1.5 * gmax, 1.5 * gmax)
            tw.set_ylabel(r"theory growth rate at $k_1 = 2\pi/L$  [$(T_0/m)^{1/2}/\sigma$]",
                          fontsize=8)
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = tw.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")
        else:
            ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3, which="both")
        # Middle: the verdict's evidence per run.
        ax = row[1]
        for key, colour, marker, label in (
                ("ux_fraction_above", "tab:purple", "o", r"$|u_x(k_1)| > 0.5\sqrt{T}$ (flow)"),
                ("density_fraction_above", "tab:brown", "s", r"$|n(k_1)|/n$ > 10 floors"),
                ("temperature_fraction_above", "tab:orange", "^",
                 r"$|T(k_1)|/T$ > 10 floors")):
            x = [box(_f(r["N"])) for r in rs]
            y = [_f(r.get(key)) for r in rs]
            ax.plot(x, y, ls="none", marker=marker, color=colour, mfc="none", ms=7, label=label)
        ax.axhline(0.10, color="k", ls=":", lw=1, label="10 % of samples (the rule's threshold)")
        if math.isfinite(nc) and nc > 0:
            ax.axvline(box(nc), color="k", ls="--", lw=1.2)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(r"box side $L/\sigma$")
        ax.set_ylabel("fraction of production samples above the threshold")
        ax.set_title("verdict evidence per run (modes at $k_1 = 2\\pi/L$ along y)", fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3, which="both")
        # Right: amplitudes.
        ax = row[2]
        x = [box(_f(r["N"])) for r in rs]
        ax.plot(x, [_f(r.get("max_ux_thermal")) for r in rs], "o", color="tab:purple", mfc="none",
                ms=7, label=r"max $|u_x(k_1)|/\sqrt{T}$")
        ax.plot(x, [_f(r.get("T_relative_std")) / _f(r.get("T_relative_std_bound")) for r in rs],
                "d", color="tab:olive", mfc="none", ms=7,
                label="T relative std / its bound (> 1: unsteady T)")
        ax.plot(x, [_f(r.get("density_max")) / _f(r.get("density_threshold")) for r in rs], "s",
                color="tab:brown", mfc="none", ms=7,
                label=r"max $|n(k_1)|/n$ / (10 floors)")
        ax.axhline(0.5, color="tab:purple", ls=":", lw=1, label=r"$u_x$ threshold 0.5")
        ax.axhline(1.0, color="k", ls=":", lw=1)
        if math.isfinite(nc) and nc > 0:
            ax.axvline(box(nc), color="k", ls="--", lw=1.2)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_yscale("log")
        ax.set_xlabel(r"box side $L/\sigma$")
        ax.set_ylabel("dimensionless")
        ax.set_title("amplitudes per run (production window)", fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3, which="both")
        if trends is None:
            continue
        # Right: measured growth rate of the k1 modes' power against the theory.
        ax = row[3]
        tr = [t for t in trends if _f(t["density"]) == density and _f(t["alpha"]) == alpha
              and t.get("trend") == "ok"]
        if th and tr:
            Tm = sum(_f(t["T_mean"]) for t in tr) / len(tr)
            keep = [t for t in th if xlim is None or xlim[0] <= _f(t["box_length"]) <= xlim[1]]
            ax.plot([_f(t["box_length"]) for t in keep],
                    [_f(t["growth_rate_T1"]) * math.sqrt(Tm) for t in keep], "k-", lw=1.5,
                    label=f"theory: largest Re $\\lambda(k_1)$ at the runs' mean T = {Tm:.3g}")
        for verdict, colour in (("stable", "tab:blue"), ("unstable", "tab:red")):
            sel = [t for t in tr if t.get("verdict") == verdict]
            if sel:
                ax.errorbar([_f(t["box_length"]) for t in sel],
                            [_f(t["mode_power_rate"]) for t in sel],
                            yerr=[_f(t["mode_power_rate_error"]) for t in sel], fmt="o",
                            color=colour, mfc="none", ms=6, capsize=3,
                            label=f"measured ({verdict} runs): growth rate of the $k_1$ modes' "
                                  "power / 2")
        ax.axhline(0, color="0.6", lw=0.8, ls=":")
        if math.isfinite(nc) and nc > 0:
            ax.axvline(box(nc), color="k", ls="--", lw=1.2)
        gmax = max((_f(t["growth_rate_T1"]) for t in th), default=math.nan)
        if gmax > 0:  # the theory's growing side in view, and every measured point
            lo, hi = -1.5 * gmax, 1.6 * gmax
            for t in tr:
                m, e = _f(t["mode_power_rate"]), _f(t["mode_power_rate_error"])
                if math.isfinite(m):
                    lo, hi = min(lo, m - 1.2 * e), max(hi, m + 1.2 * e)
            ax.set_ylim(lo, hi)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_xlabel(r"box side $L/\sigma$")
        ax.set_ylabel(r"growth rate  [$(T_0/m)^{1/2}/\sigma$]")
        ax.set_title("growth of the modes along y: measured against the theory", fontsize=10)
        ax.legend(fontsize=7, loc="lower right")
        ax.grid(alpha=0.3)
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
