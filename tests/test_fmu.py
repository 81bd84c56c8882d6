"""The FMUs (issue 16): ``strapdown export-fmu`` writes FMI 2.0 co-simulation FMUs that fmpy
validates, and simulated with fmpy they give the numbers of the Python package - the navigation
FMU on the paper's Table 2 angles and on the ``launch`` truth scenario against
``strapdown.process_angles``/``strapdown.simulate``, the instruments FMU against
``strapdown.sensors.deflection_angles``, the increments input against
``strapdown.navigate_increments``, a geodetic start with the series gravity models against
``strapdown.simulate`` - within 1e-12 of each column's largest value (the FMU's time stamps are
fmpy's, which may differ from the Python grid in the last bit)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
from ffi_support import STATE_VARIABLES, every_sample, smooth_increments, state_rows
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import strapdown
from strapdown import _core, fmu
from strapdown.compensation import paper_table2_angles
from strapdown.outputs import CSV_COLUMNS
from strapdown.sensors import SensorBlock, deflection_angles

ANGLE_INPUTS = ("beta_x_rad", "beta_y_rad", "beta_z_rad", "phi_x_rad", "phi_y_rad", "phi_z_rad")
INCREMENT_INPUTS = (
    *(f"imu_dtheta_b_{axis}_rad" for axis in "xyz"),
    *(f"imu_dv_b_{axis}_m_s" for axis in "xyz"),
)
RELATIVE_TOLERANCE = 1e-12
VECTOR_SUFFIXES = ("_i_m_s2", "_i_m_s", "_i_m", "_p_m_s", "_p_m", "_b_rad_s", "_b_m_s2")


def _state_output_names(path: Path) -> list[str]:
    """The FMU's names of the doubles of a state: its real outputs in value-reference order
    (the library numbers them 2000 + column of the core's output row)."""
    outputs = [
        v
        for v in read_model_description(str(path)).modelVariables
        if v.causality == "output" and v.type == "Real"
    ]
    names = [v.name for v in sorted(outputs, key=lambda v: v.valueReference)]
    assert len(names) == _core.OUTPUT_WIDTH  # one per double of the output row
    return names


def _export(tmp_path: Path, *arguments: str) -> Path:
    path = tmp_path / "model.fmu"
    completed = subprocess.run(
        [sys.executable, "-m", "strapdown", "export-fmu", "-o", str(path), *arguments],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    return path


def _signals(t_s: np.ndarray, names: tuple[str, ...], values: np.ndarray) -> np.ndarray:
    signals = np.zeros(
        t_s.shape[0], dtype=[("time", np.float64)] + [(n, np.float64) for n in names]
    )
    signals["time"] = t_s
    for k, name in enumerate(names):
        signals[name] = values[:, k]
    return signals


def _simulate_navigation(
    path: Path,
    t_s: np.ndarray,
    first: np.ndarray,
    second: np.ndarray,
    inputs: tuple[str, ...] = ANGLE_INPUTS,
    start_values: dict[str, float] | None = None,
) -> Any:
    """fmpy's run of the navigation FMU fed ``first``, ``second`` (N, 3 each) as ``inputs``."""
    interval_s = float(t_s[1] - t_s[0])
    return simulate_fmu(
        str(path),
        start_time=float(t_s[0]),
        stop_time=float(t_s[-1]) + interval_s,
        step_size=interval_s,
        output_interval=interval_s,
        input=_signals(t_s, inputs, np.hstack([first, second])),
        start_values=start_values or {},
        output=[*_state_output_names(path), "flags", "state_valid"],
    )


def _assert_same_states(path: Path, result: Any, expected: xr.Dataset, interval_s: float) -> None:
    want, want_flags = state_rows(expected)
    valid = result["state_valid"].astype(bool)
    names = _state_output_names(path)
    got = np.column_stack([result[name][valid] for name in names])
    index = np.rint(got[:, 0] / interval_s).astype(int)
    # Every state the FMU gave belongs to one Python row, and it gave all but its latency's tail.
    assert np.abs(got[:, 0] - want[index, 0]).max() <= 1e-12
    latency = round(result["time"][valid][0] / interval_s)
    assert got.shape[0] == want.shape[0] - latency + 1
    want = want[index]
    # The scale of a column is the largest value of its variable (a vector's over its three
    # axes: a component that stays at rounding level, like a_z on a northward launch, is
    # compared at the vector's size).
    magnitude = np.max(np.where(np.isnan(want), 0.0, np.abs(want)), axis=0)
    widths = [
        4 if v == "q_ib" else 3 if v.endswith(VECTOR_SUFFIXES) else 1 for v in STATE_VARIABLES
    ]
    scale = np.repeat([part.max() for part in np.split(magnitude, np.cumsum(widths)[:-1])], widths)
    # Angles are compared at the scale of a half turn: near pitch 90 degrees (the launch's
    # vertical rise) yaw and roll alone are ill-conditioned, and a 1e-17 rad difference is
    # relatively large against a yaw of 1e-10 rad.
    angles = np.array([name.endswith("_rad") for name in names])
    scale[angles] = np.maximum(scale[angles], np.pi)
    scale[scale == 0.0] = 1.0
    difference = np.abs(got - want)
    both_nan = np.isnan(got) & np.isnan(want)
    relative = np.where(both_nan, 0.0, difference / scale)
    worst = np.unravel_index(np.argmax(relative), relative.shape)
    assert relative.max() <= RELATIVE_TOLERANCE, (
        f"{names[worst[1]]} at row {worst[0]}: {got[worst]} vs {want[worst]}"
    )
    np.testing.assert_array_equal(result["flags"][valid], want_flags[index])


def test_export_writes_a_valid_fmu_with_the_trajectory_columns(tmp_path: Path) -> None:
    path = _export(tmp_path)
    assert validate_fmu(str(path)) == []
    description = read_model_description(str(path))
    assert description.fmiVersion == "2.0"
    assert description.coSimulation.modelIdentifier == "strapdown_navigation"
    causality = {v.name: v.causality for v in description.modelVariables}
    for column in CSV_COLUMNS:
        name = "state_time_s" if column == "t_s" else column
        assert causality.get(name) == "output", column
    for name in ANGLE_INPUTS:
        assert causality[name] == "input"
    for name in ("level", "launch_latitude_rad", "instruments.G1.angular_momentum_kg_m2_s"):
        assert causality[name] == "parameter"
    with zipfile.ZipFile(path) as archive:
        assert f"binaries/{fmu.fmi_platform()}/strapdown_navigation.so" in archive.namelist()
        parameters = archive.read("resources/parameters.txt").decode()
    # The paper's H of G1 (Table 1), exactly as the scenario gives it.
    assert "instruments.G1.angular_momentum_kg_m2_s 0.237\n" in parameters


def test_navigation_fmu_gives_the_python_numbers_on_the_paper_angles(tmp_path: Path) -> None:
    path = _export(tmp_path)
    t_s = np.arange(2001) / 1000.0
    beta, phi = paper_table2_angles(t_s)
    result = _simulate_navigation(path, t_s, beta, phi)
    expected = strapdown.process_angles(t_s, beta, phi, None, level="paper")
    _assert_same_states(path, result, expected, 1e-3)


def test_navigation_fmu_gives_the_python_numbers_on_launch(tmp_path: Path) -> None:
    scenario_file = tmp_path / "launch.toml"
    completed = subprocess.run(
        [sys.executable, "-m", "strapdown", "show", "launch"],
        capture_output=True,
        text=True,
        check=True,
    )
    scenario_file.write_text(completed.stdout)
    path = _export(tmp_path, "-c", str(scenario_file))
    scenario = every_sample(strapdown.load_scenario("launch").with_overrides(duration_s=1.0))
    run = strapdown.simulate(scenario)
    t_s = run["t_s"].to_numpy()
    result = _simulate_navigation(path, t_s, run["beta_rad"].to_numpy(), run["phi_rad"].to_numpy())
    _assert_same_states(path, result, run, 1e-3)
    # The navigation started from the truth's first state (pitch 90 degrees: pointing up).
    assert abs(result["pitch_rad"][result["state_valid"].astype(bool)][0] - np.pi / 2) < 1e-3


def test_navigation_fmu_takes_increments_as_navigate_increments_does(tmp_path: Path) -> None:
    path = _export(tmp_path)
    h = 1e-3
    t_s, dtheta, dv = smooth_increments(h, 1500)
    result = _simulate_navigation(
        path, t_s, dtheta, dv, INCREMENT_INPUTS, {"input": 2, "ellipsoid": 2}
    )
    expected = strapdown.navigate_increments(
        t_s, dtheta, dv, strapdown.NavigationConfig(ellipsoid="wgs84")
    )
    # The first row only serves as the previous sample: the FMU's first state is the Python
    # row 1, one communication step after it (the helper reads that as its latency).
    _assert_same_states(path, result, expected, h)
    valid = result["state_valid"].astype(bool)
    assert result["state_time_s"][valid][0] == pytest.approx(h, abs=1e-15)
    # Not a trivial run: the increments turned and moved the vehicle.
    assert abs(result["yaw_rad"][valid][-1] - result["yaw_rad"][valid][0]) > 1e-3


def test_navigation_fmu_takes_rates_as_navigate_does(tmp_path: Path) -> None:
    path = _export(tmp_path)
    t_s = np.arange(1500) / 1000.0
    omega = np.column_stack([0.2 * np.sin(0.8 * t_s), 0.3 * np.cos(t_s), np.full_like(t_s, 0.1)])
    w = np.column_stack([0.5 * np.sin(2.0 * t_s), np.full_like(t_s, 9.8), 0.3 * np.cos(t_s)])
    rates = (
        *(f"imu_omega_b_{axis}_rad_s" for axis in "xyz"),
        *(f"imu_w_b_{axis}_m_s2" for axis in "xyz"),
    )
    result = _simulate_navigation(path, t_s, omega, w, rates, {"input": 1, "ellipsoid": 2})
    expected = strapdown.navigate(t_s, omega, w, strapdown.NavigationConfig(ellipsoid="wgs84"))
    # No latency: the state of each sample comes out of its own step.
    _assert_same_states(path, result, expected, 1e-3)
    assert result["state_valid"][1]
    assert result["state_time_s"][1] == 0.0


def _geodetic_scenario(gravity_model: str) -> strapdown.Scenario:
    """The paper's instruments and angles, started geodetically near Paris on WGS-84 with a
    launch azimuth, a local-level attitude and a NED velocity, the Earth rotating."""
    data = strapdown.load_scenario("paper").model_dump(by_alias=True)
    data.pop("launch")
    data["sampling"]["duration_s"] = 1.0
    data["initial"] = {
        "latitude_deg": 48.85,
        "longitude_deg": 2.35,
        "height_m": 35.0,
        "ellipsoid": "wgs84",
        "launch_azimuth_deg": 20.0,
        "heading_deg": 30.0,
        "pitch_deg": 5.0,
        "roll_deg": -3.0,
        "velocity_ned_m_s": [3.0, -2.0, 0.5],
    }
    data["earth"] = {"ellipsoid": "wgs84", "gravity_model": gravity_model, "rotation": True}
    return every_sample(strapdown.Scenario.model_validate(data))


@pytest.mark.parametrize("gravity_model", ["wgs84-normal", "zonal-j6"])
def test_navigation_fmu_on_a_geodetic_start_gives_the_python_numbers(
    tmp_path: Path, gravity_model: str
) -> None:
    scenario = _geodetic_scenario(gravity_model)
    path = fmu.export_fmu(tmp_path / "geodetic.fmu", scenario=scenario)
    assert validate_fmu(str(path)) == []
    run = strapdown.simulate(scenario)
    t_s = run["t_s"].to_numpy()
    result = _simulate_navigation(path, t_s, run["beta_rad"].to_numpy(), run["phi_rad"].to_numpy())
    _assert_same_states(path, result, run, 1e-3)
    valid = result["state_valid"].astype(bool)
    # It started where the scenario says: geodetic latitude 48.85 deg, 35 m up.
    assert np.degrees(result["geodetic_latitude_rad"][valid][0]) == pytest.approx(48.85, abs=1e-6)
    assert result["geodetic_height_m"][valid][0] == pytest.approx(35.0, abs=0.1)


def test_export_refuses_the_spherical_harmonics_model_by_name(tmp_path: Path) -> None:
    data = strapdown.load_scenario("paper").model_dump(by_alias=True)
    reference = Path(__file__).parent / "reference" / "egm96_to12.gfc"
    data["earth"] = {
        "ellipsoid": "wgs84",
        "gravity_model": "spherical-harmonics",
        "gravity_file": str(reference),
    }
    scenario = strapdown.Scenario.model_validate(data)
    with pytest.raises(strapdown.errors.InvalidInputError, match=r"spherical-harmonics.*gfc"):
        fmu.export_fmu(tmp_path / "x.fmu", scenario=scenario)
    assert not (tmp_path / "x.fmu").exists()


EMBEDDING = Path(__file__).resolve().parents[1] / "docs" / "embedding.md"


def fast_loop_blocks() -> tuple[str, str]:
    """The two Python blocks of docs/embedding.md's fast FMU loop: the set-up, the run."""
    blocks = re.findall(
        r"^```python\n(.*?)^```", EMBEDDING.read_text(encoding="utf-8"), flags=re.S | re.M
    )
    setup = next(block for block in blocks if "duration_s, h = 60.0, 1e-3" in block)
    run = next(block for block in blocks if "FMU2Slave(" in block)
    return setup, run


def test_the_fast_loop_of_the_docs_gives_the_python_numbers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    setup, run = fast_loop_blocks()
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, Any] = {"__name__": "docs_example"}
    exec(compile(setup.replace("60.0, 1e-3", "2.0, 1e-3"), str(EMBEDDING), "exec"), namespace)
    try:
        exec(compile(run, str(EMBEDDING), "exec"), namespace)
    finally:
        shutil.rmtree(namespace["unzipped"])
    outputs = namespace["outputs"]
    t_s = namespace["t_s"]
    assert outputs.shape == (2000, 4)
    expected = strapdown.process_angles(t_s, *paper_table2_angles(t_s), None, level="paper")
    latency = 2  # paper level: the rows before it precede the first state
    assert np.all(outputs[:latency] == 0.0)
    want = np.column_stack([expected["t_s"], expected["r_i_m"].to_numpy()])[: 2000 - latency]
    got = outputs[latency:]
    np.testing.assert_allclose(got[:, 0], want[:, 0], rtol=0, atol=1e-12)
    scale = np.abs(want[:, 1:]).max()
    np.testing.assert_allclose(got[:, 1:], want[:, 1:], rtol=0, atol=RELATIVE_TOLERANCE * scale)
    assert scale > 1.0  # the vehicle moved


def test_instruments_fmu_gives_the_forward_model_angles(tmp_path: Path) -> None:
    path = _export(tmp_path, "--model", "instruments")
    assert validate_fmu(str(path)) == []
    t_s = np.arange(501) / 1000.0
    motion = np.tile([0.3, -0.2, 0.5, 0.0, 0.0, 0.0, 2.0, 9.0, -1.0], (t_s.shape[0], 1))
    names = (
        *(f"omega_b_{a}_rad_s" for a in "xyz"),
        *(f"omega_dot_b_{a}_rad_s2" for a in "xyz"),
        *(f"w_b_{a}_m_s2" for a in "xyz"),
    )
    result = simulate_fmu(
        str(path),
        start_time=0.0,
        stop_time=0.5,
        step_size=1e-3,
        output_interval=1e-3,
        input=_signals(t_s, names, motion),
        start_values={"forward_start": 1},
        output=[*ANGLE_INPUTS, "flags"],
    )
    expected = deflection_angles(
        t_s, motion[:, :3], motion[:, 3:6], motion[:, 6:], SensorBlock.paper(), start="rest"
    )
    got = np.column_stack([result[name] for name in ANGLE_INPUTS])
    want = np.hstack([expected.beta_rad, expected.phi_rad])
    assert got.shape == want.shape
    np.testing.assert_allclose(got, want, rtol=0, atol=RELATIVE_TOLERANCE * np.abs(want).max())
    # Started at rest: the angles rise from zero towards the steady state.
    assert np.all(got[0] == 0.0)
    assert np.abs(got[-1]).min() > 1e-4


@pytest.mark.parametrize(
    ("arguments", "fragment"),
    [
        (["--model", "gyros"], "model must be one of ['instruments', 'navigation'], got 'gyros'"),
        (["-c", "no-such-scenario"], "no-such-scenario"),
    ],
)
def test_bad_export_arguments_exit_2(tmp_path: Path, arguments: list[str], fragment: str) -> None:
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "strapdown",
            "export-fmu",
            "-o",
            str(tmp_path / "x.fmu"),
            *arguments,
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 2, completed.stderr
    assert fragment in " ".join(completed.stderr.split())
    assert not (tmp_path / "x.fmu").exists()


def test_export_refuses_an_existing_file_without_force(tmp_path: Path) -> None:
    path = _export(tmp_path)
    before = path.read_bytes()
    with pytest.raises(strapdown.errors.InvalidInputError, match="exists"):
        fmu.export_fmu(path)
    assert path.read_bytes() == before
