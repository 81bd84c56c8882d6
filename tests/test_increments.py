"""Increment input (strapdown.navigate_increments, IncrementNavigator) and vertical channel aiding
(VerticalAiding) through the public API: the tagging rule of docs/model.md ("Increment input")
against closed forms of piecewise-constant rotation, chunked feeding, bad input, and the aiding's
height sources. The algorithms' own closed forms (two-sample coning residue, second order against
the rate path, the loop's transfer function, the √(R/2g) divergence) are Rust tests beside the
code (crates/strapdown-core/src/attitude.rs, computer.rs)."""

from __future__ import annotations

import numpy as np
import pytest

import strapdown as sd
from strapdown.errors import InvalidInputError
from strapdown.navigation import VerticalAiding

H_S = 0.01
"""Interval of the rows (s)."""
SWITCH_S = 2.0
"""Time at which the rate about y steps from 0.1 to 0.3 rad/s."""


def stepped_rate_log(rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows at t_k = k H_S of a rotation about y_B at 0.1 rad/s until SWITCH_S and 0.3 rad/s
    after: each row holds ∫ω over (t_k − H_S, t_k], the interval ending at its stamp. The
    increments are parallel, so coning terms vanish and the attitude is exactly the rotation by
    ∫ω from the first stamp."""
    t = np.arange(rows) * H_S
    rate = np.where(t <= SWITCH_S + 1e-9, 0.1, 0.3)
    dtheta = np.zeros((rows, 3))
    dtheta[:, 1] = rate * H_S
    return t, dtheta, np.zeros((rows, 3))


def rotation_angle_rad(q_ib: np.ndarray) -> np.ndarray:
    """Rotation angle of each quaternion (scalar first, w ≥ 0)."""
    angle: np.ndarray = 2.0 * np.arctan2(np.linalg.norm(q_ib[:, 1:], axis=1), q_ib[:, 0])
    return angle


def closed_form_angle_rad(t: np.ndarray, start_s: float) -> np.ndarray:
    """∫ω from start_s to t of the stepped rate."""
    before = np.clip(t, None, SWITCH_S) - start_s
    after = np.clip(t - SWITCH_S, 0.0, None)
    angle: np.ndarray = 0.1 * before + 0.3 * after
    return angle


def test_each_row_is_tagged_at_the_end_of_its_interval() -> None:
    t, dtheta, dv = stepped_rate_log(501)
    ds = sd.navigate_increments(t, dtheta, dv)
    np.testing.assert_array_equal(ds.t_s.values, t)
    angle = rotation_angle_rad(ds.q_ib.values)
    # The first row is the initial state; row k has turned by ∫ω over (t_0, t_k].
    assert angle[0] == 0.0
    np.testing.assert_allclose(angle, closed_form_angle_rad(t, 0.0), rtol=0, atol=1e-13)
    # Read as tagged at the start of its interval, the log would be one row late after the
    # rate step: by (0.3 − 0.1) H_S = 2 mrad at the end.
    misread = closed_form_angle_rad(t, 0.0) - (0.3 - 0.1) * H_S * (t > SWITCH_S)
    assert abs(angle[-1] - misread[-1]) == pytest.approx(0.2 * H_S, rel=1e-9)
    # The interval means are the columns omega_b_rad_s; the first row's interval is taken as
    # long as the first one.
    np.testing.assert_allclose(ds.omega_b_rad_s.values[:, 1], dtheta[:, 1] / H_S, rtol=1e-12)


def test_shifting_the_first_row_starts_the_run_one_row_later() -> None:
    # Drop the first row: the second becomes the "previous" sample only, the initial state is
    # at t_1, and every later row has turned by ∫ω over (t_1, t_k] — not over (t_0, t_k].
    t, dtheta, dv = stepped_rate_log(501)
    ds = sd.navigate_increments(t[1:], dtheta[1:], dv[1:])
    assert ds.t_s.values[0] == t[1]
    angle = rotation_angle_rad(ds.q_ib.values)
    np.testing.assert_allclose(angle, closed_form_angle_rad(t[1:], t[1]), rtol=0, atol=1e-13)
    # And the first row's own increment is not integrated: scaling it changes nothing (its
    # coning and sculling products with the parallel second row vanish).
    scaled = dtheta.copy()
    scaled[0] *= 7.0
    ds_scaled = sd.navigate_increments(t, scaled, dv)
    full = sd.navigate_increments(t, dtheta, dv)
    np.testing.assert_array_equal(ds_scaled.q_ib.values[1:], full.q_ib.values[1:])
    np.testing.assert_array_equal(ds_scaled.r_i_m.values, full.r_i_m.values)


def test_the_first_row_enters_only_through_the_first_steps_coning_term() -> None:
    # A first row not parallel to the second changes the first rotation vector by
    # (1/12) Δθ_0 × Δθ_1 (equal intervals), nothing else.
    t = np.array([0.0, H_S])
    dtheta = np.array([[0.0, 0.0, 0.0], [0.0, 1e-3, 0.0]])
    base = sd.navigate_increments(t, dtheta, np.zeros((2, 3)))
    tilted = dtheta.copy()
    tilted[0] = [2e-3, 0.0, 0.0]
    ds = sd.navigate_increments(t, tilted, np.zeros((2, 3)))
    extra = np.cross(tilted[0], tilted[1]) / 12.0
    # q_ib is the inverse of the body-to-inertial rotation: its vector part is −sin(φ/2) φ̂.
    phi = dtheta[1] + extra
    expected = -np.sin(np.linalg.norm(phi) / 2) * phi / np.linalg.norm(phi)
    np.testing.assert_allclose(ds.q_ib.values[1, 1:], expected, rtol=0, atol=1e-17)
    assert not np.array_equal(ds.q_ib.values[1], base.q_ib.values[1])


def test_chunked_feeding_is_bit_identical_even_with_a_first_chunk_of_one_row() -> None:
    t, dtheta, _ = stepped_rate_log(301)
    dv = np.tile([0.1, 9.8, -0.2], (t.size, 1)) * H_S
    config = sd.NavigationConfig(decimation=7)
    whole = sd.navigate_increments(t, dtheta, dv, config)
    navigator = sd.IncrementNavigator(config)
    assert navigator.feed(t[:1], dtheta[:1], dv[:1]) == 0
    for start, stop in [(1, 2), (2, 50), (50, 301)]:
        navigator.feed(t[start:stop], dtheta[start:stop], dv[start:stop])
    chunked = navigator.result()
    assert whole.attrs["input"] == "increments"
    assert whole.t_s.values[-1] == t[-1]
    for name in ("r_i_m", "v_i_m_s", "q_ib", "flags", "a_i_m_s2"):
        np.testing.assert_array_equal(chunked[name].values, whole[name].values, err_msg=name)


def test_bad_increment_input_names_the_argument_and_the_row() -> None:
    t, dtheta, dv = stepped_rate_log(5)
    with pytest.raises(InvalidInputError, match="at least two rows"):
        sd.navigate_increments(t[:1], dtheta[:1], dv[:1])
    bad = dv.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InvalidInputError, match=r"dv_b_m_s\[3, 2\] is nan"):
        sd.navigate_increments(t, dtheta, bad)
    with pytest.raises(InvalidInputError, match=r"dtheta_b_rad must have shape \(N, 3\)"):
        sd.navigate_increments(t, dtheta[:, :2], dv)
    with pytest.raises(InvalidInputError, match="t_s must increase strictly"):
        sd.navigate_increments(t[::-1], dtheta, dv)
    navigator = sd.IncrementNavigator()
    navigator.feed(t[:2], dtheta[:2], dv[:2])
    with pytest.raises(InvalidInputError, match="t_s must increase strictly"):
        navigator.feed(t[1:3], dtheta[1:3], dv[1:3])


def rest_in_increments(rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows at 10 Hz of a body at rest at the launch point (paper's Earth: no rotation), 2 m
    above the truth at the start: Δθ = 0, Δv = W h with W = −g_I the specific force at rest."""
    t = np.arange(rows) * 0.1
    # With W = 0 the total acceleration is the gravitation g_I at the launch point.
    g_i = sd.navigate([0.0, 0.1], np.zeros((2, 3)), np.zeros((2, 3))).a_i_m_s2.values[0]
    return t, np.zeros((rows, 3)), np.tile(-g_i * 0.1, (rows, 1))


def test_known_height_aiding_bounds_the_vertical_channel() -> None:
    t, dtheta, dv = rest_in_increments(6001)
    start = (0.0, 2.0, 0.0)
    unaided = sd.navigate_increments(t, dtheta, dv, sd.NavigationConfig(initial_r_l_m=start))
    aiding = VerticalAiding(time_constant_s=30.0, height_m=0.0)
    aided = sd.navigate_increments(
        t, dtheta, dv, sd.NavigationConfig(initial_r_l_m=start, vertical_aiding=aiding)
    )
    # Unaided, 2 m grow as cosh(t/570 s): 2 cosh(600/570) ≈ 3.2 m after 600 s (the paper's
    # MacCullagh field shifts the gradient from 2g/r by parts in a thousand).
    assert unaided.height_m.values[-1] == pytest.approx(2.0 * np.cosh(600.0 / 570.0), rel=5e-3)
    # Aided, the error is pulled in: below 1 mm after 20 time constants.
    assert abs(aided.height_m.values[-1]) < 1e-3
    assert np.abs(aided.height_m.values).max() <= 2.0 + 1e-9
    assert aided.attrs["vertical_aiding"] == "known-height"
    assert aided.attrs["vertical_aiding_time_constant_s"] == 30.0


def test_barometric_heights_per_sample_match_the_known_height_they_repeat() -> None:
    t, dtheta, dv = rest_in_increments(201)
    omega = np.zeros((t.size, 3))
    w = dv / 0.1
    start = (0.0, 2.0, 0.0)
    known = sd.NavigationConfig(initial_r_l_m=start, vertical_aiding=VerticalAiding(height_m=0.5))
    baro = sd.NavigationConfig(
        initial_r_l_m=start, vertical_aiding=VerticalAiding(source="barometric")
    )
    heights = np.full(t.size, 0.5)
    inputs = {sd.navigate: (omega, w), sd.navigate_increments: (dtheta, dv)}
    for run, (first, second) in inputs.items():
        by_known = run(t, first, second, known)
        by_baro = run(t, first, second, baro, height_m=heights)
        np.testing.assert_array_equal(by_baro.r_i_m.values, by_known.r_i_m.values)
        # Pulled from 2 m towards 0.5 m within 20 s (0.2 time constants of 100 s).
        assert 0.5 < by_known.height_m.values[-1] < 1.99


def test_bad_aiding_input_is_refused_by_name() -> None:
    t, dtheta, dv = rest_in_increments(3)
    with pytest.raises(InvalidInputError, match="time_constant_s must be positive"):
        VerticalAiding(time_constant_s=0.0)
    with pytest.raises(InvalidInputError, match="source must be one of"):
        VerticalAiding(source="gps")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="height_m is the known height"):
        VerticalAiding(source="barometric", height_m=3.0)
    baro = sd.NavigationConfig(vertical_aiding=VerticalAiding(source="barometric"))
    with pytest.raises(InvalidInputError, match="height_m is required"):
        sd.navigate_increments(t, dtheta, dv, baro)
    with pytest.raises(InvalidInputError, match="takes no per-sample heights"):
        sd.navigate_increments(t, dtheta, dv, height_m=np.zeros(3))
    with pytest.raises(InvalidInputError, match=r"height_m\[1\] is nan"):
        sd.navigate_increments(t, dtheta, dv, baro, height_m=[0.0, np.nan, 0.0])
    with pytest.raises(InvalidInputError, match="height_m has 2 samples"):
        sd.navigate_increments(t, dtheta, dv, baro, height_m=[0.0, 0.0])


def test_the_aiding_section_of_a_config_maps_to_vertical_aiding() -> None:
    from pydantic import ValidationError

    from strapdown.scenario import AidingSection

    assert AidingSection().vertical_aiding() is None
    baro = AidingSection(vertical="barometric", height_column="baro_m", time_constant_s=60)
    assert baro.vertical_aiding() == VerticalAiding(source="barometric", time_constant_s=60.0)
    known = AidingSection(vertical="known-height", height_m=12.5)
    assert known.vertical_aiding() == VerticalAiding(height_m=12.5)
    for bad, message in [
        ({"vertical": "barometric"}, "needs height_column"),
        ({"vertical": "known-height", "height_column": "h"}, "only with vertical = 'barometric'"),
        ({"vertical": "sonar"}, "vertical"),
        ({"time_constant_s": 0.0}, "greater than 0"),
    ]:
        with pytest.raises(ValidationError, match=message):
            AidingSection.model_validate(bad)
