"""Tests of strapdown.sensors: the instrument parameters and the forward model, against closed
forms (linear steady state, the damped oscillator, the friction and stop torque balance)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from strapdown.errors import InvalidInputError, NumericalError
from strapdown.flags import Flag
from strapdown.sensors import (
    Accelerometer,
    CompensationLevel,
    Gyro,
    SensorBlock,
    deflection_angles,
)

PAPER = SensorBlock.paper()


def constant_motion(
    n: int, omega: tuple[float, float, float], w: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.tile(np.array(omega, dtype=float), (n, 1)),
        np.zeros((n, 3)),
        np.tile(np.array(w, dtype=float), (n, 1)),
    )


def test_paper_block_reproduces_table_1_and_states_its_assumptions() -> None:
    _g1, g2, _g3 = PAPER.gyros
    assert [g.q_kg_m2 for g in PAPER.gyros] == [4.3e-5, 4.8e-5, 5.85e-5]
    assert all(g.inertia_kg_m2 == g.q_kg_m2 for g in PAPER.gyros)
    assert all(g.angular_momentum_kg_m2_s == 0.237 for g in PAPER.gyros)
    assert all(g.spring_rate_n_m_rad == 2.8 for g in PAPER.gyros)
    # b = 2 ζ √(B C) with ζ = 0.7, computed here independently.
    assert g2.damping_n_m_s_rad == pytest.approx(1.4 * math.sqrt(4.8e-5 * 2.8), rel=1e-14)
    a1 = PAPER.accelerometers[0]
    assert a1.inertia_kg_m2 == pytest.approx(30e-3 * 12e-3**2, rel=1e-14)
    assert a1.d_kg_m2 == a1.inertia_kg_m2
    assert a1.damping_n_m_s_rad == pytest.approx(1.4 * math.sqrt(4.32e-6 * 15.6e-3), rel=1e-12)
    assert a1.friction_n_m == 0.0
    assert a1.stop_rad > 1.0  # Table 2 drives φ_Z to 1 rad
    assert any("B_i = Q_i" in a for a in PAPER.assumptions)
    assert any("damping ratio 0.7" in a for a in PAPER.assumptions)
    assert SensorBlock.paper(damping_ratio=0.0).gyros[0].damping_n_m_s_rad == 0.0


def test_validation_names_instrument_and_field() -> None:
    bad = dataclasses.replace(PAPER.gyros[0], angular_momentum_kg_m2_s=-1)
    with pytest.raises(
        InvalidInputError,
        match=r"gyros\[0\] \(G1\)\.angular_momentum_kg_m2_s must be > 0, got -1",
    ):
        dataclasses.replace(PAPER, gyros=(bad, PAPER.gyros[1], PAPER.gyros[2]))
    bad_a = dataclasses.replace(PAPER.accelerometers[2], friction_n_m=-0.5)
    with pytest.raises(InvalidInputError, match=r"accelerometers\[2\] \(A3\)\.friction_n_m"):
        dataclasses.replace(PAPER, accelerometers=(*PAPER.accelerometers[:2], bad_a))
    nan_arm = dataclasses.replace(PAPER.accelerometers[1], arm_m=float("nan"))
    with pytest.raises(InvalidInputError, match=r"\(A2\)\.arm_m must be finite"):
        dataclasses.replace(PAPER, accelerometers=(PAPER.accelerometers[0], nan_arm, nan_arm))
    with pytest.raises(InvalidInputError, match="inertia_kg_m2 must be a number"):
        Gyro("x", 1, 1, 1, 1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="tuple of 3"):
        SensorBlock(PAPER.gyros[:2], PAPER.accelerometers)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=r"accelerometers\[0\] must be a Accelerometer"):
        SensorBlock(PAPER.gyros, (PAPER.gyros[0],) * 3)  # type: ignore[arg-type]


def test_naive_physics_is_the_linear_law() -> None:
    t = np.linspace(0.0, 1.0, 11)
    omega, omega_dot, w = constant_motion(11, (0.2, -0.3, 0.1), (9.0, 1.0, -2.0))
    angles = deflection_angles(t, omega, omega_dot, w, PAPER, physics="naive")
    h, c = 0.237, 2.8
    # G2 (output X) senses ω_Y, G3 (output Y) ω_Z, G1 (output Z) ω_X.
    np.testing.assert_allclose(angles.beta_rad[0], [h * -0.3 / c, h * 0.1 / c, h * 0.2 / c])
    ml, k_y = 30e-3 * 12e-3, 15.6e-3
    np.testing.assert_allclose(angles.phi_rad[0], [ml * 1.0 / k_y, ml * -2.0 / k_y, ml * 9.0 / k_y])
    assert not angles.saturated.any()
    assert angles.flags.dtype == np.uint32


def test_full_physics_at_constant_motion_starts_and_stays_at_the_steady_state() -> None:
    """Constant ω and W: the steady state of section 3 solves K x = T(x); check the residual of
    that equation, written out here, and that the angles do not move (no start-up transient)."""
    omega_v, w_v = (0.3, -0.2, 0.25), (9.81, 0.5, -1.5)
    t = np.arange(201) / 1000.0
    omega, omega_dot, w = constant_motion(201, omega_v, w_v)
    angles = deflection_angles(t, omega, omega_dot, w, PAPER)
    assert np.ptp(angles.beta_rad, axis=0).max() < 1e-12
    assert np.ptp(angles.phi_rad, axis=0).max() < 1e-12
    for n, k in enumerate((2, 0, 1)):  # G1..G3 / A1..A3 output axes Z, X, Y
        i, j = (k + 1) % 3, (k + 2) % 3
        beta = angles.beta_rad[-1, k]
        g = PAPER.gyros[n]
        wi, wj = omega_v[i], omega_v[j]
        gyro_residual = (
            g.angular_momentum_kg_m2_s * (wi * math.cos(beta) + wj * math.sin(beta))
            + g.q_kg_m2
            * ((wi**2 - wj**2) * math.sin(beta) * math.cos(beta) - wi * wj * math.cos(2 * beta))
            - g.spring_rate_n_m_rad * beta
        )
        assert abs(gyro_residual) < 1e-13
        phi = angles.phi_rad[-1, k]
        a = PAPER.accelerometers[n]
        accel_residual = (
            a.mass_kg * a.arm_m * (w_v[i] * math.cos(phi) + w_v[j] * math.sin(phi))
            + a.d_kg_m2
            * ((wj**2 - wi**2) * math.sin(phi) * math.cos(phi) + wi * wj * math.cos(2 * phi))
            - a.spring_rate_n_m_rad * phi
        )
        assert abs(accel_residual) < 1e-15


def test_start_at_rest_rings_like_the_damped_oscillator() -> None:
    """A small constant W_X switched on at rest: A1 (φ_Z) follows the closed-form step response
    of I φ̈ + k_D φ̇ + k_Y φ = m L W_X (small angle; cos φ ≈ 1 to 1e-8 here)."""
    zeta = 0.2
    block = SensorBlock.paper(damping_ratio=zeta)
    a = block.accelerometers[0]
    t = np.arange(401) / 2000.0
    omega, omega_dot, w = constant_motion(401, (0.0, 0.0, 0.0), (1e-4, 0.0, 0.0))
    angles = deflection_angles(t, omega, omega_dot, w, block, start="rest")
    omega_n = math.sqrt(a.spring_rate_n_m_rad / a.inertia_kg_m2)
    omega_d = omega_n * math.sqrt(1 - zeta**2)
    final = a.mass_kg * a.arm_m * 1e-4 / a.spring_rate_n_m_rad
    expected = final * (
        1
        - np.exp(-zeta * omega_n * t)
        * (np.cos(omega_d * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(omega_d * t))
    )
    np.testing.assert_allclose(angles.phi_rad[:, 2], expected, rtol=0, atol=1e-8 * final)
    assert (
        abs(
            angles.phi_rad[:, 2].max() / final
            - 1
            - math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
        )
        < 1e-3
    )


def test_result_does_not_depend_on_the_output_rate() -> None:
    def motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        omega = np.column_stack([0.3 * np.sin(0.8 * t), 0.2 * np.cos(1.1 * t), 0.1 + 0 * t])
        omega_dot = np.column_stack([0.24 * np.cos(0.8 * t), -0.22 * np.sin(1.1 * t), 0 * t])
        w = np.column_stack([9.8 + np.sin(3 * t), np.cos(2 * t), -1.0 + 0 * t])
        return omega, omega_dot, w

    fine_t = np.arange(2001) / 1000.0
    coarse_t = fine_t[::8]
    fine = deflection_angles(fine_t, *motion(fine_t), PAPER)
    coarse = deflection_angles(coarse_t, *motion(coarse_t), PAPER)
    np.testing.assert_allclose(coarse.beta_rad, fine.beta_rad[::8], rtol=0, atol=1e-11)
    # The coarse grid also samples the *input* 8x more coarsely; its cubic interpolation of W
    # differs by ~h³ W'''' ≈ 1e-6 m/s² in slope at the start, i.e. ~1e-9 rad in the initial φ.
    np.testing.assert_allclose(coarse.phi_rad, fine.phi_rad[::8], rtol=0, atol=5e-9)


def test_dry_friction_holds_the_pendulum_while_the_torque_is_inside_the_band() -> None:
    """Q_co larger than the torque swing: a slow W_X swing of amplitude below Q_co/(m L) leaves
    φ_Z stuck at its start; a larger one moves it, and it sticks again near the turning points
    while the spring and drive torques are inside ±Q_co (the friction torque balance)."""
    a = PAPER.accelerometers[0]
    ml = a.mass_kg * a.arm_m
    friction = 2e-4
    block = SensorBlock.paper(friction_n_m=friction)
    t = np.arange(3001) / 1000.0
    for amplitude, moves in ((0.5 * friction / ml, False), (4.0 * friction / ml, True)):
        w = np.column_stack([amplitude * np.sin(2.0 * t), 0 * t, 0 * t])
        omega, omega_dot = np.zeros_like(w), np.zeros_like(w)
        angles = deflection_angles(t, omega, omega_dot, w, block)
        phi_z = angles.phi_rad[:, 2]
        # A2 and A3 feel no force at all, so some pendulum is always stuck.
        assert np.all(angles.flags & Flag.FRICTION_BAND)
        if not moves:
            assert np.all(phi_z == phi_z[0])
            continue
        assert np.ptp(phi_z) > 1e-2
        frozen = np.zeros(len(t), dtype=bool)
        frozen[1:-1] = (np.diff(phi_z)[:-1] == 0) & (np.diff(phi_z)[1:] == 0)
        assert 100 < frozen.sum() < len(t) - 100
        net = ml * w[:, 0] * np.cos(phi_z) - a.spring_rate_n_m_rad * phi_z
        assert np.all(np.abs(net[frozen]) <= friction * (1 + 1e-9))
        # Where it slides, it does so with the torque outside the band (quasi-static motion).
        sliding = np.abs(np.gradient(phi_z, t)) > 1e-3
        assert np.all(np.abs(net[sliding]) > 0.9 * friction)


def test_stops_clamp_and_flag() -> None:
    t = np.arange(101) / 1000.0
    a = PAPER.accelerometers[0]
    # Equilibrium needs m L W cos φ = k_Y φ; at the stop cos(1.2) ≈ 0.36, so 5x is beyond it.
    too_much = 5.0 * a.spring_rate_n_m_rad * a.stop_rad / (a.mass_kg * a.arm_m)
    w = np.column_stack([too_much * np.minimum(t / 0.05, 1.0), 0 * t, 0 * t])
    angles = deflection_angles(t, np.zeros_like(w), np.zeros_like(w), w, PAPER, start="rest")
    assert np.all(angles.phi_rad[:, 2] <= a.stop_rad)
    assert angles.phi_rad[-1, 2] == a.stop_rad
    assert angles.saturated[-1, 5]
    assert not angles.saturated[0, 5]
    assert angles.flags[-1] & Flag.SATURATED
    steady = deflection_angles(t, np.zeros_like(w), np.zeros_like(w), w, PAPER, physics="paper")
    assert steady.phi_rad[-1, 2] == a.stop_rad
    assert steady.saturated[-1, 5]


def test_bad_inputs_are_refused_with_their_names() -> None:
    t = np.arange(5) / 100.0
    omega, omega_dot, w = constant_motion(5, (0, 0, 0), (0, 0, 9.8))
    with pytest.raises(InvalidInputError, match="t_s must increase strictly"):
        deflection_angles(t[::-1], omega, omega_dot, w, PAPER)
    bad = w.copy()
    bad[2, 1] = np.nan
    with pytest.raises(InvalidInputError, match=r"w_b_m_s2\[2, 1\] is NaN"):
        deflection_angles(t, omega, omega_dot, bad, PAPER)
    with pytest.raises(InvalidInputError, match="has 4 samples but t_s has 5"):
        deflection_angles(t, omega[:4], omega_dot, w, PAPER)
    with pytest.raises(InvalidInputError, match="physics must be one of"):
        deflection_angles(t, omega, omega_dot, w, PAPER, physics="exact")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="max_step_s must be > 0"):
        deflection_angles(t, omega, omega_dot, w, PAPER, max_step_s=0.0)
    with pytest.raises(InvalidInputError, match="block must be a SensorBlock"):
        deflection_angles(t, omega, omega_dot, w, "paper")  # type: ignore[arg-type]


@settings(max_examples=25, deadline=None)
@given(
    st.tuples(*[st.floats(-3.0, 3.0)] * 3),
    st.tuples(*[st.floats(-20.0, 20.0)] * 3),
)
def test_paper_and_full_physics_agree_for_constant_motion(
    omega_v: tuple[float, float, float], w_v: tuple[float, float, float]
) -> None:
    """Invariant: with ω̇ = 0 and the D-term switched off (D = 0), the dynamic steady state is
    the paper's steady state."""
    a1, a2, a3 = (dataclasses.replace(a, d_kg_m2=0.0) for a in PAPER.accelerometers)
    no_d = (a1, a2, a3)
    block = dataclasses.replace(PAPER, accelerometers=no_d)
    t = np.arange(3) / 1000.0
    motion = constant_motion(3, omega_v, w_v)
    full = deflection_angles(t, *motion, block)
    paper = deflection_angles(t, *motion, block, physics="paper")
    np.testing.assert_allclose(full.beta_rad, paper.beta_rad, rtol=0, atol=1e-12)
    np.testing.assert_allclose(full.phi_rad, paper.phi_rad, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(full.saturated, paper.saturated)


def test_accelerometer_defaults() -> None:
    a = Accelerometer(1e-6, 1e-6, 0.0, 1e-2, 0.01, 0.01)
    assert a.friction_n_m == 0.0
    assert a.stop_rad == pytest.approx(1.2)


def test_paper_assumptions_follow_the_overrides() -> None:
    block = SensorBlock.paper(
        damping_ratio=0.5, gyro_stop_rad=0.3, accelerometer_stop_rad=1.4, friction_n_m=1e-5
    )
    assert all(g.stop_rad == 0.3 for g in block.gyros)
    assert all(a.stop_rad == 1.4 and a.friction_n_m == 1e-5 for a in block.accelerometers)
    g = block.gyros[2]
    assert g.damping_n_m_s_rad == pytest.approx(1.0 * math.sqrt(5.85e-5 * 2.8), rel=1e-14)
    text = " ".join(block.assumptions)
    assert "damping ratio 0.5" in text
    assert "Q_co = 1e-05" in text
    assert "+/-0.3 rad" in text
    with pytest.raises(InvalidInputError, match=r"gyros\[0\] \(G1\)\.stop_rad must be in"):
        SensorBlock.paper(gyro_stop_rad=2.0)
    with pytest.raises(InvalidInputError, match="damping_ratio must be finite and >= 0"):
        SensorBlock.paper(damping_ratio=-0.1)


def test_motion_that_overflows_the_equations_is_a_numerical_error() -> None:
    t = np.arange(4) / 1000.0
    huge = np.full((4, 3), 1e200)
    physics: CompensationLevel
    for physics in ("paper", "full"):
        with pytest.raises(NumericalError, match=r"non-finite angle at t_s\[0\]"):
            deflection_angles(t, huge, np.zeros((4, 3)), huge, PAPER, physics=physics)


def test_a_run_too_long_for_the_step_is_refused() -> None:
    t = np.array([0.0, 1e6])
    with pytest.raises(InvalidInputError, match="at most 1e8 sub-steps"):
        deflection_angles(t, np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), PAPER)
