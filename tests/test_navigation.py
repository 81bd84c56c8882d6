"""strapdown.navigate / process_angles / Navigator / navigate_batch against closed forms and
physics (spec section 11), the Dataset layout of docs/architecture.md, bad input, divergence and
chunked feeding."""

from __future__ import annotations

import itertools
import math
import tracemalloc
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import strapdown as sd
from strapdown import earth
from strapdown.errors import InvalidInputError, PaperMisprintWarning, RunStoppedError
from strapdown.navigation import AttitudeMethod
from strapdown.sensors import CompensationLevel

SITE = earth.LaunchSite.from_degrees(50.0, 36.25)


def rest_inputs() -> tuple[np.ndarray, np.ndarray]:
    """Exact ω_B and W_B of a body at rest on the rotating Earth, aligned with L, from the Earth
    model alone: ω_B = M_LPᵀ ω_e, W_B = M_LPᵀ (ω_e × (ω_e × r_O) − g_P(r_O))."""
    frame = earth.launch_frame(SITE)
    omega_p = np.array([0.0, 0.0, earth.EARTH_RATE_RAD_S])
    a_p = np.cross(omega_p, np.cross(omega_p, frame.r_o_p_m))
    g_p = earth.gravity(frame.r_o_p_m)
    return frame.m_lp.T @ omega_p, frame.m_lp.T @ (a_p - g_p)


def test_vehicle_at_rest_on_the_rotating_earth_drifts_under_1_mm_in_1_h_at_1_khz() -> None:
    omega_b, w_b = rest_inputs()
    navigator = sd.Navigator(sd.NavigationConfig(earth_rotation=True, decimation=600_000))
    chunk = 100_000
    for start in range(0, 3_600_001, chunk):
        t = np.arange(start, min(start + chunk, 3_600_001)) * 1e-3
        navigator.feed(t, np.tile(omega_b, (t.size, 1)), np.tile(w_b, (t.size, 1)))
    ds = navigator.result()
    assert ds.t_s.values[-1] == pytest.approx(3600.0)
    r_p = earth.inertial_to_planetocentric(ds.r_i_m.values, ds.t_s.values, SITE)
    frame = earth.launch_frame(SITE)
    drift_m = np.linalg.norm(r_p - frame.r_o_p_m, axis=1)
    print(f"rest on the rotating Earth, 1 h at 1 kHz: drift {drift_m[-1]:.3e} m")
    assert drift_m[-1] < 1e-3
    assert np.abs(ds.v_rel_p_m_s.values).max() < 1e-6
    assert np.abs(ds.height_m.values).max() < 1e-3
    # The initial inertial velocity is that of the ground: M_LPᵀ (ω_e × r_O).
    ground = earth.ground_velocity([0.0, 0.0, 0.0], SITE)
    np.testing.assert_allclose(ds.v_i_m_s.values[0], ground, rtol=0, atol=1e-12)


def circle(
    height_m: float, rate_rad_s: float, duration_s: float, rate_hz: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
    """A circular path about the Earth's centre in the up–north plane of the launch point, the
    body turning with it: constant ω_B and W_B = (K_g/R² − n²R) up, central gravity (f M of
    the paper). Returns (t, ω, W, exact position in I)."""
    frame = earth.launch_frame(SITE)
    centre_i = -frame.m_lp.T @ frame.r_o_p_m
    start = np.array([0.0, height_m, 0.0])
    radius = np.linalg.norm(start - centre_i)
    e_up = (start - centre_i) / radius
    e_north = np.array([1.0, 0.0, 0.0])
    k_g = 6.6742e-11 * 5.9742e24
    n = round(duration_s * rate_hz) + 1
    t = np.arange(n) / rate_hz
    omega = np.tile(np.cross(e_up, e_north) * rate_rad_s, (n, 1))
    w = np.tile(e_up * (k_g / radius**2 - rate_rad_s**2 * radius), (n, 1))
    angle = rate_rad_s * t[:, None]
    exact = centre_i + radius * (np.cos(angle) * e_up + np.sin(angle) * e_north)
    config = {
        "gravity_model": "central",
        "initial_r_l_m": tuple(start),
        "initial_velocity_i_m_s": tuple(e_north * rate_rad_s * radius),
    }
    return t, omega, w, exact, config


@pytest.mark.parametrize("method", ["rotation-vector", "poisson"])
def test_constant_specific_force_in_a_central_field_follows_the_circle(
    method: AttitudeMethod,
) -> None:
    t, omega, w, exact, config = circle(300e3, 2e-3, 600.0, 100.0)
    ds = sd.navigate(t, omega, w, sd.NavigationConfig(attitude_method=method, **config))
    error_m = np.linalg.norm(ds.r_i_m.values - exact, axis=1).max()
    assert error_m < 1e-3, error_m


def test_position_error_converges_at_second_order() -> None:
    errors = []
    for rate_hz in (5.0, 10.0, 20.0):
        t, omega, w, exact, config = circle(300e3, 2e-2, 200.0, rate_hz)
        ds = sd.navigate(t, omega, w, sd.NavigationConfig(**config))
        errors.append(np.linalg.norm(ds.r_i_m.values[-1] - exact[-1]))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 2.0, atol=0.1)


