"""Tests of strapdown.compensation (spec sections 4 and 11): round trips through the forward
model at every level, the errors a lower level leaves (predicted here from the dropped terms),
the instability of the paper's Cauchy form, the stability of ω̇ across sampling rates, flags and
refusals, and the Table 2 level comparison."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from strapdown.compensation import (
    LEVELS,
    latency_samples,
    level_table,
    paper_table2_angles,
    recover,
)
from strapdown.errors import InvalidInputError
from strapdown.flags import Flag
from strapdown.sensors import CompensationLevel, SensorBlock, deflection_angles

PAPER = SensorBlock.paper()
OUTPUT_AXIS = (2, 0, 1)


def smooth_motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An analytic motion with every component non-zero, and its exact ω̇."""
    omega = np.column_stack(
        [0.3 * np.sin(0.8 * t) + 0.1, 0.2 * np.cos(1.1 * t), -0.4 * np.sin(0.5 * t + 0.3)]
    )
    omega_dot = np.column_stack(
        [0.24 * np.cos(0.8 * t), -0.22 * np.sin(1.1 * t), -0.2 * np.cos(0.5 * t + 0.3)]
    )
    w = np.column_stack(
        [9.8 + 2.0 * np.sin(0.6 * t), 1.5 * np.cos(0.9 * t), -3.0 * np.sin(0.4 * t)]
    )
    return omega, omega_dot, w


def centred(flags: np.ndarray) -> np.ndarray:
    mask: np.ndarray = (flags & Flag.EDGE_WINDOW) == 0
    return mask


@pytest.mark.parametrize(
    ("level", "omega_tolerance", "w_tolerance"),
    [("naive", 1e-13, 1e-12), ("paper", 1e-11, 1e-9), ("full", 1e-9, 1e-7)],
)
def test_round_trip_at_each_level(
    level: CompensationLevel, omega_tolerance: float, w_tolerance: float
) -> None:
    t = np.arange(3001) / 1000.0
    omega, omega_dot, w = smooth_motion(t)
    angles = deflection_angles(t, omega, omega_dot, w, PAPER, physics=level)
    result = recover(t, angles.beta_rad, angles.phi_rad, PAPER, level)
    inside = centred(result.flags)
    edge = latency_samples(level, 1000.0)
    assert edge == {"naive": 2, "paper": 2, "full": 4}[level]
    assert not inside[:edge].any()
    assert not inside[-edge:].any()
    assert inside[edge:-edge].all()
    assert np.all(result.flags[inside] == 0)
    assert np.abs(result.omega_b_rad_s - omega)[inside].max() < omega_tolerance
    assert np.abs(result.w_b_m_s2 - w)[inside].max() < w_tolerance
    assert np.abs(result.omega_dot_b_rad_s2 - omega_dot)[inside].max() < 1e-5


@pytest.mark.parametrize(
    ("level", "rate_hz", "expected"),
    [("naive", 1e5, 20), ("paper", 1e5, 20), ("full", 1e5, 40), ("full", 2e4, 8)],
)
def test_latency_spreads_the_stencil_nodes_above_10_khz(
    level: CompensationLevel, rate_hz: float, expected: int
) -> None:
    """Nodes 1e-4 s apart: a stride of 10 samples at 100 kHz, 2 at 20 kHz."""
    assert latency_samples(level, rate_hz) == expected


@pytest.mark.parametrize("rate_hz", [0.0, -1.0, float("nan"), float("inf"), True, "1000"])
def test_latency_refuses_a_bad_rate(rate_hz: object) -> None:
    with pytest.raises(InvalidInputError, match="rate_hz must be a positive finite number"):
        latency_samples("paper", rate_hz)  # type: ignore[arg-type]


def linear_gyro_matrix(beta: np.ndarray) -> np.ndarray:
    """(N, 3, 3): row k has H cos β_k at the input axis i and H sin β_k at the third axis j."""
    matrix = np.zeros((len(beta), 3, 3))
    for n, k in enumerate(OUTPUT_AXIS):
        i, j = (k + 1) % 3, (k + 2) % 3
        h = PAPER.gyros[n].angular_momentum_kg_m2_s
        matrix[:, k, i] = h * np.cos(beta[:, k])
        matrix[:, k, j] = h * np.sin(beta[:, k])
    return matrix


