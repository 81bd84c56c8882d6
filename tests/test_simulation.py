"""Running scenarios end to end: the sampled angle laws against Table 2's closed forms, the
`naive` level against its closed form ω_i = C β / H and W_i = k_Y φ / (m L), the start of the
run against the physics of a vehicle at rest (a_I is gravity), and the comparison of levels."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import strapdown
from strapdown.scenario import load_scenario
from strapdown.simulation import comparison_table, sensor_angles, sensor_block

PAPER = load_scenario("paper")
SHORT = PAPER.with_overrides(duration_s=2.0, rate_hz=500.0)


def test_sensor_angles_follow_table_2() -> None:
    t_s, beta_rad, phi_rad = sensor_angles(PAPER)
    assert t_s.shape == (60_001,)
    assert t_s[-1] == 60.0
    assert t_s[1] == pytest.approx(1e-3, rel=1e-15)
    k = 12_345
    t = k / 1000.0
    np.testing.assert_allclose(
        beta_rad[k],
        [0.1 * math.sin(0.8 * t), 0.07 * math.sin(t), 0.13 * math.sin(0.2 * t)],
        rtol=1e-14,
    )
    np.testing.assert_allclose(
        phi_rad[k],
        [0.05 * math.sin(2.0 * t), 0.1 * math.sin(1.1 * t), math.sin(0.6 * t)],
        rtol=1e-14,
    )
    # β_X peaks at 0.8 t = π/2.
    assert beta_rad[:, 0].max() == pytest.approx(0.1, rel=1e-6)


def test_naive_level_is_the_linear_sensor_law() -> None:
    """Spec section 4, `naive`: ω_i = C β_k / H with G1 sensing ω_X through β_Z, G2 ω_Y through
    β_X, G3 ω_Z through β_Y; W_i = k_Y φ_k / (m L) with A1 W_X through φ_Z, A2 W_Y through φ_X,
    A3 W_Z through φ_Y (Table 1 values)."""
    result = strapdown.simulate(SHORT.with_overrides(level="naive"))
    beta = result["beta_rad"].values
    phi = result["phi_rad"].values
    expected_omega = 2.8 / 0.237 * beta[:, [2, 0, 1]]
    expected_w = 15.6e-3 / (30e-3 * 12e-3) * phi[:, [2, 0, 1]]
    np.testing.assert_allclose(
        result["omega_b_rad_s"].values, expected_omega, rtol=1e-9, atol=1e-12
    )
    np.testing.assert_allclose(result["w_b_m_s2"].values, expected_w, rtol=1e-9, atol=1e-9)


def test_run_starts_at_rest_under_gravity() -> None:
    """At t = 0 every angle is zero, so at the `naive` level ω = W = 0 and the total acceleration
    is gravitation at the launch point, about 9.8 m/s² down (−y, the geocentric up of the launch
    frame)."""
    result = strapdown.simulate(SHORT.with_overrides(level="naive"))
    first = result.isel(time=0)
    np.testing.assert_allclose(first["omega_b_rad_s"].values, 0.0, atol=1e-12)
    np.testing.assert_allclose(first["w_b_m_s2"].values, 0.0, atol=1e-9)
    np.testing.assert_allclose(first["v_i_m_s"].values, 0.0, atol=1e-12)
    np.testing.assert_allclose(first["r_i_m"].values, 0.0, atol=1e-9)
    a_i = first["a_i_m_s2"].values
    assert -9.84 < a_i[1] < -9.78
    assert abs(a_i[0]) < 0.05
    assert abs(a_i[2]) < 0.05
    assert result.attrs["scenario"] == "paper"
    assert result.attrs["level"] == "naive"
    assert result.sizes["time"] == 1001


def test_paper_level_adds_the_gimbal_inertia_term() -> None:
    """The `paper` level solves H ω_i = C β_k + B ω̇_k (spec section 4). At t = 0, β = 0, so
    ω_i = (B_k / H) ω̇_k with, to first order, ω̇_k = (C / H) β̇ of the gyro sensing axis k:
    ω_X = (B1/H)(C/H) β̇_Y, ω_Y = (B2/H)(C/H) β̇_Z, ω_Z = (B3/H)(C/H) β̇_X (Table 2 slopes
    0.07, 0.13·0.2, 0.1·0.8 rad/s)."""
    first = strapdown.simulate(SHORT).isel(time=0)
    h, c = 0.237, 2.8
    expected = [
        4.3e-5 / h * c / h * 0.07,
        4.8e-5 / h * c / h * 0.13 * 0.2,
        5.85e-5 / h * c / h * 0.1 * 0.8,
    ]
    np.testing.assert_allclose(first["omega_b_rad_s"].values, expected, rtol=1e-3)
    assert first.attrs["level"] == "paper"
    assert first.attrs["scenario_digest"] == SHORT.digest


def test_decimation_keeps_every_nth_sample() -> None:
    data = SHORT.model_dump(by_alias=True)
    data["outputs"]["decimation"] = 10
    decimated = strapdown.simulate(type(SHORT).model_validate(data))
    t_s = decimated["t_s"].values
    np.testing.assert_allclose(np.diff(t_s), 10 / 500.0, rtol=1e-12)
    np.testing.assert_allclose(
        decimated["beta_rad"].values[:, 1], 0.07 * np.sin(t_s), rtol=1e-13, atol=1e-16
    )


def test_compare_levels_share_the_angles_and_differ() -> None:
    comparison = strapdown.compare(SHORT)
    assert list(comparison.runs) == ["naive", "paper", "full"]
    assert comparison.levels == ()  # no truth to measure against
    runs = comparison.stacked()
    assert list(runs["level"].values) == ["naive", "paper", "full"]
    assert runs["beta_rad"].dims == ("time", "axis")
    assert runs["r_i_m"].dims == ("level", "time", "axis")
    for level, run in comparison.runs.items():
        np.testing.assert_array_equal(runs["r_i_m"].sel(level=level), run["r_i_m"])
    rows = {row["level"]: row for row in comparison_table(comparison)}
    assert set(rows) == {"naive", "paper"}
    for row in rows.values():
        assert row["max_abs_d_omega_rad_s"] > 0.0
        assert row["max_abs_d_r_m"] >= row["final_d_r_m"] >= 0.0
    # The naive law leaves out the cross-axis terms, which the paper's steady state keeps.
    assert rows["naive"]["max_abs_d_omega_rad_s"] > rows["paper"]["max_abs_d_omega_rad_s"]


def test_rotating_earth_starts_at_rest_on_the_ground() -> None:
    """With Earth rotation on, a vehicle at rest at the launch point moves east in I at
    ω_e r cos φ (about 298.7 m/s at 50° N on Krasovsky's ellipsoid), and its velocity relative
    to the Earth is zero."""
    data = SHORT.model_dump(by_alias=True)
    data["earth"]["rotation"] = True
    first = strapdown.simulate(type(SHORT).model_validate(data)).isel(time=0)
    radius_m = strapdown.earth.surface_radius(math.radians(50.0), math.radians(36.25))
    east_m_s = 7.292115e-5 * radius_m * math.cos(math.radians(50.0))
    np.testing.assert_allclose(first["v_i_m_s"].values, [0.0, 0.0, east_m_s], atol=1e-9)
    np.testing.assert_allclose(first["v_rel_p_m_s"].values, 0.0, atol=1e-9)


def test_instrument_overrides_reach_the_sensor_block() -> None:
    """Doubling G1's spring rate doubles the naive ω_X = C1 β_Z / H; halving A3's arm doubles
    the naive W_Z = k_Y φ_Y / (m L); the other axes keep the paper's values."""
    data = SHORT.with_overrides(level="naive").model_dump(by_alias=True)
    data["instruments"]["G1"]["spring_rate_n_m_rad"] = 5.6
    data["instruments"]["A3"]["arm_m"] = 6e-3
    scenario = type(SHORT).model_validate(data)
    block = sensor_block(scenario)
    assert block.gyros[0].spring_rate_n_m_rad == 5.6
    assert block.gyros[1].spring_rate_n_m_rad == 2.8
    assert block.accelerometers[2].arm_m == 6e-3
    result = strapdown.simulate(scenario)
    beta, phi = result["beta_rad"].values, result["phi_rad"].values
    omega, w = result["omega_b_rad_s"].values, result["w_b_m_s2"].values
    np.testing.assert_allclose(omega[:, 0], 5.6 / 0.237 * beta[:, 2], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(omega[:, 1], 2.8 / 0.237 * beta[:, 0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(w[:, 2], 15.6e-3 / (30e-3 * 6e-3) * phi[:, 1], rtol=1e-9, atol=1e-9)


def test_paper_block_matches_table_1() -> None:
    """The block built from the paper scenario carries Table 1 and the section 9 assumptions."""
    block = sensor_block(PAPER)
    assert [g.q_kg_m2 for g in block.gyros] == [4.3e-5, 4.8e-5, 5.85e-5]
    assert [g.inertia_kg_m2 for g in block.gyros] == [4.3e-5, 4.8e-5, 5.85e-5]
    assert {g.angular_momentum_kg_m2_s for g in block.gyros} == {0.237}
    for accelerometer in block.accelerometers:
        assert accelerometer.inertia_kg_m2 == pytest.approx(30e-3 * 12e-3**2, rel=1e-12)
        assert accelerometer.friction_n_m == 0.0
    # Damping ratio 0.7: b = 2 ζ sqrt(B C) for G1.
    assert block.gyros[0].damping_n_m_s_rad == pytest.approx(2 * 0.7 * math.sqrt(4.3e-5 * 2.8))


def test_numerics_never_load_plotting_or_file_formats() -> None:
    """The import rule of docs/architecture.md: simulating loads no matplotlib, no file writers."""
    code = (
        "import sys, strapdown\n"
        "strapdown.simulate(strapdown.load_scenario('paper').with_overrides(duration_s=1.0))\n"
        "names = ('matplotlib', 'strapdown.plots', 'strapdown.outputs', 'scipy.io', 'h5netcdf')\n"
        "print([name for name in names if name in sys.modules])\n"
    )
    process = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert process.stdout.strip() == "[]"