def test_dataset_layout_follows_the_architecture() -> None:
    t = np.arange(11) * 0.1
    ds = sd.navigate(
        t,
        np.zeros((11, 3)),
        np.tile([0.0, 9.8, 0.0], (11, 1)),
        sd.NavigationConfig(ellipsoid="wgs84", decimation=5),
    )
    assert ds.sizes == {"time": 3, "axis": 3, "quaternion": 4}
    np.testing.assert_array_equal(ds.t_s.values, [0.0, 0.5, 1.0])
    assert list(ds.axis.values) == ["x", "y", "z"]
    assert list(ds.quaternion.values) == ["w", "x", "y", "z"]
    for name in ("a_i_m_s2", "v_i_m_s", "r_i_m", "omega_b_rad_s", "w_b_m_s2"):
        assert ds[name].dims == ("time", "axis")
    assert ds.q_ib.dims == ("time", "quaternion")
    for variable in ds.data_vars:
        assert "units" in ds[variable].attrs, variable
        assert "frame" in ds[variable].attrs, variable
    assert ds.r_i_m.attrs["frame"] == "I"
    assert ds.w_b_m_s2.attrs["frame"] == "B"
    assert ds.flags.dtype == np.uint32
    assert "geodetic_height_m" in ds
    triaxial = sd.navigate(t, np.zeros((11, 3)), np.tile([0.0, 9.8, 0.0], (11, 1)))
    assert "geodetic_height_m" not in triaxial
    assert "height_m" in triaxial


def test_initial_euler_angles_come_back_out() -> None:
    t = np.arange(3) * 0.01
    ds = sd.navigate(
        t,
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        sd.NavigationConfig(initial_euler_rad=(0.4, -0.3, 1.2)),
    )
    assert ds.yaw_rad.values[0] == pytest.approx(0.4, abs=1e-14)
    assert ds.pitch_rad.values[0] == pytest.approx(-0.3, abs=1e-14)
    assert ds.roll_rad.values[0] == pytest.approx(1.2, abs=1e-14)


def test_gimbal_lock_is_flagged() -> None:
    t = np.arange(3) * 0.01
    ds = sd.navigate(
        t,
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        sd.NavigationConfig(initial_euler_rad=(0.0, math.pi / 2, 0.0)),
    )
    assert np.all(ds.flags.values & (1 << 8))


