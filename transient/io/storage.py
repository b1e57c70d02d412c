"""HDF5 trajectories: a streaming writer (resizable, chunked, compressed datasets flushed per
block, so an interrupted run leaves a readable file) and `load`, the reader.

Layout (format_version 1): see README "HDF5 layout".
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import errno
import os
import shutil
import sys

import h5py
import numpy as np

from ..errors import TrajectoryFileError
from ..physics.params import FLAT_FIELDS, Parameters
from .output import OutputError
from .records import SteadySummary

FORMAT = "transient-trajectory"
FORMAT_VERSION = 1
READABLE_VERSIONS = (1,)

SERIES = {
    "t": "s",
    "x": "m",
    "h_f": "m",
    "theta": "rad",
    "u_c": "m/s",
    "omega": "rad/s",
    "dh_f_dt": "m/s",
    "lift": "N/m",
    "drag": "N/m",
    "torque": "N m/m",
    "load_lift": "N/m",
    "load_drag": "N/m",
    "load_torque": "N m/m",
    "min_gap": "m",
    "h_min": "m",
    "steady_measure": "1",
    "residual_lift": "1",
    "residual_drag": "1",
    "residual_torque": "1",
    "spatial_error": "1",
}
"""Datasets under /trajectory (1-D, one value per saved time) and their units."""

OPTIONAL_SERIES = ("spatial_error", "h_min")
"""Series that files written before they existed lack (read back only when present)."""


def json_default(v):
    """`json.dump(..., default=json_default)`: numpy scalars and arrays as plain numbers and lists."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


FULL_BELOW = 1 << 16
"""Free bytes under which a failed write is reported as a full file system (HDF5's errors seldom say so)."""


class WriteError(OutputError):
    """A trajectory file that could not be written (the file system full, or another I/O failure)."""

    def __init__(self, path: str, error: BaseException):
        try:
            full = shutil.disk_usage(os.path.dirname(os.path.abspath(path))).free < FULL_BELOW
        except OSError:
            full = False
        full = full or getattr(error, "errno", None) == errno.ENOSPC
        why = "no space left on the device" if full else f"{type(error).__name__}: {error}"
        super().__init__(f"{path}: cannot be written: {why}; nothing was kept")


def _from_h5py_free(tb) -> bool:
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is not None and "_objects.pyx" in tb.tb_frame.f_code.co_filename


def _quiet_h5py_frees(unraisable):
    """sys.unraisablehook once a write failed: h5py's failures to free a broken file's ids (and the tracebacks it
    prints for them through sys.excepthook, `_quiet_h5py_tracebacks`) are dropped; anything else goes on as it was."""
    if "h5py._objects" not in str(unraisable.object):
        _quiet_h5py_frees.previous(unraisable)


def _quiet_h5py_tracebacks(kind, value, tb):
    if not _from_h5py_free(tb):
        _quiet_h5py_tracebacks.previous(kind, value, tb)


