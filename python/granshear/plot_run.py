#!/usr/bin/python3
"""Figures of one granshear run directory (what `granshear plot RUN_DIR` runs).

    PYTHONPATH=python /usr/bin/python3 -m granshear.plot_run RUN_DIR [--out OUTDIR] [--snapshots K]

writes to OUTDIR (default RUN_DIR/figures):

  temperature_vs_collisions.png  T (relative to the imposed profile a y) and T_local (relative to
                                 the local binned mean flow) against collisions; stage boundaries
                                 and the plotted snapshots marked
  modes.png                      Fourier amplitudes at k = 2 pi m / L along z of n, T, u_x, u_z
                                 (m = 1 bold, higher m thin) in thermal units, with noise floors
  vx_vs_y.png                    v_x against y for every grain at up to K snapshots, with a y
  peculiar_vx_vs_z.png           v_x - a y against z for every grain, with the least-squares fit
                                 A sin(2 pi z / L + phi) + c (wavevector fixed) and bin means
  density_z.png                  the density profile along z at those snapshots (profiles.csv
                                 sample nearest to the snapshot, else binned from the snapshot),
                                 with the extrema of the fitted u_x(z) marked
  stress.png                     normal stresses P_xx, P_yy, P_zz and shear stresses P_xy, P_xz,
                                 P_yz against collisions
  cooling.png                    only for a freely cooling stage (alpha < 1, no shear): T against
                                 the time since the stage started on log-log axes, with the fitted
                                 Haff's law T_s / (1 + tau / tau0)^2

Units on every axis (m = sigma = k_B = 1, T_0 the configuration's unit of temperature): lengths
/ sigma, T / T_0, velocities / sqrt(T_0 / m), time / (sigma sqrt(m / T_0)), stresses / (T_0 /
sigma^3); collisions C at the bottom and collisions per grain 2C/N on top. Legends sit outside the
axes; the snapshot triangles are in the legend (docs/figures.md).

The snapshots are the last K (default 4) of the last stage that has snapshots, spread evenly over
that stage (always including the last one). A run still being written is read as far as it is
complete. Exit status: 0 on success, 2 if RUN_DIR is not a run directory.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granshear import rundir  # noqa: E402

DPI = 110
FIELD_LABEL = {
    "n": r"$|n_k| / \bar n$",
    "T": r"$|T_k| / T$",
    "ux": r"$|u_{x,k}| / \sqrt{T}$",
    "uy": r"$|u_{y,k}| / \sqrt{T}$",
    "uz": r"$|u_{z,k}| / \sqrt{T}$",
}
FIELD_TITLE = {"n": "density", "T": "temperature", "ux": r"$u_x$ (flow)", "uy": r"$u_y$",
               "uz": r"$u_z$ (vorticity dir.)"}
MODE_PANELS = ("n", "T", "ux", "uz")
SNAP_LABELS = "abcdefghijklmnopqrstuvwxyz"

# Units (docs/figures.md): m = sigma = k_B = 1 and T_0 the unit of temperature of the
# configuration (the default initial temperature, and that of the reproduction's melts, is 1 T_0).
T_LABEL = r"$T$ / $T_0$"
V_UNIT = r"$\sqrt{T_0/m}$"
TIME_UNIT = r"$\sigma\sqrt{m/T_0}$"
STRESS_UNIT = r"$T_0/\sigma^3$"
PER_GRAIN_LABEL = r"collisions per grain $2C/N$ (= mean free times)"
SNAPSHOT_MARK = dict(marker="v", color="k", ms=6, ls="none")


def snapshot_legend_handle(what="snapshots"):
    """A legend entry for the triangles that mark snapshot times."""
    from matplotlib.lines import Line2D

    return Line2D([], [], label=what, **SNAPSHOT_MARK)


def add_per_grain_axis(ax, N, scale=1.0, label=None):
    """A secondary x axis on top in collisions per grain, 2 C / N (each collision involves two
    grains, so this is also the number of mean free times elapsed). `scale` is the divisor of the
    bottom axis (collisions / scale)."""
    if not N or N <= 0:
        return None
    f = 2.0 * scale / N
    sec = ax.secondary_xaxis("top", functions=(lambda x: x * f, lambda y: y / f))
    sec.set_xlabel(label or PER_GRAIN_LABEL, fontsize=8)
    sec.tick_params(labelsize=7.5)
    return sec


def clip_log_bottom(ax, values, floor):
    """On a log axis, keep the lower limit within three decades of the noise floor: a sample of a
    perfect lattice (|n_k| ~ 1e-15) would otherwise stretch the axis over fifteen decades.
    Returns True if some values lie below the axis."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    fl = np.asarray(floor, dtype=float) if floor is not None else np.array([])
    fl = fl[np.isfinite(fl) & (fl > 0)]
    if not len(v) or not len(fl):
        return False
    lo = float(np.min(fl)) * 1e-3
    if float(np.min(v)) < lo:
        ax.set_ylim(bottom=lo)
        return True
    return False