def test_free_fall_into_the_earth_stops_and_keeps_the_samples() -> None:
    n = 200_000
    t = np.arange(n) * 1e-3
    with pytest.raises(RunStoppedError, match="diverged") as caught:
        sd.navigate(t, np.zeros((n, 3)), np.zeros((n, 3)), sd.NavigationConfig(decimation=100))
    partial = caught.value.partial
    # Falling with W = 0 from the surface to 100 km below the polar semi-axis: ~143 s.
    assert 130.0 < partial.t_s.values[-1] < 160.0
    assert partial.height_m.values[-1] < -20e3
    assert isinstance(caught.value, sd.NumericalError)
    # The structured reason: the sample that went below the limit, after the last row kept.
    assert caught.value.kind == "diverged"
    assert caught.value.time_s == t[caught.value.sample]
    assert partial.t_s.values[-1] < caught.value.time_s < partial.t_s.values[-1] + 0.1


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"omega": "nan"}, r"omega_b_rad_s\[4, 1\] is nan"),
        ({"omega": "shape"}, r"omega_b_rad_s must have shape \(N, 3\)"),
        ({"t": "repeat"}, r"t_s must increase strictly: t_s\[3\]"),
        ({"t": "short"}, r"omega_b_rad_s has 9 samples but t_s has 10"),
        ({"raw_config": {"launch_lat": 1.0}}, "config must be a strapdown.navigation.Navigation"),
        ({"config": {"decimation": 0}}, "decimation must be an integer from 1 to"),
        ({"config": {"gravity_model": "flat"}}, "gravity_model must be one of"),
        ({"config": {"attitude_method": "euler"}}, "attitude_method must be one of"),
        ({"config": {"initial_euler_rad": (0.0, math.nan, 0.0)}}, r"initial_euler_rad\[1\]"),
        ({"config": {"initial_r_l_m": (0.0, -2e6, 0.0)}}, "initial_r_l_m"),
        ({"config": {"launch_site": (2.0, 0.0)}}, "launch_site must be a strapdown.earth.Launch"),
        ({"site": (2.0, 0.0)}, r"launch_site.latitude_rad must be within \[-pi/2, pi/2\]"),
    ],
)
def test_bad_input_names_the_argument(change: dict[str, object], match: str) -> None:
    n = 10
    t = np.arange(n) * 0.1
    omega = np.zeros((n, 3))
    w = np.zeros((n, 3))
    config: dict[str, object] = {}
    if change.get("omega") == "nan":
        omega[4, 1] = math.nan
    if change.get("omega") == "shape":
        omega = np.zeros((n, 2))
    if change.get("t") == "repeat":
        t[3] = t[2]
    if change.get("t") == "short":
        omega = omega[:9]
    if isinstance(change.get("config"), dict):
        config = change["config"]  # type: ignore[assignment]

    def run() -> None:
        if "raw_config" in change:
            sd.navigate(t, omega, w, change["raw_config"])  # type: ignore[arg-type]
        elif "site" in change:
            sd.navigate(t, omega, w, sd.NavigationConfig(earth.LaunchSite(2.0, 0.0)))
        else:
            sd.navigate(t, omega, w, sd.NavigationConfig(**config))  # type: ignore[arg-type]

    with pytest.raises(InvalidInputError, match=match):
        run()


def test_paper_printed_gravity_warns() -> None:
    with pytest.warns(PaperMisprintWarning):
        sd.navigate(
            [0.0, 0.1],
            np.zeros((2, 3)),
            np.zeros((2, 3)),
            sd.NavigationConfig(gravity_model="paper-printed"),
        )


def test_time_must_continue_across_chunks() -> None:
    navigator = sd.Navigator()
    navigator.feed([0.0, 0.1], np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match="t_s must increase"):
        navigator.feed([0.1, 0.2], np.zeros((2, 3)), np.zeros((2, 3)))


