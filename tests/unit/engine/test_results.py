"""Results files: every format round-trips the signals and the metadata, atomically."""

from __future__ import annotations

import numpy as np
import pytest

from blocksim.results import Results, mat_name, read


@pytest.fixture
def res() -> Results:
    t = np.linspace(0, 1, 11)
    data = np.column_stack([np.sin(t), t**2, -t])
    cols = ["motor.T_e", "motor.i_dq[0]", "motor.i_dq[1]"]
    return Results(t, data, cols, {"solver": "rk4", "diagram": "x.yaml"})


def test_access_by_signal(res):
    np.testing.assert_array_equal(res["motor.T_e"], np.sin(res.time))
    assert res["motor.i_dq"].shape == (11, 2)
    assert res.signals == ["motor.T_e", "motor.i_dq"]
    with pytest.raises(KeyError, match="Did you mean 'motor.T_e'"):
        res["motor.Te"]


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".parquet", ".mat"])
def test_round_trip(tmp_path, res, suffix):
    path = res.write(tmp_path / f"out{suffix}")
    back = read(path)
    np.testing.assert_array_equal(back.time, res.time)
    np.testing.assert_array_equal(back.data, res.data)  # full precision, also in CSV
    assert back.columns == res.columns
    assert back.metadata["solver"] == "rk4" and back.metadata["status"] == "ok"
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert leftovers == []  # the temporary file was renamed, nothing left behind


def test_csv_metadata_beside_the_file(tmp_path, res):
    res.write(tmp_path / "out.csv")
    assert (tmp_path / "out.meta.json").exists()
    header = (tmp_path / "out.csv").read_text().splitlines()[0]
    assert header == "time,motor.T_e,motor.i_dq[0],motor.i_dq[1]"


def test_mat_names_are_valid_matlab_identifiers(tmp_path, res):
    from scipy.io import loadmat

    res.write(tmp_path / "out.mat")
    m = loadmat(tmp_path / "out.mat", squeeze_me=True, struct_as_record=False)
    assert mat_name("motor.i_dq[0]") == "motor_i_dq_0"
    np.testing.assert_array_equal(m["signals"].motor_T_e, res["motor.T_e"])


def test_unknown_format(tmp_path, res):
    from blocksim import BlocksimError

    with pytest.raises(BlocksimError, match="unknown results format '.xlsx'"):
        res.write(tmp_path / "out.xlsx")


def test_to_pandas(res):
    df = res.to_pandas()
    assert list(df.columns) == res.columns
    assert df.index.name == "time"


def test_written_files_get_ordinary_permissions(tmp_path, res):
    import os
    import stat

    old = os.umask(0o022)
    try:
        path = res.write(tmp_path / "out.npz")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