def style():
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 7.5,
                         "axes.labelsize": 9, "figure.dpi": DPI})


def collisions_scale(cmax: float):
    """(divisor, label suffix) to show collisions as e.g. 'collisions / 1e6'."""
    if not np.isfinite(cmax) or cmax <= 0:
        return 1.0, "collisions"
    e = int(math.floor(math.log10(cmax)))
    if e < 4:
        return 1.0, "collisions"
    e = 3 * (e // 3)
    return 10.0 ** e, f"collisions / $10^{{{e}}}$"


def fmt_count(v):
    """A collision count for titles and tables: 120,000 or 2.05e8 (no '+0' exponents)."""
    if v is None or not np.isfinite(v):
        return "–"
    if abs(v) < 1e6 and float(v).is_integer():
        return f"{int(v):,}"
    txt = f"{v:.3g}"
    if "e" in txt:
        m, e = txt.split("e")
        return f"{m}e{int(e)}"
    return txt


def stage_boundaries(ts):
    """[(collisions at the end of stage s, name of the next stage index)] between stages."""
    segs = rundir.stage_segments(ts)
    out = []
    c = ts["collisions"]
    for (a, b, _), (a2, _, v2) in zip(segs[:-1], segs[1:]):
        out.append((0.5 * (c[b - 1] + c[a2]), v2))
    return out


def draw_stage_lines(ax, ts, names, scale, label=True):
    for cb, nxt in stage_boundaries(ts):
        ax.axvline(cb / scale, color="0.5", ls=":", lw=0.9)
        if label:
            name = names[nxt] if isinstance(nxt, int) and 0 <= nxt < len(names) else str(nxt)
            ax.annotate(name + " \u2192", (cb / scale, 0.97), xycoords=("data", "axes fraction"),
                        xytext=(3, 0), textcoords="offset points", ha="left", va="top",
                        fontsize=7, color="0.3", zorder=10,
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))


def last_stage_rows(ts):
    segs = rundir.stage_segments(ts)
    if not segs:
        return slice(0, 0)
    a, b, _ = segs[-1]
    return slice(a, b)


def pick_run_snapshots(run_dir, ts, k=4):
    """Up to k snapshots spread over the last stage that has any (see module doc)."""
    snaps = [s for s in rundir.list_snapshots(run_dir) if np.isfinite(s.collisions)]
    if not snaps:
        return []
    # Snapshots carry their stage name (Stage=); keep those of the last one.
    last_name = snaps[-1].stage
    cand = [s for s in snaps if s.stage == last_name] if last_name is not None else snaps
    return spread(cand or snaps, k)


def spread(items, k):
    """k items evenly spread over a sorted list, first and last included (all if len <= k)."""
    n = len(items)
    if n <= k:
        return list(items)
    idx = np.unique(np.round(np.linspace(0, n - 1, k)).astype(int))
    return [items[i] for i in idx]


def load_snapshot(info):
    try:
        return rundir.read_xyz(info.path)
    except rundir.RunDirError as e:
        print(f"plot: skipping snapshot {info.path.name}: {e}", file=sys.stderr)
        return None


def grid_for(n):
    if n <= 1:
        return 1, 1
    if n == 2:
        return 1, 2
    if n <= 4:
        return 2, 2
    return math.ceil(n / 3), 3


