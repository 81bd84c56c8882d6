"""`strapdown process` and strapdown.processing (issue 13, items 5 and 6).

Round trip: the same truth, flown in memory and written as a log by each format's own library
(tests/logfiles.py), processed in chunks, gives bit-identical results (angles and IMU, every
format). Bad input: each case of the issue exits 2 naming the key or row. Gaps: each policy.
Defaults by context: a log of a conventional IMU runs on WGS-84 with normal gravity and Earth
rotation, and says so in summary.json.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
from logfiles import LAYOUTS, column_prefix, write_log
from test_cli import strapdown as _cli

from strapdown import frames, navigation, processing, simulation, truth
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.frames import BodyAxesName
from strapdown.scenario import load_scenario

RATE_HZ = 100.0
CONTRACT_COLUMNS = (
    "geodetic_latitude_rad",
    "geodetic_longitude_rad",
    "geodetic_height_m",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "local_heading_rad",
    "local_pitch_rad",
    "local_roll_rad",
)
"""The trajectory.csv columns of a process run that issue 13's contract names."""
GYRO = ["gx", "gy", "gz"]
ACCEL = ["ax", "ay", "az"]
BETA = ["b1", "b2", "b3"]
PHI = ["p1", "p2", "p3"]


def _imu_truth(samples: int = 1500) -> tuple[np.ndarray[Any, Any], ...]:
    """An exact manoeuvre (strapdown.truth): times, body rate and specific force, paper axes."""
    t_s = np.arange(samples) / RATE_HZ
    motion = truth.sample("manoeuvre", t_s)
    return t_s, motion["omega_b_rad_s"].values, motion["w_b_m_s2"].values


def _config(
    kind: str, prefix: str = "", instruments: Any = None, **input_keys: Any
) -> processing.ProcessConfig:
    columns: dict[str, Any]
    if kind == "imu":
        columns = {
            "gyro_columns": [prefix + c for c in GYRO],
            "gyro_unit": "rad_s",
            "accel_columns": [prefix + c for c in ACCEL],
            "accel_unit": "m_s2",
            "body_axes": "paper",
        }
    else:
        columns = {
            "beta_columns": [prefix + c for c in BETA],
            "phi_columns": [prefix + c for c in PHI],
        }
    data = {
        "name": "test",
        "input": {
            "kind": kind,
            "time_column": prefix + "t",
            "chunk_rows": 97,
            **columns,
            **input_keys,
        },
        "initial": {"latitude_deg": 50.0, "longitude_deg": 36.25, "height_m": 120.0},
    }
    if instruments is not None:
        data["instruments"] = instruments.model_dump(by_alias=True, exclude_none=True)
    return processing.ProcessConfig.model_validate(data)


def _imu_table(t_s: Any, omega: Any, w: Any) -> dict[str, Any]:
    table = {"t": t_s}
    table.update({c: omega[:, i] for i, c in enumerate(GYRO)})
    table.update({c: w[:, i] for i, c in enumerate(ACCEL)})
    return table


def _same_numbers(got: xr.Dataset, expected: xr.Dataset) -> None:
    assert set(got.data_vars) == set(expected.data_vars)
    for name in expected.data_vars:
        np.testing.assert_array_equal(got[name].values, expected[name].values, err_msg=name)
    np.testing.assert_array_equal(got["t_s"].values, expected["t_s"].values)


@pytest.mark.parametrize(("suffix", "layout"), LAYOUTS)
def test_imu_log_round_trip_is_bit_identical(tmp_path: Path, suffix: str, layout: str) -> None:
    t_s, omega, w = _imu_truth()
    path = write_log(tmp_path / f"flight{suffix}", _imu_table(t_s, omega, w), layout=layout)
    config = _config("imu", column_prefix(suffix, layout))
    got = processing.process(path, config)
    expected = navigation.navigate(t_s, omega, w, config=processing.navigation_config(config))
    _same_numbers(got, expected)
    assert float(got["t_s"][-1]) == t_s[-1]


