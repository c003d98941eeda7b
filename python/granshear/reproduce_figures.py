#!/usr/bin/python3
"""Figures and report of a reproduction directory (written by `granshear reproduce`).

    PYTHONPATH=python /usr/bin/python3 -m granshear.reproduce_figures DIR

reads DIR/reproduce.json and the run directories DIR/runs/<name>/ and writes, in DIR:

  fig1_temperature.png       T vs collisions (since the start of production) of the first three
                             runs; the fourth (alpha = 0.6) on its own panel, with the reference
                             run in grey for scale; the four snapshot times (a)-(d) marked on the
                             reference run (N = 13500, alpha = 0.7) and the chosen cycle shaded
  fig2_vx_vs_y.png           v_x vs y for every grain at the four snapshots, in units of the
                             initial thermal velocity
  fig3_peculiar_vx_vs_z.png  v_x - a y vs z for every grain at the same snapshots, each with the
                             least-squares fit A sin(2 pi z / L + phi) + c (k fixed)
  modes.png                  |mode| at k = 2 pi / L of n, T, u_x, u_z vs collisions for every run
                             (thermal units), noise floors, and from each run's departure point
                             the theory's linear growth (thick
                             solid, in the run's colour) and the measured rate (thick dashed)
  density_z.png              density profile along z at the snapshots, with the extrema of the
                             fitted u_x(z)
  report.md, figures.json

report.md also has, from the "modes" block of every run in reproduce.json (granshear modes,
docs/modes.md), which mode departs from its noise floor first, its measured rate, and the
theory's eigenvalue and transient gain next to it (modes_plots.modes_report_lines).

Snapshot choice (explained in the report): the production T series of the reference run is
smoothed by a centred moving average whose width comes from the series itself (half the
autocorrelation time of the detrended series, at least 3 samples); minima of the smoothed
series with a prominence (scipy.signal.find_peaks) above max(10 % of the median T, 5 x the noise
of the smoothed series) are the cycle boundaries; a cycle is two successive such minima with a
maximum between them that clears the same threshold on both sides. Of the cycles found, the one
whose four phase targets 0, 1/4, 1/2, 3/4 (linear in collisions between the minima) are best
served by distinct snapshots is chosen (ties: the larger temperature excursion, then the
earlier). No cycle: four snapshots spread evenly over the production, and the report says so.

Missing or unfinished runs are skipped or used as far as they go, with a note; the script does not
fail on them. Exit status 2 if DIR/reproduce.json is missing or unreadable.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granshear import modes_plots, plot_run, rundir  # noqa: E402

DPI = 110
LABELS = "abcd"
PHASES = (0.0, 0.25, 0.5, 0.75)
REL_THRESHOLD = 0.10      # cycle excursion: at least 10 % of the median T ...
NOISE_MULTIPLE = 5.0      # ... and 5 x the noise of the smoothed series
RUN_COLORS = ["tab:green", "tab:red", "tab:blue", "tab:purple", "tab:orange", "tab:brown",
              "tab:pink", "tab:olive"]
MODE_PANELS = ("n", "T", "ux", "uz")


# ---------------------------------------------------------------------------------------------
# Loading


class Run:
    """One entry of reproduce.json with its run directory loaded (as far as it exists)."""

    def __init__(self, root: Path, entry: dict, index: int):
        self.entry = entry
        self.index = index
        self.name = str(entry.get("name", f"run{index}"))
        self.dir = root / entry.get("dir", f"runs/{self.name}")
        self.color = RUN_COLORS[index % len(RUN_COLORS)]
        self.ts = None
        self.problem = None  # why the run cannot be used at all
        self.note = None     # e.g. unfinished
        self.snaps = []
        try:
            if not self.dir.is_dir():
                raise rundir.RunDirError(f"run directory {self.rel()} does not exist")
            ts = rundir.read_timeseries(self.dir)
            if rundir.n_rows(ts) == 0:
                raise rundir.RunDirError(f"{self.rel()}/timeseries.csv has no complete rows")
            self.ts = ts
        except rundir.RunDirError as e:
            self.problem = str(e).replace(str(root) + "/", "")
            return
        # Production = the last stage of the run directory. Its start, in the collisions
        # column: the previous stage's last sample (a stage ends with a sample at its collision
        # count), or, for a run directory holding only the production, one sample interval
        # before the first sample (0 if that is within half an interval of 0).
        rows = plot_run.last_stage_rows(ts)
        c = ts["collisions"]
        self.rows = rows
        first = rows.start
        dc = plot_run.sample_interval(ts) or 0.0
        if first > 0:
            self.c0 = float(c[first - 1])
        else:
            self.c0 = float(c[0] - dc)
            if abs(self.c0) <= 0.5 * dc or self.c0 < 0:
                self.c0 = 0.0
        names = rundir.stage_names(self.dir)
        last_name = names[-1] if names else None
        snaps = [s for s in rundir.list_snapshots(self.dir) if np.isfinite(s.collisions)]
        if last_name is not None and any(s.stage == last_name for s in snaps):
            self.snaps = [s for s in snaps if s.stage == last_name]
        else:
            self.snaps = [s for s in snaps if s.collisions > self.c0 or
                          (first == 0 and s.collisions >= self.c0)]
        self.done = float(c[rows.stop - 1] - self.c0)

    def rel(self):
        return f"runs/{self.dir.name}"

    @property
    def ok(self):
        return self.ts is not None

    def get(self, k, default=None):
        v = self.entry.get(k, default)
        return default if v is None else v

    def x(self):
        """Collisions since the start of production, of the production rows."""
        return self.ts["collisions"][self.rows] - self.c0

    def col(self, name):
        return self.ts[name][self.rows] if name in self.ts else None

    def label(self):
        N, a = self.entry.get("N"), self.entry.get("alpha")
        if N is not None and a is not None:
            return f"N = {N}, $\\alpha$ = {a:g}"
        return self.name


def load(root: Path):
    path = root / "reproduce.json"
    try:
        rj = json.loads(path.read_text())
    except OSError as e:
        raise SystemExit(f"reproduce_figures: {path}: cannot read ({e.strerror or e})")
    except ValueError as e:
        raise SystemExit(f"reproduce_figures: {path}: not valid JSON ({e})")
    runs = [Run(root, e, i) for i, e in enumerate(rj.get("runs") or []) if isinstance(e, dict)]
    for r in runs:
        # The N = 500 production has its own length (production_collisions_N500, issue 9).
        prod = rj.get("production_collisions")
        if r.entry.get("N") == 500 and rj.get("production_collisions_N500") is not None:
            prod = rj.get("production_collisions_N500")
        if r.ok and isinstance(prod, (int, float)) and prod > 0:
            dc = plot_run.sample_interval(r.ts) or 0
            if r.done + 0.5 * dc < prod:
                r.note = (f"unfinished: {plot_run.fmt_count(r.done)} of "
                          f"{plot_run.fmt_count(float(prod))} production collisions "
                          "in timeseries.csv")
    return rj, runs


def reference_run(runs):
    """The run whose cycle and snapshots make figures 1-3: N13500_alpha0.7 by name, else the
    largest-N run at alpha 0.7, else the first usable run with snapshots."""
    usable = [r for r in runs if r.ok and r.snaps]
    for r in usable:
        if r.name == "N13500_alpha0.7":
            return r, None
    a07 = [r for r in usable if r.entry.get("alpha") is not None
           and abs(float(r.entry["alpha"]) - 0.7) < 1e-9]
    if a07:
        r = max(a07, key=lambda r: r.entry.get("N") or 0)
        return r, f"N13500_alpha0.7 is not available; the snapshots are taken from {r.name}"
    if usable:
        return usable[0], (f"N13500_alpha0.7 is not available; the snapshots are taken from "
                           f"{usable[0].name}")
    return None, "no run with snapshots is available: figures 2, 3 and density_z are not made"


# ---------------------------------------------------------------------------------------------
# Temperature cycle and snapshot choice


def autocorrelation_time(y):
    """First lag at which the autocorrelation of the linearly detrended series drops below 1/e
    (in samples; at least 1)."""
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    n = len(y)
    if n < 4:
        return 1
    t = np.arange(n)
    p = np.polyfit(t, y, 1)
    r = y - np.polyval(p, t)
    r = r - r.mean()
    var = np.dot(r, r)
    if var <= 0:
        return 1
    f = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n] / var
    below = np.where(acf < math.exp(-1))[0]
    return int(below[0]) if len(below) else n


def find_cycles(x, T):
    """Temperature cycles of a series (see the module doc). Returns (cycles, diagnostics):
    cycles = [dict(i0, i1, imax, c0, c1, rise)], diagnostics = dict(smoothing_samples,
    threshold, noise, autocorrelation_samples, minima)."""
    from scipy.signal import find_peaks

    x = np.asarray(x, dtype=float)
    T = np.asarray(T, dtype=float)
    good = np.isfinite(x) & np.isfinite(T)
    x, T = x[good], T[good]
    n = len(T)
    diag = dict(samples=n)
    if n < 12:
        diag["reason"] = f"only {n} samples"
        return [], diag
    tau = autocorrelation_time(T)
    w = max(3, int(tau // 2) | 1)
    w = min(w, max(3, (n // 8) | 1))
    Ts = rundir.smooth(T, w)
    resid = T - Ts
    noise = float(np.nanstd(resid)) / math.sqrt(w)
    medT = float(np.nanmedian(T))
    thr = max(REL_THRESHOLD * abs(medT), NOISE_MULTIPLE * noise)
    diag.update(autocorrelation_samples=tau, smoothing_samples=w, noise=noise, median_T=medT,
                threshold=thr)
    mins, _ = find_peaks(-Ts, prominence=thr)
    diag["minima"] = [float(x[i]) for i in mins]
    cycles = []
    for i0, i1 in zip(mins[:-1], mins[1:]):
        imax = i0 + int(np.nanargmax(Ts[i0:i1 + 1]))
        rise = min(Ts[imax] - Ts[i0], Ts[imax] - Ts[i1])
        if rise >= thr:
            cycles.append(dict(i0=int(i0), i1=int(i1), imax=int(imax), c0=float(x[i0]),
                               c1=float(x[i1]), c_max=float(x[imax]), rise=float(rise),
                               T_min=float(Ts[i0]), T_max=float(Ts[imax])))
    if not cycles:
        diag["reason"] = (f"no two successive minima of the smoothed T with an excursion above "
                          f"{thr:.3g} between them")
    return cycles, diag


PHASE_TOLERANCE = 0.125  # a snapshot serves a phase target if within 1/8 of a period of it


def choose_for_cycle(cyc, snaps_x):
    """For the phase targets of a cycle, the nearest distinct snapshots (indices into snaps_x)
    and their phase errors (in periods)."""
    c0, c1 = cyc["c0"], cyc["c1"]
    P = c1 - c0
    chosen = []
    for ph in PHASES:
        target = c0 + ph * P
        order = np.argsort(np.abs(np.asarray(snaps_x) - target))
        j = next((int(k) for k in order if int(k) not in chosen), None)
        if j is None:
            break
        chosen.append(j)
    err = [abs(snaps_x[j] - (c0 + ph * P)) / P for j, ph in zip(chosen, PHASES)]
    return chosen, err


def circular_distance(a, b):
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def pick_snapshots(ref: Run):
    """Choose the four snapshots (a)-(d). Returns a dict:
      mode     "cycle"  : one cycle sampled by four distinct snapshots within 1/8 period of
                          phases 0, 1/4, 1/2, 3/4;
               "folded" : the snapshots are too sparse for one cycle: each snapshot gets the phase
                          it has in the cycle containing it, and the snapshots nearest to the four
                          phases are taken (from different cycles);
               "spread" : no cycle: four snapshots spread evenly over the production;
      cycle    the cycle used (mode "cycle") or None; cycles: all cycles found;
      picked   [dict(label, target_phase, phase, info, cycle)] in label order;
      diag, notes.
    """
    notes = []
    x = ref.x()
    T = ref.col("T")
    cycles, diag = find_cycles(x, T)
    diag["cycles_found"] = len(cycles)
    sx = [s.collisions - ref.c0 for s in ref.snaps]
    out = dict(mode="spread", cycle=None, cycles=cycles, picked=[], diag=diag, notes=notes)
    # 1. one well-sampled cycle
    best = None
    for cyc in cycles:
        chosen, err = choose_for_cycle(cyc, sx)
        if len(chosen) < len(PHASES) or max(err) > PHASE_TOLERANCE:
            continue
        key = (-max(err), cyc["rise"], -cyc["c0"])
        if best is None or key > best[0]:
            best = (key, cyc, chosen, err)
    if best is not None:
        _, cyc, chosen, err = best
        P = cyc["c1"] - cyc["c0"]
        out.update(mode="cycle", cycle=cyc, picked=[
            dict(label=lab, target_phase=ph, phase=(sx[j] - cyc["c0"]) / P, info=ref.snaps[j],
                 cycle=cyc) for lab, ph, j in zip(LABELS, PHASES, chosen)])
        return out
    # 2. phase folding over the cycles that contain snapshots
    if cycles:
        ph_of = {}
        for j, xs in enumerate(sx):
            for cyc in cycles:
                if cyc["c0"] <= xs < cyc["c1"]:
                    ph_of[j] = ((xs - cyc["c0"]) / (cyc["c1"] - cyc["c0"]), cyc)
                    break
        if len(ph_of) >= len(PHASES):
            chosen = []
            for ph in PHASES:
                j = min((j for j in ph_of if j not in chosen),
                        key=lambda j: (circular_distance(ph_of[j][0], ph), j))
                chosen.append(j)
            err = [circular_distance(ph_of[j][0], ph) for j, ph in zip(chosen, PHASES)]
            out.update(mode="folded", picked=[
                dict(label=lab, target_phase=ph, phase=ph_of[j][0], info=ref.snaps[j],
                     cycle=ph_of[j][1]) for lab, ph, j in zip(LABELS, PHASES, chosen)])
            P = np.median([c["c1"] - c["c0"] for c in cycles])
            dsnap = np.median(np.diff(sx)) if len(sx) > 1 else float("nan")
            notes.append(
                f"the snapshots ({plot_run.fmt_count(dsnap)} collisions apart) are too sparse to "
                f"sample a single temperature cycle (median period {plot_run.fmt_count(P)} "
                "collisions), so each snapshot was given its phase within the cycle that "
                "contains it and (a)-(d) are the snapshots nearest to phases 0, 1/4, 1/2, 3/4, "
                "taken from different cycles (phase folding)")
            if max(err) > PHASE_TOLERANCE:
                notes.append(f"even so, the chosen snapshots miss their phase targets by up to "
                             f"{max(err):.2f} of a period")
            return out
        notes.append(f"{len(cycles)} temperature cycle(s) found, but fewer than four snapshots "
                     "lie inside them")
    spread = plot_run.spread(ref.snaps, 4)
    out["picked"] = [dict(label=lab, target_phase=None, phase=None, info=s, cycle=None)
                     for lab, s in zip(LABELS, spread)]
    return out


# ---------------------------------------------------------------------------------------------
# Figures


def fig1(runs, ref, choice, out, figures=None):
    """fig1_temperature.png; the Figure goes to figures['fig1'] if a dict is given."""
    first3 = [r for r in runs if r.index < 3]
    rest = [r for r in runs if r.index >= 3]
    mode = choice["mode"] if ref is not None else "spread"
    zoom = mode in ("cycle", "folded") and ref is not None and ref.ok
    nrow = 3 if zoom else 2
    fig, axes = plt.subplots(nrow, 1, figsize=(10, 3.1 * nrow + 0.6), squeeze=False)
    axes = axes[:, 0]
    scale_max = max([float(np.nanmax(r.x())) for r in runs if r.ok] + [1.0])
    scale, xl = plot_run.collisions_scale(scale_max)
    xl = xl.replace("collisions", "collisions since the start of production")
    for ax, group in ((axes[0], first3), (axes[1], rest)):
        for r in group:
            if not r.ok:
                continue
            ax.plot(r.x() / scale, r.col("T"), color=r.color, lw=0.9, label=r.label())
        if (group is rest and ref is not None and ref.ok and ref not in rest
                and any(r.ok for r in rest)):
            ax.plot(ref.x() / scale, ref.col("T"), color="0.65", lw=0.7, zorder=0,
                    label=ref.label() + " (for scale)")
        missing = [r.name for r in group if not r.ok]
        if missing:
            ax.text(0.99, 0.02, "not available: " + ", ".join(missing), transform=ax.transAxes,
                    ha="right", va="bottom", fontsize=7, color="0.4")
        ax.set_ylabel(plot_run.T_LABEL)
        ax.set_xlabel(xl + " (C)")
        ax.margins(y=0.12)  # room for the (a)-(d) labels above their triangles
        ax.grid(alpha=0.3)
    picked = choice["picked"] if ref is not None else []
    # Collisions per grain on top, for the largest N of the panel (the N = 500 run of the top
    # panel has 27 times as many per grain at the same C).
    for ax, group in ((axes[0], first3), (axes[1], rest)):
        Ns = [r.get("N") for r in group if r.ok and isinstance(r.get("N"), (int, float))]
        if not Ns:
            continue
        Nmax, Nmin = max(Ns), min(Ns)
        lab = f"collisions per grain $2C/N$ for N = {Nmax:g}"
        if Nmin != Nmax:
            lab += f"; for N = {Nmin:g} multiply by {Nmax / Nmin:.3g}"
        plot_run.add_per_grain_axis(ax, Nmax, scale, label=lab)

    def mark(ax, xs, Ts, lab):
        ax.plot(xs, Ts, zorder=5, **plot_run.SNAPSHOT_MARK)
        ax.annotate(f"({lab})", (xs, Ts), textcoords="offset points", xytext=(0, 7),
                    ha="center", fontsize=8, zorder=6)

    if ref is not None and ref.ok and ref in first3 + rest:
        ax = axes[0] if ref in first3 else axes[1]
        x, T = ref.x(), ref.col("T")
        if mode == "cycle":
            cyc = choice["cycle"]
            ax.axvspan(cyc["c0"] / scale, cyc["c1"] / scale, color="gold", alpha=0.35, lw=0,
                       label="chosen cycle")
        for p in picked:
            xs = p["info"].collisions - ref.c0
            j = int(np.argmin(np.abs(x - xs)))
            mark(ax, xs / scale, T[j], p["label"])
    if zoom:
        ax = axes[2]
        x, T = ref.x(), ref.col("T")
        if mode == "cycle":
            cyc = choice["cycle"]
            P = cyc["c1"] - cyc["c0"]
            lo, hi = cyc["c0"] - 0.5 * P, cyc["c1"] + 0.5 * P
            zs, zl = plot_run.collisions_scale(hi)
            sel = (x >= lo) & (x <= hi)
            ax.plot(x[sel] / zs, T[sel], color=ref.color, lw=1.1, marker=".", ms=3,
                    label=ref.label())
            ax.axvspan(cyc["c0"] / zs, cyc["c1"] / zs, color="gold", alpha=0.35, lw=0,
                       label="chosen cycle (between two\nminima of the smoothed T)")
            for p in picked:
                xs = p["info"].collisions - ref.c0
                j = int(np.argmin(np.abs(x - xs)))
                mark(ax, xs / zs, T[j], p["label"])
            ax.set_xlabel(zl.replace("collisions", "collisions since the start of production") +
                          " (C)")
            ax.set_title("zoom on the chosen temperature cycle", fontsize=8.5)
        else:
            for k, cyc in enumerate(choice["cycles"]):
                sel = (x >= cyc["c0"]) & (x <= cyc["c1"])
                ph = (x[sel] - cyc["c0"]) / (cyc["c1"] - cyc["c0"])
                ax.plot(ph, T[sel], color="0.55", lw=0.6, alpha=0.6,
                        label="each cycle of " + ref.name if k == 0 else None)
            for p in picked:
                xs = p["info"].collisions - ref.c0
                j = int(np.argmin(np.abs(x - xs)))
                mark(ax, p["phase"], T[j], p["label"])
            ax.set_xlim(0, 1)
            ax.set_xlabel("phase within the temperature cycle (0 and 1: minima of the smoothed T)")
            ax.set_title("phase-folded temperature cycles; snapshots (a)-(d) at their phases",
                         fontsize=8.5)
        ax.set_ylabel(plot_run.T_LABEL)
        ax.grid(alpha=0.3)
    fig.suptitle("Temperature against collisions; (a)-(d): the snapshots of figures 2 and 3 "
                 "and density_z", fontsize=9.5)
    if not any(r.ok for r in rest):
        axes[1].text(0.5, 0.5, "fourth run not available", transform=axes[1].transAxes,
                     ha="center")
    for k, ax in enumerate(axes):
        h, lab = ax.get_legend_handles_labels()
        if picked and (k == 2 or (k == (0 if ref in first3 else 1))):
            h.append(plot_run.snapshot_legend_handle())
            lab.append("(a)-(d): snapshots of\nfigures 2, 3, density_z")
        if h:
            # outside the axes, on the right: the legend hides no curve
            ax.legend(h, lab, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
                      frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    fig.savefig(out / "fig1_temperature.png", dpi=DPI)
    plt.close(fig)
    if figures is not None:
        figures["fig1"] = fig


def snapshot_axes(n=4):
    return plt.subplots(2, 2, figsize=(8, 6.8), squeeze=False, sharex=True, sharey=True)


def snap_title(lab, ph, s, ref, phase_actual):
    t = f"({lab}) {plot_run.fmt_count(s.collisions - ref.c0)} coll."
    if ph is not None and phase_actual is not None:
        t += f", phase {phase_actual:.2f} (target {ph:.2f})"
    return t


def figs_snapshots(ref, picked, vth0, out):
    """fig2, fig3 and density_z; returns per-snapshot records for figures.json."""
    f2, a2 = snapshot_axes()
    f3, a3 = snapshot_axes()
    f4, a4 = snapshot_axes()
    prof = rundir.read_profiles(ref.dir)
    dt = plot_run.sample_interval(ref.ts)
    records = []
    n_used = 0
    for i, pk in enumerate(picked):
        lab, ph, info, phase_actual = pk["label"], pk["target_phase"], pk["info"], pk["phase"]
        s = plot_run.load_snapshot(info)
        if s is None:
            records.append(dict(label=lab, file=str(info.path), error="unreadable"))
            continue
        n_used += 1
        title = snap_title(lab, ph, s, ref, phase_actual)
        ax = a2.flat[i]
        plot_run.panel_vx_vs_y(ax, s, v_unit=vth0)
        ax.set_title(title, fontsize=8.5)
        ax = a3.flat[i]
        fit = plot_run.panel_peculiar_vx_vs_z(ax, s, v_unit=vth0)
        ax.set_title(title, fontsize=8.5)
        if fit["ok"]:
            ax.text(0.98, 0.97, f"$A$ = {fit['A']:.3g} $v_0$, $\\phi$ = {fit['phi']:.2f}",
                    transform=ax.transAxes, ha="right", va="top", fontsize=7,
                    bbox=dict(fc="white", ec="none", alpha=0.8))
        ax = a4.flat[i]
        src = plot_run.panel_density_z(ax, s, prof, fit, 0.5 * dt if dt else None)
        # clustering at the extrema of u_x: density weighted with -cos(2(kz + phi)) (+1 at both
        # extrema of sin(kz + phi), -1 at its nodes), times 2 = the amplitude of that harmonic.
        clus = None
        if fit["ok"]:
            z = s.pos[:, 2]
            clus = float(2 * np.mean(-np.cos(2 * (fit["k"] * z + fit["phi"]))))
            ax.text(0.02, 0.03, "excess at $u_x$ extrema: %+.3f" % clus, transform=ax.transAxes,
                    fontsize=7, va="bottom", bbox=dict(fc="white", ec="none", alpha=0.8))
        ax.set_title(title, fontsize=8.5)
        T_now = None
        j = int(np.argmin(np.abs(ref.ts["collisions"] - s.collisions)))
        T_now = float(ref.ts["T"][j])
        records.append(dict(
            label=lab, target_phase=ph, phase=phase_actual, collisions=s.collisions,
            collisions_since_production=s.collisions - ref.c0, time=s.time,
            file=str(info.path.relative_to(ref.dir.parent.parent)) if ref.dir.parent.parent in
            info.path.parents else str(info.path), T_at_snapshot=T_now,
            fit=dict(A=fit["A"] * vth0 if fit["ok"] else None,
                     A_over_vth0=fit["A"] if fit["ok"] else None,
                     A_over_sqrtT=(fit["A"] * vth0 / math.sqrt(T_now)) if fit["ok"] and T_now
                     and T_now > 0 else None,
                     phi=fit["phi"] if fit["ok"] else None,
                     c_over_vth0=fit["c"] if fit["ok"] else None,
                     residual_rms_over_vth0=fit["residual_rms"] if fit["ok"] else None),
            density_source=src, density_excess_at_ux_extrema=clus))
    for ax in a2.flat[len(picked):]:
        ax.set_visible(False)
    for ax in a3.flat[len(picked):]:
        ax.set_visible(False)
    for ax in a4.flat[len(picked):]:
        ax.set_visible(False)
    for axes in (a2, a3, a4):
        for ax in axes.flat[:len(picked)]:
            ax.label_outer()
    for axes in (a2, a3):
        for row in axes:
            row[0].set_ylabel(r"$v_x / v_0$" if axes is a2 else r"$(v_x - a\,y) / v_0$")
    for row in a4:
        row[0].set_ylabel(r"$n(z) / \bar n$")
    grain = plt.Line2D([], [], **plot_run.GRAIN_HANDLE)
    h, lab = a2.flat[0].get_legend_handles_labels()
    plot_run.legend_below(f2, a2, ncol=2, handles=[grain] + h, labels=["grains"] + lab)
    h, lab = a3.flat[0].get_legend_handles_labels()
    plot_run.legend_below(f3, a3, ncol=3, handles=[grain] + h[:-1] +
                          [plt.Line2D([], [], color="tab:red", lw=1.8)],
                          labels=["grains"] + lab[:-1] +
                          [r"fit $A\sin(2\pi z/L+\phi)+c$ ($A$, $\phi$ in panel)"])
    h, lab = a4.flat[0].get_legend_handles_labels()
    plot_run.legend_below(f4, a4, ncol=2, handles=h,
                          labels=[x.split(" (")[0] if x.startswith("$n(z)") else x
                                  for x in lab])
    sub = (f"{ref.label()}; $v_0$ = $\\sqrt{{T}}$ at the start of production = "
           f"{vth0:.3g} " + plot_run.V_UNIT)
    f2.suptitle(r"$v_x$ against $y$, every grain (" + sub + ")", fontsize=9)
    f3.suptitle(r"peculiar $v_x - a\,y$ against $z$ with $A\sin(2\pi z/L+\phi)+c$" + "\n(" +
                sub + ")", fontsize=9)
    f4.suptitle(f"density along z ({ref.label()}); dashed: extrema of the fitted $u_x(z)$",
                fontsize=9)
    for f, name in ((f2, "fig2_vx_vs_y.png"), (f3, "fig3_peculiar_vx_vs_z.png"),
                    (f4, "density_z.png")):
        f.tight_layout(rect=(0, 0.06, 1, 0.95))
        f.savefig(out / name, dpi=DPI)
        plt.close(f)
    return records, n_used


def growth_line(r: Run, mode, rate, c_dep):
    """(x, amplitude) of A_dep exp(rate (t - t_dep)) from the departure point, in collisions
    since production, using the run's time column; None if not computable."""
    if rate is None or c_dep is None or not np.isfinite(rate):
        return None
    amp, _ = rundir.mode_series(r.ts, mode, 1, thermal_units=True)
    if amp is None:
        return None
    c = r.ts["collisions"][r.rows]
    t = r.ts["time"][r.rows]
    a = amp[r.rows]
    # departure_collisions is in the run's collisions column; accept also "since production".
    if c_dep < c[0] - 1e-9 and (c_dep + r.c0) >= c[0]:
        c_dep = c_dep + r.c0
    if not (c[0] - 1e-9 <= c_dep <= c[-1] + 1e-9):
        return None
    t_dep = float(np.interp(c_dep, c, t))
    ok = np.isfinite(a) & (a > 0)
    if not ok.any():
        return None
    a_dep = float(np.exp(np.interp(c_dep, c[ok], np.log(a[ok]))))
    sel = c >= c_dep
    cc = np.r_[c_dep, c[sel]]
    tt = np.r_[t_dep, t[sel]]
    yy = a_dep * np.exp(rate * (tt - t_dep))
    top = np.nanmax(a[ok]) * 3
    bottom = a_dep / 30
    keep = (yy <= top) & (yy >= bottom)
    # Stop at the first sample outside the plotted range.
    if not keep.all():
        stop = int(np.argmin(keep))
        cc, yy = cc[:max(stop, 2)], yy[:max(stop, 2)]
    return cc - r.c0, yy


