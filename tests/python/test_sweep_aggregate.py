"""The Python aggregate of a sweep (python/granshear/sweep_aggregate.py) on a synthetic
analysis.json: seeds per point, the brackets per line against the theory, the density line, the
growth-rate table, the cost, and that every output file is written. Run by ctest
(sweep_boundary_py) through pytest."""
import csv
import json
import math
import sys
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parents[2] / "python"))  # after PYTHONPATH

from granshear.sweep_aggregate import aggregate  # noqa: E402


def run(N, density, alpha, replica, verdict, N_c, cpu=10.0, rate=None):
    a = {"verdict": verdict, "verdict_detail": "synthetic", "max_mode_ux": 0.9,
         "production_time": 100.0, "T_mean": 1.0,
         "evidence": {"T_relative_std_bound": 0.1, "ux_threshold": 0.5}}
    for q, v in (("T_over_a2", 1.2), ("a_star", 0.5), ("eta_star", 1.1), ("N1", 0.2),
                 ("N2", -0.05)):
        a[q + "_stat"] = {"mean": v, "error": 0.01}
    if rate is not None:
        a.update(measured_growth_rate=rate, measured_growth_rate_error=0.002,
                 heat_mode_rate_own_state=0.03, growing_mode="n", T_growth_window=1.0)
    return {"id": f"N{N}_n{density}_a{alpha}_r{replica}", "N": N, "density": density,
            "alpha": alpha, "replica": replica, "seed": 1, "state": "finished",
            "dir": "runs/x", "melt": "", "cpu_seconds": cpu, "collisions": 1e6,
            "theory": {"N_c": N_c}, "analysis": a}


