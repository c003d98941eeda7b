"""granshear: Python side of the sheared-granular-flow simulator (docs/python.md).

    import granshear
    sim = granshear.Simulation.from_toml("examples/study_N500_alpha0.7.toml")  # or (config: dict)
    sim.run(collisions=100_000); x = sim.positions
    granshear.theory.summary(density=0.25, alpha=0.7, particles=500)
    granshear.RunDir("runs/N500_alpha0.7").timeseries["T"]

The readers and plots (rundir, plot_run, ...) need only numpy/matplotlib; Simulation and theory
need the compiled module granshear._core (built by CMake into build/python/granshear), loaded
when first used.
"""
__version__ = "0.1.0"

__all__ = ["Simulation", "RunDir", "theory", "rundir", "__version__"]


def __getattr__(name):
    import importlib
    if name == "Simulation":
        return importlib.import_module(".simulation", __name__).Simulation
    if name == "RunDir":
        return importlib.import_module(".run_directory", __name__).RunDir
    if name in ("theory", "rundir"):
        return importlib.import_module("." + name, __name__)
    raise AttributeError(f"module 'granshear' has no attribute {name!r}")
