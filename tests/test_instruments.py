"""strapdown.instruments: the errors have the statistics they are set to, seeds reproduce, the
streams are independent, misalignment rotates what an instrument senses, and parameter errors
scale exactly the named parameters."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from strapdown import instruments
from strapdown.errors import InvalidInputError
from strapdown.instruments import PickoffErrors

N = 200_000


def ramps() -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 1.0, N)
    beta = np.column_stack([0.1 * t, 0.07 * np.sin(t), -0.13 * t])
    phi = np.column_stack([0.05 * t, 0.1 * np.cos(t), 1.0 * t])
    return beta, phi


def test_no_errors_by_default_leaves_the_angles_exact() -> None:
    beta, phi = ramps()
    out_beta, out_phi = instruments.apply_pickoff_errors(beta, phi, {})
    np.testing.assert_array_equal(out_beta, beta)
    np.testing.assert_array_equal(out_phi, phi)
    out_beta, _ = instruments.apply_pickoff_errors(beta, phi, {"G1": PickoffErrors()})
    np.testing.assert_array_equal(out_beta, beta)


def test_noise_bias_and_scale_have_the_statistics_they_are_set_to() -> None:
    beta, phi = ramps()
    sigma, bias, scale = 1e-4, 3e-5, 2e-3
    errors = {
        "G2": PickoffErrors(noise_std_rad=sigma, bias_rad=bias),
        "A1": PickoffErrors(scale_factor_error=scale),
    }
    out_beta, out_phi = instruments.apply_pickoff_errors(beta, phi, errors, seed=7)
    error = out_beta[:, 0] - beta[:, 0]  # G2 reads β_X
    # Sample mean and variance of N normal draws: standard errors σ/√N and σ²·√(2/N).
    assert abs(error.mean() - bias) < 5 * sigma / math.sqrt(N)
    assert abs(error.var() - sigma**2) < 5 * sigma**2 * math.sqrt(2.0 / N)
    # White: the lag-1 autocorrelation is within 5/√N of zero.
    centred = error - error.mean()
    assert abs(np.dot(centred[1:], centred[:-1]) / np.dot(centred, centred)) < 5 / math.sqrt(N)
    np.testing.assert_allclose(out_phi[:, 2], (1.0 + scale) * phi[:, 2], rtol=1e-15)
    # The other angles are untouched.
    np.testing.assert_array_equal(out_beta[:, 1:], beta[:, 1:])
    np.testing.assert_array_equal(out_phi[:, :2], phi[:, :2])


def test_quantization_gives_multiples_of_the_step_with_uniform_error() -> None:
    beta, phi = ramps()
    step = 1e-3
    out_beta, _ = instruments.apply_pickoff_errors(
        beta, phi, {"G3": PickoffErrors(quantization_rad=step)}
    )
    reading = out_beta[:, 1]  # G3 reads β_Y
    np.testing.assert_allclose(reading / step, np.round(reading / step), atol=1e-9)
    error = reading - beta[:, 1]
    assert np.abs(error).max() <= step / 2 * (1 + 1e-12)
    # Uniform on ±q/2: variance q²/12 (the ramp spans 58 steps, so the error is well mixed).
    assert abs(error.var() / (step**2 / 12) - 1.0) < 0.02
    assert np.unique(np.round(reading / step)).size > 50


def test_same_seed_gives_identical_readings_and_different_seeds_differ() -> None:
    beta, phi = ramps()
    errors = {name: PickoffErrors(noise_std_rad=1e-5) for name in instruments.INSTRUMENTS}
    first = instruments.apply_pickoff_errors(beta, phi, errors, seed=42)
    again = instruments.apply_pickoff_errors(beta, phi, errors, seed=42)
    other = instruments.apply_pickoff_errors(beta, phi, errors, seed=43)
    for a, b, c in zip(first, again, other, strict=True):
        np.testing.assert_array_equal(a, b)
        assert np.all(a != c)


def test_adding_one_instruments_errors_does_not_change_anothers_draws() -> None:
    beta, phi = ramps()
    alone = {"G1": PickoffErrors(noise_std_rad=1e-5)}
    more = {
        "G1": PickoffErrors(noise_std_rad=1e-5),
        "A3": PickoffErrors(noise_std_rad=2e-5, quantization_rad=1e-4),
        "G2": PickoffErrors(noise_std_rad=1e-6),
    }
    beta_alone, _ = instruments.apply_pickoff_errors(beta, phi, alone, seed=3)
    beta_more, _ = instruments.apply_pickoff_errors(beta, phi, more, seed=3)
    np.testing.assert_array_equal(beta_alone[:, 2], beta_more[:, 2])
    # G1's and G2's noise are independent streams: nearly uncorrelated.
    g1 = beta_more[:, 2] - beta[:, 2]
    g2 = beta_more[:, 0] - beta[:, 0]
    assert abs(np.corrcoef(g1, g2)[0, 1]) < 5 / math.sqrt(N)


def linear_block(
    omega: np.ndarray, omega_dot: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """A toy aligned block: the instrument with output axis k reads its input axis i (spec
    section 2: (k, i) = (X, Y), (Y, Z), (Z, X)) plus 1e-3 of ω̇ along k."""
    input_of = [1, 2, 0]
    return omega[:, input_of] + 1e-3 * omega_dot, w[:, input_of]


def test_misalignment_rotates_what_one_instrument_senses() -> None:
    omega = np.array([[0.1, 0.2, 0.3], [0.0, -1.0, 0.5]])
    omega_dot = np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    w = np.array([[9.8, 0.1, -0.2], [1.0, 2.0, 3.0]])
    aligned = linear_block(omega, omega_dot, w)
    # G1 (output Z, input X) turned by 90° about Z: its x axis is body y, so it reads ω_Y.
    beta, phi = instruments.misaligned_angles(
        linear_block, omega, omega_dot, w, {"G1": [0.0, 0.0, math.pi / 2]}
    )
    np.testing.assert_allclose(beta[:, 2], omega[:, 1] + 1e-3 * omega_dot[:, 2], atol=1e-15)
    np.testing.assert_array_equal(beta[:, :2], aligned[0][:, :2])
    np.testing.assert_array_equal(phi, aligned[1])
    # A small rotation δ: to first order the instrument senses v − δ × v.
    delta = np.array([1e-6, -2e-6, 3e-6])
    _, phi = instruments.misaligned_angles(linear_block, omega, omega_dot, w, {"A2": delta})
    sensed = w - np.cross(delta, w)
    np.testing.assert_allclose(phi[:, 0], sensed[:, 1], atol=1e-11)


@dataclass(frozen=True)
class Gyro:
    angular_momentum_kg_m2_s: float = 0.237
    spring_rate_n_m_rad: float = 2.8


@dataclass(frozen=True)
class Accelerometers:
    spring_rate_n_m_rad: tuple[float, float, float] = (15.6e-3, 15.6e-3, 15.6e-3)


@dataclass(frozen=True)
class Block:
    gyros: tuple[Gyro, Gyro, Gyro] = (Gyro(), Gyro(), Gyro())
    accelerometers: Accelerometers = Accelerometers()
    m_l_kg_m: float = 30e-3 * 12e-3
    name: str = "paper"


def test_parameter_errors_scale_exactly_the_named_parameters() -> None:
    block = Block()
    changed = instruments.with_parameter_errors(
        block,
        {
            "m_l_kg_m": 0.01,
            "gyros.angular_momentum_kg_m2_s": [0.0, -0.002, 0.001],
            "gyros.2.spring_rate_n_m_rad": 0.05,
            "accelerometers.spring_rate_n_m_rad": -0.1,
        },
    )
    assert changed.m_l_kg_m == pytest.approx(3.6e-4 * 1.01, rel=1e-15)
    h = [g.angular_momentum_kg_m2_s for g in changed.gyros]
    assert h == pytest.approx([0.237, 0.237 * 0.998, 0.237 * 1.001], rel=1e-15)
    assert [g.spring_rate_n_m_rad for g in changed.gyros] == pytest.approx([2.8, 2.8, 2.94])
    assert changed.accelerometers.spring_rate_n_m_rad == pytest.approx((15.6e-3 * 0.9,) * 3)
    assert changed.name == "paper"
    assert block == Block()  # the original is untouched


@pytest.mark.parametrize(
    ("errors", "message"),
    [
        ({"k_y": 0.1}, "unknown parameter 'k_y'"),
        ({"gyros.3.spring_rate_n_m_rad": 0.1}, "index below 3"),
        ({"gyros.1.h": 0.1}, "unknown parameter 'gyros.1.h'"),
        ({"gyros.spring_rate_n_m_rad": [0.1, 0.2]}, "2 values for 3 instruments"),
        ({"accelerometers.spring_rate_n_m_rad": [0.1]}, "1 values for 3 instruments"),
        ({"name": 0.1}, "not a number"),
        ({"m_l_kg_m": -1.0}, "greater than -1"),
    ],
)
def test_bad_parameter_errors_are_refused_by_their_path(
    errors: dict[str, object], message: str
) -> None:
    with pytest.raises(InvalidInputError, match=message):
        instruments.with_parameter_errors(Block(), errors)


@settings(max_examples=30, deadline=None)
@given(st.floats(1e-6, 1e-2), st.integers(0, 2**63))
def test_quantized_readings_are_within_half_a_step(step: float, seed: int) -> None:
    rng = np.random.default_rng(seed % 2**32)
    beta = rng.uniform(-0.2, 0.2, (100, 3))
    errors = {"G1": PickoffErrors(quantization_rad=step, noise_std_rad=step)}
    out, _ = instruments.apply_pickoff_errors(beta, beta, errors, seed=seed)
    clean = instruments.apply_pickoff_errors(
        beta, beta, {"G1": PickoffErrors(noise_std_rad=step)}, seed=seed
    )[0]
    assert np.abs(out[:, 2] - clean[:, 2]).max() <= step / 2 * (1 + 1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"noise_std_rad": -1.0}, "noise_std_rad"),
        ({"quantization_rad": float("nan")}, "quantization_rad"),
        ({"scale_factor_error": -1.0}, "scale_factor_error"),
    ],
)
def test_bad_error_settings_are_refused_by_name(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        PickoffErrors(**kwargs)


def test_bad_calls_are_refused_by_name() -> None:
    beta, phi = ramps()
    with pytest.raises(InvalidInputError, match="unknown instrument 'G4'"):
        instruments.apply_pickoff_errors(beta, phi, {"G4": PickoffErrors()})
    with pytest.raises(InvalidInputError, match="seed"):
        instruments.apply_pickoff_errors(beta, phi, {}, seed=-1)
    with pytest.raises(InvalidInputError, match="same shape"):
        instruments.apply_pickoff_errors(beta, phi[:10], {})
    with pytest.raises(InvalidInputError, match="misalignment_rad"):
        instruments.misaligned_angles(linear_block, beta, beta, beta, {"A1": [0.0, 0.0]})
