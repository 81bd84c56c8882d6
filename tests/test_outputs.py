"""Result files: the CSV columns of issue 5 in order, the same float64 numbers in the CSV, MAT and
NetCDF files, the summary, and atomic writes that never leave a complete-looking partial file."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from synthetic import result_dataset

from strapdown import InvalidInputError, outputs

ISSUE_5_COLUMNS = [
    "t_s",
    "a_i_x_m_s2",
    "a_i_y_m_s2",
    "a_i_z_m_s2",
    "v_i_x_m_s",
    "v_i_y_m_s",
    "v_i_z_m_s",
    "r_i_x_m",
    "r_i_y_m",
    "r_i_z_m",
    "yaw_rad",
    "pitch_rad",
    "roll_rad",
    "latitude_rad",
    "longitude_rad",
    "height_m",
    "omega_b_x_rad_s",
    "omega_b_y_rad_s",
    "omega_b_z_rad_s",
    "w_b_x_m_s2",
    "w_b_y_m_s2",
    "w_b_z_m_s2",
    "flags",
]


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text(encoding="ascii").splitlines()
    return lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)


def interrupted_run(target: Path, *, force: bool) -> None:
    """Write one file into an output folder, then stop as Ctrl-C would."""
    with outputs.output_directory(target, force=force) as staging:
        (staging / "new.txt").write_text("new", encoding="ascii")
        raise KeyboardInterrupt


def test_csv_columns_in_issue_order(tmp_path: Path, result: xr.Dataset) -> None:
    assert list(outputs.CSV_COLUMNS) == ISSUE_5_COLUMNS
    outputs.write_csv(result, tmp_path / "trajectory.csv")
    header, table = read_csv(tmp_path / "trajectory.csv")
    assert header == ISSUE_5_COLUMNS
    assert table.shape == (result.sizes["time"], len(ISSUE_5_COLUMNS))


def test_csv_columns_hold_their_variables(tmp_path: Path, result: xr.Dataset) -> None:
    outputs.write_csv(result, tmp_path / "trajectory.csv")
    header, table = read_csv(tmp_path / "trajectory.csv")
    column = {name: table[:, index] for index, name in enumerate(header)}
    np.testing.assert_array_equal(column["t_s"], result["t_s"].values)
    np.testing.assert_array_equal(column["r_i_y_m"], result["r_i_m"].sel(axis="y").values)
    np.testing.assert_array_equal(column["a_i_z_m_s2"], result["a_i_m_s2"].sel(axis="z").values)
    np.testing.assert_array_equal(column["v_i_x_m_s"], result["v_i_m_s"].sel(axis="x").values)
    np.testing.assert_array_equal(column["omega_b_z_rad_s"], result["omega_b_rad_s"][:, 2].values)
    np.testing.assert_array_equal(column["w_b_y_m_s2"], result["w_b_m_s2"][:, 1].values)
    np.testing.assert_array_equal(column["pitch_rad"], result["pitch_rad"].values)
    np.testing.assert_array_equal(column["height_m"], result["height_m"].values)
    np.testing.assert_array_equal(column["flags"], [0, 0, 0, 1, 0, 258, *[0] * 194, 512])


def test_csv_mat_netcdf_hold_the_same_numbers(tmp_path: Path, result: xr.Dataset) -> None:
    outputs.write_csv(result, tmp_path / "trajectory.csv")
    outputs.write_mat(result, tmp_path / "trajectory.mat")
    outputs.write_netcdf(result, tmp_path / "trajectory.nc")
    _, table = read_csv(tmp_path / "trajectory.csv")
    mat = scipy.io.loadmat(tmp_path / "trajectory.mat", squeeze_me=False)
    with xr.open_dataset(tmp_path / "trajectory.nc", engine="h5netcdf") as netcdf:
        netcdf.load()
    csv_by_variable = {
        "a_i_m_s2": table[:, 1:4],
        "v_i_m_s": table[:, 4:7],
        "r_i_m": table[:, 7:10],
        "yaw_rad": table[:, 10],
        "latitude_rad": table[:, 13],
        "height_m": table[:, 15],
        "omega_b_rad_s": table[:, 16:19],
        "w_b_m_s2": table[:, 19:22],
        "flags": table[:, 22],
    }
    np.testing.assert_array_equal(mat["t_s"][:, 0], table[:, 0])
    np.testing.assert_array_equal(netcdf["t_s"].values, table[:, 0])
    for name, from_csv in csv_by_variable.items():
        from_mat = mat[name][:, 0] if from_csv.ndim == 1 else mat[name]
        np.testing.assert_array_equal(from_mat, from_csv, err_msg=f"MAT {name}")
        np.testing.assert_array_equal(netcdf[name].values, from_csv, err_msg=f"NetCDF {name}")
    assert netcdf["flags"].dtype == np.uint32
    assert mat["flags"].dtype == np.uint32
    np.testing.assert_array_equal(mat["q_ib"], result["q_ib"].values)
    np.testing.assert_array_equal(netcdf["beta_rad"].values, result["beta_rad"].values)
    assert netcdf.attrs["scenario"] == "synthetic"
    assert netcdf["r_i_m"].attrs["frame"] == "I"
    assert str(mat["attributes"]["level"][0, 0][0]) == "paper"


def test_summary_final_state_extremes_and_flags(tmp_path: Path, result: xr.Dataset) -> None:
    summary = outputs.summarize(result, level="paper", wall_time_s=1.5)
    outputs.write_json(summary, tmp_path / "summary.json")
    loaded = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert loaded["metadata"] == {"level": "paper", "wall_time_s": 1.5}
    assert loaded["samples"] == 201
    final = loaded["final_state"]
    assert final["t_s"] == 0.2
    assert final["r_i_m"] == result["r_i_m"].values[-1].tolist()
    assert final["height_m"] == float(result["height_m"].values[-1])
    extremes = loaded["extremes"]
    assert extremes["v_i_m_s"]["max"] == result["v_i_m_s"].values.max(axis=0).tolist()
    assert extremes["roll_rad"]["min"] == float(result["roll_rad"].values.min())
    assert loaded["flagged_samples"] == {
        "saturated": 1,
        "singular": 1,
        "gimbal_lock": 1,
        "diverged": 1,
    }


def test_atomic_file_leaves_nothing_on_failure(tmp_path: Path) -> None:
    target = tmp_path / "trajectory.csv"
    target.write_text("old complete file", encoding="ascii")

    def interrupted_write() -> None:
        with outputs.atomic_file(target) as temporary:
            temporary.write_text("half of the new", encoding="ascii")
            raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError):
        interrupted_write()
    assert target.read_text(encoding="ascii") == "old complete file"
    assert [p.name for p in tmp_path.iterdir()] == ["trajectory.csv"]


def test_atomic_file_replaces_on_success(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    with outputs.atomic_file(target) as temporary:
        assert temporary.parent == tmp_path
        assert not target.exists()
        temporary.write_text("{}", encoding="ascii")
    assert target.read_text(encoding="ascii") == "{}"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_output_directory_appears_only_when_complete(tmp_path: Path) -> None:
    target = tmp_path / "runs" / "paper-1"
    with outputs.output_directory(target) as staging:
        (staging / "trajectory.csv").write_text("x", encoding="ascii")
        assert not target.exists()
    assert sorted(p.name for p in target.iterdir()) == ["trajectory.csv"]
    assert [p.name for p in target.parent.iterdir()] == ["paper-1"]


def test_output_directory_failure_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        interrupted_run(target, force=False)
    assert list(tmp_path.iterdir()) == []


def test_output_directory_refuses_existing_without_force(tmp_path: Path) -> None:
    target = tmp_path / "run"
    target.mkdir()
    (target / "keep.txt").write_text("mine", encoding="ascii")
    with pytest.raises(InvalidInputError, match=r"already exists.*--force"):
        interrupted_run(target, force=False)
    assert (target / "keep.txt").read_text(encoding="ascii") == "mine"


def test_output_directory_force_replaces_only_when_complete(tmp_path: Path) -> None:
    target = tmp_path / "run"
    target.mkdir()
    (target / "old.txt").write_text("old", encoding="ascii")
    with pytest.raises(KeyboardInterrupt):
        interrupted_run(target, force=True)
    assert [p.name for p in target.iterdir()] == ["old.txt"]
    with outputs.output_directory(target, force=True) as staging:
        (staging / "new.txt").write_text("new", encoding="ascii")
    assert [p.name for p in target.iterdir()] == ["new.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_output_path_that_is_a_file_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "run"
    target.write_text("a file", encoding="ascii")
    with pytest.raises(InvalidInputError, match="is not a folder"):
        interrupted_run(target, force=True)


def test_table_csv(tmp_path: Path) -> None:
    rows = [
        {"level": "naive", "max_abs_d_r_m": 0.1 + 0.2},
        {"level": "paper", "max_abs_d_r_m": 1e-9},
    ]
    outputs.write_table_csv(rows, tmp_path / "comparison.csv")
    lines = (tmp_path / "comparison.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0] == "level,max_abs_d_r_m"
    assert lines[1].split(",")[0] == "naive"
    assert float(lines[1].split(",")[1]) == 0.1 + 0.2
    with pytest.raises(InvalidInputError, match="at least one row"):
        outputs.write_table_csv([], tmp_path / "empty.csv")


def test_single_sample_dataset(tmp_path: Path) -> None:
    one = result_dataset(samples=1)
    outputs.write_csv(one, tmp_path / "one.csv")
    _, table = read_csv(tmp_path / "one.csv")
    assert table.shape == (1, 23)
    assert table[0, 0] == 0.0


def test_files_and_folder_get_the_usual_permissions(tmp_path: Path) -> None:
    """Temporary files and folders are private; the results must not stay so."""
    mask = os.umask(0o022)
    try:
        with (
            outputs.output_directory(tmp_path / "run") as staging,
            outputs.atomic_file(staging / "summary.json") as temporary,
        ):
            temporary.write_text("{}", encoding="ascii")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "run").stat().st_mode) == 0o755
    assert stat.S_IMODE((tmp_path / "run" / "summary.json").stat().st_mode) == 0o644


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    arrays(
        np.float64,
        (4, 3),
        elements=st.floats(allow_nan=False, allow_infinity=False, width=64),
    )
)
def test_csv_round_trips_every_float(tmp_path: Path, positions_m: np.ndarray) -> None:
    """17 significant digits give back the same float64, for any finite value."""
    dataset = result_dataset(samples=4)
    dataset["r_i_m"] = (("time", "axis"), positions_m)
    outputs.write_csv(dataset, tmp_path / "trajectory.csv")
    _, table = read_csv(tmp_path / "trajectory.csv")
    np.testing.assert_array_equal(table[:, 7:10], positions_m)


def test_csv_writes_each_float_as_its_shortest_round_trip_decimal(tmp_path: Path) -> None:
    """Each number of the CSV is the shortest decimal that reads back as the same float64, the
    one Python's ``repr`` gives (Python's float repr is that shortest decimal, David Gay's
    algorithm; the writer is Rust's): ``0.003``, not ``0.0030000000000000001``. Signed zeros,
    NaN and infinities survive, and the flags stay integers."""
    from decimal import Decimal

    dataset = result_dataset(samples=4)
    special = np.array(
        [[0.003, 0.1 + 0.2, -0.0], [1e-7, 6.02214076e23, 5e-324], [np.nan, np.inf, -np.inf]]
    )
    dataset["r_i_m"] = (("time", "axis"), np.vstack([special, [[1.0, 2.0**60, -123.456]]]))
    outputs.write_csv(dataset, tmp_path / "trajectory.csv")
    lines = (tmp_path / "trajectory.csv").read_text(encoding="ascii").splitlines()
    assert lines[0].split(",") == ISSUE_5_COLUMNS
    fields = [line.split(",") for line in lines[1:]]
    r_columns = slice(ISSUE_5_COLUMNS.index("r_i_x_m"), ISSUE_5_COLUMNS.index("r_i_z_m") + 1)
    assert fields[0][r_columns] == ["0.003", "0.30000000000000004", "-0.0"]
    numbers, flags = outputs._csv_table(dataset)
    for row, values, flag in zip(fields, numbers, flags, strict=True):
        assert row[values.size :] == [str(int(bits)) for bits in flag]
        for text, value in zip(row[: values.size], values, strict=True):
            read = float(text)
            if np.isnan(value):
                assert np.isnan(read)
                continue
            assert np.float64(read).tobytes() == np.float64(value).tobytes(), text
            if np.isfinite(value):
                assert Decimal(text) == Decimal(repr(float(value))), (text, repr(float(value)))


def test_errors_csv_round_trips_bit_for_bit_in_short_text(tmp_path: Path) -> None:
    """errors.csv through the same writer: every number reads back bit for bit, and a number
    with three decimals is written with those three (17 significant digits wrote 0.123 as
    0.12300000000000000)."""
    dataset = result_dataset(samples=6)
    rng = np.random.default_rng(7)
    for name, unit in (
        ("attitude_error", "rad"),
        ("velocity_error", "m_s"),
        ("position_error", "m"),
    ):
        vectors = np.round(rng.normal(size=(6, 3)), 3)
        dataset[f"{name}_{unit}"] = (("time", "axis"), vectors)
        dataset[f"{name}_norm_{unit}"] = ("time", np.linalg.norm(vectors, axis=1))
    outputs.write_errors_csv(dataset, tmp_path / "errors.csv")
    header, table = read_csv(tmp_path / "errors.csv")
    assert header == list(outputs.ERROR_CSV_COLUMNS)
    np.testing.assert_array_equal(table[:, 0], dataset["t_s"].values)
    np.testing.assert_array_equal(table[:, 1:4], dataset["attitude_error_rad"].values)
    np.testing.assert_array_equal(table[:, 12], dataset["position_error_norm_m"].values)
    first_row = (tmp_path / "errors.csv").read_text(encoding="ascii").splitlines()[1].split(",")
    assert first_row[1:4] == [repr(float(v)) for v in dataset["attitude_error_rad"].values[0]]
    assert all(len(field.lstrip("-")) <= 5 for field in first_row[1:4]), first_row