@pytest.mark.parametrize("axes", ["frd", "flu"])
def test_named_body_axes_are_turned_into_the_papers_once(
    tmp_path: Path, axes: BodyAxesName
) -> None:
    """The log holds ω and W in ``axes`` (the paper's vectors rotated by the inverse of
    body_axes_matrix, exact for a signed permutation): the run equals the paper-axes run."""
    t_s, omega, w = _imu_truth(600)
    matrix = frames.body_axes_matrix(axes)
    path = write_log(tmp_path / "log.parquet", _imu_table(t_s, omega @ matrix, w @ matrix))
    got = processing.process(path, _config("imu", body_axes=axes))
    settings = processing.navigation_config(_config("imu"))
    _same_numbers(got, navigation.navigate(t_s, omega, w, config=settings))
    in_named_axes = dataclasses.replace(settings, body_axes=axes)
    _same_numbers(got, navigation.navigate(t_s, omega @ matrix, w @ matrix, config=in_named_axes))


def test_units_ticks_and_scale(tmp_path: Path) -> None:
    """deg/s, g, integer ticks and a scale factor: the same run as the SI log to rounding."""
    t_s, omega, w = _imu_truth(400)
    table = _imu_table(np.arange(t_s.size) * 4, np.degrees(omega), w / 9.80665)
    table["gz"] = table["gz"] / 2.0
    path = write_log(tmp_path / "log.parquet", table)
    config = _config(
        "imu",
        gyro_unit="deg_s",
        accel_unit="g",
        time_unit="ticks",
        tick_rate_hz=400.0,
        scale={"gz": 2.0},
    )
    got = processing.process(path, config)
    expected = navigation.navigate(t_s, omega, w, config=processing.navigation_config(config))
    np.testing.assert_array_equal(got["t_s"].values, t_s)
    scale = np.max(np.abs(expected["r_i_m"].values))
    np.testing.assert_allclose(got["r_i_m"].values, expected["r_i_m"].values, atol=1e-12 * scale)


def _paper_angles() -> tuple[Any, Any, Any, Any]:
    scenario = load_scenario("paper").with_overrides(duration_s=0.3)
    t_s, beta, phi = simulation.sensor_angles(scenario)
    return scenario, t_s, beta, phi


@pytest.mark.parametrize(("suffix", "layout"), LAYOUTS)
def test_angle_log_round_trip_is_bit_identical(tmp_path: Path, suffix: str, layout: str) -> None:
    scenario, t_s, beta, phi = _paper_angles()
    table = {"t": t_s}
    table.update({c: beta[:, i] for i, c in enumerate(BETA)})
    table.update({c: phi[:, i] for i, c in enumerate(PHI)})
    path = write_log(tmp_path / f"bench{suffix}", table, layout=layout)
    config = _config("angles", column_prefix(suffix, layout), scenario.instruments)
    got = processing.process(path, config)
    expected = navigation.process_angles(
        t_s,
        beta,
        phi,
        simulation.sensor_block(scenario),
        level="paper",
        config=processing.navigation_config(config),
    )
    _same_numbers(got, expected)


def test_defaults_by_context() -> None:
    config = _config("imu")
    defaults = processing.defaults_in_force(config)
    assert defaults["initial.ellipsoid"] == "wgs84"
    assert defaults["earth.gravity_model"] == processing.REAL_DATA_GRAVITY
    assert defaults["earth.rotation"] is True
    assert defaults["time.gap_policy"] == "stop"
    settings = processing.navigation_config(config)
    assert settings.earth_rotation is True
    assert settings.gravity_model == processing.REAL_DATA_GRAVITY
    assert settings.shape.name == "wgs84"
    paper = load_scenario("paper")
    assert (paper.earth.ellipsoid, paper.earth.gravity_model, paper.earth.rotation) == (
        "krasovsky_triaxial",
        "maccullagh",
        False,
    )


def test_real_data_gravity_is_the_wgs84_normal_field() -> None:
    assert processing.REAL_DATA_GRAVITY == "wgs84-normal"


def _with_gap(tmp_path: Path) -> tuple[Path, Any, Any, Any]:
    t_s, omega, w = _imu_truth(500)
    t_s = t_s.copy()
    t_s[300:] += 0.5  # 51 sample intervals missing before row 300
    return write_log(tmp_path / "gap.csv", _imu_table(t_s, omega, w)), t_s, omega, w


def test_gap_policy_stop_names_the_row(tmp_path: Path) -> None:
    path, *_ = _with_gap(tmp_path)
    with pytest.raises(InvalidInputError, match=r"line 302 \(data row 300\): a gap of 0.51 s"):
        processing.process(path, _config("imu"))


