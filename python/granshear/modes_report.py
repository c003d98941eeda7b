"""The report of `granshear modes` (modes_report.md), written from modes.json.

    python -m granshear.modes_report OUT_DIR [--no-plots]

reads OUT_DIR/modes.json (written by `granshear modes`) and writes OUT_DIR/modes_report.md: the
run, the stationary window, the theory state, per mode the theory's spectrum, the branch fits, the
measured generators, the lift-up response, the agreement of the correlation matrix and the growth
table, then the first departure from the noise floor and the plots that exist in OUT_DIR (those of
granshear.modes_plots; none with --no-plots). Method and conventions: docs/modes.md.

Numbers are printed as C's printf would ("%.4g" unless said otherwise); a value modes.json holds
as null (none, or not finite) is printed as "–".
"""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

FIELDS = ["n", "T", "ux", "uy", "uz"]
PLOTS = ["branches.png", "lift_up.png", "growth.png"]

CONVENTIONS = (
    "Conventions: the simulation's amplitude is the coefficient of exp(-i k z); a theory "
    "eigenvalue lambda (perturbations exp(+i k z)) appears as exp((-gamma + i omega) t) with "
    "gamma = -Re lambda, omega = -Im lambda. Errors are delete-one-block jackknife errors "
    "over 20 blocks of time origins.\n\n")

GROWTH_METHOD = (
    "Growth (all samples of the stage): departure = first of 5 consecutive samples above 3 "
    "noise floors; rate = d ln|A|/dt from the departure to 25 % of the maximum of the first "
    "growth episode (which ends where the 5-sample smoothed amplitude falls below half its "
    "running maximum), cut at a plateau if the rise levels off (the running maximum of "
    "the smoothed ln|A| gains less than a quarter of the rise so far over a stretch as "
    "long as that rise, and the window goes on; mode_growth.hpp); the growth after a "
    "plateau is fitted separately (column 'after plateau').\n\n")


def _num(x) -> float:
    """A JSON number as a float; null (none, or not finite when written) as NaN."""
    return math.nan if x is None else float(x)


def _div(a, b) -> float:
    """a / b with IEEE semantics (as the C++ analysis computes it)."""
    a, b = _num(a), _num(b)
    if b == 0:
        return math.nan if a == 0 or math.isnan(a) else math.copysign(math.inf, a) * (
            math.copysign(1.0, b))
    return a / b


def fmt(x, spec: str = "%.4g") -> str:
    x = _num(x)
    return spec % x if math.isfinite(x) else "–"


def pm(x, e, spec: str = "%.4g") -> str:
    if not math.isfinite(_num(x)):
        return "–"
    return fmt(x, spec) + " ± " + fmt(e, "%.2g")


def _complex(z, separator: str) -> str:
    """re, then '- ' or '+ ' (separator holds the spaces around it), then |im| and i."""
    re, im = _num(z.get("re")), _num(z.get("im"))
    sign = "-" if im < 0 else "+"
    return fmt(re) + separator.replace("+", sign) + fmt(abs(im)) + "i"


def _header(a: dict) -> str:
    o = "# Hydrodynamic modes of " + (a["name"] or "the run") + "\n\n"
    o += ("Mode-by-mode comparison of the run's Fourier modes along z with the linearised "
          "Navier-Stokes (Enskog) hydrodynamics of uniform shear; method in docs/modes.md.\n\n")
    stage_name = f" ({a['stage_name']})" if a["stage_name"] else ""
    o += f"- run: `{a['dir']}`, stage {a['stage']}{stage_name}\n"
    o += (f"- N = {a['N']}, L = {fmt(a['box'], '%.5g')}, n = {fmt(a['density'], '%.4g')}, "
          f"alpha = {fmt(a['alpha'])}, shear rate a = {fmt(a['shear_rate'], '%.6g')}\n")
    o += f"- samples: {a['samples']}; {a['sampling']}\n\n"
    return o