class Writer:
    """Streams a trajectory into an HDF5 file while the run goes on. Any failure to write raises `WriteError`
    after removing the file (a file it could not write is not a trajectory)."""

    def __init__(self, path: str, *, grid_x: np.ndarray, save_pressure: bool, attrs: dict, groups: dict):
        self.path = path
        self.f: h5py.File | None = None
        with self._writing():
            self._create(grid_x, save_pressure, attrs, groups)

    @property
    def file(self) -> h5py.File:
        """The open file (a Writer that has discarded its file has none)."""
        if self.f is None:
            raise WriteError(self.path, ValueError("the file was discarded"))
        return self.f

    @contextlib.contextmanager
    def _writing(self):
        try:
            yield
        except (OSError, RuntimeError, ValueError) as e:
            self.discard()
            raise WriteError(self.path, e) from None

    def discard(self):
        """Close and remove the file. A file HDF5 failed to write leaves ids it cannot free: their complaints, at
        whatever moment they are collected, are not shown (`_quiet_h5py_frees`)."""
        if sys.unraisablehook is not _quiet_h5py_frees:
            _quiet_h5py_frees.previous, sys.unraisablehook = sys.unraisablehook, _quiet_h5py_frees
            _quiet_h5py_tracebacks.previous, sys.excepthook = sys.excepthook, _quiet_h5py_tracebacks
        self._datasets = []
        with contextlib.suppress(Exception):
            if self.f is not None and self.f.id.valid:
                self.f.close()
        self.f = None
        with contextlib.suppress(FileNotFoundError):
            os.remove(self.path)

    def _create(self, grid_x, save_pressure, attrs, groups):
        self.f = h5py.File(self.path, "w")
        self.f.attrs.update(
            format=FORMAT,
            format_version=FORMAT_VERSION,
            status="running",
            message="",
            created=datetime.datetime.now(datetime.timezone.utc).isoformat(),
            command_line=" ".join(sys.argv),
        )
        self.f.attrs.update(attrs)
        for name, values in groups.items():
            g = self.f.require_group(name)
            g.attrs.update(values)
        grid = self.f.create_group("grid")
        grid.create_dataset("x", data=grid_x).attrs["units"] = "m"
        traj = self.f.create_group("trajectory")
        for name, units in SERIES.items():
            traj.create_dataset(
                name, shape=(0,), maxshape=(None,), chunks=(256,), dtype="f8", compression="gzip"
            ).attrs["units"] = units
        if save_pressure:
            traj.create_dataset(
                "pressure",
                shape=(0, len(grid_x)),
                maxshape=(None, len(grid_x)),
                chunks=(16, len(grid_x)),
                dtype="f8",
                compression="gzip",
            ).attrs["units"] = "Pa"
        self._datasets = list(traj.items())  # held: not looked up again for every block
        self.f.flush()

    def append(self, block: dict):
        k = len(block["t"])
        with self._writing():
            self._room(sum(np.asarray(block[name]).nbytes for name, _ in self._datasets))
            for name, ds in self._datasets:
                n = ds.shape[0]
                ds.resize(n + k, axis=0)
                ds[n : n + k] = block[name]
            self.file.flush()

    def _room(self, nbytes: int):
        """Refuse a write the file system has no room for (HDF5 itself would fail it half-way, with an unreadable
        file): twice the raw bytes and FULL_BELOW to spare."""
        if shutil.disk_usage(os.path.dirname(os.path.abspath(self.path))).free < 2 * nbytes + FULL_BELOW:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), self.path)

    def finish(self, status: str, message: str, groups: dict, attrs: dict | None = None):
        with self._writing():
            self.file.attrs["status"] = status
            self.file.attrs["message"] = message
            self.file.attrs.update(attrs or {})
            for name, values in groups.items():
                self.file.require_group(name).attrs.update(values)
            self.file.flush()

    def close(self):
        with self._writing():
            if self.f is not None and self.f.id.valid:
                self.f.close()


@dataclasses.dataclass
class Trajectory:
    """A trajectory read back: named arrays (SI, see `SERIES`), the grid, the parameters and metadata."""

    series: dict
    pressure: np.ndarray | None
    grid_x: np.ndarray
    parameters: Parameters
    attrs: dict
    groups: dict

    def __getattr__(self, name):
        series = self.__dict__.get("series", {})
        if name in series:
            return series[name]
        raise AttributeError(name)

    @property
    def status(self) -> str:
        return self.attrs["status"]

    @property
    def steady(self) -> SteadySummary | None:
        """The run's steady summary (None in a file whose run did not finish)."""
        values = self.groups.get("steady")
        return SteadySummary.from_dict(values) if values else None

    def to_xarray(self):
        """An xarray.Dataset (needs the optional dependency xarray)."""
        try:
            import xarray as xr
        except ImportError as e:
            raise ImportError("to_xarray needs xarray: pip install 'transient[xarray]'") from e
        data = {k: ("t", v, {"units": SERIES[k]}) for k, v in self.series.items() if k != "t"}
        if self.pressure is not None:
            data["pressure"] = (("t", "x"), self.pressure, {"units": "Pa"})
        coords = {"t": ("t", self.series["t"], {"units": "s"}), "x": ("x", self.grid_x, {"units": "m"})}
        return xr.Dataset(data, coords=coords, attrs={k: v for k, v in self.attrs.items() if k != "scenario"})


REQUIRED_ATTRS = ("status", "message")
"""Root attributes every trajectory has besides format and format_version."""