def accelerometer_matrix(phi: np.ndarray) -> np.ndarray:
    """(N, 3, 3) of spec section 4: row k: cos φ_k at column i, sin φ_k at column j."""
    matrix = np.zeros((len(phi), 3, 3))
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3
        matrix[:, k, i] = np.cos(phi[:, k])
        matrix[:, k, j] = np.sin(phi[:, k])
    return matrix


def test_paper_level_on_full_physics_leaves_the_dropped_terms() -> None:
    """Angles from the full dynamics, inverted at `paper`: the error in ω is the solution of the
    linear gyro system for the dropped torques b β̇ + B β̈, and the error in W that of the
    accelerometer system for (k_D φ̇ + I φ̈ − D·centrifugal + I δω̇)/(m L). The derivatives here come
    from numpy.gradient, the systems from numpy.linalg.solve."""
    t = np.arange(4001) / 1000.0
    omega, omega_dot, w = smooth_motion(t)
    angles = deflection_angles(t, omega, omega_dot, w, PAPER)
    paper = recover(t, angles.beta_rad, angles.phi_rad, PAPER, "paper")
    beta, phi = angles.beta_rad, angles.phi_rad
    beta_dot = np.gradient(beta, t, axis=0, edge_order=2)
    beta_ddot = np.gradient(beta_dot, t, axis=0, edge_order=2)
    phi_dot = np.gradient(phi, t, axis=0, edge_order=2)
    phi_ddot = np.gradient(phi_dot, t, axis=0, edge_order=2)
    dropped_gyro = np.zeros_like(beta)
    dropped_acc = np.zeros_like(phi)
    for n, k in enumerate(OUTPUT_AXIS):
        g, a = PAPER.gyros[n], PAPER.accelerometers[n]
        i, j = (k + 1) % 3, (k + 2) % 3
        dropped_gyro[:, k] = (
            g.damping_n_m_s_rad * beta_dot[:, k] + g.inertia_kg_m2 * beta_ddot[:, k]
        )
        s, c = np.sin(phi[:, k]), np.cos(phi[:, k])
        centrifugal = (omega[:, j] ** 2 - omega[:, i] ** 2) * s * c + omega[:, i] * omega[:, j] * (
            c**2 - s**2
        )
        omega_dot_error = omega_dot[:, k] - paper.omega_dot_b_rad_s2[:, k]
        dropped_acc[:, k] = (
            a.damping_n_m_s_rad * phi_dot[:, k]
            + a.inertia_kg_m2 * (phi_ddot[:, k] + omega_dot_error)
            - a.d_kg_m2 * centrifugal
        ) / (a.mass_kg * a.arm_m)
    predicted_omega = np.linalg.solve(linear_gyro_matrix(beta), dropped_gyro[..., None])[..., 0]
    predicted_w = np.linalg.solve(accelerometer_matrix(phi), dropped_acc[..., None])[..., 0]
    inside = slice(10, -10)
    omega_error = (omega - paper.omega_b_rad_s)[inside]
    w_error = (w - paper.w_b_m_s2)[inside]
    assert np.abs(omega_error).max() > 1e-4  # the dropped terms matter
    assert np.abs(w_error).max() > 1e-3
    # Agreement to the size of the neglected Q and ω̇ cross terms (a few per cent).
    assert np.abs(omega_error - predicted_omega[inside]).max() < 0.03 * np.abs(omega_error).max()
    assert np.abs(w_error - predicted_w[inside]).max() < 0.01 * np.abs(w_error).max()


def test_naive_level_on_paper_physics_leaves_the_nonlinear_terms() -> None:
    """Naive gyro inversion drops cos β, the cross-axis ω_j sin β and B ω̇; for a pure ω_i the
    naive estimate is C β / H, whose error against ω_i cos β... is checked on its closed form."""
    t = np.arange(2001) / 1000.0
    omega, omega_dot, w = smooth_motion(t)
    angles = deflection_angles(t, omega, omega_dot, w, PAPER, physics="paper")
    naive = recover(t, angles.beta_rad, angles.phi_rad, PAPER, "naive")
    for n, k in enumerate(OUTPUT_AXIS):
        g = PAPER.gyros[n]
        i = (k + 1) % 3
        np.testing.assert_allclose(
            naive.omega_b_rad_s[:, i],
            g.spring_rate_n_m_rad * angles.beta_rad[:, k] / g.angular_momentum_kg_m2_s,
            rtol=1e-14,
        )
        a = PAPER.accelerometers[n]
        np.testing.assert_allclose(
            naive.w_b_m_s2[:, i],
            a.spring_rate_n_m_rad * angles.phi_rad[:, k] / (a.mass_kg * a.arm_m),
            rtol=1e-14,
        )
    assert np.abs(naive.omega_b_rad_s - omega).max() > 1e-3