def snapshot_title(s, label=None, T=None):
    parts = []
    if label:
        parts.append(f"({label})")
    parts.append(f"{fmt_count(s.collisions)} coll.")
    if np.isfinite(s.time):
        parts.append(f"t = {s.time:.4g}")
    if s.stage:
        parts.append(str(s.stage))
    return "  ".join(parts)


def scatter_kw(n):
    size = 4.0 if n <= 1000 else (1.5 if n <= 5000 else 0.6)
    alpha = 0.8 if n <= 1000 else 0.35
    return dict(s=size, alpha=alpha, linewidths=0, rasterized=True)


# ---------------------------------------------------------------------------------------------
# Panels shared with reproduce_figures


def panel_vx_vs_y(ax, s, v_unit=1.0, show_profile=True):
    y, vx = s.pos[:, 1], s.vel[:, 0]
    ax.scatter(y, vx / v_unit, color="tab:blue", **scatter_kw(len(y)))
    if show_profile:
        yy = np.array([-s.L / 2, s.L / 2])
        ax.plot(yy, s.shear_rate * yy / v_unit, color="k", lw=1.0, label=r"$a\,y$ (imposed)")
    ax.set_xlim(-s.L / 2, s.L / 2)
    ax.set_xlabel(r"$y$ / $\sigma$")


def panel_peculiar_vx_vs_z(ax, s, v_unit=1.0, nbins=24):
    """Scatter V_x vs z, bin means, and the fixed-k sine fit. Returns the fit dict (in units of
    v_unit)."""
    z, V = s.pos[:, 2], s.peculiar_vx()
    ax.scatter(z, V / v_unit, color="tab:blue", **scatter_kw(len(z)))
    fit = rundir.fit_sine(z, V / v_unit, s.L)
    edges = np.linspace(-s.L / 2, s.L / 2, nbins + 1)
    idx = np.clip(np.digitize(z, edges) - 1, 0, nbins - 1)
    cnt = np.bincount(idx, minlength=nbins)
    sums = np.bincount(idx, weights=V / v_unit, minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(cnt > 0, sums / cnt, np.nan)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ax.plot(centres, means, "o", ms=3, mfc="white", mec="k", mew=0.8, label="bin mean")
    if fit["ok"]:
        zz = np.linspace(-s.L / 2, s.L / 2, 300)
        ax.plot(zz, fit["A"] * np.sin(fit["k"] * zz + fit["phi"]) + fit["c"], color="tab:red",
                lw=1.8, label=r"$A\sin(2\pi z/L+\phi)+c$: $A$=%.3g, $\phi$=%.2f"
                % (fit["A"], fit["phi"]))
    ax.set_xlim(-s.L / 2, s.L / 2)
    ax.set_xlabel(r"$z$ / $\sigma$")
    return fit


def ux_extrema(fit, L):
    """z of the maximum and minimum of A sin(k z + phi) in [-L/2, L/2)."""
    if not fit or not fit.get("ok"):
        return None, None
    k, phi = fit["k"], fit["phi"]

    def wrap(z):
        return (z + L / 2) % L - L / 2

    return wrap((math.pi / 2 - phi) / k), wrap((-math.pi / 2 - phi) / k)


def density_profile_for(s, prof, sample_dt=None):
    """(centres, n/nbar, source) for snapshot s: from profiles.csv if a sample lies within
    sample_dt collisions of it, else binned from the snapshot."""
    p = (rundir.profile_at(prof, s.collisions, "z", tolerance=sample_dt)
         if prof is not None else None)
    if p is not None and len(p["density"]) > 1:
        dens = p["density"]
        nbar = np.nanmean(dens)
        if nbar > 0:
            src = "profiles.csv"
            if p["sample_collisions"] != s.collisions:
                src += f" ({p['sample_collisions']:.4g} coll.)"
            return p["center"], dens / nbar, src
    c, d = rundir.binned_density(s.pos[:, 2], s.L, nbins=32)
    return c, d, "binned from snapshot"


def panel_density_z(ax, s, prof, fit=None, sample_dt=None, color="tab:green"):
    c, d, src = density_profile_for(s, prof, sample_dt)
    ax.step(np.r_[c - (c[1] - c[0]) / 2, c[-1] + (c[1] - c[0]) / 2], np.r_[d, d[-1]],
            where="post", color=color, lw=1.3, label=f"$n(z)/\\bar n$ ({src})")
    ax.axhline(1.0, color="0.6", lw=0.7)
    # Poisson band of the bin counts: +- 1/sqrt(N / nbins)
    nb = len(c)
    if s.N and nb:
        e = 1.0 / math.sqrt(s.N / nb)
        ax.axhspan(1 - e, 1 + e, color="0.85", zorder=0, label=r"$\pm1/\sqrt{N_{bin}}$ (noise)")
    zmax, zmin = ux_extrema(fit, s.L)
    if zmax is not None:
        ax.axvline(zmax, color="tab:red", ls="--", lw=1.0, label=r"max of fitted $u_x(z)$")
        ax.axvline(zmin, color="tab:purple", ls="--", lw=1.0, label=r"min of fitted $u_x(z)$")
    ax.set_xlim(-s.L / 2, s.L / 2)
    ax.set_xlabel(r"$z$ / $\sigma$")
    return src


# ---------------------------------------------------------------------------------------------
# Figures of one run


def legend_below(fig, ax_or_axes, ncol=3, handles=None, labels=None):
    """One legend for the figure, below the axes, so that it hides no data and no stage label."""
    axes = np.atleast_1d(ax_or_axes).ravel()
    if handles is None:
        handles, labels = [], []
        for ax in axes:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                if lab not in labels and not lab.startswith("_"):
                    handles.append(h)
                    labels.append(lab)
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False,
                   fontsize=7.5)
    return len(handles)