def test_gap_policy_bridge_integrates_over_it_and_flags_it(tmp_path: Path) -> None:
    path, t_s, omega, w = _with_gap(tmp_path)
    config = _config("imu").model_copy(update={"time": processing.TimeSection(gap_policy="bridge")})
    outcome = processing.run(path, config)
    assert [gap.row for gap in outcome.gaps] == [300]
    assert outcome.gaps[0].interval_s == pytest.approx(0.51)
    (result,) = outcome.segments
    expected = navigation.navigate(t_s, omega, w, config=processing.navigation_config(config))
    np.testing.assert_array_equal(result["r_i_m"].values, expected["r_i_m"].values)
    assert np.flatnonzero(result["time_gap"].values).tolist() == [300]


def test_gap_policy_split_navigates_each_segment_from_the_initial_state(tmp_path: Path) -> None:
    path, t_s, omega, w = _with_gap(tmp_path)
    config = _config("imu").model_copy(update={"time": processing.TimeSection(gap_policy="split")})
    first, second = processing.run(path, config).segments
    settings = processing.navigation_config(config)
    _same_numbers(first, navigation.navigate(t_s[:300], omega[:300], w[:300], config=settings))
    _same_numbers(second, navigation.navigate(t_s[300:], omega[300:], w[300:], config=settings))


def test_jitter_within_the_tolerance_is_integrated_as_it_is(tmp_path: Path) -> None:
    t_s, omega, w = _imu_truth(300)
    jittered = t_s + np.random.default_rng(3).uniform(-0.002, 0.002, t_s.size)
    path = write_log(tmp_path / "jitter.parquet", _imu_table(jittered, omega, w))
    config = _config("imu")
    got = processing.process(path, config)
    expected = navigation.navigate(jittered, omega, w, config=processing.navigation_config(config))
    _same_numbers(got, expected)


def test_time_that_does_not_increase_names_the_row(tmp_path: Path) -> None:
    t_s, omega, w = _imu_truth(300)
    t_s = t_s.copy()
    t_s[250] = t_s[249]
    path = write_log(tmp_path / "back.parquet", _imu_table(t_s, omega, w))
    with pytest.raises(InvalidInputError, match=r"row 250: time 2.49 s does not increase"):
        processing.process(path, _config("imu"))


def test_uneven_angle_log_names_the_row(tmp_path: Path) -> None:
    _, t_s, beta, phi = _paper_angles()
    t_s = t_s.copy()
    t_s[100] += 1e-3 * (t_s[1] - t_s[0])
    table = {"t": t_s}
    table.update({c: beta[:, i] for i, c in enumerate(BETA)})
    table.update({c: phi[:, i] for i, c in enumerate(PHI)})
    path = write_log(tmp_path / "uneven.parquet", table)
    with pytest.raises(InvalidInputError, match=r"row 100: the interval .* needs even sampling"):
        processing.process(path, _config("angles"))


def test_config_errors_name_the_key() -> None:
    def refused(match: str, **input_keys: Any) -> None:
        with pytest.raises(ScenarioError, match=match):
            processing.parse_config(_toml(**input_keys))

    refused(r"input.gyro_unit = 'rpm': unknown unit", gyro_unit="rpm")
    refused(r"input.accel_unit = 'm_s' with gyro_unit = 'rad_s'", accel_unit="m_s")
    refused(r"input.tick_rate_hz: required when time_unit = 'ticks'", time_unit="ticks")
    refused(r"input.scale.qq: not a column", scale={"qq": 2.0})
    refused(r"input.body_axes = 'nwu'", body_axes="nwu")
    refused(r"input.colour: unknown key; allowed keys here: .*gyro_columns", colour="red")


def _toml(**input_keys: Any) -> str:
    keys = {
        "kind": "imu",
        "time_column": "t",
        "gyro_columns": GYRO,
        "gyro_unit": "rad_s",
        "accel_columns": ACCEL,
        "accel_unit": "m_s2",
        "body_axes": "frd",
        **input_keys,
    }
    lines = ['name = "cli"', "[input]"]
    tables = []
    for key, value in keys.items():
        if isinstance(value, dict):
            tables.append(f"[input.{key}]")
            tables += [f"{k} = {json.dumps(v)}" for k, v in value.items()]
        else:
            lines.append(f"{key} = {json.dumps(value)}")
    lines += tables
    lines += ["[initial]", "latitude_deg = 50.0", "longitude_deg = 36.25"]
    return "\n".join(lines) + "\n"


