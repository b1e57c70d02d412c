"""A sweep's HDF5 table: one row per point (inputs, status, model, steady outputs with units, wall time), written as
points finish, so that an interrupted sweep resumes with the rows it has. Layout (format "transient-sweep", version 1):

    /                  attrs: format, format_version, sweep (the sweep file's text), sweep_path, base, combine, axes
    /points/<column>   one entry per point; the axis columns are named by their scenario keys ("incline.angle_deg");
                       status "" marks a point not yet run
    /trajectories/point_<i>/t, h_f, u_c, omega, x   (when the sweep keeps trajectories)
"""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from ..errors import TrajectoryFileError

FORMAT, VERSION = "transient-sweep", 1
DONE = ("steady", "t_end", "contact")  # a point's run ended with a result (not a failure)
STEADY = {
    "u_c": "m/s",
    "h_f": "m",
    "h_min": "m",
    "omega": "rad/s",
    "t_final": "s",
    "Lambda": "",
    "u_c_closed": "m/s",
    "h_f_closed": "m",
    "omega_closed": "rad/s",
    "Lambda_star": "",
}
TEXT = ("status", "message", "model")
TRAJECTORY = ("t", "h_f", "u_c", "omega", "x")


def _h5():
    import h5py

    return h5py


def is_sweep_table(path: str) -> bool:
    """Whether `path` is an HDF5 file holding a sweep table (not a trajectory)."""
    try:
        with _h5().File(path, "r") as f:
            return f.attrs.get("format") == FORMAT
    except OSError:
        return False


def open_table(path: str, sweep) -> set[int]:
    """Create the table for `sweep` or reopen it; returns the indices already run. A file that holds another sweep
    is refused (its rows would be mixed with this one's)."""
    h5py = _h5()
    n = len(sweep.points)
    if os.path.exists(path):
        try:
            with h5py.File(path, "r") as f:
                if f.attrs.get("format") != FORMAT or f.attrs.get("sweep") != sweep.text:
                    raise TrajectoryFileError(
                        f"{path} holds another sweep's results (or another file): remove it or choose another "
                        "output.path"
                    )
                status = f["points/status"].asstr()[:]
                return {i for i, s in enumerate(status) if s}
        except OSError as e:
            raise TrajectoryFileError(f"{path}: not readable as a sweep table ({e})") from None
    with h5py.File(path, "w") as f:
        f.attrs.update(
            format=FORMAT,
            format_version=VERSION,
            sweep=sweep.text,
            sweep_path=os.path.abspath(sweep.path),
            base=sweep.base,
            combine=sweep.combine,
            axes=json.dumps(sweep.axes),
        )
        g = f.create_group("points")
        for key in sweep.axes:
            column = [p[key] for p in sweep.points]
            if all(isinstance(v, str) for v in column):
                g.create_dataset(key, data=np.array(column, dtype=h5py.string_dtype()))
            else:
                g.create_dataset(key, data=np.asarray(column, dtype=float))
        for name, units in STEADY.items():
            g.create_dataset(name, data=np.full(n, np.nan)).attrs["units"] = units
        g.create_dataset("wall_s", data=np.full(n, np.nan)).attrs["units"] = "s"
        g.create_dataset("attempts", data=np.zeros(n, dtype=int))
        for name in TEXT:
            g.create_dataset(name, data=np.array([""] * n, dtype=h5py.string_dtype()))
    return set()


def append(path: str, sweep, point: dict, row: dict) -> None:
    """Write one finished point's row (and its trajectory when kept), then flush by closing."""
    h5py = _h5()
    i = row["index"]
    with h5py.File(path, "a") as f:
        g = f["points"]
        for name in STEADY:
            if name in row and name in g:  # a table begun before a column existed resumes without it
                g[name][i] = row[name]
        g["wall_s"][i] = row["wall_s"]
        g["attempts"][i] = row.get("attempts", 2)
        for name in TEXT:
            g[name][i] = str(row.get(name, ""))
        if row.get("trajectory") is not None:
            t = f.require_group("trajectories").create_group(f"point_{i}")
            for k, v in row["trajectory"].items():
                t.create_dataset(k, data=np.asarray(v))


@dataclasses.dataclass
class SweepResult:
    """A sweep table read back: `columns` (name -> array, one entry per point), the axes, and units."""

    path: str
    axes: dict
    combine: str
    columns: dict
    units: dict
    trajectories: dict  # index -> {t, h_f, u_c, omega, x}

    def to_xarray(self):
        """The steady outputs as an xarray.Dataset on the sweep's axes (product sweeps), or on `point` (zip)."""
        import xarray as xr

        names = [n for n in (*STEADY, "wall_s") if n in self.columns]
        if self.combine == "product":
            shape = tuple(len(v) for v in self.axes.values())
            dims = tuple(self.axes)
            data = {
                n: (dims, np.asarray(self.columns[n]).reshape(shape), {"units": self.units.get(n, "")}) for n in names
            }
            data |= {n: (dims, np.asarray(self.columns[n]).reshape(shape)) for n in TEXT}
            return xr.Dataset(data, coords={k: list(v) for k, v in self.axes.items()})
        data = {n: ("point", np.asarray(self.columns[n]), {"units": self.units.get(n, "")}) for n in names}
        data |= {n: ("point", np.asarray(self.columns[n])) for n in TEXT}
        coords = {k: ("point", list(v)) for k, v in self.axes.items()}
        return xr.Dataset(data, coords=coords)


def load_sweep(path: str) -> SweepResult:
    """Read a sweep table; raises `TrajectoryFileError` with the reason if it cannot."""
    h5py = _h5()
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise TrajectoryFileError(f"{path} is not a sweep table (format {f.attrs.get('format')!r})")
            axes = json.loads(f.attrs["axes"])
            g = f["points"]
            columns, units = {}, {}
            for name, ds in g.items():
                columns[name] = ds.asstr()[:] if ds.dtype.kind == "O" else ds[:]
                units[name] = ds.attrs.get("units", "")
            trajectories = {}
            for name, t in f.get("trajectories", {}).items():
                trajectories[int(name.split("_")[1])] = {k: t[k][:] for k in t}
            return SweepResult(path, axes, str(f.attrs["combine"]), columns, units, trajectories)
    except OSError as e:
        raise TrajectoryFileError(f"{path}: cannot read ({e})") from None


__all__ = ["DONE", "STEADY", "SweepResult", "append", "is_sweep_table", "load_sweep", "open_table"]