def legend_rows(n, ncol):
    return max(1, math.ceil(n / ncol))


def cooling_stages(run_dir, ts):
    """[(row slice, stage name, alpha)] of the stages that cool freely: alpha < 1 and no shear
    (homogeneous cooling, Haff's law), from config.toml and the stage column."""
    cfg = rundir.read_config(run_dir).get("stage", [])
    out = []
    for a, b, v in rundir.stage_segments(ts):
        try:
            v = int(v)
        except (TypeError, ValueError):
            continue
        if not 0 <= v < len(cfg):
            continue
        st = cfg[v]
        alpha = st.get("alpha", 1.0)
        rate = st.get("shear_rate", 0.0)
        if isinstance(alpha, (int, float)) and alpha < 1 and isinstance(rate, (int, float)) \
                and rate == 0 and b - a >= 3:
            out.append((slice(a, b), str(st.get("name", f"stage {v}")), float(alpha)))
    return out


def haff_fit(tau, T):
    """Least-squares fit of log T = log(T_s / (1 + tau / tau0)^2): returns (T_s, tau0) or None."""
    from scipy.optimize import curve_fit

    ok = np.isfinite(tau) & np.isfinite(T) & (T > 0) & (tau >= 0)
    if ok.sum() < 3:
        return None
    x, y = tau[ok], np.log(T[ok])

    def model(x, lts, ltau0):
        return lts - 2.0 * np.log1p(x / np.exp(ltau0))

    # start: tau0 from the time the temperature falls to a quarter (Haff: tau = tau0)
    q = np.nonzero(y <= y[0] - math.log(4.0))[0]
    guess = x[q[0]] if len(q) and x[q[0]] > 0 else max(float(x[-1]), 1e-9)
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p, _ = curve_fit(model, x, y, p0=(y[0], math.log(guess)), maxfev=5000)
    except (RuntimeError, ValueError):
        return None
    return float(np.exp(p[0])), float(np.exp(p[1]))


