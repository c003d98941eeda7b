"""Plots of `granshear modes` (modes.json), and the modes lines of the reproduction report.

    python -m granshear.modes_plots OUT_DIR

reads OUT_DIR/modes.json (written by `granshear modes`) and writes, in OUT_DIR:

  correlation_m<m>.png  every element C_ab(t) of the 5 x 5 time-correlation matrix at k_m: the
                        simulation (line, shaded +-1 error), the theory G(t) C(0) at the run's
                        state (measured T, the run's shear rate; solid) and at the energy-balance
                        state at the same T (dashed). Each panel
                        shows the part the z -> -z symmetry allows (Re, or Im where exactly one
                        index is u_z), divided by sqrt(|C_aa(0) C_bb(0)|).
  branches.png          fitted decay rates gamma and frequencies omega against the theory's
                        (-Re lambda, -Im lambda), every m and branch.
  lift_up.png           the lift-up response R(t) with its error band against -a t, per m.
  growth.png            |A_f(k_m)| against time with the noise floor, 3 floors and the fitted
                        growth lines, per m.

For the reproduction report (`granshear reproduce`): `modes_report_lines(runs)` returns markdown
lines (a table: which mode departs from noise first in each run, its measured rate, and the
theory's eigenvalue and transient gain next to it), from the `modes` block that
`analysis::reproduce_modes_block` puts in every run of reproduce.json.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path


class NotMade(str):
    """Returned by a plot function instead of a file name: why the plot was not made."""


TIME_LABEL = r"lag $t$ / ($\sigma\sqrt{m/T_0}$)"
FIELDS = ["n", "T", "ux", "uy", "uz"]
LABEL = {"n": "n", "T": "T", "ux": "u_x", "uy": "u_y", "uz": "u_z"}


def _arr(v):
    import numpy as np
    return np.array([math.nan if x is None else x for x in v], dtype=float)


def plot_correlations(mode, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    c = mode.get("correlation")
    if not c:
        why = mode.get("correlation_note") or "no reason recorded"
        return NotMade(f"correlation_m{mode.get('m')}.png: modes.json has no correlation matrix "
                       f"for m = {mode.get('m')} ({why})")
    t = np.array(c["lags"], dtype=float)
    el = {(e["a"], e["b"]): e for e in c["elements"]}
    fig, axes = plt.subplots(5, 5, figsize=(15, 12), sharex=True)
    for i, a in enumerate(FIELDS):
        for j, b in enumerate(FIELDS):
            ax = axes[i][j]
            e = el[(a, b)]
            part = e["part"]
            caa = abs(el[(a, a)]["re"][0])
            cbb = abs(el[(b, b)]["re"][0])
            norm = math.sqrt(caa * cbb) if caa > 0 and cbb > 0 else 1.0
            y = _arr(e[part]) / norm
            err = _arr(e["err_" + part]) / norm
            th = _arr(e["theory_" + part]) / norm
            thb = _arr(e["theory_balance_" + part]) / norm
            ax.fill_between(t, y - err, y + err, color="C0", alpha=0.3, lw=0)
            ax.plot(t, y, color="C0", lw=1.2, label="simulation")
            ax.plot(t, th, color="C3", lw=1.2, label="theory G(t) C(0), run state")
            ax.plot(t, thb, color="C2", lw=1.0, ls="--", label="same, energy-balance state")
            ax.axhline(0, color="0.7", lw=0.5)
            ax.set_title(f"{'Re' if part == 're' else 'Im'} C[{LABEL[a]},{LABEL[b]}]", fontsize=9)
            ax.tick_params(labelsize=7)
            if i == 4:
                ax.set_xlabel(TIME_LABEL, fontsize=8)
    axes[0][0].legend(fontsize=6, loc="upper right")
    fig.suptitle(f"m = {mode['m']}, k = {mode['k']:.4g}: C_ab(t) / sqrt|C_aa(0) C_bb(0)|")
    fig.tight_layout()
    name = f"correlation_m{mode['m']}.png"
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name


def plot_branches(data, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []
    for m in data["modes"]:
        for b in m.get("branches", []):
            if b.get("ok") and b.get("gamma") is not None:
                rows.append((m["m"], b))
    if not rows:
        notes = sorted({b.get("note") for m in data["modes"] for b in m.get("branches", [])
                        if b.get("note")} | {m.get("correlation_note") for m in data["modes"]
                                             if not m.get("correlations", True)
                                             and m.get("correlation_note")})
        return NotMade("branches.png: no branch was fitted" +
                       (" (" + "; ".join(notes) + ")" if notes else ""))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 5))
    markers = {"shear_x": "s", "shear_y": "D", "sound": "o", "heat": "^", "sound+": ">",
               "sound-": "<"}
    for m, b in rows:
        col = f"C{m - 1}"
        mk = markers.get(b["branch"], "x")
        ax1.errorbar(b["theory_gamma"], b["gamma"], yerr=b["gamma_error"], fmt=mk, color=col,
                     label=f"m={m} {b['branch']}")
        if b["branch"] in ("sound", "sound+", "sound-"):
            ax2.errorbar(b["theory_omega"], b["omega"], yerr=b["omega_error"], fmt=mk, color=col,
                         label=f"m={m} {b['branch']}")
    for ax, what in ((ax1, r"decay rate $\gamma = -\mathrm{Re}\,\lambda$"),
                     (ax2, r"frequency $\omega = -\mathrm{Im}\,\lambda$")):
        lo, hi = ax.get_xlim()
        lo2, hi2 = ax.get_ylim()
        lim = [min(lo, lo2, 0), max(hi, hi2)]
        ax.plot(lim, lim, color="0.5", lw=0.8)
        ax.set_xlabel("theory " + what + r" / ($\sqrt{T_0/m}/\sigma$)")
        ax.set_ylabel("measured, same units")
        ax.legend(fontsize=7)
    ax1.set_title("decay rates (theory: run state; balance state where a projection used it)",
                  fontsize=9)
    ax2.set_title("frequencies (pair fit: |Im lambda|)")
    fig.tight_layout()
    fig.savefig(out / "branches.png", dpi=90)
    plt.close(fig)
    return "branches.png"


def plot_lift_up(data, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ms = [m for m in data["modes"] if (m.get("lift_up_response") or {}).get("R")]
    if not ms:
        notes = sorted({(m.get("lift_up_response") or {}).get("note") or m.get("correlation_note")
                        or "" for m in data["modes"]} - {""})
        return NotMade("lift_up.png: modes.json has no lift-up response R(t)" +
                       (" (" + "; ".join(notes) + ")" if notes else ""))
    fig, axes = plt.subplots(1, len(ms), figsize=(5 * len(ms), 4), squeeze=False)
    for ax, m in zip(axes[0], ms):
        r = m["lift_up_response"]
        t = np.array(r["t"], dtype=float)
        R = _arr(r["R"])
        E = _arr(r["R_error"])
        ax.fill_between(t, R - E, R + E, color="C0", alpha=0.3, lw=0)
        ax.plot(t, R, color="C0", label="simulation R(t)")
        ax.plot(t, r["slope_theory"] * t, color="C3", label="theory -a t")
        if r.get("slope") is not None:
            ax.plot(t, r["slope"] * t, color="C2", ls=":", label=f"fitted slope {r['slope']:.3g}")
        ax.axvspan(r["fit_first"], r["fit_last"], color="0.9", zorder=0)
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylabel(r"$R(t)$ (dimensionless: $a t$)")
        ax.set_title(f"m = {m['m']}: [C_xy(t) - C_xy(0) C_yy(t)/C_yy(0)] / C_yy(t)", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "lift_up.png", dpi=90)
    plt.close(fig)
    return "lift_up.png"


def plot_growth(data, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ser = data.get("series")
    if not ser or not ser.get("time"):
        return NotMade("growth.png: modes.json has no amplitude series")
    t = np.array(ser["time"], dtype=float)
    ms = ser["modes"]
    fig, axes = plt.subplots(len(ms), 1, figsize=(10, 3.2 * len(ms)), squeeze=False, sharex=True)
    growth = {(g["m"], g["field"]): g for m in data["modes"] for g in m.get("growth", [])}
    for ax, e in zip(axes[:, 0], ms):
        for i, f in enumerate(FIELDS):
            amp = _arr(e["amp_" + f])
            fl = _arr(e["floor_" + f])
            ax.semilogy(t, amp / fl, color=f"C{i}", lw=0.6, label=LABEL[f])
            g = growth.get((e["m"], f))
            if g and g.get("rate") is not None:
                tt = np.linspace(g["fit_t_first"], g["fit_t_last"], 50)
                # the fit is of |A|; show it against the floor at the window's start
                i0 = int(np.searchsorted(t, g["fit_t_first"]))
                f0 = fl[min(i0, len(fl) - 1)]
                ax.semilogy(tt, np.exp(g["fit_intercept"] + g["rate"] * tt) / f0, color=f"C{i}",
                            lw=2, ls="--")
        ax.axhline(1, color="0.5", lw=0.8)
        ax.axhline(3, color="0.5", lw=0.8, ls=":")
        ax.set_ylabel(r"$|A_k|$ / noise floor")
        ax.set_title(f"m = {e['m']} (dashed: fitted growth; dotted: 3 floors, the departure level)",
                     fontsize=9)
        ax.legend(fontsize=7, ncol=5)
    axes[-1, 0].set_xlabel(r"time $t$ / ($\sigma\sqrt{m/T_0}$)")
    fig.tight_layout()
    fig.savefig(out / "growth.png", dpi=90)
    plt.close(fig)
    return "growth.png"


def make_plots(out: Path, skipped: list | None = None):
    """Make every plot; returns the files written. Reasons for plots not made are appended to
    `skipped` (strings "file: why")."""
    data = json.loads((out / "modes.json").read_text())
    written = []
    results = [plot_correlations(m, out) for m in data.get("modes", [])]
    if not data.get("modes"):
        results.append(NotMade("correlation_m<m>.png: modes.json has no modes"))
    results += [fn(data, out) for fn in (plot_branches, plot_lift_up, plot_growth)]
    for name in results:
        if isinstance(name, NotMade):
            if skipped is not None:
                skipped.append(str(name))
        elif name:
            written.append(name)
    return written


# ------------------------------------------------------------------------------------------
# Reproduction report.

def _f(v, spec=".3g"):
    if v is None:
        return "–"
    try:
        if isinstance(v, float) and not math.isfinite(v):
            return "–"
        return format(v, spec)
    except (TypeError, ValueError):
        return str(v)


def _lam(z):
    if not z or z.get("re") is None:
        return "–"
    re, im = z["re"], z.get("im") or 0.0
    if abs(im) < 1e-12:
        return _f(re)
    return f"{_f(re)} {'+' if im >= 0 else '-'} {_f(abs(im))}i"


def _rate(g):
    """The fitted rate with its window in time, and (plateau split, mode_growth.hpp) the
    plateau time and the rate of the growth after it."""
    if g.get("rate") is not None:
        s = f"{_f(g.get('rate'))} ± {_f(g.get('rate_error'), '.2g')}"
        if g.get("fit_t_first") is not None and g.get("fit_t_last") is not None:
            s += f" (t {_f(g.get('fit_t_first'), '.3g')}–{_f(g.get('fit_t_last'), '.3g')})"
    else:
        s = f"– ({g.get('growth_fit', '')})"
    if g.get("plateau_split"):
        s += f"; plateau from t = {_f(g.get('plateau_time'), '.3g')}"
        if g.get("after_plateau_rate") is not None:
            s += (f", then {_f(g.get('after_plateau_rate'))} ± "
                  f"{_f(g.get('after_plateau_rate_error'), '.2g')} "
                  f"(t {_f(g.get('after_plateau_t_first'), '.3g')}–"
                  f"{_f(g.get('after_plateau_t_last'), '.3g')})")
    return s


def modes_report_lines(runs):
    """Markdown lines for report.md: per run, which mode departs from its noise floor first,
    its measured rate, and the theory's eigenvalue and transient gain next to it.

    `runs`: the entries of reproduce.json["runs"]; each may carry a "modes" block (written by
    analysis::reproduce_modes_block); runs without one are listed as not analysed."""
    L = ["## Which mode departs from noise first", ""]
    L.append("From each run's Fourier modes along z (`granshear modes`, docs/modes.md): the first "
             "field and wavevector k = 2π m / L (m = 1, 2, 3) whose amplitude stays above 3 noise "
             "floors for 5 consecutive samples, its growth rate d ln|A|/dt fitted from the "
             "departure to 25 % of the maximum of its first growth episode (cut where the rise "
             "levels off into a plateau that is followed by later growth; the later growth is "
             "then fitted separately and shown after it; fitted window in time in brackets), "
             "and, next to it, the "
             "linear theory at the mean T of the fitted window (else the T at the departure) and "
             "the run's shear "
             "rate: the eigenvalue of the branch carrying that field (u_x, u_y: the shear "
             "eigenvalue −ν k², which never grows — u_x rises by the transient lift-up; n, T, "
             "u_z: the leading longitudinal root, the heat mode), and the transient gains (u_y → "
             "u_x lift-up a/(e ν k²) at t = 1/(ν k²); the largest gain of any perturbation, "
             "unbounded if a mode grows). Rates are per unit time.")
    L.append("")
    L.append("| run | first to depart | at t (collisions) | measured rate | theory: its branch λ | "
             "lift-up gain (at t) | largest gain | first at k = 2π/L | next departures |")
    L.append("| --- | --- | ---: | ---: | ---: | ---: | ---: | --- | --- |")
    heat_rows = []
    for r in runs:
        name = r.get("name", "?")
        mb = r.get("modes")
        if not mb:
            L.append(f"| {name} | not analysed | | | | | | | |")
            continue
        if "error" in mb:
            L.append(f"| {name} | analysis failed: {mb['error']} | | | | | | | |")
            continue
        for e in mb.get("longitudinal", []):
            g = e.get("first")
            if g:
                heat_rows.append(
                    f"| {name} | {e['m']} ({_f(e.get('k'), '.4g')}) | {g['field']} | "
                    f"{_f(g.get('departure_time'), '.4g')} | {_rate(g)} | "
                    f"{_lam(g.get('theory_eigenvalue'))} | "
                    f"{_lam(g.get('theory_eigenvalue_balance'))} | {_f(g.get('T_fit'), '.4g')} |")
            else:
                heat_rows.append(f"| {name} | {e['m']} ({_f(e.get('k'), '.4g')}) | none | | | "
                                 f"{_lam(e.get('heat_eigenvalue'))} | "
                                 f"{_lam(e.get('heat_eigenvalue_balance'))} | |")
        fd = mb.get("first_departure")
        if not fd:
            L.append(f"| {name} | none (every mode stays at its floor) | | | | | | | |")
            continue
        k1 = mb.get("first_departure_k1")
        k1s = (f"{k1['field']} at {_f(k1.get('departure_time'), '.4g')}, rate {_rate(k1)}"
               if k1 else "none")
        nxt = [f"{d['field']} m={d['m']} at {_f(d.get('departure_time'), '.4g')}"
               for d in mb.get("departures", [])[1:4]]
        gain = _f(fd.get("max_gain")) if fd.get("gain_bounded") else "unbounded"
        L.append(
            f"| {name} | {fd['field']} (m = {fd['m']}, k = {_f(fd.get('k'), '.4g')}) | "
            f"{_f(fd.get('departure_time'), '.4g')} "
            f"({_f(fd.get('departure_collisions'), '.3g')}) | "
            f"{_rate(fd)} | {fd.get('theory_branch', '?')}: {_lam(fd.get('theory_eigenvalue'))} | "
            f"{_f(fd.get('lift_up_gain'))} ({_f(fd.get('lift_up_time'))}) | {gain} | {k1s} | "
            f"{'; '.join(nxt) or '–'} |")
    L.append("")
    if heat_rows:
        L.append("The density / temperature / u_z (heat-mode) branch, which carries the linear "
                 "instability: per run and wavevector the first of n, T, u_z to depart, its rate, "
                 "and the heat eigenvalue at the run's state (measured T, run's shear rate) and at "
                 "the energy-balance state at the same T:")
        L.append("")
        L.append("| run | m (k) | field | departs at t | measured rate | heat λ (run state) | "
                 "heat λ (balance state) | T of the fit |")
        L.append("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |")
        L.extend(heat_rows)
        L.append("")
    # The shear block: lift-up coupling measured from the correlations, where resolved.
    rows = []
    for r in runs:
        mb = r.get("modes") or {}
        for s in mb.get("shear", []):
            g = s.get("shear_generator") or {}
            if not g.get("ok"):
                continue
            K = {(e["a"], e["b"]): e for e in g.get("K", [])}
            kxy = K.get(("ux", "uy"), {})
            kyx = K.get(("uy", "ux"), {})
            kxx = K.get(("ux", "ux"), {})
            if "measured" not in kxy:
                continue
            rows.append(f"| {r.get('name', '?')} | {s['m']} | "
                        f"{_f(kxy['measured']['re'])} ± {_f(kxy.get('error_re'), '.2g')} | "
                        f"{_f(kxy['theory']['re'])} | "
                        f"{_f(kyx['measured']['re'])} ± {_f(kyx.get('error_re'), '.2g')} | "
                        f"{_f(kxx['measured']['re'])} ± {_f(kxx.get('error_re'), '.2g')} | "
                        f"{_f(kxx['theory']['re'])} |")
    if rows:
        L.append("Shear block measured from the stationary correlations (generator "
                 "K = log(C(t0 + t) C(t0)⁻¹)/t; theory K_xy = −a, K_yx = 0, K_xx = −ν k²). "
                 "Only meaningful where the sampling resolves 1/(ν k²) and the window is "
                 "stationary (see `granshear modes RUN_DIR` for the full analysis):")
        L.append("")
        L.append("| run | m | K_xy | theory | K_yx | K_xx | theory |")
        L.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        L.extend(rows)
        L.append("")
    return L


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m granshear.modes_plots OUT_DIR", file=sys.stderr)
        return 2
    out = Path(argv[0])
    if not (out / "modes.json").exists():
        print(f"modes_plots: no {out / 'modes.json'}", file=sys.stderr)
        return 2
    skipped = []
    for name in make_plots(out, skipped):
        print(out / name)
    for why in skipped:
        print(f"not made: {why}")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
