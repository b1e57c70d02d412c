"""HDF5 trajectories: layout, round trip through the public reader, truncated files."""

import pytest

from transient import simulation
from transient.io import scenario, storage

from ..helpers import write_scenario

FAST_OUT = {"samples": 40}


def run(path, out):
    return simulation.run(scenario.load(path), out_path=str(out))


def test_hdf5_layout(tmp_path):
    import h5py

    r = run(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST_OUT), tmp_path / "o.h5")
    with h5py.File(r.path) as f:
        assert f.attrs["status"] == "steady"
        assert "[layer]" in f.attrs["scenario"]
        for k in ("t", "x", "h_f", "theta", "u_c", "omega"):
            assert f["trajectory"][k].ndim == 1 and f["trajectory"][k].attrs["units"]
        assert f["trajectory/pressure"].shape == (len(f["trajectory/t"]), len(f["grid/x"]))
        assert f["trajectory/pressure"].attrs["units"] == "Pa" and f["grid/x"].attrs["units"] == "m"
        st = f["steady"].attrs
        for k in (
            "u_c",
            "h_f",
            "omega",
            "u_c_closed",
            "h_f_closed",
            "omega_closed",
            "Lambda_star",
            "rel_diff_u_c",
            "rel_diff_h_f",
            "rel_diff_omega",
        ):
            assert k in st, k
        assert st["u_c"] == r.series["u_c"][-1]


def test_truncated_file_is_reported(tmp_path):
    r = run(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST_OUT), tmp_path / "o.h5")
    data = open(r.path, "rb").read()
    bad = tmp_path / "bad.h5"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(storage.TrajectoryFileError, match="bad.h5"):
        storage.load(str(bad))