def fig_cooling(run_dir, ts, out):
    """cooling.png: each freely cooling stage on log-log axes, T against the time since the stage
    started, with the fitted Haff's law T_s / (1 + tau / tau0)^2 (slope -2 at late times). Returns
    the file written, or None if the run has no such stage."""
    stages = cooling_stages(run_dir, ts)
    if not stages or "time" not in ts:
        return None
    fig, axes = plt.subplots(1, len(stages), figsize=(5.6 * len(stages) + 0.6, 4.5),
                             squeeze=False)
    for ax, (rows, name, alpha) in zip(axes[0], stages):
        t = ts["time"][rows]
        T = ts["T"][rows]
        a = rows.start
        # the stage starts where the previous one ended (its last sample), else at its first
        t_start = float(ts["time"][a - 1]) if a > 0 else float(t[0])
        T_start = float(ts["T"][a - 1]) if a > 0 else float(T[0])
        tau = t - t_start
        pos = tau > 0
        ax.loglog(tau[pos], T[pos], color="tab:red", lw=1.3, label=r"$T$ (simulation)")
        fit = haff_fit(np.r_[0.0, tau[pos]], np.r_[T_start, T[pos]])
        if fit is not None:
            Ts, tau0 = fit
            tt = np.geomspace(max(tau[pos].min(), 1e-12), tau[pos].max(), 200)
            ax.loglog(tt, Ts / (1 + tt / tau0) ** 2, color="k", ls="--", lw=1.0,
                      label=r"Haff's law $T_s/(1+\tau/\tau_0)^2$, fitted:" "\n"
                      f"$T_s$ = {Ts:.3g} $T_0$, $\\tau_0$ = {tau0:.3g} " + TIME_UNIT)
            ax.axvline(tau0, color="0.6", ls=":", lw=0.9, label=r"$\tau = \tau_0$")
        ax.set_xlabel(r"time since the stage started, $\tau$ / (" + TIME_UNIT + ")")
        ax.set_ylabel(T_LABEL)
        ax.set_title(f"homogeneous cooling, stage '{name}', $\\alpha$ = {alpha:g}"
                     " (Haff: slope $-2$ at late times)", fontsize=8.5)
        ax.grid(alpha=0.3, which="both", lw=0.4)
        ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    path = out / "cooling.png"
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def fig_temperature(ts, names, snaps, out, N=None):
    c = ts["collisions"]
    scale, xl = collisions_scale(np.nanmax(c) if len(c) else 0)
    fig, ax = plt.subplots(figsize=(7, 4.6))
    ax.plot(c / scale, ts["T"], color="tab:red", lw=1.2, label=r"$T$ (relative to $a\,y$)")
    if "T_local" in ts:
        ax.plot(c / scale, ts["T_local"], color="tab:blue", lw=0.9, ls="--", alpha=0.8,
                label=r"$T_{local}$ (relative to binned mean flow)")
    # A run that cools over decades (homogeneous cooling) is read on a log axis.
    T = ts["T"][np.isfinite(ts["T"]) & (ts["T"] > 0)]
    if len(T) and T.max() / T.min() > 30:
        ax.set_yscale("log")
    draw_stage_lines(ax, ts, names, scale)
    for i, s in enumerate(snaps):
        j = int(np.argmin(np.abs(c - s.collisions))) if len(c) else None
        if j is not None:
            ax.plot(s.collisions / scale, ts["T"][j], **SNAPSHOT_MARK)
            ax.annotate(f"({SNAP_LABELS[i]})", (s.collisions / scale, ts["T"][j]),
                        textcoords="offset points", xytext=(0, 6), ha="center", fontsize=8)
    ax.set_xlabel(xl + " (C, all grains)")
    ax.set_ylabel(T_LABEL)
    ax.margins(y=0.1)  # room for the snapshot labels above their triangles
    add_per_grain_axis(ax, N, scale)
    ax.grid(alpha=0.3)
    h, lab = ax.get_legend_handles_labels()
    if snaps:
        h.append(snapshot_legend_handle())
        lab.append("(a), (b), ...: the snapshots of vx_vs_y, peculiar_vx_vs_z, density_z")
    h.append(plt.Line2D([], [], color="0.5", ls=":", lw=0.9))
    lab.append("stage boundary (the next stage named)")
    legend_below(fig, ax, ncol=2, handles=h, labels=lab)
    fig.tight_layout(rect=(0, 0.05 * legend_rows(len(h), 2) + 0.01, 1, 1))
    fig.savefig(out / "temperature_vs_collisions.png", dpi=DPI)
    plt.close(fig)
    return fig


