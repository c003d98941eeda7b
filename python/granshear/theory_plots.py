#!/usr/bin/python3
"""Plots for `granshear theory --out DIR`.

Reads the tables the command writes in DIR (dispersion.csv (d = 3 only), kc_vs_alpha.csv,
Nc_vs_alpha.csv, stability_diagram.csv, optional stability_map.csv, directions.csv and
growth_vs_k.csv, theory.json) and writes

  dispersion.png         Re and Im of the five branches vs k, with k_c and 2 pi / L marked (d = 3)
  kc_vs_alpha.png        critical wavevector k_c(alpha), with 2 pi / L of the chosen cell and the
                         range k_c l < 1 (l the Enskog mean free path) where hydrodynamics applies
  Nc_vs_alpha.png        critical size N_c(alpha) (log scale), with the chosen N
  stability_diagram.png  the (density, alpha) plane for the chosen N: alpha_c(density) separates
                         stable (above) from unstable (below)
  directions.png         k_c(theta) for k = k (0, sin theta, cos theta), and the growth rate vs k
                         for several theta (d = 2: k along y only)

Units: lengths in sigma, rates in sqrt(T/m)/sigma at the state's temperature (T = 1 unless
--temperature), the flow x, gradient y, vorticity z.

Usage: /usr/bin/python3 -m granshear.theory_plots DIR [--quiet]   (--quiet: no 'wrote' lines)
"""
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

BRANCHES = ["shear_x", "shear_y", "sound+", "sound-", "heat"]
STYLE = {
    "shear_x": dict(color="tab:blue", ls="-"),
    "shear_y": dict(color="tab:cyan", ls="--"),
    "sound+": dict(color="tab:green", ls="-"),
    "sound-": dict(color="tab:olive", ls="--"),
    "heat": dict(color="tab:red", ls="-", lw=2.0),
}


