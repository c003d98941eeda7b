#!/usr/bin/python3
"""Collisions per CPU second against N and against density, from the measured tables.

    bench/plot_rates.py --out rates.png TABLE.md [TABLE.md ...] [--bench RUNS.jsonl ...]

TABLE.md: the Markdown tables that bench/compare_peer.sh writes with --out (medians of the
interleaved runs of granshear and each peer variant, one row per (N, n sigma^3)). RUNS.jsonl:
JSON lines of engine_bench (e.g. the sheared system at several N: engine_bench --only
dilute_sheared --n N), drawn as their own series (median per N and system). Left panel: rate
against N at the most common density of the tables; right panel: rate against packing fraction
at the most common N. Nothing is measured here: the figure shows what the files hold.
"""
import argparse
import json
import math
import statistics
from collections import Counter, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_table(path):
    """Rows of a compare_peer table: {(N, n): {code: rate}}."""
    rows, header = {}, None
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|") or set("".join(cells)) <= set("- "):
            continue
        if cells[0] == "N":
            header = cells
            continue
        if header is None:
            continue
        key = (int(cells[0]), float(cells[1]))
        codes = header[2:header.index("fastest peer")]
        rows[key] = {c: float(v) for c, v in zip(codes, cells[2:2 + len(codes)])}
        if "granshear shells" in header:  # compare_peer.sh --shells
            rows[key]["granshear shells"] = float(cells[header.index("granshear shells")])
    return rows


def read_bench(paths):
    """Median rate per (system, N, density) of engine_bench JSON lines."""
    runs = defaultdict(list)
    for path in paths:
        for line in open(path):
            if line.strip():
                r = json.loads(line)
                # One series per rule and shear rate (engine_bench names systems of one kind
                # differently by size: dilute_sheared, huge_dilute_sheared).
                kind = ("alpha = %g, sheared a = %g" % (r["alpha"], r["shear_rate"])
                        if r.get("shear_rate") else "alpha = %g, unsheared" % r["alpha"])
                runs[(kind, int(r["N"]), float(r["density"]))].append(
                    float(r["collisions_per_cpu_second"]))
    return {k: statistics.median(v) for k, v in runs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tables", nargs="*", help="compare_peer.sh --out tables")
    ap.add_argument("--bench", nargs="*", default=[], help="engine_bench JSON lines")
    ap.add_argument("--out", required=True, help="PNG file")
    ap.add_argument("--title", default="", help="a line above both panels (machine, date)")
    a = ap.parse_args()
    rows = {}
    for t in a.tables:
        rows.update(read_table(t))
    bench = read_bench(a.bench)
    if not rows and not bench:
        raise SystemExit("plot_rates: no measurements in the files given")
    keys = list(rows) + [(N, n) for (_, N, n) in bench]
    n_common = Counter(n for _, n in keys).most_common(1)[0][0]
    N_common = Counter(N for N, _ in keys).most_common(1)[0][0]

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    codes = sorted({c for r in rows.values() for c in r},
                   key=lambda c: (not c.startswith("granshear"), c))
    for k, code in enumerate(codes):  # one colour per code in both panels
        ours = code.startswith("granshear")
        style = dict(marker="o" if code == "granshear" else "D", lw=2) if ours else dict(
            marker="s", ls="--")
        style["color"] = f"C{k}"
        label = {"granshear": "granshear (cells), elastic",
                 "granshear shells": "granshear (neighbour shells), elastic"}.get(
                     code, f"peer EDMD {code}, elastic")
        byN = sorted((N, r[code]) for (N, n), r in rows.items() if n == n_common and code in r)
        if len(byN) > 1:
            left.plot(*zip(*byN), label=label, **style)
        byn = sorted((math.pi * n / 6, r[code]) for (N, n), r in rows.items()
                     if N == N_common and code in r)
        if len(byn) > 1:
            right.plot(*zip(*byn), label=label, **style)
    for system in sorted({s for s, _, _ in bench}):
        byN = sorted((N, v) for (s, N, n), v in bench.items() if s == system and n == n_common)
        if len(byN) > 1:
            left.plot(*zip(*byN), marker="^", color=f"C{len(codes) + 1}",
                      label=f"granshear, {system} (engine_bench)")
    left.set_xscale("log")
    left.set_xlabel("N (spheres)")
    left.set_title(f"n sigma^3 = {n_common:g} (packing fraction {math.pi * n_common / 6:.3f})")
    right.set_xlabel("packing fraction phi = pi n sigma^3 / 6")
    right.set_title(f"N = {N_common}")
    for ax in (left, right):
        ax.set_ylabel("collisions per CPU second")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    if a.title:
        fig.suptitle(a.title, fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)


if __name__ == "__main__":
    main()