def fig_modes(runs, out, figures=None):
    """modes.png (the Figure goes to figures['modes'] if a dict is given). Collisions on a log
    axis: the departure from the floor happens early (within the first per cent of the
    production) and would be invisible on a linear axis that also shows the whole production."""
    fig, axes = plt.subplots(2, 2, figsize=(9, 7.0), sharex=True)
    lines = []
    for ax, f in zip(axes.flat, MODE_PANELS):
        values, floors = [], []
        for r in runs:
            if not r.ok:
                continue
            amp, floor = rundir.mode_series(r.ts, f, 1, thermal_units=True)
            if amp is None:
                continue
            x = r.x()
            a = amp[r.rows]
            good = np.isfinite(a) & (a > 0) & (x > 0)
            ax.plot(x[good], a[good], color=r.color, lw=0.8, label=r.label())
            values.append(a[good])
            fl = floor[r.rows]
            okf = np.isfinite(fl) & (x > 0)
            if okf.any():
                ax.plot(x[okf], fl[okf], color=r.color, ls="--", lw=0.9, alpha=0.9)
                floors.append(fl[okf])
            if r.get("growing_mode") == f:
                c_dep = r.get("departure_collisions")
                # in the run's colour, thick: theory solid and outlined in black, measured
                # dashed, so that they stand out from the run's own (thin) amplitude line
                import matplotlib.patheffects as pe

                edge = [pe.Stroke(linewidth=3.4, foreground="k"), pe.Normal()]
                for key, style, what in (("predicted_growth_rate",
                                          dict(color=r.color, lw=2.0, path_effects=edge),
                                          "theory"),
                                         ("measured_growth_rate",
                                          dict(color=r.color, lw=2.0, ls=(0, (2, 1.5))),
                                          "measured")):
                    gl = growth_line(r, f, r.get(key), c_dep)
                    if gl is not None and np.any(gl[0] > 0):
                        pos = gl[0] > 0
                        ax.plot(gl[0][pos], gl[1][pos], **style)
                        ax.plot(gl[0][pos][0], gl[1][pos][0], "o", color=r.color, mec="k",
                                ms=5)
                        lines.append((r.name, f, what, r.get(key)))
        ax.set_xscale("log")
        ax.set_yscale("log")
        if values and plot_run.clip_log_bottom(ax, np.concatenate(values),
                                               np.concatenate(floors) if floors else None):
            ax.text(0.99, 0.02, "values below $10^{-3}$ floor (e.g. a perfect lattice) "
                    "not shown", transform=ax.transAxes, ha="right", va="bottom",
                    fontsize=6.5, color="0.35")
        ax.set_title(plot_run.FIELD_TITLE[f] + r" at $k = 2\pi/L$", fontsize=8.5)
        ax.set_ylabel(plot_run.FIELD_LABEL[f])
        ax.grid(alpha=0.3, lw=0.4)
    for ax in axes[1]:
        ax.set_xlabel("collisions since the start of production, C")
    h, lab = axes[0, 0].get_legend_handles_labels()
    from matplotlib.lines import Line2D
    import matplotlib.patheffects as pe

    edge = [pe.Stroke(linewidth=3.4, foreground="k"), pe.Normal()]
    h += [Line2D([], [], color="0.3", ls="--", lw=0.9),
          Line2D([], [], color="0.6", lw=2.0, path_effects=edge, marker="o", mfc="0.6",
                 mec="k", ms=5),
          Line2D([], [], color="0.6", lw=2.0, ls=(0, (2, 1.5)))]
    lab += ["noise floor of the run (same colour)",
            r"theory growth $A_{dep}\,e^{\lambda(t-t_{dep})}$ from the departure point (dot), "
            "run colour", "measured growth rate from the same point, run colour"]
    fig.legend(h, lab, loc="lower center", ncol=3, fontsize=7.5, frameon=False)
    fig.suptitle("Fourier amplitudes at $k = 2\\pi/L$ along $z$, thermal units "
                 "(velocities / $\\sqrt{T}$, $T_k$ / T, $n_k$ / $\\bar n$)", fontsize=9)
    fig.tight_layout(rect=(0, 0.1, 1, 0.97))
    fig.savefig(out / "modes.png", dpi=DPI)
    plt.close(fig)
    if figures is not None:
        figures["modes"] = fig
    return lines