def load(path: str) -> Trajectory:
    """Read a trajectory file; raises TrajectoryFileError with the reason if it cannot (missing, truncated, not a
    trajectory, an unknown format version, missing attributes or datasets, wrong shapes or types)."""
    holder = _writer_of(str(path))
    if holder:
        raise TrajectoryFileError(f"{path}: still being written by {holder}; wait for the run to end")
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as e:
        raise TrajectoryFileError(
            f"{path}: cannot open as HDF5 ({e}); the file may be truncated or not a trajectory"
        ) from None
    with f:
        try:
            attrs = {k: _plain(v) for k, v in f.attrs.items()}
        except (OSError, TypeError, ValueError) as e:
            raise TrajectoryFileError(f"{path}: unreadable attributes ({e})") from None
        fmt = attrs.get("format")
        if not isinstance(fmt, str) or fmt != FORMAT:  # an array's != is an array: its truth is ambiguous
            raise TrajectoryFileError(f"{path}: not a transient trajectory (format attribute {_shown(fmt)!r})")
        version = attrs.get("format_version")
        if not (isinstance(version, int) and not isinstance(version, bool) and version in READABLE_VERSIONS):
            raise TrajectoryFileError(
                f"{path}: unknown format version (format_version {_shown(version)!r}; this version reads "
                f"{list(READABLE_VERSIONS)})"
            )
        missing = [k for k in REQUIRED_ATTRS if not isinstance(attrs.get(k), str)]
        if missing:
            raise TrajectoryFileError(
                f"{path}: incomplete trajectory file (root attribute {missing[0]!r} missing or not text)"
            )
        try:
            traj = f["trajectory"]
            series = {k: _series(traj, k) for k in SERIES if k in traj or k not in OPTIONAL_SERIES}
            pressure = traj["pressure"][()] if "pressure" in traj else None
            grid_x = f["grid/x"][()]
            groups = {g: {k: _plain(v) for k, v in f[g].attrs.items()} for g in f if g not in ("trajectory", "grid")}
        except (KeyError, OSError, TypeError, ValueError) as e:
            raise TrajectoryFileError(f"{path}: incomplete trajectory file ({e})") from None
    _check_shapes(path, series, pressure, grid_x)
    try:
        flat = {
            k: (str(v) if k == "wall_law" else float(v))
            for k, v in groups.get("parameters", {}).items()
            if k in FLAT_FIELDS
        }
        parameters = Parameters.from_flat(**flat)
    except (TypeError, ValueError) as e:
        raise TrajectoryFileError(f"{path}: its /parameters are not a valid parameter set ({e})") from None
    return Trajectory(series, pressure, grid_x, parameters, attrs, groups)


def _writer_of(path: str) -> str | None:
    """'pid N on HOST (command)' if a live run holds the lock of the output this partial file belongs to."""
    from .output import OutputLock

    if not path.endswith(".partial.h5"):
        return None
    stem = path[: -len(".partial.h5")]
    for ext in (".h5", ".hdf5", ".hdf"):  # the partial name drops the target's extension: try the usual ones
        holder = OutputLock(stem + ext).live_holder()
        if holder:
            return f"pid {holder.get('pid')} on {holder.get('host')} ({holder.get('command')!r})"
    return None


def _series(traj, name: str) -> np.ndarray:
    v = traj[name][()]
    if not (isinstance(v, np.ndarray) and v.ndim == 1 and np.issubdtype(v.dtype, np.floating)):
        raise TypeError(f"dataset trajectory/{name} is not a 1-D float array")
    return v


def _check_shapes(path, series, pressure, grid_x):
    n = len(series["t"])
    bad = [k for k, v in series.items() if len(v) != n]
    if bad:
        raise TrajectoryFileError(f"{path}: trajectory/{bad[0]} has {len(series[bad[0]])} values, trajectory/t has {n}")
    if not (isinstance(grid_x, np.ndarray) and grid_x.ndim == 1 and np.issubdtype(grid_x.dtype, np.floating)):
        raise TrajectoryFileError(f"{path}: grid/x is not a 1-D float array")
    if pressure is not None and (pressure.ndim != 2 or pressure.shape != (n, len(grid_x))):
        raise TrajectoryFileError(
            f"{path}: trajectory/pressure has shape {pressure.shape}, expected ({n}, {len(grid_x)}) (times x grid)"
        )


def _shown(v):
    """An attribute's value as a message shows it: an array as a list."""
    return v.tolist() if isinstance(v, np.ndarray) else v


def _plain(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v