def test_cauchy_form_diverges_while_recover_stays_bounded() -> None:
    """The paper's eq. 5 (each gyro equation solved for ω̇_k) integrated forward by RK4 from the
    exact state on Table 2's angles leaves the bounded solution within tens of milliseconds;
    `recover` on the same angles stays bounded for the whole run."""
    t = np.arange(1001) / 10000.0
    beta, phi = paper_table2_angles(t)
    reference = recover(t, beta, phi, PAPER, "paper")
    gyro = {k: PAPER.gyros[n] for n, k in enumerate(OUTPUT_AXIS)}

    def beta_at(time: float) -> np.ndarray:
        beta_now: np.ndarray = paper_table2_angles(np.array([time]))[0][0]
        return beta_now

    def omega_dot_cauchy(time: float, omega: np.ndarray) -> np.ndarray:
        b = beta_at(time)
        rate = np.zeros(3)
        for k in range(3):
            g = gyro[k]
            i, j = (k + 1) % 3, (k + 2) % 3
            sb, cb = math.sin(b[k]), math.cos(b[k])
            torque = g.angular_momentum_kg_m2_s * (omega[i] * cb + omega[j] * sb) + g.q_kg_m2 * (
                (omega[i] ** 2 - omega[j] ** 2) * sb * cb - omega[i] * omega[j] * math.cos(2 * b[k])
            )
            rate[k] = (torque - g.spring_rate_n_m_rad * b[k]) / g.inertia_kg_m2
        return rate

    state = reference.omega_b_rad_s[5].copy()
    h = t[1] - t[0]
    deviation = []
    for index in range(5, len(t) - 1):
        time = t[index]
        k1 = omega_dot_cauchy(time, state)
        k2 = omega_dot_cauchy(time + h / 2, state + h / 2 * k1)
        k3 = omega_dot_cauchy(time + h / 2, state + h / 2 * k2)
        k4 = omega_dot_cauchy(time + h, state + h * k3)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        deviation.append(float(np.abs(state - reference.omega_b_rad_s[index + 1]).max()))
        if deviation[-1] > 1.0 or not np.isfinite(deviation[-1]):
            break
    steps_to_diverge = len(deviation)
    assert deviation[-1] > 1.0
    assert steps_to_diverge * h < 0.05  # diverged within 50 ms
    assert np.isfinite(reference.omega_b_rad_s).all()
    assert np.abs(reference.omega_b_rad_s).max() < 2.0


@pytest.mark.parametrize("level", ["paper", "full"])
def test_omega_dot_is_stable_from_100_hz_to_100_khz(level: CompensationLevel) -> None:
    """Table 2 angles at four sampling rates: ω and ω̇ at common instants agree across rates (a
    fixed-point scheme would blow up above ~5 kHz), and ω̇ matches the derivative of ω."""
    probe_s = np.array([0.3, 0.5, 0.7])
    found = {}
    for rate_hz in (100.0, 1e3, 1e4, 1e5):
        t = np.arange(round(rate_hz) + 1) / rate_hz
        beta, phi = paper_table2_angles(t)
        result = recover(t, beta, phi, PAPER, level)
        index = np.rint(probe_s * rate_hz).astype(int)
        assert np.all(result.flags[index] == 0)
        found[rate_hz] = (result.omega_b_rad_s[index], result.omega_dot_b_rad_s2[index])
        if rate_hz == 1e5:
            slope = np.gradient(result.omega_b_rad_s, t, axis=0)[index]
            np.testing.assert_allclose(result.omega_dot_b_rad_s2[index], slope, atol=1e-6)
    omega_fine, omega_dot_fine = found[1e5]
    for omega, omega_dot in found.values():
        np.testing.assert_allclose(omega, omega_fine, rtol=0, atol=1e-9)
        np.testing.assert_allclose(omega_dot, omega_dot_fine, rtol=0, atol=2e-6)