def fig_modes(ts, names, out, N=None):
    c = ts["collisions"]
    scale, xl = collisions_scale(np.nanmax(c) if len(c) else 0)
    ms = rundir.mode_numbers(ts)
    fig, axes = plt.subplots(2, 2, figsize=(8.4, 6.8), sharex=True)
    colors = {1: "tab:blue", 2: "tab:orange", 3: "tab:green"}
    for ax, f in zip(axes.flat, MODE_PANELS):
        any_line = False
        values, floor1 = [], None
        for m in ms:
            amp, floor = rundir.mode_series(ts, f, m, thermal_units=True)
            if amp is None:
                continue
            col = colors.get(m, "0.4")
            lw, a = (1.3, 1.0) if m == 1 else (0.7, 0.6)
            good = amp > 0
            ax.plot(c[good] / scale, amp[good], color=col, lw=lw, alpha=a, label=f"m = {m}")
            values.append(amp[good])
            if m == 1 and floor is not None and np.any(np.isfinite(floor)):
                ax.plot(c / scale, floor, color="k", ls="--", lw=0.9,
                        label="noise floor of m = 1 (N independent grains)")
                floor1 = floor
            any_line = True
        # m = 1 along y (the gradient direction), where the run recorded it
        amp, _ = rundir.mode_series(ts, f + "_y", 1, thermal_units=False)
        if amp is not None:
            T = np.asarray(ts["T"], dtype=float)
            unit = np.sqrt(T) if f in ("ux", "uy", "uz") else (T if f == "T" else 1.0)
            amp = amp / np.where(np.asarray(unit) > 0, unit, np.nan)
            good = amp > 0
            ax.plot(c[good] / scale, amp[good], color="tab:purple", lw=0.9, alpha=0.85,
                    label="m = 1 along $y$")
            values.append(amp[good])
        if not any_line:
            ax.text(0.5, 0.5, "no mode columns", transform=ax.transAxes, ha="center")
        else:
            ax.set_yscale("log")
            if clip_log_bottom(ax, np.concatenate(values), floor1):
                ax.text(0.99, 0.02, "values below $10^{-3}$ floor (e.g. a perfect lattice) "
                        "not shown",
                        transform=ax.transAxes, ha="right", va="bottom", fontsize=6.5,
                        color="0.35")
        draw_stage_lines(ax, ts, names, scale, label=(f in ("n", "T")))
        ax.set_title(FIELD_TITLE[f] + r", $k = 2\pi m/L$", fontsize=8.5)
        ax.set_ylabel(FIELD_LABEL[f])
        ax.grid(alpha=0.3, lw=0.4)
    for ax in axes[0]:
        add_per_grain_axis(ax, N, scale, label="collisions per grain $2C/N$")
    for ax in axes[1]:
        ax.set_xlabel(xl + " (C)")
    h, lab = axes[0, 0].get_legend_handles_labels()
    h.append(plt.Line2D([], [], color="0.5", ls=":", lw=0.9))
    lab.append("stage boundary")
    legend_below(fig, axes, ncol=3, handles=h, labels=lab)
    fig.suptitle("Fourier amplitudes along $z$ (and $y$) in thermal units (velocities / "
                 "$\\sqrt{T}$, "
                 "$T_k$ / T, $n_k$ / $\\bar n$)", fontsize=9)
    fig.tight_layout(rect=(0, 0.045 * legend_rows(len(h), 3) + 0.01, 1, 0.98))
    fig.savefig(out / "modes.png", dpi=DPI)
    plt.close(fig)
    return fig


GRAIN_HANDLE = dict(color="tab:blue", marker="o", ls="none", ms=3)