# ---------------------------------------------------------------------------------------------
# Report


def fmt(v, spec=".3g", none="–"):
    if v is None:
        return none
    if isinstance(v, bool):
        return "yes" if v else "no"
    if spec == "count":
        return plot_run.fmt_count(float(v)) if isinstance(v, (int, float, np.number)) else str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, float):
        if math.isnan(v):
            return none
        if math.isinf(v):
            return "∞" if v > 0 else "-∞"
        return format(v, spec)
    return str(v)


def predicted_verdict(e):
    N, Nc = e.get("N"), e.get("N_c")
    if N is None or Nc is None:
        return None
    try:
        return "unstable" if float(N) > float(Nc) else "stable"
    except (TypeError, ValueError):
        return None


STUDY = {(500, 0.7): "T constant; no 3-D structure",
         (13500, 0.7): "T rises, then oscillates; u_x(z) sine mode of many thermal velocities, "
                       "comes and goes with the T cycle; grains cluster at its extrema",
         (13500, 0.9): "T constant; no 3-D structure",
         (13500, 0.6): "T variations over 5 times those at alpha = 0.7"}


def comparison_paragraph(rj, runs):
    th = rj.get("theory") or {}
    parts = []
    a, N = th.get("alpha"), th.get("N")
    kc, Nc, ac = th.get("k_c"), th.get("N_c"), th.get("alpha_c")
    n = rj.get("density", 0.25)
    if kc is not None and Nc is not None:
        s = (f"At n σ³ = {fmt(n)} and α = {fmt(a)} the linear theory gives k_c = {fmt(kc, '.4g')} "
             f"(critical wavelength 2π/k_c = {fmt(2 * math.pi / kc, '.4g') if kc else '∞'} σ), "
             f"so a cubic cell is unstable for N > N_c = {fmt(Nc, '.4g')}")
        verdict_at = []
        for Nt in (500, 13500):
            verdict_at.append(f"N = {Nt} is {'unstable' if Nt > Nc else 'stable'}")
        s += ": " + " and ".join(verdict_at) + f" at α = {fmt(a)}."
        parts.append(s)
    if ac is not None and N is not None:
        s = (f"At N = {N} the critical restitution is α_c = {fmt(ac, '.4g')} (unstable below it): "
             f"α = 0.9 is predicted {'stable' if 0.9 > ac else 'unstable'} and α = 0.6 "
             f"{'unstable' if 0.6 < ac else 'stable'}.")
        parts.append(s)
    agree, total, lines = 0, 0, []
    for r in runs:
        e = r.entry
        pv = predicted_verdict(e)
        v = e.get("verdict")
        if not r.ok or v is None:
            lines.append(f"{r.name}: not available")
            continue
        if pv is None:
            lines.append(f"{r.name}: simulation {v} (no theory prediction)")
            continue
        total += 1
        agree += pv == v
        lines.append(f"{r.name}: theory {pv} (N_c = {fmt(e.get('N_c'), '.4g')}), simulation "
                     f"{v}{'' if pv == v else ' — DISAGREES'}")
    if lines:
        parts.append("Simulation verdicts against the theory: " + "; ".join(lines) + ". "
                     + (f"{agree} of {total} available runs agree with the linear theory."
                        if total else ""))
    # A rate is set against the heat-mode eigenvalue only when the mode that grew is one of the
    # fields that branch carries (n, T, u_z). u_x and u_y rise by the transient lift-up of the
    # shear branch, whose eigenvalue never grows: no ratio is like for like there.
    rates, transient = [], []
    for r in runs:
        m, p = r.entry.get("measured_growth_rate"), r.entry.get("predicted_growth_rate")
        mode = r.entry.get("growing_mode")
        if not r.ok or m is None:
            continue
        if mode in ("ux", "uy"):
            transient.append(f"{r.name}: {mode} rises at {fmt(m, '.3g')} per unit time")
        elif p is not None and p != 0:
            rates.append(f"{r.name}: measured {fmt(m, '.3g')} "
                         f"vs predicted {fmt(p, '.3g')} per unit "
                         f"time (ratio {m / p:.2f}, mode {mode})")
    if rates:
        parts.append("Growth rates of the first mode to leave its floor, against the heat-mode "
                     "eigenvalue: " + "; ".join(rates) + ".")
    if transient:
        parts.append("First to leave its floor: " + "; ".join(transient) + ". That is the "
                     "transient lift-up of u_x by the shear (the shear branch's eigenvalue −ν k² "
                     "never grows), not an eigen-instability, so it is not compared with the "
                     "heat-mode rate of the runs table; the section \"Which mode departs from "
                     "noise first\" compares each mode with the theory of its own branch.")
    by = {(r.entry.get("N"), r.entry.get("alpha")): r for r in runs if r.ok}
    r7, r6 = by.get((13500, 0.7)), by.get((13500, 0.6))
    if r7 is not None and r6 is not None:
        s7, s6 = r7.entry.get("T_relative_std"), r6.entry.get("T_relative_std")
        m7, m6 = r7.entry.get("T_mean"), r6.entry.get("T_mean")
        if s7 and s6 and m7 and m6:
            # The study compares the temperature curves of its figure 1, i.e. absolute variations
            # in units of the initial temperature (T0 = 1 here), not relative ones.
            a7, a6 = s7 * m7, s6 * m6
            parts.append(f"Temperature variations: the standard deviation of T over the production "
                         f"(in units of the initial T = 1) is {fmt(a6)} at α = 0.6 and {fmt(a7)} "
                         f"at α = 0.7, a ratio of {a6 / a7:.1f} (relative to the mean: {fmt(s6)} "
                         f"and {fmt(s7)}, ratio {s6 / s7:.2f}). The study reports variations over "
                         "5 times larger at α = 0.6; in absolute terms, as its figure 1 shows "
                         "them, this reproduction "
                         + ("agrees." if a6 / a7 > 5 else "finds a smaller ratio."))
    return "\n\n".join(parts)