def _window(w: dict) -> str:
    o = "## Stationary window\n\n"
    if w["ok"]:
        o += (f"- t = {fmt(w['t_start'], '%.6g')} to {fmt(w['t_end'], '%.6g')} (length "
              f"{fmt(w['length'], '%.6g')}, {w['last'] - w['first']} samples)\n")
    o += f"- how: {w['how']}\n"
    o += (f"- T = {pm(w['T_mean'], w['T_error'])} (blocking error), relative std "
          f"{fmt(w['T_relative_std'], '%.3g')}\n")
    o += f"- stationary: **{'yes' if w['stationary'] else 'NO'}** — {w['stationarity']}\n\n"
    return o


def _theory(a: dict) -> str:
    t = a["theory"]
    o = "## Theory state\n\n"
    if not t["ok"]:
        return o + f"Theory not available: {t['error']}\n\n"
    o += ("Evaluated at the run's density and alpha, the window's mean temperature T = "
          f"{fmt(t['T'])} and the run's imposed shear rate a = {fmt(t['shear_rate'], '%.6g')} "
          f"(LinearizedHydrodynamics(n, T, alpha, a)). nu = eta/n = {fmt(t['nu'])}, Enskog "
          f"collision frequency {fmt(t['collision_frequency'])} per particle; fits skip lags "
          f"below 3 mean free times, {fmt(t['lag_first'])}.\n\n")
    if _num(a["alpha"]) < 1.0:
        o += ("Distance from the theory's steady state: the Navier-Stokes energy balance at this "
              f"T needs a = {fmt(t['shear_rate_balance'], '%.6g')} (run: "
              f"{fmt(t['shear_rate'], '%.6g')}); for the run's a the theory's steady temperature "
              f"is T = {fmt(t['T_balance'])} (run: {fmt(t['T'])}, ratio "
              f"{fmt(_div(t['T'], t['T_balance']), '%.3f')}). heating_imbalance = 2 eta a^2/(3n) "
              f"- zeta0 T = {fmt(t['heating_imbalance'])} = "
              f"{fmt(t['heating_imbalance_relative'], '%.3f')} zeta0 T. Eigenvalues are also "
              "listed at the energy-balance state at the same T (\"balance\").\n\n")
    else:
        heats = ("with shear the state heats (heating_imbalance = "
                 f"{fmt(t['heating_imbalance'])}) and is not steady")
        o += ("Elastic (alpha = 1): no cooling; "
              + (heats if _num(a["shear_rate"]) != 0 else "equilibrium, steady") + ".\n\n")
    return o


def _spectrum(mr: dict) -> str:
    if not mr["spectrum"]:
        return ""
    parts = [e["branch"] + " " + _complex(e, " + ") for e in mr["spectrum"]]
    tr = mr["transient"]
    largest = (fmt(tr["max_gain"], "%.3g") + " at t = " + fmt(tr["time_of_max"], "%.3g")
               if tr["bounded"] else "unbounded (a mode grows)")
    return ("Theory spectrum (lambda): " + "; ".join(parts)
            + f". Transient gain: u_y -> u_x {fmt(tr['lift_up_gain'], '%.3g')} at t = "
            f"{fmt(tr['lift_up_time'], '%.3g')}; largest of any perturbation {largest}.\n\n")


def _branches(mr: dict) -> str:
    if not mr["branches"]:
        return ""
    o = ("| branch | measured gamma | theory gamma | ratio | measured omega | theory omega | "
         "balance-state lambda | lags | note |\n")
    o += "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |\n"
    for b in mr["branches"]:
        ok = b["ok"]
        ratio = "–"
        if ok and _num(b["theory_gamma"]) != 0:
            ratio = (fmt(_div(b["gamma"], b["theory_gamma"]), "%.3f") + " ± "
                     + fmt(_div(b["gamma_error"], abs(_num(b["theory_gamma"]))), "%.2g"))
        o += (f"| {b['branch']} | {pm(b['gamma'], b['gamma_error']) if ok else '–'} | "
              f"{fmt(b['theory_gamma'])} | {ratio} | "
              f"{pm(b['omega'], b['omega_error']) if ok else '–'} | {fmt(b['theory_omega'])} | "
              f"{_complex(b['eigenvalue_balance'], ' + ')} | "
              f"{fmt(b['lag_first'], '%.3g')}–{fmt(b['lag_last'], '%.3g')} | {b['note']} |\n")
    return o + "\n"