def _row(suffix: str, index: int) -> str:
    """How the messages name data row ``index`` of a log in the format of ``suffix``."""
    return rf"line {index + 2} \(data row {index}\)" if suffix == ".csv" else rf"\brow {index}\b"


def _damaged_log(tmp_path: Path, suffix: str, layout: str, case: str) -> tuple[Path, str]:
    """A 200-row IMU log in the format of ``suffix`` and ``layout`` with the fault ``case``,
    and the pattern the message must match. Faults of the numbers are made in the table, before
    the format's own library writes it; faults of the text (a column count, a byte-order mark)
    in the CSV text."""
    prefix = column_prefix(suffix, layout)
    t_s, omega, w = _imu_truth(200)
    table = {name: values.copy() for name, values in _imu_table(t_s, omega, w).items()}
    match = ""
    if case == "missing column":
        table = {("gyro_x" if name == "gx" else name): values for name, values in table.items()}
        match = rf"input.gyro_columns\[0\] = '{prefix}gx': log .* has no column '{prefix}gx'; "
        match += rf"its columns are .*'{prefix}gyro_x'"
    elif case == "nan row":
        table["ay"][10] = math.nan
        match = rf"{_row(suffix, 10)}: column '{prefix}ay' is nan"
    elif case == "time not increasing":
        table["t"][5] = table["t"][4]
        match = rf"{_row(suffix, 5)}: time 0.04 s does not increase"
    elif case == "gap":
        table = {name: np.concatenate([v[:100], v[149:]]) for name, v in table.items()}
        match = rf"{_row(suffix, 100)}: a gap of 0.5 s before t = 1.49 s"
    elif case == "unequal lengths":
        table["az"] = table["az"][:-1]
        match = rf"the columns differ in length: .*'{prefix}az' has 199"
    elif case == "no rows":
        table = {name: values[:0] for name, values in table.items()}
        match = {
            ".csv": r"has a header line but no data rows",
            ".parquet": r"has no rows",
        }.get(suffix, r"the columns have no rows")
        if layout == "v7.3":  # MATLAB stores an empty array as its dimensions
            match = r"column 't' is an empty MATLAB array: it has no rows"
    log = write_log(tmp_path / f"flight{suffix}", table, layout=layout)
    if case == "empty file":
        log.write_bytes(b"")
        match = r"is empty \(0 bytes\)" if suffix != ".csv" else r"is empty"
    elif case == "column count":
        lines = log.read_text(encoding="ascii").splitlines(keepends=True)
        lines[3] = ",".join(lines[3].split(",")[:6]) + "\n"
        log.write_text("".join(lines), encoding="ascii")
        match = r"line 4: 6 fields where the header has 7"
    elif case == "byte-order mark":
        log.write_bytes(b"\xef\xbb\xbf" + log.read_bytes())
        match = r"line 1: starts with a UTF-8 byte-order mark"
    return log, match


def _cases() -> list[tuple[str, str, str]]:
    """Each fault of the issue's list in each format (and layout) where it can occur: a column
    count and a byte-order mark are faults of text (CSV); columns of unequal length are their
    analogue in the formats of separate arrays (HDF5 datasets, MATLAB variables)."""
    common = ["missing column", "nan row", "time not increasing", "gap", "empty file", "no rows"]
    cases = [(case, *layout) for case in common for layout in LAYOUTS]
    cases += [("column count", ".csv", "columns"), ("byte-order mark", ".csv", "columns")]
    return [*cases, ("unequal lengths", ".h5", "columns"), ("unequal lengths", ".mat", "v7.3")]


@pytest.mark.parametrize(("case", "suffix", "layout"), _cases())
def test_bad_log_is_refused_naming_the_key_or_row(
    tmp_path: Path, case: str, suffix: str, layout: str
) -> None:
    log, match = _damaged_log(tmp_path, suffix, layout, case)
    with pytest.raises(InvalidInputError, match=match):
        processing.process(log, _config("imu", column_prefix(suffix, layout)))