def fig_snapshots(loaded, prof, sample_dt, out, figures=None, with_z=True):
    """vx_vs_y.png, peculiar_vx_vs_z.png and density_z.png for the loaded snapshots (the Figures
    go to figures[file name] if a dict is given); with_z False (hard disks, d = 2): only
    vx_vs_y.png."""
    n = len(loaded)
    r, cc = grid_for(n)
    figsize = (3.6 * cc + 0.6, 2.9 * r + 1.1)
    f1, a1 = plt.subplots(r, cc, figsize=figsize, squeeze=False, sharey=True)
    f2, a2 = plt.subplots(r, cc, figsize=figsize, squeeze=False, sharey=True)
    f3, a3 = plt.subplots(r, cc, figsize=figsize, squeeze=False, sharey=True)
    fits = []
    for i, s in enumerate(loaded):
        lab = SNAP_LABELS[i] if n > 1 else None
        ax = a1.flat[i]
        panel_vx_vs_y(ax, s)
        ax.set_title(snapshot_title(s, lab), fontsize=8)
        ax = a2.flat[i]
        fit = panel_peculiar_vx_vs_z(ax, s)
        fits.append(fit)
        ax.set_title(snapshot_title(s, lab), fontsize=8)
        if fit["ok"]:
            ax.text(0.98, 0.97, f"$A$ = {fit['A']:.3g}, $\\phi$ = {fit['phi']:.2f}",
                    transform=ax.transAxes, ha="right", va="top", fontsize=7,
                    bbox=dict(fc="white", ec="none", alpha=0.8))
        ax = a3.flat[i]
        panel_density_z(ax, s, prof, fit, sample_dt)
        ax.set_title(snapshot_title(s, lab), fontsize=8)
    for axes, yl in ((a1, r"$v_x$ / " + V_UNIT), (a2, r"$v_x - a\,y$ / " + V_UNIT),
                     (a3, r"$n(z) / \bar n$")):
        for row in axes:
            row[0].set_ylabel(yl)
        for ax in axes.flat[:n]:
            ax.label_outer()
        for ax in axes.flat[n:]:
            ax.set_visible(False)
    figs = ((f1, a1, "vx_vs_y.png", r"$v_x$ of every grain against $y$"),
            (f2, a2, "peculiar_vx_vs_z.png",
             r"peculiar velocity $v_x - a\,y$ of every grain against $z$"),
            (f3, a3, "density_z.png", "density profile along $z$"))
    if not with_z:
        plt.close(f2)
        plt.close(f3)
        figs = figs[:1]
    for f, axes, name, title in figs:
        h, lab = axes.flat[0].get_legend_handles_labels()
        if axes is a1:
            h, lab = [plt.Line2D([], [], **GRAIN_HANDLE)] + h, ["grains"] + lab
        elif axes is a2:
            h = [plt.Line2D([], [], **GRAIN_HANDLE)] + h[:-1] + \
                [plt.Line2D([], [], color="tab:red", lw=1.8)]
            lab = ["grains"] + lab[:-1] + [r"fit $A\sin(2\pi z/L+\phi)+c$ ($A$, $\phi$ in panel)"]
        f.suptitle(title + ("; (a), (b), ...: the snapshots marked in "
                            "temperature_vs_collisions.png" if n > 1 else ""), fontsize=8.5)
        legend_below(f, axes, ncol=2, handles=h, labels=lab)
        f.tight_layout(rect=(0, 0.22 * legend_rows(len(h), 2) / figsize[1] + 0.01, 1, 0.97))
        f.savefig(out / name, dpi=DPI)
        plt.close(f)
        if figures is not None:
            figures[name] = f
    return fits


