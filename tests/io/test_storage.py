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
        # the thinnest film between the nodes, at most the nodes' least value; the last the summary's
        h_min, min_gap = f["trajectory/h_min"][()], f["trajectory/min_gap"][()]
        assert f["trajectory/h_min"].attrs["units"] == "m" and len(h_min) == len(f["trajectory/t"])
        assert (0 < h_min).all() and (h_min <= min_gap).all() and (h_min < min_gap).any()
        assert st["h_min"] == pytest.approx(h_min[-1], rel=1e-12)


def test_a_file_written_before_the_optional_series_reads_back_without_them(tmp_path):
    """h_min and spatial_error are newer than the format: a file without them is read, and inspected, without them."""
    import h5py

    from transient.post import analysis

    r = run(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST_OUT), tmp_path / "o.h5")
    with h5py.File(r.path, "a") as f:
        for name in storage.OPTIONAL_SERIES:
            del f["trajectory"][name]
    tr = storage.load(r.path)
    assert not set(storage.OPTIONAL_SERIES) & set(tr.series) and tr.series["u_c"][-1] == r.series["u_c"][-1]
    assert analysis.analyse(tr)["final"]["u_c"] == r.series["u_c"][-1]


def test_truncated_file_is_reported(tmp_path):
    r = run(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST_OUT), tmp_path / "o.h5")
    data = open(r.path, "rb").read()
    bad = tmp_path / "bad.h5"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(storage.TrajectoryFileError, match="bad.h5"):
        storage.load(str(bad))
