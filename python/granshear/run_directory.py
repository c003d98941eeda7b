"""granshear.RunDir: every output of a `granshear run` (or a granshear.Simulation) as numpy.

A thin, documented front of the readers in granshear.rundir (which stay usable on their own):

    rd = granshear.RunDir("runs/N500_alpha0.7")
    rd.timeseries["T"]            # timeseries.csv: column name -> numpy array
    rd.profiles                   # profiles.csv (dict of arrays, one row per bin per sample)
    rd.profile(collisions, "z")   # the profile along z of the sample nearest to `collisions`
    rd.config, rd.summary, rd.status      # config.toml, summary.json, status.json as dicts
    rd.snapshots                  # [SnapshotInfo(collisions, time, path, stage)] of snapshots/
    rd.snapshot(-1)               # one XYZ snapshot: .pos, .vel (N x 3), .L, .offset, .time ...
    rd.frames()                   # trajectory.h5: dict of step, time, position, velocity, image,
                                  # box_edges, offset (numpy arrays, frames first)
    rd.observable("T")            # an H5MD observable: (step, time, value)

Files are read when first asked for and cached; ``refresh()`` forgets the cache (a run that is
still being written). Missing files: an empty dict / list, or RunDirError for trajectory.h5.
"""
from __future__ import annotations

import json
from functools import cached_property
from pathlib import Path

import numpy as np

from . import rundir

__all__ = ["RunDir"]


class RunDir:
    def __init__(self, path):
        self.path = Path(path)
        if not self.path.is_dir():
            raise rundir.RunDirError(f"run directory '{self.path}' does not exist")

    def refresh(self):
        for k in ("timeseries", "profiles", "config", "summary", "status", "snapshots"):
            self.__dict__.pop(k, None)

    @cached_property
    def timeseries(self) -> dict[str, np.ndarray]:
        return rundir.read_timeseries(self.path)

    @cached_property
    def profiles(self) -> dict[str, np.ndarray]:
        return rundir.read_profiles(self.path) or {}

    def profile(self, collisions: float, axis: str = "z") -> dict:
        """Profile along ``axis`` of the sample nearest to ``collisions``."""
        return rundir.profile_at(self.profiles or None, collisions, axis)

    @cached_property
    def config(self) -> dict:
        return rundir.read_config(self.path)

    @cached_property
    def summary(self) -> dict:
        return rundir.read_summary(self.path)

    @cached_property
    def status(self) -> dict:
        p = self.path / "status.json"
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return {}

    @cached_property
    def snapshots(self) -> list:
        return rundir.list_snapshots(self.path)

    def snapshot(self, index: int = -1):
        snaps = self.snapshots
        if not snaps:
            raise rundir.RunDirError(f"'{self.path}': no snapshots in snapshots/")
        return rundir.read_xyz(snaps[index].path)

    @property
    def stage_names(self) -> list[str]:
        return rundir.stage_names(self.path)

    def _h5(self):
        p = self.path / "trajectory.h5"
        if not p.is_file():
            raise rundir.RunDirError(f"'{p}' does not exist (output.h5md = false?)")
        import h5py
        return h5py.File(p, "r")

    def frames(self) -> dict[str, np.ndarray]:
        """The H5MD trajectory frames: step (collisions), time, position, velocity, image,
        box_edges, offset."""
        with self._h5() as f:
            p = f["particles/all"]
            return {
                "step": p["position/step"][:], "time": p["position/time"][:],
                "position": p["position/value"][:], "velocity": p["velocity/value"][:],
                "image": p["image/value"][:], "box_edges": p["box/edges/value"][:],
                "offset": p["lees_edwards/offset/value"][:, 0],
            }

    def observable(self, name: str):
        """(step, time, value) of the H5MD observable ``name`` (T, pressure_tensor, mode_ux_m1,
        profile_z_T, ...)."""
        with self._h5() as f:
            g = f["observables/" + name]
            return g["step"][:], g["time"][:], g["value"][:]

    def observable_names(self) -> list[str]:
        with self._h5() as f:
            return sorted(f["observables"].keys())

    def __repr__(self):
        return f"RunDir('{self.path}')"