def write_report(root, rj, runs, ref, ref_note, choice, picked_records, lines, figures,
                 skipped):
    cyc, diag, notes, mode = choice["cycle"], choice["diag"], choice["notes"], choice["mode"]
    L = []
    quick = bool(rj.get("quick"))
    L.append("# Reproduction: spontaneous 3-D structure in sheared granular flows")
    L.append("")
    L.append("Reproduction of J. F. Lutsko, *Spontaneous development of 3-D structure in sheared "
             "granular flows*, by granshear.")
    L.append("")
    if quick:
        L.append("> **QUICK MODE** (`--quick`): a scaled-down smoke run of the same pipeline. Its "
                 "numbers and figures are **not** the reproduction; run without `--quick` for "
                 "that.")
        L.append("")
    L.append(f"- quick: {'yes' if quick else 'no'}")
    L.append(f"- command: `{rj.get('command', '?')}`")
    L.append(f"- machine: {rj.get('machine', '?')}")
    L.append(f"- version: {rj.get('version', '?')}")
    L.append(f"- density: n σ³ = {fmt(rj.get('density'))}")
    if rj.get("production_collisions_N500") is not None:
        L.append(f"- production length: {fmt(rj.get('production_collisions'), 'count')} collisions "
                 f"per run at N = 13500, {fmt(rj.get('production_collisions_N500'), 'count')} at "
                 "N = 500")
    else:
        L.append(f"- production length: {fmt(rj.get('production_collisions'), 'count')} collisions "
                 "per run")
    if rj.get("every_time") is not None:
        L.append(f"- sampling: every {fmt(rj.get('every_time'))} time units at N = 13500, every "
                 f"{fmt(rj.get('every_time_N500'))} at N = 500 (equally spaced in time)")
    L.append("")
    if rj.get("production_reason"):
        L.append("## Production length")
        L.append("")
        L.append(str(rj["production_reason"]))
        L.append("")
    L.append("## Runs")
    L.append("")
    L.append("| run | N | α | a | T_mean | T rel. std | max \\|u_x,k\\|/√T | growing mode | "
             "departure (coll.) | measured rate | predicted rate (heat mode) | verdict | "
             "theory (N vs N_c) |")
    L.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | --- "
             "| --- |")
    for r in runs:
        e = r.entry
        status = e.get("verdict")
        if not r.ok:
            status = f"{status or '–'} (run missing)"
        elif r.note:
            status = f"{status or '–'} (unfinished)"
        L.append("| " + " | ".join([
            r.name, fmt(e.get("N")), fmt(e.get("alpha")), fmt(e.get("shear_rate"), ".4g"),
            fmt(e.get("T_mean"), ".4g"), fmt(e.get("T_relative_std"), ".3g"),
            fmt(e.get("max_mode_ux"), ".3g"), fmt(e.get("growing_mode")),
            fmt(e.get("departure_collisions"), "count"), fmt(e.get("measured_growth_rate"), ".3g"),
            fmt(e.get("predicted_growth_rate"), ".3g"), status or "–",
            fmt(predicted_verdict(e))]) + " |")
    L.append("")
    L.append("Rates are per unit time, of ln(amplitude). The measured rate is that of the growing "
             "mode, fitted from its departure to 25 % of the largest amplitude of the whole run "
             "(the "
             "section \"Which mode departs from noise first\" fits to 25 % of the first growth "
             "episode's maximum instead, so its rates differ where the mode keeps growing after "
             "that episode); the predicted rate is the theory's heat-mode (instability) "
             "eigenvalue at "
             "k = 2π/L, scaled to the run's mean temperature. The two are like for like only when "
             "the growing mode is n, T or u_z: a u_x that grows first is the shear's transient "
             "lift-up (see \"Which mode departs from noise first\"). The last column is the "
             "theory's verdict (unstable iff N > N_c at the run's α).")
    L.append("")
    if skipped:
        L.append("Runs not (fully) available:")
        L.append("")
        for s in skipped:
            L.append(f"- **{s['name']}**: {s['reason']}")
        L.append("")
    details = [(r.name, r.entry.get("verdict_detail")) for r in runs
               if r.entry.get("verdict_detail")]
    if details:
        L.append("Verdict details:")
        L.append("")
        for nm, dtl in details:
            L.append(f"- {nm}: {dtl}")
        L.append("")
    L.append("## Verdict rule")
    L.append("")
    L.append(str(rj.get("verdict_rule", "(not given in reproduce.json)")))
    if rj.get("every_time") is not None:
        L.append("")
        L.append("The productions are sampled at equal intervals of simulation time, so a "
                 "fraction of the samples is a fraction of the production's duration (not of its "
                 "collisions: the collision rate follows √T, so the hot phases of a cycling run "
                 "hold more collisions per sample than the cold ones).")
    L.append("")
    th = rj.get("theory") or {}
    L.append("## Theory against simulation")
    L.append("")
    L.append(f"Linear stability theory (Enskog / Garzó-Dufty Navier-Stokes hydrodynamics) at "
             f"α = {fmt(th.get('alpha'))}, N = {fmt(th.get('N'))}:")
    L.append("")
    L.append("| k_c | N_c | α_c | shear rate (T = 1) | growth rate at 2π/L (T = 1) |")
    L.append("| ---: | ---: | ---: | ---: | ---: |")
    L.append(f"| {fmt(th.get('k_c'), '.4g')} | {fmt(th.get('N_c'), '.4g')} | "
             f"{fmt(th.get('alpha_c'), '.4g')} | {fmt(th.get('shear_rate'), '.4g')} | "
             f"{fmt(th.get('growth_rate'), '.3g')} |")
    L.append("")
    L.append(comparison_paragraph(rj, runs))
    L.append("")
    L.append("What the study observed, next to this reproduction:")
    L.append("")
    L.append("| N | α | study | here |")
    L.append("| ---: | ---: | --- | --- |")
    for r in runs:
        e = r.entry
        key = (e.get("N"), e.get("alpha"))
        here = (f"{e.get('verdict', '–')}, T rel. std {fmt(e.get('T_relative_std'))}, max "
                f"\\|u_x,k\\|/√T {fmt(e.get('max_mode_ux'))}") if r.ok else "not available"
        L.append(f"| {fmt(e.get('N'))} | {fmt(e.get('alpha'))} | {STUDY.get(key, '–')} | "
                 f"{here} |")
    L.append("")
    # Mode by mode (issue 9): the "modes" block of every run in reproduce.json.
    L.extend(modes_plots.modes_report_lines(rj.get("runs", [])))
    L.append("## Snapshot choice")
    L.append("")
    if ref is None:
        L.append(ref_note or "No snapshots available.")
    else:
        if ref_note:
            L.append(f"**Note:** {ref_note}.")
            L.append("")
        L.append(f"Snapshots (a)-(d) are from **{ref.name}**. Method: the production temperature "
                 f"series is smoothed by a centred moving average of width w samples, with w "
                 f"half the autocorrelation time of the detrended series (at least 3; here "
                 f"autocorrelation time {diag.get('autocorrelation_samples', '–')} samples, "
                 f"w = {diag.get('smoothing_samples', '–')}). Minima of the smoothed series with "
                 f"a prominence above max({REL_THRESHOLD:.0%} of the median T, "
                 f"{NOISE_MULTIPLE:g} × the noise of the smoothed series) = "
                 f"{fmt(diag.get('threshold'))} bound the cycles; a cycle is two successive such "
                 "minima with a maximum between them that clears the same threshold on both "
                 "sides. Of the cycles found, the one whose phases 0, 1/4, 1/2, 3/4 (linear in "
                 "collisions from one minimum to the next) are best matched by distinct snapshot "
                 "files is used (ties: larger excursion, then earlier). The threshold is "
                 "physical (a 10 % temperature excursion is far above the steady-state noise of "
                 "the stable runs) and the smoothing comes from the data, so nothing is tuned "
                 "per run.")
        L.append("")
        if mode == "cycle":
            L.append(f"Cycle used: from {fmt(cyc['c0'], 'count')} to {fmt(cyc['c1'], 'count')} "
                     f"collisions since the start of production (period "
                     f"{fmt(cyc['c1'] - cyc['c0'], 'count')} collisions; "
                     f"smoothed T from {cyc['T_min']:.3g} up to {cyc['T_max']:.3g}); "
                     f"{diag.get('cycles_found', 0)} cycle(s) found in total. The four snapshots "
                     "lie within 1/8 of a period of their phase targets.")
        elif mode == "folded":
            per = [c["c1"] - c["c0"] for c in choice["cycles"]]
            L.append(f"{len(per)} temperature cycles were found (period "
                     f"{fmt(float(np.min(per)), 'count')} to {fmt(float(np.max(per)), 'count')}, "
                     f"median {fmt(float(np.median(per)), 'count')} collisions), but no single "
                     "cycle holds four snapshots near its phases 0, 1/4, 1/2, 3/4. **The "
                     "snapshots are therefore phase-folded**: each is given its phase within the "
                     "cycle containing it, and (a)-(d) are the snapshots nearest to the four "
                     "phases, from different cycles (bottom panel of figure 1).")
        elif choice["cycles"]:
            L.append(f"{len(choice['cycles'])} temperature cycle(s) were found in {ref.name}, "
                     "but fewer than four snapshots lie inside them: **the four snapshots are "
                     "spread evenly over the production run** (first to last snapshot), not "
                     "over a temperature cycle.")
        else:
            L.append(f"**No temperature cycle was found** in {ref.name} "
                     f"({diag.get('reason', 'no usable cycle')}): the four snapshots are instead "
                     "spread evenly over the production run (first to last snapshot), not over "
                     "a temperature cycle.")
        L.append("")
        for n in notes:
            L.append(f"- {n}")
        if notes:
            L.append("")
        L.append("| | file | collisions since production | phase (target) | T | fitted A / v_0 |"
                 " A / √T | φ | density excess at u_x extrema |")
        L.append("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        for p in picked_records:
            if "error" in p:
                L.append(f"| ({p['label']}) | {p['file']} | unreadable | | | | | | |")
                continue
            ph = (f"{p['phase']:.2f} ({p['target_phase']:.2f})" if p.get("phase") is not None
                  else "–")
            fit = p["fit"]
            L.append(f"| ({p['label']}) | `{p['file']}` | "
                     f"{fmt(p['collisions_since_production'], 'count')} "
                     f"| {ph} | {fmt(p.get('T_at_snapshot'))} | {fmt(fit['A_over_vth0'])} | "
                     f"{fmt(fit['A_over_sqrtT'])} | {fmt(fit['phi'], '.2f')} | "
                     f"{fmt(p.get('density_excess_at_ux_extrema'), '+.3f')} |")
        L.append("")
        L.append("v_0 is the initial thermal velocity √T at the start of production. The fit is "
                 "the linear least-squares fit of A sin(2π z/L + φ) + c to the peculiar v_x of "
                 "every grain, with the wavevector fixed at 2π/L. The density excess is "
                 "2⟨−cos 2(kz + φ)⟩ over the grains: positive when grains gather at both "
                 "extrema of the fitted u_x(z) (pure noise: ±2/√N).")
        L.append("")
    L.append("## Figures")
    L.append("")
    for f in figures:
        L.append(f"### {f['title']}")
        L.append("")
        L.append(f"![{f['title']}]({f['file']})")
        L.append("")
        L.append(f["what"])
        L.append("")
    if lines:
        L.append("Growth lines drawn in modes.png: " + "; ".join(
            f"{n} {m} {w} rate {fmt(v)}" for n, m, w, v in lines) + ".")
        L.append("")
    L.append("figures.json lists the choices made for these figures (cycle, snapshots, fits).")
    L.append("")
    (root / "report.md").write_text("\n".join(L))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="reproduce_figures",
                                 description="Figures and report.md of a reproduction directory")
    ap.add_argument("dir", help="reproduction directory (holds reproduce.json and runs/)")
    a = ap.parse_args(argv)
    root = Path(a.dir).resolve()
    if not (root / "reproduce.json").is_file():
        print(f"reproduce_figures: {root}/reproduce.json not found (run granshear reproduce "
              "first)", file=sys.stderr)
        return 2
    try:
        rj, runs = load(root)
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    plot_run.style()
    skipped = []
    for r in runs:
        if not r.ok:
            skipped.append(dict(name=r.name, reason=f"missing: {r.problem}"))
            print(f"reproduce_figures: skipping {r.name}: {r.problem}", file=sys.stderr)
        elif r.note:
            skipped.append(dict(name=r.name, reason=r.note + " (plotted as far as it goes)"))
    ref, ref_note = reference_run(runs)
    choice = dict(mode="spread", cycle=None, cycles=[], picked=[], diag={}, notes=[])
    if ref is not None:
        choice = pick_snapshots(ref)
    notes = choice["notes"]
    picked = choice["picked"]
    figures = []
    fig1(runs, ref, choice, root)
    figures.append(dict(file="fig1_temperature.png", title="Figure 1: temperature",
                        runs=[r.name for r in runs if r.ok],
                        what="T (relative to the imposed profile a y) against collisions since "
                             "the start of production. Top: the first three runs; middle: the "
                             "fourth, with the reference run in grey for scale. Triangles "
                             "(a)-(d): the snapshot times. Bottom (when a temperature cycle was "
                             "found): a zoom on the chosen cycle (shaded), or, when the "
                             "snapshots are too sparse for one cycle, T of every cycle against "
                             "its phase with the snapshots at their phases."))
    records = []
    if ref is not None and picked:
        vth0 = ref.entry.get("initial_thermal_velocity")
        if not vth0 or not np.isfinite(vth0) or vth0 <= 0:
            T0 = ref.col("T")
            vth0 = float(math.sqrt(T0[np.isfinite(T0)][0])) if np.isfinite(T0).any() else 1.0
            notes.append("initial_thermal_velocity missing in reproduce.json: v_0 = √T of the "
                         "first production sample")
        records, n_used = figs_snapshots(ref, picked, vth0, root)
        if n_used:
            figures += [
                dict(file="fig2_vx_vs_y.png", title="Figure 2: v_x against y", runs=[ref.name],
                     what="v_x of every grain against y at the four snapshots, in units of the "
                          "initial thermal velocity v_0; the line is the imposed profile a y."),
                dict(file="fig3_peculiar_vx_vs_z.png", title="Figure 3: v_x − a y against z",
                     runs=[ref.name],
                     what="Peculiar v_x − a y of every grain against z at the four snapshots, "
                          "with bin means (open circles) and the least-squares fit "
                          "A sin(2π z/L + φ) + c (red), wavevector fixed at 2π/L."),
                dict(file="density_z.png", title="Density along z", runs=[ref.name],
                     what="Density profile n(z)/n̄ at the four snapshots (profiles.csv sample at "
                          "the snapshot, else binned from it); grey band: Poisson noise of a "
                          "bin; dashed: maximum and minimum of the fitted u_x(z) — clustering "
                          "shows as density peaks at those lines.")]
    lines = fig_modes(runs, root)
    figures.append(dict(file="modes.png", title="Mode amplitudes",
                        runs=[r.name for r in runs if r.ok],
                        what="Amplitudes at k = 2π/L along z of density (relative), temperature "
                             "(/T), u_x and u_z (/√T) for every run, with their noise floors "
                             "(dashed, 2/√N, 2√(2/3)/√N). From each run's departure point (dot) "
                             "the theory's linear growth A_dep exp(rate (t − t_dep)) is drawn "
                             "(solid), converted to collisions with the run's time column, and "
                             "the measured rate (dotted)."))
    cyc = choice["cycle"]
    cycles = choice["cycles"]
    diag = choice["diag"]
    periods = [c["c1"] - c["c0"] for c in cycles]
    fj = dict(
        reference_run=ref.name if ref else None, reference_note=ref_note,
        cycle=dict(found=bool(cycles), selection=choice["mode"],
                   method="moving-average smoothing (width = half the autocorrelation time, "
                          ">= 3 samples), minima with prominence >= max(10% of the median T, "
                          "5 x the noise of the smoothed series), a cycle = two successive "
                          "minima with a maximum clearing that threshold on both sides",
                   chosen=({k: v for k, v in cyc.items() if k not in ("i0", "i1", "imax")}
                           if cyc else None),
                   period_collisions=((cyc["c1"] - cyc["c0"]) if cyc else
                                      (float(np.median(periods)) if periods else None)),
                   cycles=[dict(start=c["c0"], end=c["c1"], rise=c["rise"]) for c in cycles],
                   diagnostics=diag),
        snapshots=records, figures=figures, growth_lines=[
            dict(run=n, mode=m, kind=w, rate=v) for n, m, w, v in lines],
        runs_skipped=skipped, notes=notes)
    (root / "figures.json").write_text(json.dumps(_clean(fj), indent=2, default=_json_default)
                                       + "\n")
    write_report(root, rj, runs, ref, ref_note, choice, records, lines, figures, skipped)
    for f in figures:
        print(root / f["file"])
    print(root / "report.md")
    print(root / "figures.json")
    return 0


def _clean(o):
    """NaN / inf -> None (JSON has neither), recursively."""
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if np.isfinite(o) else None
    if isinstance(o, np.integer):
        return int(o)
    return o


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return None if not np.isfinite(o) else float(o)
    if isinstance(o, Path):
        return str(o)
    return str(o)


if __name__ == "__main__":
    sys.exit(main())
