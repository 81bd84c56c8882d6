"""Instrument errors with the sensor branch's real block and forward model: parameter errors on
``strapdown.sensors.SensorBlock`` and misalignment through ``strapdown.sensors.deflection_angles``,
checked at the naive level, whose model β = H ω_i / C, φ = m L W_i / k_Y makes the effect of each
error a closed form."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from strapdown import compensation, instruments, sensors, truth

T_S = np.linspace(0.0, 2.0, 201)
BLOCK = sensors.SensorBlock.paper()


def coning_inputs() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ds = truth.sample("coning", T_S, half_angle_rad=0.2, frequency_hz=0.7)
    return (
        ds["omega_b_rad_s"].to_numpy(),
        ds["omega_dot_b_rad_s2"].to_numpy(),
        ds["w_b_m_s2"].to_numpy(),
    )


def naive_forward(
    omega: np.ndarray, omega_dot: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    angles = sensors.deflection_angles(T_S, omega, omega_dot, w, BLOCK, physics="naive")
    return angles.beta_rad, angles.phi_rad


def test_a_navigation_computer_with_wrong_parameters_scales_what_it_recovers() -> None:
    omega, omega_dot, w = coning_inputs()
    beta, phi = naive_forward(omega, omega_dot, w)
    believed = instruments.with_parameter_errors(
        BLOCK,
        {
            "gyros.angular_momentum_kg_m2_s": [0.01, 0.0, 0.0],  # G1: output Z, input X
            "accelerometers.1.spring_rate_n_m_rad": -0.02,  # A2: output X, input Y
        },
    )
    assert isinstance(believed, sensors.SensorBlock)
    assert sensors.SensorBlock.paper() == BLOCK
    recovered = compensation.recover(T_S, beta, phi, believed, level="naive")
    # ω_X = C β_Z / H' = ω_X / 1.01; W_Y = k_Y' φ_X / (m L) = 0.98 W_Y; the rest exact.
    np.testing.assert_allclose(recovered.omega_b_rad_s[:, 0], omega[:, 0] / 1.01, rtol=1e-12)
    np.testing.assert_allclose(recovered.omega_b_rad_s[:, 1:], omega[:, 1:], rtol=1e-12)
    np.testing.assert_allclose(recovered.w_b_m_s2[:, 1], 0.98 * w[:, 1], rtol=1e-12)
    np.testing.assert_allclose(recovered.w_b_m_s2[:, [0, 2]], w[:, [0, 2]], rtol=1e-12)


@pytest.mark.parametrize(
    ("instrument", "axis", "kind"),
    [("G2", 1, "gyro"), ("A3", 2, "accelerometer")],  # G2 senses ω_Y, A3 senses W_Z
)
def test_a_misaligned_instrument_senses_its_rotated_input(
    instrument: str, axis: int, kind: str
) -> None:
    omega, omega_dot, w = coning_inputs()
    delta = np.array([0.01, -0.02, 0.03])
    beta, phi = instruments.misaligned_angles(
        naive_forward, omega, omega_dot, w, {instrument: delta}
    )
    recovered = compensation.recover(T_S, beta, phi, BLOCK, level="naive")
    # exp(−[δ×]) from the matrix exponential, independently of SciPy's Rotation.
    skew = np.array(
        [[0.0, -delta[2], delta[1]], [delta[2], 0.0, -delta[0]], [-delta[1], delta[0], 0.0]]
    )
    to_instrument = expm(-skew)
    truth_vectors, got = (
        (omega, recovered.omega_b_rad_s) if kind == "gyro" else (w, recovered.w_b_m_s2)
    )
    sensed = truth_vectors @ to_instrument.T
    np.testing.assert_allclose(got[:, axis], sensed[:, axis], rtol=1e-12, atol=1e-15)
    others = [i for i in range(3) if i != axis]
    np.testing.assert_allclose(got[:, others], truth_vectors[:, others], rtol=1e-12, atol=1e-15)
    assert np.abs(sensed[:, axis] - truth_vectors[:, axis]).max() > 1e-3