def smooth_inputs(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(n) * 1e-2
    omega = np.stack([0.1 * np.sin(t), 0.05 + 0 * t, -0.02 * t], axis=1)
    w = np.stack([1.0 + 0 * t, 9.9 + np.cos(t), 0.3 + 0 * t], axis=1)
    return t, omega, w


@settings(max_examples=25, deadline=None)
@given(
    cuts=st.lists(st.integers(min_value=1, max_value=499), max_size=6, unique=True),
    decimation=st.integers(min_value=1, max_value=40),
)
def test_chunked_feeding_gives_the_same_result(cuts: list[int], decimation: int) -> None:
    t, omega, w = smooth_inputs(500)
    whole = sd.navigate(t, omega, w, sd.NavigationConfig(decimation=decimation))
    navigator = sd.Navigator(sd.NavigationConfig(decimation=decimation))
    bounds = [0, *sorted(cuts), 500]
    for a, b in itertools.pairwise(bounds):
        navigator.feed(t[a:b], omega[a:b], w[a:b])
    chunked = navigator.result()
    # Every decimation-th sample from the first, and the last one (issue 12, defect 8).
    assert chunked.sizes["time"] == -(-500 // decimation) + (499 % decimation > 0)
    for name in whole.data_vars:
        np.testing.assert_array_equal(chunked[name].values, whole[name].values)


def _as_columns(
    t: np.ndarray, omega: np.ndarray, w: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray], list[tuple[float, float]], np.ndarray, np.ndarray]:
    """ω and W as a log might hold them: ω in deg/s, the y axes flipped, a scale on W's z; with
    the (scale, factor) pairs that undo it and the products NumPy gives for them."""
    factors = [
        (1.0, math.pi / 180.0),
        (1.0, -math.pi / 180.0),
        (1.0, math.pi / 180.0),
        (1.0, 1.0),
        (1.0, -1.0),
        (0.5, 1.0),
    ]
    first = [np.degrees(omega[:, 0]), -np.degrees(omega[:, 1]), np.degrees(omega[:, 2])]
    second = [w[:, 0].copy(), -w[:, 1], 2.0 * w[:, 2]]
    products = [(c * s) * f for c, (s, f) in zip(first + second, factors, strict=True)]
    return first, second, factors, np.stack(products[:3], 1), np.stack(products[3:], 1)


@pytest.mark.parametrize("cuts", [[], [255, 256, 513], [1, 300, 557]])
def test_columns_with_factors_are_feed_of_the_products_bit_for_bit(cuts: list[int]) -> None:
    """feed_columns gathers blocks of 256 samples in Rust: chunks that end inside and on the
    blocks' edges give the run of feed on the (N, 3) products that NumPy computes."""
    t, omega, w = smooth_inputs(700)
    first, second, factors, omega_in, w_in = _as_columns(t, omega, w)
    config = sd.NavigationConfig(decimation=7)
    expected = sd.navigate(t, omega_in, w_in, config)
    navigator = sd.Navigator(config)
    for a, b in itertools.pairwise([0, *cuts, 700]):
        added = navigator.feed_columns(
            t[a:b], [c[a:b] for c in first], [c[a:b] for c in second], factors
        )
        assert added == len(range(-a % 7, b - a, 7))
    got = navigator.result()
    for name in expected.data_vars:
        np.testing.assert_array_equal(got[name].values, expected[name].values, err_msg=name)


def test_columns_that_stop_the_run_stop_it_where_feed_does() -> None:
    """A specific force of 10^12 m/s² from sample 600 (in the chunk's third gather block) sends
    the vehicle out of the valid range: the same sample, message and rows kept as feed's."""
    t, omega, w = smooth_inputs(700)
    w[600:] = 1e12
    first, second, factors, omega_in, w_in = _as_columns(t, omega, w)
    config = sd.NavigationConfig(decimation=50)
    by_columns, by_rows = sd.Navigator(config), sd.Navigator(config)
    for navigator in (by_columns, by_rows):
        navigator.feed(t[:10], omega_in[:10], w_in[:10])
    parts = [c[10:] for c in first], [c[10:] for c in second]
    with pytest.raises(RunStoppedError) as stopped_columns:
        by_columns.feed_columns(t[10:], *parts, factors)
    with pytest.raises(RunStoppedError) as stopped_rows:
        by_rows.feed(t[10:], omega_in[10:], w_in[10:])
    got, expected = stopped_columns.value, stopped_rows.value
    assert str(got) == str(expected)
    assert "sample 6" in str(got)
    assert got.partial is not None
    assert expected.partial is not None
    np.testing.assert_array_equal(got.partial["r_i_m"].values, expected.partial["r_i_m"].values)


def test_columns_are_refused_with_the_argument_named() -> None:
    t, omega, w = smooth_inputs(10)
    first, second, factors, _, _ = _as_columns(t, omega, w)
    navigator = sd.Navigator()
    with pytest.raises(InvalidInputError, match="first_columns must be a sequence of three"):
        navigator.feed_columns(t, first[:2], second, factors)
    with pytest.raises(InvalidInputError, match="factors must be six"):
        navigator.feed_columns(t, first, second, factors[:5])
    with pytest.raises(InvalidInputError, match="factor must be finite"):
        navigator.feed_columns(t, first, second, [*factors[:5], (1.0, math.inf)])
    bad = second[2].copy()
    bad[4] = math.nan
    with pytest.raises(InvalidInputError, match=r"w_b_m_s2 column 2\[4\] is NaN"):
        navigator.feed_columns(t, first, [second[0], second[1], bad], factors)
    with pytest.raises(InvalidInputError, match="has 9 samples but t_s has 10"):
        navigator.feed_columns(t, first, [second[0], second[1], second[2][:9]], factors)
    with pytest.raises(InvalidInputError, match="t_s must increase"):
        navigator.feed_columns(t[::-1], first, second, factors)
    frd = sd.Navigator(sd.NavigationConfig(body_axes="frd"))
    with pytest.raises(InvalidInputError, match="paper's body axes; this run has body_axes"):
        frd.feed_columns(t, first, second, factors)


def test_memory_follows_the_decimated_output_not_the_input() -> None:
    # 2e6 samples (96 MB of ω and W) fed in chunks of 2e4: the memory held at the peak is the
    # chunk's input and its output, far below the input total; what is kept is the output.
    # At 1 kHz the run lasts 2000 s: the unaided vertical channel is unstable with a time
    # constant of about √(R/2g) ≈ 570 s, and over 100 Hz's 20000 s the round-off of W + g
    # grew by e^35 into a divergence that depended on the last bit of gravity.
    chunk = 20_000
    frame = earth.launch_frame(SITE)
    t0 = np.arange(chunk) * 1e-3
    omega0 = np.zeros((chunk, 3))
    # At rest on the non-rotating Earth: W = −g in L axes.
    w0 = np.tile(-frame.m_lp.T @ earth.gravity(frame.r_o_p_m), (chunk, 1))
    navigator = sd.Navigator(sd.NavigationConfig(decimation=1000))
    tracemalloc.start()
    try:
        for k in range(100):
            navigator.feed(t0 + k * chunk * 1e-3, omega0.copy(), w0.copy())
        _, peak = tracemalloc.get_traced_memory()
        ds = navigator.result()
    finally:
        tracemalloc.stop()
    assert ds.sizes["time"] == 2001  # every 1000th sample and the last one
    output_bytes = 2000 * (31 * 8 + 4)
    input_total_bytes = 100 * chunk * 6 * 8
    print(f"peak traced {peak / 1e6:.2f} MB for {input_total_bytes / 1e6:.0f} MB of input")
    assert peak < 2 * chunk * 6 * 8 + 4 * output_bytes
    assert peak < input_total_bytes / 20


def test_batch_equals_one_run_at_a_time() -> None:
    runs = []
    for k in range(6):
        t, omega, w = smooth_inputs(300 + 50 * k)
        runs.append((t, omega * (1 + 0.1 * k), w))
    batch = sd.navigate_batch(runs, sd.NavigationConfig(decimation=7, earth_rotation=True))
    for (t, omega, w), ds in zip(runs, batch, strict=True):
        single = sd.navigate(t, omega, w, sd.NavigationConfig(decimation=7, earth_rotation=True))
        for name in single.data_vars:
            np.testing.assert_array_equal(ds[name].values, single[name].values)


def test_batch_reports_the_run_that_diverged() -> None:
    n = 200_000
    t = np.arange(n) * 1e-3
    rest = np.tile([0.0, 9.8, 0.0], (n, 1))
    runs = [(t, np.zeros((n, 3)), rest), (t, np.zeros((n, 3)), np.zeros((n, 3)))]
    with pytest.raises(RunStoppedError, match=r"runs\[1\]") as caught:
        sd.navigate_batch(runs, sd.NavigationConfig(decimation=1000))
    first, second = caught.value.partial
    assert first.sizes["time"] == 201  # every 1000th sample and the last one
    assert second.sizes["time"] < 200
    assert caught.value.kind == "diverged"
    assert caught.value.time_s == t[caught.value.sample]


# The paper's block (spec section 9): H = 0.237 kg·m²/s, C = 2.8 N·m/rad for every gyro;
# m = 30 g, L = 12 mm, k_Y = 15.6e-3 N·m/rad for every accelerometer.
H, C, M, L, KY = 0.237, 2.8, 30e-3, 12e-3, 15.6e-3


def naive_angles(omega: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The `naive` model's angles (β_k = H ω_i / C, φ_k = m L W_i / k_Y), by output axis k with
    input axis i: X→Y, Y→Z, Z→X (spec section 2)."""
    input_of = [1, 2, 0]
    return H * omega[:, input_of] / C, M * L * w[:, input_of] / KY


def test_process_angles_at_naive_level_matches_navigate_on_the_same_motion() -> None:
    t, omega, w = smooth_inputs(2001)
    beta, phi = naive_angles(omega, w)
    from_angles = sd.process_angles(
        t, beta, phi, level="naive", config=sd.NavigationConfig(decimation=10)
    )
    from_rates = sd.navigate(t, omega, w, sd.NavigationConfig(decimation=10))
    assert from_angles.sizes["time"] == from_rates.sizes["time"]
    np.testing.assert_allclose(from_angles.omega_b_rad_s, from_rates.omega_b_rad_s, atol=1e-12)
    np.testing.assert_allclose(from_angles.w_b_m_s2, from_rates.w_b_m_s2, atol=1e-12)
    np.testing.assert_allclose(from_angles.r_i_m, from_rates.r_i_m, atol=1e-6)
    assert from_angles.attrs["level"] == "naive"


def test_process_angles_needs_even_sampling() -> None:
    t = np.array([0.0, 0.01, 0.02, 0.035])
    with pytest.raises(InvalidInputError, match="evenly spaced"):
        sd.process_angles(t, np.zeros((4, 3)), np.zeros((4, 3)))


def test_process_angles_refuses_an_unknown_block() -> None:
    with pytest.raises(InvalidInputError, match="block must be"):
        sd.process_angles(np.arange(3) * 0.01, np.zeros((3, 3)), np.zeros((3, 3)), block=42)  # type: ignore[arg-type]


def test_process_angles_at_paper_level_keeps_a_vehicle_at_rest() -> None:
    # At rest on the non-rotating Earth: ω = 0, so β = 0, and each pendulum obeys the `paper`
    # steady state m L (W_i cos φ_k + W_j sin φ_k) = k_Y φ_k with W = −g (spec section 4),
    # solved here by bisection; its nonlinear geometry matters at φ ≈ 0.2 rad.
    from scipy.optimize import brentq

    frame = earth.launch_frame(SITE)
    w_b = -frame.m_lp.T @ earth.gravity(frame.r_o_p_m)
    phi_k = []
    for i, j in ((1, 2), (2, 0), (0, 1)):  # output axis X, Y, Z
        phi_k.append(
            brentq(
                lambda phi, i=i, j=j: (
                    M * L * (w_b[i] * np.cos(phi) + w_b[j] * np.sin(phi)) - KY * phi
                ),
                -1.0,
                1.0,
                xtol=1e-15,
            )
        )
    n = 60_001
    t = np.arange(n) * 1e-3
    ds = sd.process_angles(
        t, np.zeros((n, 3)), np.tile(phi_k, (n, 1)), config=sd.NavigationConfig(decimation=1000)
    )
    np.testing.assert_allclose(ds.w_b_m_s2.values, np.tile(w_b, (61, 1)), rtol=0, atol=1e-12)
    assert np.abs(ds.r_i_m.values).max() < 1e-6
    assert ds.t_s.values[-1] == pytest.approx(60.0)


@pytest.mark.parametrize("level", ["paper", "full"])
def test_full_chain_follows_the_circle_from_simulated_angles(level: CompensationLevel) -> None:
    # The circle's exact ω and W through the sensor simulator (strapdown.sensors) with the
    # physics of `level`, then process_angles at the same level: the closed-form path again.
    from strapdown.sensors import SensorBlock, deflection_angles

    t, omega, w, exact, config = circle(300e3, 2e-3, 200.0, 100.0)
    block = SensorBlock.paper()
    angles = deflection_angles(t, omega, np.zeros_like(omega), w, block, physics=level)
    ds = sd.process_angles(
        t, angles.beta_rad, angles.phi_rad, block, level=level, config=sd.NavigationConfig(**config)
    )
    assert ds.sizes["time"] == t.size
    error_m = np.linalg.norm(ds.r_i_m.values - exact, axis=1).max()
    assert error_m < 1e-3, error_m
    assert ds.attrs["level"] == level


@pytest.mark.parametrize("method", ["rotation-vector", "poisson"])
def test_euler_angles_move_at_the_rates_of_spec_section_1(method: AttitudeMethod) -> None:
    # ψ̇ = (ω_Y cos γ − ω_Z sin γ)/cos ϑ, ϑ̇ = ω_Y sin γ + ω_Z cos γ,
    # γ̇ = ω_X − tan ϑ (ω_Y cos γ − ω_Z sin γ), against central differences of the output angles.
    n = 4001
    t = np.arange(n) * 1e-3
    omega = np.stack([0.3 * np.sin(2 * t), 0.2 + 0.1 * np.cos(3 * t), -0.25 * np.cos(t)], axis=1)
    ds = sd.navigate(
        t,
        omega,
        np.zeros((n, 3)),
        sd.NavigationConfig(initial_euler_rad=(0.2, 0.3, -0.4), attitude_method=method),
    )
    yaw, pitch, roll = (ds[k].values for k in ("yaw_rad", "pitch_rad", "roll_rad"))
    wx, wy, wz = omega.T
    across = wy * np.cos(roll) - wz * np.sin(roll)
    expected = {
        "yaw": across / np.cos(pitch),
        "pitch": wy * np.sin(roll) + wz * np.cos(roll),
        "roll": wx - np.tan(pitch) * across,
    }
    for name, angle in (("yaw", yaw), ("pitch", pitch), ("roll", roll)):
        rate = (angle[2:] - angle[:-2]) / 2e-3
        np.testing.assert_allclose(rate, expected[name][1:-1], rtol=0, atol=1e-5, err_msg=name)


@pytest.mark.parametrize("level", ["naive", "paper", "full"])
def test_angles_fed_in_chunks_give_the_whole_run(level: CompensationLevel) -> None:
    t, omega, w = smooth_inputs(1000)
    beta, phi = naive_angles(omega, w)
    whole = sd.process_angles(t, beta, phi, level=level, config=sd.NavigationConfig(decimation=3))
    navigator = sd.AngleNavigator(1e-2, level=level, config=sd.NavigationConfig(decimation=3))
    for a, b in ((0, 1), (1, 5), (5, 377), (377, 1000)):
        navigator.feed(t[a:b], beta[a:b], phi[a:b])
    chunked = navigator.result()
    assert chunked.sizes["time"] == 334
    for name in whole.data_vars:
        np.testing.assert_array_equal(chunked[name].values, whole[name].values)


def test_a_sample_that_cannot_be_compensated_stops_the_run_and_keeps_the_samples() -> None:
    # φ = (π/2, 0, 0) makes the accelerometers' Δ = cX cY cZ + sX sY sZ vanish (spec section 4).
    n = 200
    t = np.arange(n) * 1e-2
    phi = np.tile([0.2, 0.0, 0.0], (n, 1))
    phi[50] = [math.pi / 2, 0.0, 0.0]
    with pytest.raises(RunStoppedError, match=r"sample 50: .* could not be compensated") as caught:
        sd.process_angles(t, np.zeros((n, 3)), phi)
    partial = caught.value.partial
    np.testing.assert_array_equal(partial.t_s.values, t[:50])
    assert (caught.value.kind, caught.value.sample, caught.value.time_s) == (
        "unrecoverable",
        50,
        t[50],
    )
