"""Instrument errors with the sensor branch's real block and forward model: parameter errors on
``strapdown.sensors.SensorBlock`` and misalignment through ``strapdown.sensors.deflection_angles``,
checked at the naive level, whose model β = H ω_i / C, φ = m L W_i / k_Y makes the effect of each
error a closed form."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from strapdown import compensation, instruments, sensors, truth
from strapdown.errors import InvalidInputError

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


def test_one_forward_run_turns_each_misaligned_instrument() -> None:
    """``deflection_angles(misalignment_rad=...)`` turns every misaligned instrument's inputs in
    the one run: at ``naive`` each reads its own turned input (the closed form with
    exp(−[δ×]) from the matrix exponential); at ``full`` it equals the separate runs of
    :func:`strapdown.instruments.misaligned_angles` on turned samples within the forward
    model's accuracy target, 1e-12 rad (the same equations, the turn applied after the
    interpolation instead of before: 6e-14 rad apart seen)."""
    omega, omega_dot, w = coning_inputs()
    deltas = {
        "G1": np.array([0.01, -0.02, 0.03]),
        "G3": np.array([-0.02, 0.01, 0.0]),
        "A1": np.array([0.0, 0.03, -0.01]),
        "A2": np.array([0.02, 0.0, 0.01]),
    }
    naive = sensors.deflection_angles(
        T_S, omega, omega_dot, w, BLOCK, physics="naive", misalignment_rad=deltas
    )
    recovered = compensation.recover(T_S, naive.beta_rad, naive.phi_rad, BLOCK, level="naive")
    for name, delta in deltas.items():
        skew = np.array(
            [[0.0, -delta[2], delta[1]], [delta[2], 0.0, -delta[0]], [-delta[1], delta[0], 0.0]]
        )
        vectors, got = (
            (omega, recovered.omega_b_rad_s) if name[0] == "G" else (w, recovered.w_b_m_s2)
        )
        axis = {"G1": 0, "G3": 2, "A1": 0, "A2": 1}[name]  # the input axis
        sensed = vectors @ expm(-skew).T
        np.testing.assert_allclose(got[:, axis], sensed[:, axis], rtol=1e-12, atol=1e-15)
    # G2 (input Y) and A3 (input Z) are aligned.
    np.testing.assert_allclose(recovered.omega_b_rad_s[:, 1], omega[:, 1], rtol=1e-12)
    np.testing.assert_allclose(recovered.w_b_m_s2[:, 2], w[:, 2], rtol=1e-12)

    def full_forward(
        omega: np.ndarray, omega_dot: np.ndarray, w: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        angles = sensors.deflection_angles(T_S, omega, omega_dot, w, BLOCK)
        return angles.beta_rad, angles.phi_rad

    separate = instruments.misaligned_angles(full_forward, omega, omega_dot, w, deltas)
    one = sensors.deflection_angles(T_S, omega, omega_dot, w, BLOCK, misalignment_rad=deltas)
    np.testing.assert_allclose(one.beta_rad, separate[0], rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(one.phi_rad, separate[1], rtol=0.0, atol=1e-12)
    assert np.abs(one.beta_rad - full_forward(omega, omega_dot, w)[0]).max() > 1e-6


def test_a_bad_misalignment_is_refused_by_name() -> None:
    omega, omega_dot, w = coning_inputs()
    with pytest.raises(InvalidInputError, match="misalignment_rad has unknown instrument 'G4'"):
        sensors.deflection_angles(
            T_S, omega, omega_dot, w, BLOCK, misalignment_rad={"G4": [0, 0, 0]}
        )
    with pytest.raises(InvalidInputError, match=r"misalignment_rad\['A1'\]"):
        sensors.deflection_angles(
            T_S, omega, omega_dot, w, BLOCK, misalignment_rad={"A1": [0.0, float("nan"), 0.0]}
        )
