"""The C library (issue 16): ``examples/c/navigate.c``, built with gcc against
``libstrapdown.a`` and fed the same angles, gives bit for bit the numbers of the Python package
(``strapdown.process_angles`` on the paper's Table 2 angles; ``strapdown.simulate`` on the
``launch`` truth scenario), and refuses bad input with exit code 2 and a message."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from ffi_support import (
    assert_bit_identical,
    build_example,
    every_sample,
    smooth_increments,
    state_rows,
)

import strapdown
from strapdown import _core
from strapdown.compensation import paper_table2_angles
from strapdown.earth import GravityModelName
from strapdown.sensors import CompensationLevel


@pytest.fixture(scope="module")
def navigate(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_example(tmp_path_factory.mktemp("c"))


def _run_c(
    navigate: Path, t_s: np.ndarray, beta: np.ndarray, phi: np.ndarray, **params: float
) -> tuple[np.ndarray, np.ndarray]:
    interval_s = (t_s[-1] - t_s[0]) / (t_s.shape[0] - 1)
    params = {"sample_interval_s": interval_s, **params}
    arguments = [f"{name}={float(value).hex()}" for name, value in params.items()]
    lines = "\n".join(
        " ".join(float(x).hex() for x in (t, *b, *p))
        for t, b, p in zip(t_s, beta, phi, strict=True)
    )
    completed = subprocess.run(
        [str(navigate), *arguments], input=lines + "\n", capture_output=True, text=True, check=True
    )
    rows = [line.split() for line in completed.stdout.splitlines()]
    doubles = np.array([[float.fromhex(x) for x in row[:-1]] for row in rows])
    flags = np.array([int(row[-1]) for row in rows], dtype=np.uint32)
    return doubles, flags


@pytest.mark.parametrize("level", ["naive", "paper", "full"])
def test_paper_angles_give_the_python_numbers_bit_for_bit(
    navigate: Path, level: CompensationLevel
) -> None:
    t_s = np.arange(3000) / 1000.0
    beta, phi = paper_table2_angles(t_s)
    expected = strapdown.process_angles(t_s, beta, phi, None, level=level)
    doubles, flags = _run_c(navigate, t_s, beta, phi, level=["naive", "paper", "full"].index(level))
    want_doubles, want_flags = state_rows(expected)
    assert doubles.shape == (3000, _core.OUTPUT_WIDTH)
    assert_bit_identical(doubles, want_doubles)
    np.testing.assert_array_equal(flags, want_flags)
    # Not a trivial run: the vehicle moved and turned (Table 2's angles are large).
    assert np.abs(doubles[-1, 7:10]).max() > 1.0


def test_launch_truth_scenario_gives_the_python_numbers_bit_for_bit(navigate: Path) -> None:
    scenario = every_sample(strapdown.load_scenario("launch").with_overrides(duration_s=2.0))
    run: xr.Dataset = strapdown.simulate(scenario)
    assert scenario.launch is not None
    first = run.isel(time=0)
    t_s = run["t_s"].to_numpy()
    initial = {
        "level": 2,
        "launch_latitude_rad": math.radians(scenario.launch.latitude_deg),
        "launch_longitude_rad": math.radians(scenario.launch.longitude_deg),
        "initial_yaw_rad": float(first["true_yaw_rad"]),
        "initial_pitch_rad": float(first["true_pitch_rad"]),
        "initial_roll_rad": float(first["true_roll_rad"]),
        "initial_velocity_given": 1,
    }
    for k, axis in enumerate("xyz"):
        initial[f"initial_r_l_{axis}_m"] = float(first["true_r_i_m"][k])
        initial[f"initial_velocity_i_{axis}_m_s"] = float(first["true_v_i_m_s"][k])
    doubles, flags = _run_c(
        navigate, t_s, run["beta_rad"].to_numpy(), run["phi_rad"].to_numpy(), **initial
    )
    want_doubles, want_flags = state_rows(run)
    assert_bit_identical(doubles, want_doubles)
    np.testing.assert_array_equal(flags, want_flags)
    # The launch climbs: the last state is metres above the first.
    assert doubles[-1, 8] - doubles[0, 8] > 1.0


def test_rates_in_give_the_python_numbers_bit_for_bit(navigate: Path) -> None:
    t_s = np.arange(2000) / 500.0
    omega = np.column_stack([0.2 * np.sin(0.8 * t_s), 0.3 * np.cos(t_s), np.full_like(t_s, 0.1)])
    w = np.column_stack([0.5 * np.sin(2.0 * t_s), np.full_like(t_s, 9.8), 0.3 * np.cos(t_s)])
    expected = strapdown.navigate(t_s, omega, w, strapdown.NavigationConfig(ellipsoid="wgs84"))
    doubles, flags = _run_c(navigate, t_s, omega, w, input=1, ellipsoid=2)
    want_doubles, want_flags = state_rows(expected)
    assert_bit_identical(doubles, want_doubles)
    np.testing.assert_array_equal(flags, want_flags)
    # On WGS-84 the geodetic columns are numbers (NaN on the triaxial ellipsoid).
    assert np.isfinite(doubles[:, 20:22]).all()


def test_increments_in_give_the_python_numbers_bit_for_bit(navigate: Path) -> None:
    t_s, dtheta, dv = smooth_increments(0.005, 1000)  # 200 Hz
    config = strapdown.NavigationConfig(ellipsoid="wgs84")
    expected = strapdown.navigate_increments(t_s, dtheta, dv, config)
    doubles, flags = _run_c(navigate, t_s, dtheta, dv, input=2, ellipsoid=2)
    want_doubles, want_flags = state_rows(expected)
    # The first row only serves as the previous sample: the C step gives no state for it (the
    # Python row 0 is the initial state of the parameters); every later row is bit-identical.
    assert doubles.shape == (999, want_doubles.shape[1])
    assert_bit_identical(doubles, want_doubles[1:])
    np.testing.assert_array_equal(flags, want_flags[1:])
    assert np.abs(doubles[-1, 7:10]).max() > 1.0


@pytest.mark.parametrize("gravity_model", ["wgs84-normal", "zonal-j6"])
def test_a_geodetic_start_gives_the_python_numbers_bit_for_bit(
    navigate: Path, gravity_model: GravityModelName
) -> None:
    # A geodetic site with its height and launch azimuth, a local-level attitude, an
    # Earth-relative NED velocity and the Earth rotating, with a series gravity model.
    t_s = np.arange(1500) / 500.0
    omega = np.column_stack([0.2 * np.sin(0.8 * t_s), 0.3 * np.cos(t_s), np.full_like(t_s, 0.1)])
    w = np.column_stack([0.5 * np.sin(2.0 * t_s), np.full_like(t_s, 9.8), 0.3 * np.cos(t_s)])
    site = strapdown.earth.GeodeticSite.from_degrees(48.85, 2.35, 35.0, "wgs84", 20.0)
    attitude = (math.radians(30.0), math.radians(5.0), math.radians(-3.0))
    velocity = (3.0, -2.0, 0.5)
    config = strapdown.NavigationConfig(
        launch_site=site,
        ellipsoid="wgs84",
        gravity_model=gravity_model,
        earth_rotation=True,
        initial_attitude_local_rad=attitude,
        initial_velocity_ned_m_s=velocity,
    )
    expected = strapdown.navigate(t_s, omega, w, config)
    params: dict[str, float] = {
        "input": 1,
        "ellipsoid": 2,
        "gravity_model": ["wgs84-normal", "zonal-j6"].index(gravity_model) + 4,
        "earth_rotation": 1,
        "launch_latitude_kind": 1,
        "launch_latitude_rad": site.latitude_rad,
        "launch_longitude_rad": site.longitude_rad,
        "launch_height_m": site.height_m,
        "launch_azimuth_rad": site.azimuth_rad,
        "initial_attitude_local_given": 1,
        "initial_velocity_ned_given": 1,
    }
    for name, angle in zip(("heading", "pitch", "roll"), attitude, strict=True):
        params[f"initial_attitude_local_{name}_rad"] = angle
    for axis, component in zip("ned", velocity, strict=True):
        params[f"initial_velocity_ned_{axis}_m_s"] = component
    doubles, flags = _run_c(navigate, t_s, omega, w, **params)
    want_doubles, want_flags = state_rows(expected)
    assert_bit_identical(doubles, want_doubles)
    np.testing.assert_array_equal(flags, want_flags)
    # The start is the site: geodetic latitude 48.85 degrees, 35 m up (columns 20, 21).
    assert math.degrees(doubles[0, 20]) == pytest.approx(48.85, abs=1e-9)
    assert doubles[0, 21] == pytest.approx(35.0, abs=1e-6)


@pytest.mark.parametrize(
    ("arguments", "stdin", "message"),
    [
        (["level=3"], "", "parameter level got 3; allowed: an integer code 0..2"),
        (["no_such=1"], "", 'unknown parameter "no_such"'),
        (["instruments.G2.spring_rate_n_m_rad=-1"], "0 0 0 0 0 0 0\n", "G2"),
        ([], "0 0 0 0 0 0 0\n0.001 0 nan 0 0 0 0\n", "line 2: beta_rad[1] must be finite"),
        ([], "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n", "t_s must increase strictly"),
        ([], "0 0 0 0 0 0 0\n0.0025 0 0 0 0 0 0\n", "must follow the sampling grid"),
        (["input=2"], "0 0 0 0 0 0 0\n0.001 0 0 0 0 inf 0\n", "line 2: dv_b_m_s[1] must be"),
        (["input=2"], "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n", "t_s must increase strictly"),
        (["gravity_model=6"], "", "parameter gravity_model got 6; allowed: an integer code 0..5"),
        (
            ["initial_velocity_given=1", "initial_velocity_ned_given=1"],
            "0 0 0 0 0 0 0\n",
            "initial_velocity_ned_given are both 1",
        ),
        (
            ["launch_latitude_kind=1"],
            "0 0 0 0 0 0 0\n",
            "defined here only for biaxial ellipsoids",
        ),
    ],
)
def test_bad_input_exits_2_with_a_message(
    navigate: Path, arguments: list[str], stdin: str, message: str
) -> None:
    completed = subprocess.run(
        [str(navigate), *arguments], input=stdin, capture_output=True, text=True, check=False
    )
    assert completed.returncode == 2, completed.stderr
    assert message in completed.stderr
