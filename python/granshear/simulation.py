"""granshear.Simulation: drive the engine of `granshear run` from Python (docs/python.md).

A Simulation is a run of `granshear run`: the same validation, the same stages, the same
samples and outputs in a run directory, the same checkpoint. It adds control between the pieces:
run for a number of collisions or a time, look at the state, change alpha, the shear rate or the
TC time, save.
"""
from __future__ import annotations

import math
import numbers
import shutil
import signal
import tempfile
from pathlib import Path

import numpy as np

from . import _toml

__all__ = ["Simulation"]


def _core():
    from . import _core as c  # the compiled module (built by CMake)
    return c


def _check_count(name, v):
    if isinstance(v, bool) or not isinstance(v, (numbers.Integral, numbers.Real)):
        raise ValueError(f"{name} = {v!r} is not allowed: must be a non-negative integer")
    if isinstance(v, numbers.Real) and not isinstance(v, numbers.Integral):
        if not (math.isfinite(v) and v >= 0 and float(v).is_integer()):
            raise ValueError(f"{name} = {v!r} is not allowed: must be a non-negative integer")
    if v < 0:
        raise ValueError(f"{name} = {v!r} is not allowed: must be a non-negative integer")
    return int(v)


def _check_time(name, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v < 0:
        raise ValueError(f"{name} = {v!r} is not allowed: must be a finite number >= 0")
    return float(v)


class Simulation:
    """A granshear run driven from Python.

    ``Simulation(config)`` takes a configuration dictionary shaped like the TOML file
    (``{"system": {...}, "stage": [{...}, ...], "output": {...}}``);
    ``Simulation.from_toml(path)`` reads a file. Both validate exactly as ``granshear run`` does
    and raise ValueError with its message on bad input.

    ``out``: the run directory for the outputs (timeseries.csv, profiles.csv, summary.json,
    trajectory.h5, snapshots/, checkpoint.bin, config.toml, status.json), which must not hold a
    run yet. Without it the outputs go to a temporary directory removed by ``close()`` (or when
    the object is collected). ``progress=True`` prints the CLI's progress and stage lines.
    """

    def __init__(self, config: dict, *, out=None, progress: bool = False, base_dir=None):
        text = _toml.dumps(config)
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        self._open(lambda d: _core().Simulation.create_from_text(
            text, "", str(base), str(d), not progress, "granshear.Simulation(config)"), out)

    @classmethod
    def from_toml(cls, path, *, overrides=(), out=None, progress: bool = False) -> "Simulation":
        """A run of the configuration file ``path``; ``overrides`` are ``--set`` assignments
        (``["stage.production.alpha=0.6"]``)."""
        self = cls.__new__(cls)
        ov = [str(o) for o in overrides]
        cmd = "granshear.Simulation.from_toml(" + str(path) + ")"
        self._open(lambda d: _core().Simulation.create_from_file(
            str(path), ov, str(d), not progress, cmd), out)
        return self

    @classmethod
    def load(cls, run_dir, *, progress: bool = False) -> "Simulation":
        """Continue the run in ``run_dir`` from its checkpoint, in place, like
        ``granshear run --resume run_dir`` (a run started by the CLI or saved by ``save``)."""
        self = cls.__new__(cls)
        self._tmp = None
        self._c = _core().Simulation.resume(str(run_dir), not progress)
        return self

    def _open(self, make, out):
        self._tmp = None
        if out is None:
            self._tmp = tempfile.mkdtemp(prefix="granshear-")
            d = Path(self._tmp) / "run"
        else:
            d = Path(out)
        try:
            self._c = make(d)
        except BaseException:
            self._cleanup()
            raise

    def _cleanup(self):
        if getattr(self, "_tmp", None):
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def close(self):
        """Flush and close the outputs (and remove a temporary run directory)."""
        c = getattr(self, "_c", None)
        if c is not None:
            c.close()
            self._c = None
        self._cleanup()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _core_sim(self):
        if getattr(self, "_c", None) is None:
            raise ValueError("granshear.Simulation: the simulation is closed")
        return self._c

    # --- running ---------------------------------------------------------------------------

    def run(self, collisions=None, time=None) -> str:
        """Run the schedule for ``collisions`` more collisions and/or ``time`` more simulation
        time (whichever comes first), or, with neither, to the end of the schedule. Stages are
        crossed as ``granshear run`` crosses them (each begins with its configured alpha and
        shear rate). Returns ``"limit"`` (the amount is done) or ``"finished"`` (the schedule
        ended first, or exactly there). A stage that ends exactly at the limit is ended (its
        end-of-stage outputs written) before run returns. The GIL is released while the engine runs.

        Ctrl-C (SIGINT) stops at an event boundary: the checkpoint is written and
        KeyboardInterrupt raised; the state is consistent and ``run`` continues it exactly."""
        c = self._core_sim()
        st = c.status()
        lim_c = lim_t = None
        if collisions is not None:
            lim_c = st["collisions"] + _check_count("collisions", collisions)
        if time is not None:
            lim_t = st["time"] + _check_time("time", time)
        return self._run(c.run_until(lim_c, lim_t, False))

    def run_stage(self) -> str:
        """Run to the end of the current stage (its end-of-stage sample, snapshot, frame and
        checkpoint written). Returns ``"stage_end"``, or ``"finished"`` after the last stage."""
        c = self._core_sim()
        return self._run(c.run_until(None, None, True))

    def _run(self, why: str) -> str:
        if why == "interrupted":
            sig = self._c.interrupted_signal()
            if sig == signal.SIGTERM:
                raise SystemExit(128 + sig)
            raise KeyboardInterrupt
        return why

    # --- changing the run ------------------------------------------------------------------

    def set(self, *, alpha=None, shear_rate=None, tc=None) -> None:
        """Change the current stage from now on: ``alpha`` in (0, 1], ``shear_rate`` a number or
        ``"energy-balance"`` (from the theory at the current T), ``tc`` the TC-model time (>= 0,
        0 = off). The engine is rebuilt from the current state as at a stage boundary; the next
        stage starts with its configured values. The checkpoint records the change."""
        if alpha is not None:
            if isinstance(alpha, bool) or not isinstance(alpha, numbers.Real) or \
                    not (0 < alpha <= 1):
                raise ValueError(f"alpha = {alpha!r} is out of range: must be in (0, 1]")
            alpha = float(alpha)
        eb = False
        if shear_rate is not None:
            if isinstance(shear_rate, str):
                if shear_rate != "energy-balance":
                    raise ValueError(f"shear_rate = {shear_rate!r} is not allowed: must be a "
                                     "finite number or \"energy-balance\"")
                eb, shear_rate = True, None
            elif isinstance(shear_rate, bool) or not isinstance(shear_rate, numbers.Real) or \
                    not math.isfinite(shear_rate):
                raise ValueError(f"shear_rate = {shear_rate!r} is not allowed: must be a finite "
                                 "number or \"energy-balance\"")
            else:
                shear_rate = float(shear_rate)
        if tc is not None:
            tc = _check_time("tc", tc)
        self._core_sim().change(alpha, tc, shear_rate, eb)

    @property
    def alpha(self) -> float:
        """Coefficient of restitution now in force (settable)."""
        return self._status()["alpha"]

    @alpha.setter
    def alpha(self, value):
        self.set(alpha=value)

    @property
    def shear_rate(self) -> float:
        """Shear rate a now in force (settable: a number or "energy-balance")."""
        return self._status()["shear_rate"]

    @shear_rate.setter
    def shear_rate(self, value):
        self.set(shear_rate=value)

    @property
    def tc(self) -> float:
        """TC-model time now in force, 0 = off (settable)."""
        return self._status()["tc"]

    @tc.setter
    def tc(self, value):
        self.set(tc=value)

    # --- state -----------------------------------------------------------------------------

    def _status(self) -> dict:
        return self._core_sim().status()

    @property
    def status(self) -> dict:
        """collisions, events, time, stage (index), stages, stage_name, alpha, tc, shear_rate,
        box, particles, finished."""
        return self._status()

    @property
    def time(self) -> float:
        return self._status()["time"]

    @property
    def collisions(self) -> int:
        return self._status()["collisions"]

    @property
    def stage(self) -> int:
        """Index of the current stage (== number of stages once the schedule is finished)."""
        return self._status()["stage"]

    @property
    def finished(self) -> bool:
        return self._status()["finished"]

    @property
    def box(self) -> float:
        """Side L of the cubic cell."""
        return self._status()["box"]

    @property
    def lees_edwards_offset(self) -> float:
        """Lees-Edwards offset delta in [0, L) at the current time."""
        return self.snapshot()["offset"]

    @property
    def n_particles(self) -> int:
        return self._status()["particles"]

    @property
    def out_dir(self) -> Path:
        """The run directory the outputs are written to."""
        return Path(self._core_sim().out_dir())

    def snapshot(self) -> dict:
        """All grains at the current time (a copy): positions (N, 3) in the primary cell,
        velocities (N, 3) in the lab frame, image (N, 3) int32, and L, shear_rate, offset,
        time, collisions; for rough spheres (``[system] model = "rough"``) also
        angular_velocities (N, 3) and inertia (the moment of inertia I = q m sigma^2 / 4); for
        mixtures (``model = "mixture"``, docs/mixtures.md) also diameters (N,), masses (N,)
        and species (N,) int32 (the species label, -1 for a continuous size distribution)."""
        return self._core_sim().snapshot()

    @property
    def is_mixture(self) -> bool:
        """True for a size mixture ([system] model = "mixture", docs/mixtures.md)."""
        return "diameters" in self.snapshot()

    @property
    def diameters(self) -> np.ndarray:
        """(N,) float64 diameters by grain id (a copy): each grain's own for a mixture, all 1
        (sigma, the unit of length) for identical grains."""
        s = self.snapshot()
        return s["diameters"] if "diameters" in s else np.ones(len(s["positions"]))

    @property
    def masses(self) -> np.ndarray:
        """(N,) float64 masses by grain id (a copy): each grain's own for a mixture, all 1 (the
        unit of mass) for identical grains."""
        s = self.snapshot()
        return s["masses"] if "masses" in s else np.ones(len(s["positions"]))

    @property
    def species(self) -> np.ndarray:
        """(N,) int32 species labels by grain id: a mixture's [[species]] index (-1 for a
        continuous size distribution), 0 for identical grains."""
        s = self.snapshot()
        return s["species"] if "species" in s else np.zeros(len(s["positions"]), np.int32)

    def species_temperatures(self) -> dict:
        """A mixture's temperature per species, {"S0": T_S0, ...}: sum_{i in s} m_i |V_i|^2 /
        (3 N_s), the T_S<k> columns of timeseries.csv; {} for a continuous size distribution
        and for identical grains."""
        s = self.snapshot()
        if "species" not in s:
            return {}
        V = s["velocities"]
        V[:, 0] -= s["shear_rate"] * s["positions"][:, 1]
        e = s["masses"] * np.einsum("ij,ij->i", V, V)
        return {f"S{k}": float(e[s["species"] == k].sum() / (3 * np.count_nonzero(
            s["species"] == k))) for k in sorted(set(s["species"].tolist())) if k >= 0}

    @property
    def positions(self) -> np.ndarray:
        """(N, 3) float64, a new copy on every access: every grain at the current time (the
        engine's grains each live on their own clock; they are brought to now), in the primary
        cell [-L/2, L/2)^3 with the Lees-Edwards wraps applied, indexed by grain id."""
        return self.snapshot()["positions"]

    @property
    def velocities(self) -> np.ndarray:
        """(N, 3) float64 lab-frame velocities at the current time (a copy)."""
        return self.snapshot()["velocities"]

    @property
    def peculiar_velocities(self) -> np.ndarray:
        """(N, 3) float64 V = v - a y x_hat at the current time (a copy)."""
        s = self.snapshot()
        v = s["velocities"]
        v[:, 0] -= s["shear_rate"] * s["positions"][:, 1]
        return v

    @property
    def angular_velocities(self) -> np.ndarray:
        """(N, 3) float64 angular velocities of rough spheres at the current time (a copy);
        ValueError for smooth spheres, which have none."""
        s = self.snapshot()
        if "angular_velocities" not in s:
            raise ValueError("smooth spheres have no angular velocities "
                             "(set [system] model = \"rough\")")
        return s["angular_velocities"]

    def rotational_temperature(self) -> float:
        """Rotational temperature of rough spheres, I sum_i |w_i|^2 / (3 N), the T_rot of
        timeseries.csv (docs/rough-spheres.md); ValueError for smooth spheres."""
        s = self.snapshot()
        if "angular_velocities" not in s:
            raise ValueError("smooth spheres have no rotational temperature "
                             "(set [system] model = \"rough\")")
        w = s["angular_velocities"]
        return float(s["inertia"] * np.einsum("ij,ij->", w, w) / (3 * len(w)))

    # --- observables -----------------------------------------------------------------------

    def observe(self, restart_window: bool = True) -> dict:
        """Everything a sample of timeseries.csv holds, measured now: ``values`` (a dict with the
        timeseries.csv column names: T, T_local, Txx..Tyz, Pxx..Pyz, Z, collision_rate,
        dissipation_rate, px.., mode_*), ``profile_y`` and ``profile_z`` (dicts of arrays as in
        profiles.csv), ``modes`` (per m: k and (complex amplitude, noise floor) of n, T, ux, uy,
        uz), and ``window``. The windowed quantities (P, Z, rates) average over the window: the
        time since the previous observe() or pressure_tensors() (or the last change of stage,
        alpha, shear rate or tc); NaN for an empty window. ``restart_window=False`` leaves the
        window running (the other observables below never restart it). Measuring never changes
        the trajectory."""
        return self._core_sim().observe(restart_window)

    def temperature(self) -> float:
        """Granular temperature relative to the imposed profile a y, the T of timeseries.csv:
        sum_i |V_i - Vbar|^2 / (3 (N - 1)) with V = v - a y x (docs/observables.md); for hard disks
        (dimension 2) / (2 (N - 1)). Mixtures: mass-weighted, sum_i m_i |V_i - Vbar|^2 /
        (3 (N - 1)) with Vbar the centre-of-mass velocity."""
        s = self.snapshot()
        V = s["velocities"]
        V[:, 0] -= s["shear_rate"] * s["positions"][:, 1]
        if "masses" in s:
            m = s["masses"]
            V = V - (m[:, None] * V).sum(axis=0) / m.sum()
            return float(np.einsum("i,ij,ij->", m, V, V) / (3 * (len(V) - 1)))
        V = V - V.mean(axis=0)
        return float(np.einsum("ij,ij->", V, V) / (self.dimension * (len(V) - 1)))

    def local_temperature(self) -> float:
        """Temperature relative to the local mean flow (T_local of timeseries.csv)."""
        return self.observe(False)["values"]["T_local"]

    def kinetic_pressure_tensor(self) -> np.ndarray:
        """Instantaneous kinetic pressure tensor sum_i V_i V_i^T / L^3, (3, 3) (hard disks: / L^2,
        the z row and column 0; mixtures: sum_i m_i V_i V_i^T / L^3)."""
        s = self.snapshot()
        V = s["velocities"]
        V[:, 0] -= s["shear_rate"] * s["positions"][:, 1]
        if "masses" in s:
            return (s["masses"][:, None] * V).T @ V / self.box ** 3
        return V.T @ V / self.box ** self.dimension

    def pressure_tensors(self) -> dict:
        """The pressure tensor averaged over the window (see observe), which then starts again:
        {"kinetic", "collisional", "total"} (3, 3) arrays, "duration" of the window. NaN for an
        empty window. Hard disks: per unit area, L^2."""
        w = self.observe()["window"]
        vol = self.box ** self.dimension
        dt = w["duration"]
        if not dt > 0:
            nan = np.full((3, 3), np.nan)
            return {"kinetic": nan, "collisional": nan.copy(), "total": nan.copy(), "duration": dt}
        k = w["kinetic"] / (vol * dt)
        c = w["virial"] / (vol * dt)
        return {"kinetic": k, "collisional": c, "total": k + c, "duration": dt}

    def fourier_modes(self) -> dict:
        """Fourier modes along z (hard disks: along y) at the configured output.modes:
        {m: {"k": k, "n": A, "T": A, "ux": A, "uy": A, "uz": A}} with A the complex amplitude
        (docs/modes.md)."""
        out = {}
        for md in self.observe(False)["modes"]:
            out[md["m"]] = {"k": md["k"], **{f: md[f][0] for f in ("n", "T", "ux", "uy", "uz")}}
        return out

    def profiles(self, axis: str = "z") -> dict:
        """The profile along ``axis`` ("y" or "z") now: center, count, density, ux_lab, ux, uy,
        uz, T (arrays of output.profile_bins bins, as in profiles.csv)."""
        if axis not in ("y", "z"):
            raise ValueError(f"axis = {axis!r} is not allowed: must be 'y' or 'z'")
        return self.observe(False)["profile_" + axis]

    # --- checkpoints -----------------------------------------------------------------------

    def save(self, run_dir=None) -> Path:
        """Write the checkpoint (outputs flushed first). With ``run_dir``, also copy the whole
        run directory there (it must not exist): ``granshear run --resume run_dir`` and
        ``Simulation.load(run_dir)`` continue from this point. Returns the directory."""
        c = self._core_sim()
        c.write_checkpoint()
        src = Path(c.out_dir())
        if run_dir is None:
            return src
        dst = Path(run_dir)
        if dst.exists():
            raise ValueError(f"save: '{dst}' exists; choose a new directory")
        shutil.copytree(src, dst)
        return dst

    @property
    def dimension(self) -> int:
        """3 for spheres, 2 for hard disks ([system] dimension = 2, docs/two-dimensions.md)."""
        if getattr(self, "_dimension", None) is None:
            import tomllib
            system = tomllib.loads(self.config_toml).get("system", {})
            self._dimension = int(system.get("dimension", 3))
        return self._dimension

    @property
    def config_toml(self) -> str:
        """The effective configuration (config.toml of the run directory)."""
        return self._core_sim().config_toml()

    def __repr__(self):
        if getattr(self, "_c", None) is None:
            return "<granshear.Simulation (closed)>"
        s = self._status()
        return (f"<granshear.Simulation N={s['particles']} L={s['box']:.6g} stage={s['stage']}/"
                f"{s['stages']} collisions={s['collisions']} time={s['time']:.6g} "
                f"alpha={s['alpha']:g} a={s['shear_rate']:.6g}>")
