#!/usr/bin/python3
"""Plots for `granshear theory --out DIR`.

Reads the tables the command writes in DIR (dispersion.csv, kc_vs_alpha.csv, Nc_vs_alpha.csv,
stability_diagram.csv, optional stability_map.csv, theory.json) and writes

  dispersion.png         Re and Im of the five branches vs k, with k_c and 2 pi / L marked
  kc_vs_alpha.png        critical wavevector k_c(alpha), with 2 pi / L of the chosen cell
  Nc_vs_alpha.png        critical size N_c(alpha) (log scale), with the chosen N
  stability_diagram.png  the (density, alpha) plane for the chosen N: alpha_c(density) separates
                         stable (above) from unstable (below)

Usage: /usr/bin/python3 theory_plots.py DIR
"""
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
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


def mark_k(ax, theory):
    kc, kbox = theory.get("k_c"), theory.get("k_box")
    if kc is not None and 0 < kc < math.inf:
        ax.axvline(kc, color="k", ls=":", lw=1)
        ax.annotate("$k_c$", (kc, 1.0), xycoords=("data", "axes fraction"), ha="left", va="top")
    if kbox is not None:
        ax.axvline(kbox, color="tab:purple", ls="-.", lw=1)
        ax.annotate(r"$2\pi/L$", (kbox, 0.92), xycoords=("data", "axes fraction"), ha="left",
                    va="top", color="tab:purple")


def plot_dispersion(d, theory, out):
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
    mark_k(ax2, theory)
    ax1.set_ylabel(r"Re $\lambda$  (growth rate)")
    ax2.set_ylabel(r"Im $\lambda$  (frequency)")
    ax2.set_xlabel(r"$k\sigma$ (along the vorticity direction $z$)")
    ax1.legend(loc="lower left", fontsize=8, ncol=2)
    ax1.set_title("n = %g, alpha = %g, T = %g: spectrum of M(k)"
                  % (theory["density"], theory["alpha"], theory["temperature"]))
    fig.tight_layout()
    fig.savefig(out / "dispersion.png", dpi=120)
    plt.close(fig)


def plot_kc(d, theory, out):
    t = read_csv(d / "kc_vs_alpha.csv")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    kc = np.where(np.isfinite(t["k_c"]), t["k_c"], np.nan)
    ax.plot(t["alpha"], kc, "k-", label="$k_c$ (closed form)")
    every = t["alpha"][np.isinf(t["k_c"])]
    if every.size:
        # p_T mu > p_n kappa: the Navier-Stokes theory makes every wavevector unstable there.
        ax.axvspan(t["alpha"][0], every.max(), color="0.85",
                   label=r"every $k$ unstable ($p_T\mu > p_n\kappa$)")
    ax.axhline(theory["k_box"], color="tab:purple", ls="-.",
               label=r"$2\pi/L$, N = %g" % theory["particles"])
    ax.axvline(theory["alpha"], color="grey", ls=":", lw=1)
    ax.set_xlabel(r"coefficient of restitution $\alpha$")
    ax.set_ylabel(r"$k_c\sigma$")
    ax.set_title("n = %g: unstable for k < k_c" % theory["density"])
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "kc_vs_alpha.png", dpi=120)
    plt.close(fig)


def plot_nc(d, theory, out):
    t = read_csv(d / "Nc_vs_alpha.csv")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    nc = np.where(np.isfinite(t["N_c"]) & (t["N_c"] > 0), t["N_c"], np.nan)
    ax.semilogy(t["alpha"], nc, "k-", label="$N_c = n (2\\pi/k_c)^3$")
    ax.axhline(theory["particles"], color="tab:purple", ls="-.", label="N = %g" % theory["particles"])
    for n_study in (500, 13500):
        ax.axhline(n_study, color="grey", ls=":", lw=0.8)
    if theory.get("alpha_c") is not None:
        ax.axvline(theory["alpha_c"], color="tab:red", ls="--", lw=1,
                   label=r"$\alpha_c$ = %.4f" % theory["alpha_c"])
    ax.set_xlabel(r"coefficient of restitution $\alpha$")
    ax.set_ylabel(r"critical particle number $N_c$")
    ax.set_title("n = %g: a cube of N > N_c particles is unstable" % theory["density"])
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "Nc_vs_alpha.png", dpi=120)
    plt.close(fig)


def plot_diagram(d, theory, out):
    t = read_csv(d / "stability_diagram.csv")
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    mp = d / "stability_map.csv"
    if mp.exists():
        m = read_csv(mp)
        ns, als = np.unique(m["density"]), np.unique(m["alpha"])
        g = m["growth_rate"].reshape(len(ns), len(als)).T
        ax.contourf(ns, als, (g > 0).astype(float), levels=[-0.5, 0.5, 1.5],
                    colors=["#e8f0ff", "#ffd9d0"])
    ax.plot(t["density"], t["alpha_c"], "k-", lw=2, label=r"$\alpha_c$(n), N = %g" % theory["particles"])
    ax.plot([theory["density"]], [theory["alpha"]], "o", color="tab:red", label="this state")
    ax.set_xlabel(r"density $n\sigma^3$")
    ax.set_ylabel(r"coefficient of restitution $\alpha$")
    ax.set_ylim(0, 1)
    ax.set_xlim(0, np.nanmax(t["density"]))
    ax.set_title("stability of uniform shear to z-modes (unstable: shaded red, below the curve)",
                 fontsize=9)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "stability_diagram.png", dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = Path(argv[1])
    theory = json.loads((d / "theory.json").read_text())
    plot_dispersion(d, theory, d)
    plot_kc(d, theory, d)
    plot_nc(d, theory, d)
    plot_diagram(d, theory, d)
    for name in ("dispersion", "kc_vs_alpha", "Nc_vs_alpha", "stability_diagram"):
        print("wrote", d / (name + ".png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