def test_bad_samples_are_flagged_and_bad_time_stamps_refused() -> None:
    t = np.arange(40) / 1000.0
    beta, phi = paper_table2_angles(t + 1.0)
    beta[20, 1] = np.nan
    result = recover(t, beta, phi, PAPER, "full")
    invalid = (result.flags & Flag.INVALID_INPUT) != 0
    # The sample and every sample whose stencils (two stages of ±2) reach it, and no other.
    np.testing.assert_array_equal(np.flatnonzero(invalid), np.arange(16, 25))
    assert np.isnan(result.omega_b_rad_s[20]).all()
    assert np.isfinite(result.omega_b_rad_s[~invalid]).all()
    with pytest.raises(InvalidInputError, match="t_s must increase strictly"):
        recover(t[::-1], beta, phi, PAPER)
    uneven = t.copy()
    uneven[7] += 1e-4
    with pytest.raises(InvalidInputError, match="evenly spaced"):
        recover(uneven, beta, phi, PAPER)
    with pytest.raises(InvalidInputError, match="has 39 samples but t_s has 40"):
        recover(t, beta[:-1], phi, PAPER)
    with pytest.raises(InvalidInputError, match="level must be one of"):
        recover(t, beta, phi, PAPER, "exact")  # type: ignore[arg-type]
    bad_t = t.copy()
    bad_t[3] = np.nan
    with pytest.raises(InvalidInputError, match=r"t_s\[3\] is NaN"):
        recover(bad_t, beta, phi, PAPER)


def test_singular_accelerometer_geometry_and_stops_are_flagged() -> None:
    """Δ = cX cY cZ + sX sY sZ vanishes at φ = (π/2, 0, 0)... with stops opened to π/2."""
    import dataclasses

    a1, a2, a3 = (dataclasses.replace(a, stop_rad=math.pi / 2) for a in PAPER.accelerometers)
    wide = (a1, a2, a3)
    block = dataclasses.replace(PAPER, accelerometers=wide)
    t = np.arange(10) / 1000.0
    beta = np.zeros((10, 3))
    phi = np.zeros((10, 3))
    phi[:, 0] = math.pi / 2
    result = recover(t, beta, phi, block, "paper")
    assert np.all(result.flags & Flag.SINGULAR)
    assert np.isnan(result.w_b_m_s2).all()
    assert np.isfinite(result.omega_b_rad_s).all()
    saturated = recover(t, beta + 0.6, np.zeros((10, 3)), PAPER, "paper")
    assert np.all(saturated.flags & Flag.SATURATED)


def test_dry_friction_band_is_reported_at_full_level() -> None:
    block = SensorBlock.paper(friction_n_m=1e-4)
    t = np.arange(30) / 1000.0
    beta = np.zeros((30, 3))
    phi = np.full((30, 3), 0.01)
    result = recover(t, beta, phi, block, "full")
    assert np.all(result.flags & Flag.FRICTION_BAND)
    assert not np.any(recover(t, beta, phi, block, "paper").flags & Flag.FRICTION_BAND)


def test_stick_slip_round_trip_flags_every_sample_it_cannot_resolve() -> None:
    """Simulated dry friction at ``full`` physics: where the compensation flags a pendulum stuck
    (or one within its stencils' reach) W is off by at most the friction band Q_co/(m L), spread
    a little by the coupling of the three equations; everywhere else it is exact to the forward
    model's precision."""
    friction = 1e-5
    block = SensorBlock.paper(friction_n_m=friction)
    band = friction / (30e-3 * 12e-3)
    t = np.arange(20001) / 1000.0
    omega, omega_dot, w = smooth_motion(t)
    angles = deflection_angles(t, omega, omega_dot, w, block, physics="full")
    assert np.count_nonzero(angles.flags & Flag.FRICTION_BAND) > 1000
    result = recover(t, angles.beta_rad, angles.phi_rad, block, "full")
    inside = centred(result.flags)
    stuck = (result.flags & Flag.FRICTION_BAND) != 0
    error = np.abs(result.w_b_m_s2 - w).max(axis=1)
    assert 1000 < np.count_nonzero(stuck & inside) < np.count_nonzero(~stuck & inside)
    assert error[~stuck & inside].max() < 1e-7
    assert error[stuck & inside].max() < 1.1 * band
    # The band is real: some stuck samples are off by most of it.
    assert error[stuck & inside].max() > 0.5 * band
    assert np.abs(result.omega_b_rad_s - omega)[inside].max() < 1e-9