def fig_stress(ts, names, out, N=None):
    c = ts["collisions"]
    scale, xl = collisions_scale(np.nanmax(c) if len(c) else 0)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.6, 6), sharex=True)
    # P_yy and P_zz nearly coincide in uniform shear: P_zz thick and light below, P_yy dashed on
    # top, so that both stay visible.
    for k, col, lw, ls, z in (("Pxx", "tab:blue", 1.0, "-", 2), ("Pzz", "tab:green", 2.6, "-", 1),
                              ("Pyy", "tab:orange", 1.0, (0, (4, 2)), 3)):
        if k in ts:
            ax1.plot(c / scale, ts[k], color=col, lw=lw, ls=ls, zorder=z,
                     alpha=0.5 if k == "Pzz" else 1.0, label=f"$P_{{{k[1:]}}}$")
    for k, col, lw in (("Pxy", "tab:red", 1.3), ("Pxz", "0.5", 0.7), ("Pyz", "tab:cyan", 0.7)):
        if k in ts:
            ax2.plot(c / scale, ts[k], color=col, lw=lw, label=f"$P_{{{k[1:]}}}$")
    ax2.axhline(0, color="k", lw=0.5)
    draw_stage_lines(ax1, ts, names, scale)
    draw_stage_lines(ax2, ts, names, scale, label=False)
    ax1.set_ylabel("normal stress / (" + STRESS_UNIT + ")")
    ax2.set_ylabel("shear stress / (" + STRESS_UNIT + ")")
    ax1.set_title("pressure tensor, kinetic + collisional", fontsize=9)
    add_per_grain_axis(ax1, N, scale)
    ax2.set_xlabel(xl + " (C)")
    for ax in (ax1, ax2):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7.5, frameon=False)
        ax.grid(alpha=0.3)
    h = [plt.Line2D([], [], color="0.5", ls=":", lw=0.9)]
    legend_below(fig, ax2, ncol=1, handles=h, labels=["stage boundary (the next stage named)"])
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out / "stress.png", dpi=DPI)
    plt.close(fig)
    return fig


def sample_interval(ts):
    c = ts["collisions"]
    if len(c) < 2:
        return None
    d = np.diff(c)
    d = d[d > 0]
    return float(np.median(d)) if len(d) else None


def plot_run(run_dir, out=None, k=4) -> list[Path]:
    """Make every figure of one run; returns the files written."""
    style()
    run_dir = Path(run_dir)
    ts = rundir.read_timeseries(run_dir)
    if rundir.n_rows(ts) == 0:
        raise rundir.RunDirError(f"{run_dir}/timeseries.csv: no complete rows yet")
    out = Path(out) if out else run_dir / "figures"
    out.mkdir(parents=True, exist_ok=True)
    names = rundir.stage_names(run_dir)
    written = []
    snaps = pick_run_snapshots(run_dir, ts, k)
    loaded = [s for s in (load_snapshot(i) for i in snaps) if s is not None]
    N = rundir.n_particles(run_dir)
    fig_temperature(ts, names, [s for s in loaded], out, N)
    written.append(out / "temperature_vs_collisions.png")
    fig_modes(ts, names, out, N)
    written.append(out / "modes.png")
    fig_stress(ts, names, out, N)
    written.append(out / "stress.png")
    cooling = fig_cooling(run_dir, ts, out)
    if cooling is not None:
        written.append(cooling)
    if loaded:
        dt = sample_interval(ts)
        flat = rundir.dimension(run_dir) == 2
        fig_snapshots(loaded, rundir.read_profiles(run_dir), 0.5 * dt if dt else None, out,
                      with_z=not flat)
        written.append(out / "vx_vs_y.png")
        if flat:  # hard disks: no z axis, so no z profiles (stale ones from an earlier plot go)
            for name in ("peculiar_vx_vs_z.png", "density_z.png"):
                (out / name).unlink(missing_ok=True)
        else:
            written += [out / "peculiar_vx_vs_z.png", out / "density_z.png"]
    else:
        print(f"plot: {run_dir} has no snapshots yet: vx_vs_y, peculiar_vx_vs_z and density_z "
              "not made", file=sys.stderr)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="granshear plot",
                                 description="Figures of one granshear run directory.")
    ap.add_argument("run_dir", help="run directory (written by granshear run)")
    ap.add_argument("--out", help="output directory (default RUN_DIR/figures)")
    ap.add_argument("--snapshots", type=int, default=4,
                    help="number of snapshots to plot, spread over the last stage (default 4)")
    a = ap.parse_args(argv)
    rd = Path(a.run_dir)
    if not rd.is_dir():
        print(f"granshear plot: {rd}: no such directory", file=sys.stderr)
        return 2
    if not (rd / "timeseries.csv").is_file():
        print(f"granshear plot: {rd}: no timeseries.csv (not a granshear run directory?)",
              file=sys.stderr)
        return 2
    try:
        files = plot_run(rd, a.out, max(1, a.snapshots))
    except rundir.RunDirError as e:
        print(f"granshear plot: {e}", file=sys.stderr)
        return 2
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