def _generator(g: dict) -> str:
    if not g["fields"]:
        return ""
    o = (f"Measured generator of the {g['block']} block, K = log(C(t0 + t) C(t0)^-1) / t with "
         f"t0 = {fmt(g['t0'], '%.3g')}, t = {fmt(g['t'], '%.3g')} (simulation convention "
         "dA/dt = K A; theory: S conj(M) S^-1):")
    if not g["ok"]:
        return o + f" not available ({g['note']}).\n\n"
    o += "\n\n| element | measured | theory |\n| --- | ---: | ---: |\n"
    complex_block = g["block"] != "shear"
    for e in g["K"]:
        v, th = e["measured"], e["theory"]
        o += f"| K_{e['a']},{e['b']} | " + pm(v["re"], e["error_re"])
        if complex_block:
            o += " + i (" + pm(v["im"], e["error_im"]) + ")"
        o += " | " + fmt(th["re"])
        if complex_block:
            o += " + i (" + fmt(th["im"]) + ")"
        o += " |\n"
    parts = [f"{e['label']} {pm(e['measured']['re'], e['error_re'])} + i "
             f"({pm(e['measured']['im'], e['error_im'])}) [theory {fmt(e['theory']['re'])} + i "
             f"({fmt(e['theory']['im'])})]" for e in g["eigenvalues"]]
    return o + "\nEigenvalues of K: " + "; ".join(parts) + ".\n\n"


def _lift_up(mr: dict) -> str:
    r = mr["lift_up_response"]
    if not r["ok"]:
        return ""
    return ("Lift-up response R(t) = [C_xy(t) - C_xy(0) C_yy(t)/C_yy(0)] / C_yy(t) (theory -a t): "
            f"slope over t = {fmt(r['fit_first'], '%.3g')} to {fmt(r['fit_last'], '%.3g')}: "
            f"{pm(r['slope'], r['slope_error'])} (theory {fmt(r['slope_theory'])})\n\n")


def _agreement(mr: dict, lag_first) -> str:
    if not mr["correlations"]:
        return ""
    o = ("Correlation matrix against G(t) C(0) (run state / energy-balance state): rms of "
         f"(measured - theory) / error over lags from {fmt(lag_first, '%.3g')} to "
         f"{fmt(mr['correlation']['lags'][-1], '%.3g')} (symmetry-allowed part: Re, or Im where "
         "exactly one index is u_z; ~1 means agreement within the errors, which are correlated "
         "between lags, so read it as a guide):\n\n")
    o += "| | n | T | ux | uy | uz |\n| --- | ---: | ---: | ---: | ---: | ---: |\n"
    ag = mr["agreement"]
    for x, name in enumerate(FIELDS):
        o += f"| **{name}** |"
        for y in range(len(FIELDS)):
            e = ag[x * len(FIELDS) + y]
            o += f" {fmt(e['rms_z'], '%.2f')} / {fmt(e['rms_z_balance'], '%.2f')} |"
        o += "\n"
    return o + "\n"


