#!/usr/bin/python3
"""The Python interface against the command line: collisions per CPU-second of `sim.run` and of
`granshear run` on the same configuration, interleaved (the machine is shared and its load
drifts), and what running in short chunks costs (BENCHMARKS.md, "Python interface").

usage: PYTHONPATH=build/python bench/python_bench.py [--exe build/apps/granshear] [--n 4000]
           [--collisions 2000000] [--reps 5] [--chunks 100,1000,10000,100000]

Both sides run one sheared stage at alpha = 0.9 and the energy-balance shear rate (steady) with
samples every 100000 collisions and no snapshots; CPU seconds: getrusage of the child (CLI,
whole process: start-up, lattice and first prediction included) and time.process_time around
sim.run (Python, set-up excluded). Not a test: numbers only.
"""
import argparse
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def config(n, collisions):
    return f"""[system]
N = {n}
density = 0.25
seed = 3

[[stage]]
name = "run"
alpha = 0.9
shear_rate = "energy-balance"
collisions = {collisions}

[output]
every_collisions = 100000
checkpoint_every_collisions = 0
xyz = false
"""


def cli_cpu(exe, cfg, out):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([exe, "run", str(cfg), "--out", str(out), "--quiet"], check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def py_cpu(cfg, out, chunk=None):
    import granshear
    sim = granshear.Simulation.from_toml(cfg, out=out)
    sim.collisions  # set-up done (stage begun) before the clock starts
    t0 = time.process_time()
    calls = 0
    if chunk is None:
        sim.run()
        calls = 1
    else:
        while sim.run(collisions=chunk) != "finished":
            calls += 1
    t = time.process_time() - t0
    sim.close()
    return t, calls


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default="build/apps/granshear")
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--collisions", type=int, default=2_000_000)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--chunks", default="100,1000,10000,100000")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="granshear-pybench-"))
    cfg = tmp / "bench.toml"
    cfg.write_text(config(a.n, a.collisions))
    chunks = [int(c) for c in a.chunks.split(",") if c]
    rates = {"cli": [], "python": []}
    chunk_rates = {c: [] for c in chunks}
    chunk_calls = {}
    try:
        for rep in range(a.reps):
            for side in ("cli", "python"):
                out = tmp / f"{side}{rep}"
                if side == "cli":
                    t = cli_cpu(a.exe, cfg, out)
                else:
                    t, _ = py_cpu(cfg, out)
                rates[side].append(a.collisions / t)
                shutil.rmtree(out)
            for c in chunks:
                out = tmp / f"chunk{c}_{rep}"
                t, calls = py_cpu(cfg, out, c)
                chunk_rates[c].append(a.collisions / t)
                chunk_calls[c] = calls
                shutil.rmtree(out)
            print(f"rep {rep}: cli {rates['cli'][-1]:.4g}  "
                  f"python {rates['python'][-1]:.4g}  " +
                  "  ".join(f"chunk {c}: {chunk_rates[c][-1]:.4g}" for c in chunks),
                  file=sys.stderr, flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    mc, mp = statistics.median(rates["cli"]), statistics.median(rates["python"])
    print(f"N = {a.n}, n = 0.25, alpha = 0.9, energy-balance a, {a.collisions} collisions, "
          f"{a.reps} "
          "interleaved repetitions, medians of collisions per CPU-second")
    print("| way | collisions / CPU s | vs CLI |\n| --- | --- | --- |")
    print(f"| `granshear run` (whole process) | {mc:.4g} | 1 |")
    print(f"| `sim.run()` (one call) | {mp:.4g} | {mp / mc:.3f} |")
    for c in chunks:
        m = statistics.median(chunk_rates[c])
        # per call: the extra CPU time over one call, divided by the calls
        extra = (a.collisions / m - a.collisions / mp) / max(chunk_calls[c], 1)
        print(f"| `sim.run(collisions={c})` x {chunk_calls[c]} | {m:.4g} | {m / mc:.3f} "
              f"(+{extra * 1e6:.0f} us per call) |")


if __name__ == "__main__":
    main()