def test_level_table_on_table_2(capsys: pytest.CaptureFixture[str]) -> None:
    t = np.arange(60001) / 1000.0
    beta, phi = paper_table2_angles(t)
    table = level_table(t, beta, phi, PAPER)
    with capsys.disabled():
        print("\nTable 2 angle laws, 60 s at 1 kHz, SensorBlock.paper():")
        print(table.format())
    rows = {row.quantity: row for row in table.rows}
    assert list(rows) == [f"omega_b_{a}_rad_s" for a in "xyz"] + [f"w_b_{a}_m_s2" for a in "xyz"]
    # Naive W_X amplitude is k_Y · 1 rad / (m L) (φ_Z = sin 0.6t), computed here.
    assert rows["w_b_x_m_s2"].naive == pytest.approx(15.6e-3 / (30e-3 * 12e-3), rel=1e-6)
    # ω_X naive amplitude: C · 0.13 / H.
    assert rows["omega_b_x_rad_s"].naive == pytest.approx(2.8 * 0.13 / 0.237, rel=1e-6)
    for row in table.rows:
        assert row.paper_minus_naive > row.full_minus_paper > 0


@settings(max_examples=30, deadline=None)
@given(
    st.tuples(*[st.floats(-2.0, 2.0)] * 3),
    st.tuples(*[st.floats(-15.0, 15.0)] * 3),
    st.sampled_from(LEVELS),
)
def test_constant_motion_round_trips_at_every_level(
    omega_v: tuple[float, float, float], w_v: tuple[float, float, float], level: CompensationLevel
) -> None:
    t = np.arange(16) / 500.0
    omega = np.tile(omega_v, (16, 1))
    w = np.tile(w_v, (16, 1))
    angles = deflection_angles(t, omega, np.zeros_like(omega), w, PAPER, physics=level)
    result = recover(t, angles.beta_rad, angles.phi_rad, PAPER, level)
    np.testing.assert_allclose(result.omega_b_rad_s, omega, rtol=0, atol=1e-11)
    np.testing.assert_allclose(result.w_b_m_s2, w, rtol=0, atol=1e-10)
    np.testing.assert_allclose(result.omega_dot_b_rad_s2, 0.0, atol=1e-9)


def test_pickoff_zero_offsets_are_read_and_removed() -> None:
    # Truth: the analytic motion. A block whose pick-offs have zero offsets (pickoff_bias_rad)
    # reads the angles plus them (forward model) and the compensation removes them: the round
    # trip recovers the motion as closely as the offset-free one, while the same readings
    # compensated by a block that does not know the offsets are off by C b / H in ω.
    import dataclasses

    biases = (2e-3, -1e-3, 5e-4, -2e-3, 1e-3, 3e-3)
    g = [
        dataclasses.replace(x, pickoff_bias_rad=b)
        for x, b in zip(PAPER.gyros, biases[:3], strict=True)
    ]
    a = [
        dataclasses.replace(x, pickoff_bias_rad=b)
        for x, b in zip(PAPER.accelerometers, biases[3:], strict=True)
    ]
    offset = dataclasses.replace(PAPER, gyros=(g[0], g[1], g[2]), accelerometers=(a[0], a[1], a[2]))
    t = np.arange(3001) / 1000.0
    omega, omega_dot, w = smooth_motion(t)
    plain = deflection_angles(t, omega, omega_dot, w, PAPER, physics="full")
    read = deflection_angles(t, omega, omega_dot, w, offset, physics="full")
    for n, column in enumerate(OUTPUT_AXIS):
        np.testing.assert_allclose(
            read.beta_rad[:, column] - plain.beta_rad[:, column], biases[n], rtol=1e-9
        )
        np.testing.assert_allclose(
            read.phi_rad[:, column] - plain.phi_rad[:, column], biases[3 + n], rtol=1e-9
        )
    result = recover(t, read.beta_rad, read.phi_rad, offset, "full")
    inside = centred(result.flags)
    np.testing.assert_allclose(result.omega_b_rad_s[inside], omega[inside], atol=1e-9)
    np.testing.assert_allclose(result.w_b_m_s2[inside], w[inside], atol=1e-7)
    unaware = recover(t, read.beta_rad, read.phi_rad, PAPER, "full")
    g1 = PAPER.gyros[0]  # output axis Z, input X
    shift = g1.spring_rate_n_m_rad * biases[0] / g1.angular_momentum_kg_m2_s
    assert np.median(unaware.omega_b_rad_s[inside, 0] - omega[inside, 0]) == pytest.approx(
        shift, rel=0.05
    )