@pytest.mark.parametrize(
    ("case", "suffix", "layout"),
    [case for case in _cases() if case[1] == ".csv"]
    + [("missing column", *layout) for layout in LAYOUTS if layout[0] != ".csv"],
)
def test_bad_log_exits_2_naming_the_key_or_row(
    tmp_path: Path, case: str, suffix: str, layout: str
) -> None:
    """The command: exit 2, one line, no output folder (every fault of CSV, and each other
    format's missing column)."""
    log, match = _damaged_log(tmp_path, suffix, layout, case)
    prefix = column_prefix(suffix, layout)
    config = tmp_path / "config.toml"
    config.write_text(
        _toml(
            body_axes="paper",
            time_column=prefix + "t",
            gyro_columns=[prefix + c for c in GYRO],
            accel_columns=[prefix + c for c in ACCEL],
        ),
        encoding="utf-8",
    )
    done = _cli("process", str(log), "-c", str(config), "-o", str(tmp_path / "out"), "--quiet")
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert re.search(match, done.stderr), done.stderr
    assert not (tmp_path / "out").exists()


def test_an_unknown_unit_in_the_config_exits_2_naming_the_key(tmp_path: Path) -> None:
    log = write_log(tmp_path / "flight.csv", _imu_table(*_imu_truth(200)))
    config = tmp_path / "config.toml"
    config.write_text(_toml(body_axes="paper", gyro_unit="furlong_s"), encoding="utf-8")
    done = _cli("process", str(log), "-c", str(config), "-o", str(tmp_path / "out"), "--quiet")
    assert done.returncode == 2, done.stderr
    assert re.search(r"input.gyro_unit = 'furlong_s': unknown unit; allowed: rad_s", done.stderr)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("key", "match"),
    [
        ("gyro_unit", r"input.gyro_unit = 'rpm': unknown unit; allowed: rad_s, deg_s, deg_h"),
        ("accel_unit", r"input.accel_unit = 'rpm': unknown unit; allowed: m_s2, g"),
        ("angle_unit", r"input.angle_unit = 'rpm': Input should be 'rad' or 'deg'"),
        ("time_unit", r"input.time_unit = 'rpm': Input should be 's' or 'ticks'"),
    ],
)
def test_each_unit_key_names_itself_and_the_allowed_units(key: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        processing.parse_config(_toml(**{key: "rpm"}))


@pytest.mark.parametrize(
    ("keys", "match"),
    [
        (
            {"gyro_columns": ["gx", "gy"]},
            r"input.gyro_columns = \['gx', 'gy'\]: List should have at least 3",
        ),
        (
            {"accel_columns": [*ACCEL, "aw"]},
            r"input.accel_columns = .*: List should have at most 3",
        ),
        ({"time_column": ""}, r"input.time_column = '': String should have at least 1 character"),
        ({"kind": "rates"}, r"input.kind = 'rates': Input should be 'imu' or 'angles'"),
        ({"gyro_columns": ["gx", "gx", "gz"]}, r"input: columns named more than once: \['gx'\]"),
    ],
)
def test_a_wrong_column_list_in_the_config_names_the_key(keys: dict[str, Any], match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        processing.parse_config(_toml(**keys))


@pytest.mark.parametrize(
    ("kind", "key", "column"),
    [
        ("imu", "input.time_column", "t"),
        ("imu", "input.gyro_columns[2]", "gz"),
        ("imu", "input.accel_columns[1]", "ay"),
        ("imu", "aiding.height_column", "baro"),
        ("angles", "input.time_column", "t"),
        ("angles", "input.beta_columns[0]", "b1"),
        ("angles", "input.phi_columns[2]", "p3"),
    ],
)
@pytest.mark.parametrize("suffix", [".parquet", ".mat"])
def test_a_missing_column_names_its_config_key(
    tmp_path: Path, kind: str, key: str, column: str, suffix: str
) -> None:
    """Every column key; the file lacks the column (its name written with a different case)."""
    names = ["t", *GYRO, *ACCEL, "baro"] if kind == "imu" else ["t", *BETA, *PHI]
    table = {(name.upper() if name == column else name): np.arange(5.0) for name in names}
    path = write_log(tmp_path / f"log{suffix}", table)
    data = _config(kind).model_dump(exclude_unset=True)
    if kind == "imu":
        data["aiding"] = {"vertical": "barometric", "height_column": "baro"}
    config = processing.ProcessConfig.model_validate(data)
    pattern = (
        rf"^{re.escape(key)} = '{column}': log .* has no column '{column}'; its columns are "
        rf".*'{column.upper()}'.*; did you mean '{column.upper()}'\?$"
    )
    with pytest.raises(InvalidInputError, match=pattern):
        processing.process(path, config)


def test_command_writes_the_run_files_and_the_defaults(tmp_path: Path) -> None:
    log = write_log(tmp_path / "flight.csv", _imu_table(*_imu_truth(300)))
    config = tmp_path / "config.toml"
    config.write_text(_toml(body_axes="paper"), encoding="utf-8")
    out = tmp_path / "out"
    done = _cli("process", str(log), "-c", str(config), "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert f"earth.gravity_model = {processing.REAL_DATA_GRAVITY!r}" in done.stdout
    for name in ("trajectory.csv", "trajectory.mat", "trajectory.nc", "summary.json"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["metadata"]["defaults"]["earth.rotation"] is True
    assert summary["metadata"]["rows_read"] == 300
    table = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    assert table["t_s"][-1] == 2.99  # the last row is the last sample of the log
    for column in CONTRACT_COLUMNS:
        assert np.all(np.isfinite(table[column])), column
    # The first row is the [initial] state: geodetic 50 deg N, at rest relative to the Earth.
    assert math.degrees(table["geodetic_latitude_rad"][0]) == pytest.approx(50.0, abs=1e-12)
    assert abs(table["v_north_m_s"][0]) < 1e-12
    again = _cli("process", str(log), "-c", str(config), "-o", str(out), "--quiet")
    assert again.returncode == 2
    assert "already exists" in again.stderr
    assert (
        _cli("process", str(log), "-c", str(config), "-o", str(out), "-q", "--force").returncode
        == 0
    )


@pytest.mark.parametrize("name", processing.EXAMPLES)
def test_show_prints_commented_example_configs_that_validate(name: str) -> None:
    done = _cli("show", name)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("#") > 10
    config = processing.parse_config(done.stdout, name)
    assert config.input.kind == ("imu" if name == "process-imu" else "angles")
    assert math.isfinite(config.initial.latitude_deg)


def test_angle_log_split_at_a_gap_is_two_runs(tmp_path: Path) -> None:
    scenario, t_s, beta, phi = _paper_angles()
    t_s = t_s.copy()
    t_s[150:] += 0.05  # 50 samples lost before row 150
    table = {"t": t_s}
    table.update({c: beta[:, i] for i, c in enumerate(BETA)})
    table.update({c: phi[:, i] for i, c in enumerate(PHI)})
    path = write_log(tmp_path / "bench.csv", table)
    config = _config("angles", instruments=scenario.instruments).model_copy(
        update={"time": processing.TimeSection(gap_policy="split")}
    )
    outcome = processing.run(path, config)
    assert [gap.row for gap in outcome.gaps] == [150]
    block = simulation.sensor_block(scenario)
    settings = processing.navigation_config(config)
    for segment, part in zip(outcome.segments, (slice(0, 150), slice(150, None)), strict=True):
        expected = navigation.process_angles(
            t_s[part], beta[part], phi[part], block, level="paper", config=settings
        )
        _same_numbers(segment, expected)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_increment_log_round_trip_is_bit_identical(tmp_path: Path, suffix: str) -> None:
    """Angle and velocity increments (rad, m/s) in chunks equal navigate_increments in memory."""
    t_s, omega, w = _imu_truth(700)
    dtheta, dv = omega / RATE_HZ, w / RATE_HZ
    path = write_log(tmp_path / f"increments{suffix}", _imu_table(t_s, dtheta, dv))
    config = _config("imu", gyro_unit="rad", accel_unit="m_s")
    got = processing.process(path, config)
    settings = processing.navigation_config(config)
    expected = navigation.navigate_increments(t_s, dtheta, dv, config=settings)
    _same_numbers(got, expected)
    assert got.attrs["input"] == "increments"


def test_barometric_aiding_reads_the_height_column(tmp_path: Path) -> None:
    t_s, omega, w = _imu_truth(500)
    table = _imu_table(t_s, omega, w)
    table["baro"] = 120.0 + 0.5 * np.sin(t_s)
    path = write_log(tmp_path / "baro.parquet", table)
    data = _config("imu").model_dump(exclude_unset=True)
    data["aiding"] = {"vertical": "barometric", "height_column": "baro"}
    config = processing.ProcessConfig.model_validate(data)
    got = processing.process(path, config)
    settings = processing.navigation_config(config)
    assert settings.vertical_aiding is not None
    expected = navigation.navigate(t_s, omega, w, config=settings, height_m=table["baro"])
    _same_numbers(got, expected)
