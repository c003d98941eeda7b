"""Readers for a granshear run directory (written by `granshear run`).

Everything here is plain numpy + the standard library (no pandas, no ASE), and tolerant of a run
that is still being written: a CSV whose last line is incomplete (the writer appends and flushes
in blocks) loses that line only; rows whose field count does not match the header are skipped;
"nan", "inf" and empty fields read as NaN.

    from granshear import rundir
    ts = rundir.read_timeseries("run")          # dict: column name -> numpy array (float or str)
    amp, floor = rundir.mode_series(ts, "ux")   # |u_x,k| at k = 2 pi / L and its noise floor
    prof = rundir.read_profiles("run")          # dict of arrays, one row per bin per sample
    snaps = rundir.list_snapshots("run")        # [SnapshotInfo(collisions, time, path), ...]
    s = rundir.read_xyz(snaps[-1].path)         # Snapshot: pos, vel (N x 3), L, offset, ...
    cfg = rundir.read_config("run"); summ = rundir.read_summary("run")
    frames = rundir.read_frame_info("run")     # per H5MD frame: step, time, stage, alpha, a (h5py)

Column layout of timeseries.csv: collisions, events, time, stage, T, T_local, T_ab, P_ab, Z,
collision_rate, dissipation_rate, px, py, pz, pec_px, shear_rate, alpha, strain_offset, then for
each field f in n, T, ux, uy, uz and each mode number m: mode_<f>[_m<m>]_{re,im,amp,phase,floor}
(no _m suffix for m = 1).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MODE_FIELDS = ("n", "T", "ux", "uy", "uz")


class RunDirError(RuntimeError):
    """A run directory (or one of its files) cannot be read."""


# ---------------------------------------------------------------------------------------------
# CSV


def _to_float(s: str) -> float:
    s = s.strip()
    if not s:
        return math.nan
    try:
        return float(s)  # accepts nan, inf, -inf, 1e-3 ...
    except ValueError:
        return math.nan


def _split_csv_line(line: str) -> list[str]:
    """Split one CSV line; fields with a quote go through the csv module (rare: stage names)."""
    if '"' not in line:
        return line.split(",")
    import csv

    return next(csv.reader([line]))


def read_csv(path) -> dict[str, np.ndarray]:
    """Columns of a CSV file with a header line, as numpy arrays.

    Numeric columns become float64 arrays (NaN where a field is empty or not a number); a column in
    which some non-empty field is not a number (e.g. profiles' `axis`) stays an array of str.
    Comment lines (#...) and blank lines are ignored. If the file does not end with a newline the
    last line is dropped (a writer is appending to it); rows with the wrong number of fields are
    dropped. A file with a header only gives arrays of length 0.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise RunDirError(f"{path}: cannot read ({e.strerror or e})") from e
    text = raw.decode("utf-8", errors="replace")
    lines = text.split("\n")
    if lines and lines[-1] != "":
        lines = lines[:-1]  # incomplete last line (file being appended to)
    lines = [ln.rstrip("\r") for ln in lines if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise RunDirError(f"{path}: empty (no header line)")
    header = [h.strip() for h in _split_csv_line(lines[0])]
    # A trailing comma in the header would give an empty last name: drop it (and the matching
    # empty field of each row).
    trailing = header and header[-1] == ""
    if trailing:
        header = header[:-1]
    nf = len(header)
    rows = []
    for ln in lines[1:]:
        f = _split_csv_line(ln)
        if trailing and len(f) == nf + 1 and f[-1].strip() == "":
            f = f[:-1]
        if len(f) == nf:
            rows.append(f)
    cols: dict[str, np.ndarray] = {}
    if not rows:
        for h in header:
            cols[h] = np.zeros(0)
        return cols
    table = list(zip(*rows))
    for h, col in zip(header, table):
        try:
            cols[h] = np.array(col, dtype=float)  # fast path: every field is a number / nan
        except ValueError:
            vals = [_to_float(v) for v in col]
            nonnum = sum(1 for v, s in zip(vals, col) if math.isnan(v) and s.strip().lower()
                         not in ("", "nan", "-nan", "+nan"))
            if nonnum:
                cols[h] = np.array([s.strip() for s in col], dtype=str)
            else:
                cols[h] = np.array(vals, dtype=float)
    return cols


def read_timeseries(run_dir) -> dict[str, np.ndarray]:
    """timeseries.csv of a run directory as a dict of arrays (see read_csv)."""
    path = Path(run_dir) / "timeseries.csv"
    if not path.is_file():
        raise RunDirError(f"{run_dir}: no timeseries.csv (not a granshear run directory?)")
    ts = read_csv(path)
    for needed in ("collisions", "time", "T"):
        if needed not in ts:
            raise RunDirError(f"{path}: no column '{needed}'")
    return ts


def n_rows(cols: dict[str, np.ndarray]) -> int:
    return len(next(iter(cols.values()))) if cols else 0


def mode_stem(f: str, m: int = 1) -> str:
    """Column stem of field f at mode m: mode_ux, mode_ux_m2, ..."""
    return f"mode_{f}" if m == 1 else f"mode_{f}_m{m}"


def mode_numbers(ts: dict[str, np.ndarray]) -> list[int]:
    """The mode numbers m present in a time series (from its column names)."""
    ms = set()
    for c in ts:
        mt = re.fullmatch(r"mode_[A-Za-z]+(?:_m(\d+))?_amp", c)
        if mt:
            ms.add(int(mt.group(1)) if mt.group(1) else 1)
    return sorted(ms)


def mode_series(ts: dict[str, np.ndarray], f: str, m: int = 1, thermal_units: bool = False):
    """(amplitude, floor) arrays of field f at k = 2 pi m / L, or (None, None) if absent.

    thermal_units=True divides velocity modes by sqrt(T) and the temperature mode by T (density is
    already relative to the mean density), so amplitudes of runs at different T compare; the
    floors become 2/sqrt(N), 2 sqrt(2/3)/sqrt(N) and 2/sqrt(N).
    """
    stem = mode_stem(f, m)
    if stem + "_amp" not in ts:
        return None, None
    amp = np.asarray(ts[stem + "_amp"], dtype=float)
    floor = np.asarray(ts.get(stem + "_floor", np.full_like(amp, np.nan)), dtype=float)
    if thermal_units:
        T = np.asarray(ts["T"], dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            if f in ("ux", "uy", "uz"):
                s = np.sqrt(T)
            elif f == "T":
                s = T
            else:
                s = np.ones_like(T)
            s = np.where(s > 0, s, np.nan)
            amp, floor = amp / s, floor / s
    return amp, floor


def stage_segments(ts: dict[str, np.ndarray]) -> list[tuple[int, int, object]]:
    """[(first_row, last_row_exclusive, stage_value), ...] for consecutive runs of `stage`."""
    n = n_rows(ts)
    st = ts.get("stage")
    if st is None or n == 0:
        return [(0, n, 0)] if n else []
    segs = []
    start = 0
    for i in range(1, n + 1):
        if i == n or st[i] != st[start]:
            v = st[start]
            if isinstance(v, (float, np.floating)) and float(v).is_integer():
                v = int(v)
            segs.append((start, i, v))
            start = i
    return segs


# ---------------------------------------------------------------------------------------------
# Profiles


def read_profiles(run_dir) -> dict[str, np.ndarray] | None:
    """profiles.csv as a dict of arrays (axis is str), or None if the file is missing/empty."""
    path = Path(run_dir) / "profiles.csv"
    if not path.is_file():
        return None
    try:
        p = read_csv(path)
    except RunDirError:
        return None
    if n_rows(p) == 0 or "axis" not in p:
        return None
    p["axis"] = np.asarray(p["axis"]).astype(str)
    return p


def profile_at(prof: dict[str, np.ndarray] | None, collisions: float, axis: str = "z",
               tolerance: float | None = None):
    """The profile sample nearest in collisions (dict of per-bin arrays sorted by bin), or None.

    tolerance: maximum allowed |sample collisions - collisions| (None: any).
    """
    if prof is None:
        return None
    sel = prof["axis"] == axis
    if not np.any(sel):
        return None
    c = prof["collisions"][sel]
    uniq = np.unique(c)
    j = int(np.argmin(np.abs(uniq - collisions)))
    cbest = uniq[j]
    if tolerance is not None and abs(cbest - collisions) > tolerance:
        return None
    rows = np.where(sel)[0][c == cbest]
    # If two samples share a collision count (end of a stage and start of the next), keep the
    # last row of each bin; then sort by bin.
    last = {}
    for r in rows:
        last[prof["bin"][r]] = r
    rows = np.array([last[b] for b in sorted(last)], dtype=int)
    out = {k: v[rows] for k, v in prof.items()}
    out["sample_collisions"] = float(cbest)
    return out


# ---------------------------------------------------------------------------------------------
# Extended XYZ snapshots

_KV = re.compile(r'([A-Za-z_][A-Za-z0-9_\-]*)=("(?:[^"\\]|\\.)*"|\'[^\']*\'|\S+)')


def parse_xyz_comment(line: str) -> dict[str, str]:
    """key=value pairs of an extended-XYZ comment line (quotes removed, \\" unescaped)."""
    info = {}
    for k, v in _KV.findall(line):
        if len(v) >= 2 and v[0] == v[-1] and v[0] in "\"'":
            v = v[1:-1].replace('\\"', '"').replace("\\\\", "\\")
        info[k] = v
    return info


@dataclass
class Snapshot:
    path: Path
    N: int
    L: float
    offset: float
    time: float
    collisions: float
    shear_rate: float
    pos: np.ndarray  # N x 3, from the cell centre, in [-L/2, L/2)
    vel: np.ndarray  # N x 3, lab frame
    radius: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    @property
    def stage(self):
        return self.info.get("Stage")

    @property
    def alpha(self):
        return _float_or_nan(self.info.get("Alpha"))

    def peculiar_vx(self) -> np.ndarray:
        """v_x - a y (the imposed profile removed)."""
        return self.vel[:, 0] - self.shear_rate * self.pos[:, 1]


def _float_or_nan(s) -> float:
    if s is None:
        return math.nan
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def _properties_columns(props: str) -> dict[str, tuple[int, int]]:
    """Properties=species:S:1:pos:R:3:... -> {name: (first column, count)}."""
    parts = props.split(":")
    cols = {}
    c = 0
    for i in range(0, len(parts) - 2, 3):
        name, _, cnt = parts[i], parts[i + 1], int(parts[i + 2])
        cols[name] = (c, cnt)
        c += cnt
    return cols


def read_xyz_header(path) -> dict[str, str]:
    """Only the comment line of an XYZ file (cheap: for listing snapshots)."""
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        fh.readline()
        return parse_xyz_comment(fh.readline())


def read_xyz(path) -> Snapshot:
    """Read one extended-XYZ snapshot (granshear's, or any with Lattice, pos and velo)."""
    path = Path(path)
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as fh:
            first = fh.readline()
            comment = fh.readline()
            body = fh.read()
    except OSError as e:
        raise RunDirError(f"{path}: cannot read ({e.strerror or e})") from e
    try:
        N = int(first.strip())
    except ValueError as e:
        raise RunDirError(
            f"{path}:1: expected the number of particles, got {first.strip()!r}") from e
    info = parse_xyz_comment(comment)
    props = info.get("Properties", "species:S:1:pos:R:3:velo:R:3:radius:R:1")
    pc = _properties_columns(props)
    if "pos" not in pc:
        raise RunDirError(f"{path}:2: Properties has no pos column")
    vname = next((v for v in ("velo", "velocities", "vel", "momenta") if v in pc), None)
    lines = body.split("\n")
    rows = [ln.split() for ln in lines[:N]]
    if len(rows) < N or any(len(r) < sum(c for _, c in pc.values()) for r in rows):
        raise RunDirError(f"{path}: truncated ({len(rows)} of {N} particle lines complete)")
    try:
        # Drop string columns (species), keep the numbers.
        def block(name):
            c0, cnt = pc[name]
            return np.array([r[c0:c0 + cnt] for r in rows], dtype=float)

        pos = block("pos")
        vel = block(vname) if vname else np.full((N, 3), np.nan)
        radius = block("radius")[:, 0] if "radius" in pc else None
    except ValueError as e:
        raise RunDirError(f"{path}: bad number in particle lines ({e})") from e
    lat = [float(x) for x in info.get("Lattice", "").split()] if "Lattice" in info else []
    if len(lat) == 9:
        L = lat[0]
        offset_lat = lat[3]
    else:
        span = pos.max(axis=0) - pos.min(axis=0)
        L = float(np.max(span))
        offset_lat = 0.0
    offset = _float_or_nan(info.get("LeesEdwardsOffset"))
    if math.isnan(offset):
        offset = offset_lat
    shear = _float_or_nan(info.get("ShearRate"))
    if math.isnan(shear):
        shear = 0.0
    # Positions of a cell not centred on 0 (Origin = corner of the sheared cell): shift.
    if "Origin" in info and len(lat) == 9:
        org = np.array([float(x) for x in info["Origin"].split()])
        centre = org + 0.5 * (np.array(lat[0:3]) + np.array(lat[3:6]) + np.array(lat[6:9]))
        if np.max(np.abs(centre)) > 1e-9 * max(L, 1.0):
            pos = pos - centre
    return Snapshot(path=path, N=N, L=L, offset=offset, time=_float_or_nan(info.get("Time")),
                    collisions=_float_or_nan(info.get("Collisions")), shear_rate=shear, pos=pos,
                    vel=vel, radius=radius, info=info)


@dataclass
class SnapshotInfo:
    collisions: float
    time: float
    path: Path
    stage: str | None = None


def list_snapshots(run_dir) -> list[SnapshotInfo]:
    """The complete XYZ snapshots of a run (snapshots/*.xyz, *.tmp ignored), sorted by collisions.

    The collision count comes from the comment line (Collisions=), or the file name
    snapshot_<collisions>.xyz if the comment line has none.
    """
    d = Path(run_dir) / "snapshots"
    out = []
    if not d.is_dir():
        return out
    for p in sorted(d.glob("*.xyz")):
        try:
            info = read_xyz_header(p)
        except OSError:
            continue
        c = _float_or_nan(info.get("Collisions"))
        if math.isnan(c):
            mt = re.search(r"(\d+)", p.stem)
            c = float(mt.group(1)) if mt else math.nan
        out.append(SnapshotInfo(collisions=c, time=_float_or_nan(info.get("Time")), path=p,
                                stage=info.get("Stage")))
    out.sort(key=lambda s: (math.isnan(s.collisions), s.collisions, s.path.name))
    return out


# ---------------------------------------------------------------------------------------------
# Config and summary


def read_config(run_dir) -> dict:
    """config.toml as a dict ({} if missing or unreadable)."""
    path = Path(run_dir) / "config.toml"
    if not path.is_file():
        return {}
    try:
        import tomllib

        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except Exception:  # noqa: BLE001 - a plot must not die on a config it cannot parse
        return {}


def read_summary(run_dir) -> dict:
    """summary.json as a dict ({} if missing or unreadable; written at the end of each stage)."""
    path = Path(run_dir) / "summary.json"
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def read_frame_info(run_dir) -> dict[str, np.ndarray] | None:
    """Per-frame record of trajectory.h5: step, time, offset, shear_rate, stage, alpha (arrays,
    one entry per frame). None without a trajectory; shear_rate, stage and alpha are None for a
    file written before granshear recorded them. Needs h5py (imported here only)."""
    path = Path(run_dir) / "trajectory.h5"
    if not path.is_file():
        return None
    import h5py

    with h5py.File(path, "r") as f:
        p = f["particles/all"]

        def get(name, column=False):
            if name not in p:
                return None
            v = p[name][()]
            return v[:, 0] if column else v

        return {"step": p["position/step"][()], "time": p["position/time"][()],
                "offset": get("lees_edwards/offset/value", True),
                "shear_rate": get("lees_edwards/shear_rate/value", True),
                "stage": get("stage/value"), "alpha": get("alpha/value")}


def box_side(run_dir, N: int | None = None) -> float | None:
    """L of the run: summary.json box, or config [system] box, or (N / density)^(1/3)."""
    s = read_summary(run_dir)
    if isinstance(s.get("box"), (int, float)):
        return float(s["box"])
    cfg = read_config(run_dir).get("system", {})
    if isinstance(cfg.get("box"), (int, float)):
        return float(cfg["box"])
    N = N or cfg.get("N") or s.get("N")
    dens = cfg.get("density") or s.get("density")
    if N and dens:
        return float((N / dens) ** (1.0 / 3.0))
    return None


def stage_names(run_dir) -> list[str]:
    """Stage names from config.toml, in order."""
    return [str(st.get("name", f"stage {i}")) for i, st in
            enumerate(read_config(run_dir).get("stage", []))]


def dimension(run_dir) -> int:
    """2 for hard disks ([system] dimension = 2), else 3."""
    d = read_config(run_dir).get("system", {}).get("dimension", 3)
    return 2 if d == 2 else 3


def n_particles(run_dir) -> int | None:
    cfg = read_config(run_dir).get("system", {})
    if isinstance(cfg.get("N"), int):
        return cfg["N"]
    s = read_summary(run_dir)
    return s.get("N") if isinstance(s.get("N"), int) else None


# ---------------------------------------------------------------------------------------------
# Small numerical helpers shared by the plot modules


def fit_sine(z, f, L: float, m: int = 1, with_offset: bool = True) -> dict:
    """Least-squares fit f = A sin(k z + phi) + c, k = 2 pi m / L fixed (as in sine_fit.hpp).

    Linear in (b_s, b_c, c): A = hypot(b_s, b_c), phi = atan2(b_c, b_s). Returns dict with A, phi,
    c, k, residual_rms, n_points, ok.
    """
    z = np.asarray(z, dtype=float)
    f = np.asarray(f, dtype=float)
    ok = np.isfinite(z) & np.isfinite(f)
    z, f = z[ok], f[ok]
    k = 2 * math.pi * m / L
    cols = [np.sin(k * z), np.cos(k * z)]
    if with_offset:
        cols.append(np.ones_like(z))
    X = np.column_stack(cols) if len(z) else np.zeros((0, len(cols)))
    if len(z) < X.shape[1]:
        return dict(ok=False, A=math.nan, phi=math.nan, c=math.nan, k=k, residual_rms=math.nan,
                    n_points=int(len(z)))
    coef, *_ = np.linalg.lstsq(X, f, rcond=None)
    bs, bc = coef[0], coef[1]
    c = coef[2] if with_offset else 0.0
    res = f - X @ coef
    return dict(ok=True, A=float(math.hypot(bs, bc)), phi=float(math.atan2(bc, bs)), c=float(c),
                k=k, residual_rms=float(np.sqrt(np.mean(res ** 2))), n_points=int(len(z)))


def binned_density(z, L: float, nbins: int = 32, N: int | None = None):
    """Histogram of z in nbins over [-L/2, L/2): (centres, density relative to the mean)."""
    z = np.asarray(z, dtype=float)
    edges = np.linspace(-L / 2, L / 2, nbins + 1)
    cnt, _ = np.histogram(z, bins=edges)
    centres = 0.5 * (edges[1:] + edges[:-1])
    mean = (N or len(z)) / nbins
    return centres, cnt / mean if mean > 0 else cnt * np.nan


def smooth(y, w: int):
    """Centred moving average of width w (odd), NaN-aware, edges with the available points."""
    y = np.asarray(y, dtype=float)
    w = max(1, int(w) | 1)
    if w == 1 or len(y) == 0:
        return y.copy()
    good = np.isfinite(y)
    yy = np.where(good, y, 0.0)
    ker = np.ones(w)
    num = np.convolve(yy, ker, mode="same")
    den = np.convolve(good.astype(float), ker, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, np.nan)