def test_aggregate_writes_brackets_report_and_plots(tmp_path):
    runs = [
        run(500, 0.25, 0.7, 1, "stable", 4611),
        run(2916, 0.25, 0.7, 1, "stable", 4611),
        run(2916, 0.25, 0.7, 2, "stable", 4611),
        run(6912, 0.25, 0.7, 1, "unstable", 4611, rate=0.028),
        run(6912, 0.25, 0.7, 2, "stable", 4611),          # mixed point
        run(13500, 0.25, 0.7, 1, "unstable", 4611, rate=0.031),
        run(2048, 0.25, 0.9, 1, "stable", 59698),
        run(16384, 0.25, 0.9, 1, "unstable", 59698),      # theory says stable
        run(4000, 0.45, 0.7, 1, "stable", None),          # theory: no instability along z
        run(32000, 0.45, 0.7, 1, "stable", None),
    ]
    runs.append({"id": "N500_n0.25_a0.9_r1", "N": 500, "density": 0.25, "alpha": 0.9,
                 "replica": 1, "seed": 1, "state": "running", "dir": "runs/y",
                 "theory": {"N_c": 59698}})
    data = {"version": "test", "runs_total": len(runs), "finished": len(runs) - 1,
            "unfinished": ["N500_n0.25_a0.9_r1 (running)"], "verdict_rule": "rule",
            "plan": {"sweep_file": "/x/examples/stability_map.toml", "melt_reuse": True},
            "runs": runs, "melts": [{"id": "m", "state": "finished", "cpu_seconds": 5.0,
                                     "collisions": 1e5}],
            "theory_curves": [{"density": 0.25, "alpha": a, "N_c": 4611 * (1 + 10 * (a - 0.7)),
                               "k_c": 0.2, "T_over_a2": 1.3, "eta_star": 1.1, "a_star": 0.5}
                              for a in (0.6, 0.7, 0.8, 0.9)],
            "theory_density_lines": [{"alpha": 0.7, "density": n, "N_c": 4000 if n < 0.3 else None}
                                     for n in (0.1, 0.2, 0.3, 0.4, 0.5)]}
    (tmp_path / "analysis.json").write_text(json.dumps(data))
    out = tmp_path / "report"
    assert aggregate(tmp_path, out) == 0
    for f in ("sweep.csv", "ensemble.csv", "boundary.csv", "growth_rates.csv", "report.md",
              "stability.json", "stability_map.png", "density_line.png",
              "stability_diagram.png", "rheology.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    for f in ("report.md", "stability_map.png", "density_line.png", "boundary.csv"):
        assert (out / f).exists(), f
    b = {(float(r["density"]), float(r["alpha"])): r
         for r in csv.DictReader(open(tmp_path / "boundary.csv"))}
    r = b[(0.25, 0.7)]
    assert (float(r["lower"]), float(r["upper"])) == (2916, 13500)
    assert math.isclose(float(r["estimate"]), math.sqrt(2916 * 13500))
    assert r["mixed_N"] == "6912" and r["comparison"] == "agrees"
    assert b[(0.25, 0.9)]["comparison"] == "theory-above"  # unstable at 16384 < N_c
    assert b[(0.45, 0.7)]["comparison"] == "no-theory-boundary"
    ens = {(float(e["N"]), float(e["alpha"]), float(e["density"])): e
           for e in csv.DictReader(open(tmp_path / "ensemble.csv"))}
    e = ens[(6912, 0.7, 0.25)]
    assert (e["analysed"], e["unstable"], e["verdict"]) == ("2", "1", "mixed")
    assert ens[(500, 0.9, 0.25)]["analysed"] == "0"
    g = list(csv.DictReader(open(tmp_path / "growth_rates.csv")))
    # every unstable run has a row; two carry a first-departure fit; none has a time series here,
    # so the heat-mode projection fit says why it was not made
    assert len(g) == 3
    fitted = [r for r in g if r["ratio"]]
    assert len(fitted) == 2 and math.isclose(float(fitted[0]["ratio"]), 0.028 / 0.03)
    assert all(r["heat_fit"].startswith("not fitted") for r in g)
    st = json.loads((tmp_path / "stability.json").read_text())
    assert st["cost"]["cpu_seconds"] == 9 * 10.0 + 10.0 + 5.0 - 0  # 10 finished runs + melt
    text = (tmp_path / "report.md").read_text()
    assert "differ beyond the bracket" in text and "Density line at alpha = 0.7" in text
    assert "no instability along z" in text


def test_aggregate_of_hard_disks_labels_d2_and_draws_the_size_scan(tmp_path):
    """dimension = 2 (hard disks): n sigma^2 and k along y in the report and the brackets, no
    heat-mode projection fit (it is the d = 3 longitudinal block), the size-scan figure and its
    theory table written and copied."""
    runs = [run(480, 0.6, 0.7, 1, "stable", 827.6), run(1512, 0.6, 0.7, 1, "stable", 827.6),
            run(2900, 0.6, 0.7, 1, "unstable", 827.6, rate=0.0004),
            run(2900, 0.4, 0.7, 1, "stable", None)]
    for r in runs:
        r["analysis"]["evidence"].update(ux_fraction_above=0.02, density_fraction_above=0.0,
                                         temperature_fraction_above=0.0, density_max=0.1,
                                         density_threshold=0.5, T_relative_std=0.03)
    lines = [{"density": d, "alpha": 0.7, "N": N, "box_length": math.sqrt(N / d),
              "growth_rate_T1": 1e-4 * (N - 828) / 828 if d == 0.6 else -1e-3, "N_c": None}
             for d in (0.4, 0.6) for N in (200, 800, 3000, 9000)]
    data = {"version": "test", "dimension": 2, "runs_total": 4, "finished": 4, "unfinished": [],
            "verdict_rule": "rule", "plan": {"sweep_file": "/x/examples/size_scan_2d.toml",
                                             "dimension": 2},
            "runs": runs, "melts": [], "theory_curves": [], "theory_density_lines": [],
            "theory_size_lines": lines}
    (tmp_path / "analysis.json").write_text(json.dumps(data))
    out = tmp_path / "two-dimensions"
    assert aggregate(tmp_path, out) == 0
    for f in ("size_scan.png", "size_scan_theory.csv", "report.md", "boundary.csv"):
        assert (out / f).stat().st_size > 0, f
    b = {float(r["density"]): r for r in csv.DictReader(open(tmp_path / "boundary.csv"))}
    assert (float(b[0.6]["lower"]), float(b[0.6]["upper"])) == (1512, 2900)
    assert b[0.6]["comparison"] == "theory-below"  # 828 < 1512: stable beyond the theory's N_c
    assert b[0.4]["comparison_text"] == "the theory predicts no instability along y at any N"
    g = list(csv.DictReader(open(tmp_path / "growth_rates.csv")))
    assert len(g) == 1 and "k along z (d = 3)" in g[0]["heat_fit"]
    text = (tmp_path / "report.md").read_text()
    assert "of hard disks (d = 2)" in text and "| n sigma^2 |" in text
    assert "--report docs/two-dimensions" in text
    assert "no instability along y" in text and "no instability along z" not in text
    assert json.loads((tmp_path / "stability.json").read_text())["dimension"] == 2


def test_mode_trend_measures_a_known_growth_rate(tmp_path):
    """mode_trend (2-D size scans): modes growing as exp(r t) from their floors give rate r (the
    power grows as exp(2 r t)); a flat series gives 0 within its error; the theory's rate is scaled
    by sqrt(T_mean)."""
    from granshear.sweep_aggregate import mode_trend
    fields = ("n", "T", "ux", "uy")

    def write(path, amp):
        cols = ["stage", "time", "T"]
        cols += [f"mode_{f}_{q}" for f in fields for q in ("amp", "floor")]
        lines = [",".join(cols)]
        lines.append(",".join(["0", "0", "1"] + ["0.5", "0.1"] * 4))  # the melt: ignored
        for i in range(400):
            t = 10.0 * i
            lines.append(",".join(["1", repr(t), "0.81"] +
                                  [repr(0.1 * amp(t, k)) + ",0.1" for k in range(4)]))
        path.mkdir()
        (path / "timeseries.csv").write_text("\n".join(lines) + "\n")

    write(tmp_path / "grow", lambda t, k: (1 + 0.1 * k) * math.exp(3e-4 * t))
    g = mode_trend(tmp_path / "grow", 5e-4)
    assert g["trend"] == "ok"
    assert math.isclose(g["mode_power_rate"], 3e-4, rel_tol=1e-3)
    assert math.isclose(g["theory_rate"], 5e-4 * 0.9, rel_tol=1e-12)
    assert math.isclose(g["window_time"], 3990.0)
    write(tmp_path / "flat", lambda t, k: 1.0 + 0.3 * math.sin(0.37 * t + k))
    f = mode_trend(tmp_path / "flat", 5e-4)
    assert abs(f["mode_power_rate"]) < 3 * f["mode_power_rate_error"] + 1e-6
    assert f["deviation_in_errors"] < -10