def _growth(mr: dict) -> str:
    o = GROWTH_METHOD
    o += ("| field | departs at t | collisions | measured rate | fit | theory branch | theory Re "
          "lambda | balance Re lambda | lift-up gain (at t) | after plateau |\n")
    o += "| --- | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: |\n"
    for g in mr["growth"]:
        dep, fit = g["departs"], g["growth_fit"] == "ok"
        gain = (fmt(g["lift_up_gain"], "%.3g") + " (" + fmt(g["lift_up_time"], "%.3g") + ")"
                if g["field"] == "ux" else "–")
        after = "–"
        if g["plateau_split"]:
            then = (pm(g["after_plateau_rate"], g["after_plateau_rate_error"], "%.3g")
                    if g["after_plateau_rate"] is not None else "not fitted")
            after = "plateau at t = " + fmt(g["plateau_time"], "%.4g") + ", then " + then
        o += (f"| {g['field']} | {fmt(g['departure_time'], '%.5g') if dep else '–'} | "
              f"{fmt(g['departure_collisions'], '%.4g') if dep else '–'} | "
              f"{pm(g['rate'], g['rate_error'], '%.3g') if fit else '–'} | "
              f"{g['growth_fit']} | {g['theory_branch']} | "
              f"{fmt(g['theory_eigenvalue']['re'], '%.3g')} | "
              f"{fmt(g['theory_eigenvalue_balance']['re'], '%.3g')} | {gain} | {after} |\n")
    return o + "\n"


def _first_departure(a: dict) -> str:
    o = "## First departure from the noise floor\n\n"
    g = a["first_departure"]
    if not g:
        return o + "No mode leaves its noise floor (3 floors for 5 consecutive samples).\n\n"
    rate = (pm(g["rate"], g["rate_error"], "%.3g") if g["growth_fit"] == "ok"
            else "– (" + g["growth_fit"] + ")")
    o += (f"**{g['field']} at m = {g['m']}** (k = {fmt(g['k'], '%.4g')}) leaves its floor first, "
          f"at t = {fmt(g['departure_time'], '%.5g')} ({fmt(g['departure_collisions'], '%.4g')} "
          f"collisions); measured rate {rate}; theory: {g['theory_branch']} eigenvalue Re lambda "
          f"= {fmt(g['theory_eigenvalue']['re'], '%.3g')}")
    if "heat_eigenvalue" in g and g["theory_branch"] != "heat":
        o += ", heat branch " + fmt(g["heat_eigenvalue"]["re"], "%.3g")
    largest = fmt(g["max_gain"], "%.3g") if g["gain_bounded"] else "unbounded"
    o += (f", transient u_y -> u_x gain {fmt(g['lift_up_gain'], '%.3g')} at t = "
          f"{fmt(g['lift_up_time'], '%.3g')}, largest gain {largest}.\n\n")
    return o


def markdown_report(a: dict, plots: list[str]) -> str:
    """modes_report.md from the content of modes.json; `plots`: the PNG file names to show."""
    o = _header(a) + _window(a["window"]) + _theory(a)
    for note in a["notes"]:
        o += f"> {note}\n\n"
    o += CONVENTIONS
    for mr in a["modes"]:
        o += f"## m = {mr['m']}, k = {fmt(mr['k'], '%.5g')}\n\n"
        o += _spectrum(mr)
        if mr["correlation_note"]:
            o += f"> {mr['correlation_note']}\n\n"
        o += _branches(mr)
        o += _generator(mr["shear_generator"]) + _generator(mr["longitudinal_generator"])
        o += _lift_up(mr) + _agreement(mr, a["theory"]["lag_first"]) + _growth(mr)
    o += _first_departure(a)
    if plots:
        o += "## Plots\n\n" + "".join(f"![{p}]({p})\n\n" for p in plots)
    return o


def existing_plots(out: Path, a: dict) -> list[str]:
    """The plots of granshear.modes_plots found in `out`, in the report's order."""
    names = [f"correlation_m{mr['m']}.png" for mr in a["modes"]] + PLOTS
    return [n for n in names if (out / n).exists()]


def write_report(out: Path, with_plots: bool = True) -> Path:
    a = json.loads((out / "modes.json").read_text())
    text = markdown_report(a, existing_plots(out, a) if with_plots else [])
    target = out / "modes_report.md"
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, target)  # a reader sees the old report or the new one, never a part
    return target


def main(argv: list[str]) -> int:
    args = [a for a in argv if a != "--no-plots"]
    if len(args) != 1:
        print("usage: python -m granshear.modes_report OUT_DIR [--no-plots]", file=sys.stderr)
        return 2
    write_report(Path(args[0]), with_plots="--no-plots" not in argv)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