def read_csv(path):
    """Columns of a CSV with a header line (lines starting with # are comments); empty -> nan."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    cols = {h: [] for h in header}
    for ln in lines[1:]:
        for h, v in zip(header, ln.split(",")):
            cols[h].append(float(v) if v.strip() else math.nan)
    return {h: np.array(v) for h, v in cols.items()}


def dimension(theory):
    return int(theory.get("dimension", 3))


def mean_free_path(theory):
    """Enskog mean free path: 1 / (sqrt(2) pi n chi) (spheres), 1 / (2 sqrt(2) n chi) (disks)."""
    n, chi = theory["density"], theory["coefficients"]["chi"]
    if dimension(theory) == 2:
        return 1.0 / (2.0 * math.sqrt(2.0) * n * chi)
    return 1.0 / (math.sqrt(2.0) * math.pi * n * chi)


def rate_unit(theory):
    return r"$\sqrt{T/m}/\sigma$, T = %g" % theory["temperature"]


def mark_k(ax, theory, legend=True):
    kc, kbox = theory.get("k_c"), theory.get("k_box")
    if kc is not None and 0 < kc < math.inf:
        ax.axvline(kc, color="k", ls=":", lw=1, label=r"$k_c$ = %.4g" % kc if legend else None)
    if kbox is not None:
        ax.axvline(kbox, color="tab:purple", ls="-.", lw=1,
                   label=r"box $2\pi/L$ = %.4g" % kbox if legend else None)


def plot_dispersion(d, theory, out):
    if not (d / "dispersion.csv").exists():
        return False
    t = read_csv(d / "dispersion.csv")
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 7))
    for b in BRANCHES:
        ax1.plot(t["k"], t[b + "_re"], label=b, **STYLE[b])
        ax2.plot(t["k"], t[b + "_im"], label=b, **STYLE[b])
    ax1.axhline(0, color="grey", lw=0.5)
    ax2.axhline(0, color="grey", lw=0.5)
    # Keep the interesting range visible: fast diffusive decay at large k dwarfs the growth.
    re_heat = t["heat_re"]
    lo = min(np.nanmin(re_heat), -3 * max(np.nanmax(re_heat), 0.05))
    ax1.set_ylim(max(lo, np.nanmin([t[b + "_re"] for b in BRANCHES])) * 1.05,
                 max(np.nanmax(re_heat), 0.0) * 1.3 + 0.02)
    mark_k(ax1, theory)
    mark_k(ax2, theory, legend=False)
    ax1.set_ylabel(r"Re $\lambda$, growth rate [%s]" % rate_unit(theory))
    ax2.set_ylabel(r"Im $\lambda$, frequency [$\sqrt{T/m}/\sigma$]")
    ax2.set_xlabel(r"wavevector $k\sigma$ (along the vorticity direction $z$)")
    ax1.legend(loc="lower left", fontsize=8, ncol=2)
    ax1.set_title(r"n$\sigma^3$ = %g, $\alpha$ = %g, T = %g: spectrum of M(k)"
                  % (theory["density"], theory["alpha"], theory["temperature"]))
    fig.tight_layout()
    fig.savefig(out / "dispersion.png", dpi=120)
    plt.close(fig)
    return True


def plot_kc(d, theory, out):
    t = read_csv(d / "kc_vs_alpha.csv")
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    kc = np.where(np.isfinite(t["k_c"]), t["k_c"], np.nan)
    ell = mean_free_path(theory)
    k_hydro = 1.0 / ell  # k l = 1: the wavelength is 2 pi mean free paths
    top = max(1.6 * k_hydro, 1.2 * theory["k_box"])
    every = t["alpha"][np.isinf(t["k_c"])]
    if every.size:
        # p_T mu > p_n kappa: the Navier-Stokes theory makes every wavevector unstable there.
        ax.axvspan(t["alpha"][0], every.max(), color="0.85",
                   label=r"every $k$ unstable ($p_T\mu > p_n\kappa$)")
    ax.axhspan(k_hydro, top, facecolor="none", edgecolor="0.6", hatch="///", lw=0,
               label=r"$k\ell > 1$ (mean free path $\ell$ = %.2g$\sigma$): outside hydrodynamics"
               % ell)
    ax.plot(t["alpha"], np.where(kc <= k_hydro, kc, np.nan), "k-", lw=2,
            label="$k_c$ (closed form), $k_c\\ell \\leq 1$")
    ax.plot(t["alpha"], np.where(kc >= k_hydro, kc, np.nan), "k--", lw=1,
            label=r"$k_c$ beyond the theory's range")
    ax.axhline(theory["k_box"], color="tab:purple", ls="-.",
               label=r"box $2\pi/L$, N = %g" % theory["particles"])
    ax.axvline(theory["alpha"], color="grey", ls=":", lw=1,
               label=r"this state, $\alpha$ = %g" % theory["alpha"])
    ax.set_ylim(0, top)
    ax.set_xlim(t["alpha"][0], 1.0)
    ax.set_xlabel(r"coefficient of restitution $\alpha$")
    ax.set_ylabel(r"critical wavevector $k_c\sigma$")
    unit = r"n$\sigma^2$" if dimension(theory) == 2 else r"n$\sigma^3$"
    along = "y" if dimension(theory) == 2 else "z"
    ax.set_title(r"%s = %g: modes along %s with $k < k_c$ grow" % (unit, theory["density"], along))
    ax.legend(fontsize=7.5, loc="center right", framealpha=0.95)
    fig.tight_layout()
    fig.savefig(out / "kc_vs_alpha.png", dpi=120)
    plt.close(fig)


def plot_nc(d, theory, out):
    t = read_csv(d / "Nc_vs_alpha.csv")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    nc = np.where(np.isfinite(t["N_c"]) & (t["N_c"] > 0), t["N_c"], np.nan)
    dim = dimension(theory)
    ax.semilogy(t["alpha"], nc, "k-", label="$N_c = n (2\\pi/k_c)^%d$" % dim)
    ell = mean_free_path(theory)
    n_hydro = theory["density"] * (2 * math.pi * ell) ** dim  # k_c l = 1
    ax.axhspan(min(np.nanmin(nc), n_hydro) / 2, n_hydro, facecolor="none", edgecolor="0.6",
               hatch="///", lw=0, label=r"$k_c\ell > 1$: outside hydrodynamics")
    ax.axhline(theory["particles"], color="tab:purple", ls="-.",
               label="this cell, N = %g" % theory["particles"])
    studied = [n for n in (500, 13500) if n != theory["particles"]]
    for i, n_study in enumerate(studied):
        ax.axhline(n_study, color="grey", ls=":", lw=0.8,
                   label="the study's N = %s" % ", ".join("%g" % x for x in studied) if i == 0
                   else None)
    if theory.get("alpha_c") is not None:
        ax.axvline(theory["alpha_c"], color="tab:red", ls="--", lw=1,
                   label=r"$\alpha_c$ = %.4f" % theory["alpha_c"])
    ax.set_xlabel(r"coefficient of restitution $\alpha$")
    ax.set_ylabel(r"critical particle number $N_c$")
    cell = "square" if dim == 2 else "cube"
    ax.set_title(r"n = %g: a %s of N > $N_c$ particles is unstable" % (theory["density"], cell))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "Nc_vs_alpha.png", dpi=120)
    plt.close(fig)


def plot_diagram(d, theory, out):
    t = read_csv(d / "stability_diagram.csv")
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    dens = t["density"]
    ac = t["alpha_c"]
    n_max = float(np.nanmax(dens))
    # Shade from the boundary itself (alpha < alpha_c(n): unstable), so the colours meet the curve
    # and fill the axes to the edges.
    ax.fill_between(dens, 0.0, np.where(np.isfinite(ac), ac, 0.0), color="#f4a582", lw=0,
                    label=r"unstable ($\alpha < \alpha_c$)")
    ax.fill_between(dens, np.where(np.isfinite(ac), ac, 0.0), 1.0, color="#92c5de", lw=0,
                    label="stable")
    ax.plot(dens, ac, "k-", lw=2, label=r"$\alpha_c$(n), N = %g" % theory["particles"])
    ax.plot([theory["density"]], [theory["alpha"]], "o", color="k", mfc="white", mew=1.5,
            label=r"this state (n = %g, $\alpha$ = %g)" % (theory["density"], theory["alpha"]))
    unit = r"n$\sigma^2$" if dimension(theory) == 2 else r"n$\sigma^3$"
    ax.set_xlabel(r"density %s" % unit)
    ax.set_ylabel(r"coefficient of restitution $\alpha$")
    ax.set_ylim(0, 1)
    ax.set_xlim(float(np.nanmin(dens)), n_max)
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(8))
    along = "y" if dimension(theory) == 2 else "z"
    cell = "square" if dimension(theory) == 2 else "cube"
    ax.set_title("stability of uniform shear to modes along %s, %s of N = %g"
                 % (along, cell, theory["particles"]), fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "stability_diagram.png", dpi=120)
    plt.close(fig)


def plot_directions(d, theory, out):
    if not (d / "directions.csv").exists() or not (d / "growth_vs_k.csv").exists():
        return False
    t = read_csv(d / "directions.csv")
    g = read_csv(d / "growth_vs_k.csv")
    dim = dimension(theory)
    ncols = 2 if dim == 3 else 1
    fig, axes = plt.subplots(1, ncols, figsize=(5.6 * ncols + 0.6, 4.6), squeeze=False)
    axes = axes[0]
    if dim == 3:
        ax = axes[0]
        deg = np.degrees(t["theta"])
        kc = np.where(np.isfinite(t["k_c"]), t["k_c"], np.nan)
        ax.plot(deg, kc, "k-", lw=2, label=r"$k_c(\theta)$")
        k_top = 1.5 * max(np.nanmax(kc), 0.01)
        modes = [m for m in theory.get("box_modes", []) if m["k"] <= k_top]
        for unstable, style in ((True, dict(marker="o", color="tab:red", ls="none")),
                                (False, dict(marker="o", mfc="white", color="tab:blue",
                                             ls="none"))):
            sel = [m for m in modes if m["unstable"] == unstable]
            if sel:
                ax.plot([math.degrees(m["theta"]) for m in sel], [m["k"] for m in sel],
                        label="box modes (m, l), %s" % ("growing" if unstable else "decaying"),
                        **style)
            for m in sel:
                ax.annotate("(%d,%d)" % (m["m"], m["l"]), (math.degrees(m["theta"]), m["k"]),
                            textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xlim(0, 90)
        ax.set_ylim(bottom=0)
        ax.set_xticks([0, 15, 30, 45, 60, 75, 90])
        ax.set_xlabel(r"direction $\theta$ [degrees] of $k = k(0, \sin\theta, \cos\theta)$"
                      "\n(0: vorticity z, 90: gradient y)")
        ax.set_ylabel(r"wavevector $k\sigma$")
        ax.set_title(r"unstable for $k < k_c(\theta)$; box modes $k = (2\pi/L)(0, m, l)$, L = %.4g"
                     % theory["box_length"], fontsize=9)
        ax.legend(fontsize=7.5)
    ax = axes[-1]
    cols = [c for c in g if c.startswith("growth_")]
    cmap = plt.get_cmap("viridis")
    for i, c in enumerate(cols):
        th = float(c[len("growth_"):])
        label = r"$\theta$ = %g$^\circ$" % th if dim == 3 else "k along y"
        ax.plot(g["k"], g[c], color=cmap(i / max(1, len(cols) - 1) * 0.9), lw=1.6, label=label)
    ax.axhline(0, color="grey", lw=0.6)
    ax.axvline(theory["k_box"], color="tab:purple", ls="-.", lw=1, label=r"box $2\pi/L$")
    allg = np.concatenate([g[c] for c in cols])
    hi = max(float(np.nanmax(allg)), 0.0)
    lo = float(np.nanmin(allg))
    ax.set_ylim(max(lo, -4 * hi) if hi > 0 else lo, hi * 1.3 + 0.005)
    ax.set_xlim(0, float(np.nanmax(g["k"])))
    ax.set_xlabel(r"wavevector $k\sigma$")
    ax.set_ylabel(r"growth rate max Re $\lambda$ [%s]" % rate_unit(theory))
    unit = r"n$\sigma^2$" if dim == 2 else r"n$\sigma^3$"
    ax.set_title(r"%s = %g, $\alpha$ = %g" % (unit, theory["density"], theory["alpha"]),
                 fontsize=10)
    ax.legend(fontsize=7.5, loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "directions.png", dpi=120)
    plt.close(fig)
    return True


def main(argv):
    args = argv[1:]
    quiet = "--quiet" in args
    args = [a for a in args if a != "--quiet"]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    d = Path(args[0])
    theory = json.loads((d / "theory.json").read_text())
    written = []
    if plot_dispersion(d, theory, d):
        written.append("dispersion")
    plot_kc(d, theory, d)
    plot_nc(d, theory, d)
    plot_diagram(d, theory, d)
    written += ["kc_vs_alpha", "Nc_vs_alpha", "stability_diagram"]
    if plot_directions(d, theory, d):
        written.append("directions")
    for name in written:
        if not quiet:
            print("wrote", d / (name + ".png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
