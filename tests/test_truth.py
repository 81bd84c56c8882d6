"""strapdown.truth against independent references: finite differences of the sampled position
and attitude, SciPy's rotation algebra, the Earth model's gravity evaluated separately, the rest
state in P, the spline's knots, and a round trip through the trajectory.csv format."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from strapdown import earth, truth
from strapdown.errors import InvalidInputError

G0_M_S2 = 9.80665
SITE = earth.LaunchSite.from_degrees(50.0, 36.25)


def c_ib_of(dataset: xr.Dataset) -> np.ndarray:
    q = dataset["q_ib"].to_numpy()
    # SciPy takes scalar-last quaternions; its matrix is the active rotation, i.e. C_IB here.
    matrix: np.ndarray = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    return matrix


@pytest.mark.parametrize("kind", ["static", "coning", "launch", "manoeuvre"])
def test_layout_has_every_variable_with_units_and_frames(kind: truth.TrajectoryKind) -> None:
    ds = truth.sample(kind, np.linspace(0.0, 10.0, 11))
    for name in ("a_i_m_s2", "v_i_m_s", "r_i_m", "omega_b_rad_s", "omega_dot_b_rad_s2", "w_b_m_s2"):
        assert ds[name].dims == ("time", "axis")
        assert ds[name].shape == (11, 3)
        assert ds[name].attrs["units"]
        assert ds[name].attrs["frame"]
    assert ds["q_ib"].dims == ("time", "quaternion")
    for name in ("yaw_rad", "pitch_rad", "roll_rad", "latitude_rad", "longitude_rad", "height_m"):
        assert ds[name].dims == ("time",)
    assert ds["flags"].dtype == np.uint32
    assert list(ds["axis"].values) == ["x", "y", "z"]
    assert ds.attrs["trajectory"] == kind
    assert "geodetic_latitude_rad" not in ds  # the default ellipsoid is triaxial
    assert "geodetic_latitude_rad" in truth.sample(kind, [0.0, 1.0], ellipsoid="wgs84")


@pytest.mark.parametrize("earth_rotation", [False, True])
@pytest.mark.parametrize(
    ("kind", "times_s", "tolerance"),
    [
        ("coning", np.linspace(0.0, 2.0, 2001), 2e-5),
        ("launch", np.linspace(0.0, 120.0, 4001), 2e-5),
        ("manoeuvre", np.linspace(280.0, 340.0, 6001), 2e-5),
    ],
)
def test_derivatives_agree_with_finite_differences(
    kind: truth.TrajectoryKind, times_s: np.ndarray, tolerance: float, earth_rotation: bool
) -> None:
    ds = truth.sample(kind, times_s, earth_rotation=earth_rotation)
    inner = slice(5, -5)

    def check(derivative: np.ndarray, of: np.ndarray) -> None:
        numeric = np.gradient(of, times_s, axis=0, edge_order=2)
        scale = 1.0 + np.abs(derivative).max()
        assert np.abs(numeric - derivative)[inner].max() < tolerance * scale

    check(ds["v_i_m_s"].to_numpy(), ds["r_i_m"].to_numpy())
    check(ds["a_i_m_s2"].to_numpy(), ds["v_i_m_s"].to_numpy())
    check(ds["omega_dot_b_rad_s2"].to_numpy(), ds["omega_b_rad_s"].to_numpy())
    # ω from the attitude: Ċ_IB = −[ω×] C_IB.
    c_ib = c_ib_of(ds)
    skew = -np.einsum("nij,nkj->nik", np.gradient(c_ib, times_s, axis=0, edge_order=2), c_ib)
    omega_numeric = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)
    omega = ds["omega_b_rad_s"].to_numpy()
    assert np.abs(omega_numeric - omega)[inner].max() < tolerance * (1.0 + np.abs(omega).max())


@pytest.mark.parametrize("kind", ["static", "coning", "launch", "manoeuvre"])
def test_specific_force_is_acceleration_minus_gravity_in_body_axes(
    kind: truth.TrajectoryKind,
) -> None:
    times_s = np.linspace(0.0, 100.0, 21)
    ds = truth.sample(kind, times_s, earth_rotation=True, gravity_model="j2")
    rate = earth.EARTH_RATE_RAD_S
    r_i = ds["r_i_m"].to_numpy()
    r_p = earth.inertial_to_planetocentric(r_i, times_s, SITE, earth_rate_rad_s=rate)
    g_p = earth.gravity(r_p, "j2")
    _, m_lp = earth.launch_frame(SITE)
    g_i = np.empty_like(g_p)
    for n, t in enumerate(times_s):
        c, s = math.cos(rate * t), math.sin(rate * t)
        r3 = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        g_i[n] = (r3 @ m_lp).T @ g_p[n]
    expected = np.einsum("nij,nj->ni", c_ib_of(ds), ds["a_i_m_s2"].to_numpy() - g_i)
    np.testing.assert_allclose(ds["w_b_m_s2"].to_numpy(), expected, rtol=0, atol=1e-11)


def test_static_truth_stays_fixed_in_the_planetocentric_frame() -> None:
    sidereal_day_s = 2.0 * math.pi / earth.EARTH_RATE_RAD_S
    times_s = np.linspace(0.0, sidereal_day_s, 25)
    ds = truth.sample("static", times_s, earth_rotation=True, r_l_x_m=5.0, r_l_y_m=2.0, yaw_rad=0.3)
    for name in ("latitude_rad", "longitude_rad", "height_m"):
        values = ds[name].to_numpy()
        assert np.ptp(values) < (1e-8 if name == "height_m" else 1e-14), name
    start = earth.planetocentric(earth.launch_to_planetocentric([5.0, 2.0, 0.0], SITE))
    assert abs(ds["height_m"].to_numpy()[0] - start.height_m) < 1e-8
    # The inertial position goes round a circle of latitude in one sidereal day.
    r_i = ds["r_i_m"].to_numpy()
    assert np.linalg.norm(r_i[-1] - r_i[0]) < 1e-6
    assert np.linalg.norm(r_i[12]) > 8e6
    omega_norm = np.linalg.norm(ds["omega_b_rad_s"].to_numpy(), axis=1)
    np.testing.assert_allclose(omega_norm, earth.EARTH_RATE_RAD_S, rtol=1e-14)


def test_launch_peaks_near_five_g_and_is_flagged_vertical_at_lift_off() -> None:
    ds = truth.sample("launch", np.linspace(0.0, 120.0, 1201), azimuth_rad=0.5)
    g_number = np.linalg.norm(ds["w_b_m_s2"].to_numpy(), axis=1) / G0_M_S2
    assert 4.9 < g_number.max() < 5.1
    assert 1.3 < g_number[0] < 1.5
    assert ds["flags"].to_numpy()[0] != 0
    assert not ds["flags"].to_numpy()[1:].any()
    downrange = ds["r_i_m"].to_numpy()[-1]
    assert math.isclose(math.atan2(downrange[2], downrange[0]), 0.5, abs_tol=1e-12)
    with pytest.raises(InvalidInputError, match=r"t_s\[1\].*outside the trajectory's span"):
        truth.sample("launch", [0.0, 121.0])


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(0.05, 3.0), min_size=2, max_size=8),
    st.integers(0, 2**32 - 1),
)
def test_waypoints_pass_through_their_knots(steps: list[float], seed: int) -> None:
    rng = np.random.default_rng(seed)
    t_s = np.concatenate([[0.0], np.cumsum(steps)])
    r_i_m = rng.normal(0.0, 100.0, (t_s.size, 3))
    euler_rad = rng.uniform(-1.0, 1.0, (t_s.size, 3))
    ds = truth.sample(truth.Waypoints(t_s, r_i_m, euler_rad), t_s)
    np.testing.assert_allclose(ds["r_i_m"].to_numpy(), r_i_m, rtol=0, atol=1e-10)
    euler = np.column_stack([ds[n].to_numpy() for n in ("yaw_rad", "pitch_rad", "roll_rad")])
    np.testing.assert_allclose(euler, euler_rad, rtol=0, atol=1e-12)


def test_waypoints_reproduce_a_sampled_quadratic() -> None:
    t_s = np.array([0.0, 0.5, 1.7, 2.0, 3.5])
    r = np.column_stack([3.0 * t_s**2, 1.0 - t_s, 0.5 * t_s**2 + t_s])
    e = np.column_stack([0.1 * t_s, -0.02 * t_s**2, 0.3 + 0.0 * t_s])
    ds = truth.sample(truth.Waypoints(t_s, r, e), np.linspace(0.0, 3.5, 36))
    np.testing.assert_allclose(ds["a_i_m_s2"].to_numpy(), [[6.0, 0.0, 1.0]] * 36, atol=1e-11)


def write_csv(ds: xr.Dataset, path: Path) -> None:
    t = ds["t_s"].to_numpy()[:, None]
    parts = [t]
    for name in ("a_i_m_s2", "v_i_m_s", "r_i_m"):
        parts.append(ds[name].to_numpy())
    for name in ("yaw_rad", "pitch_rad", "roll_rad", "latitude_rad", "longitude_rad", "height_m"):
        parts.append(ds[name].to_numpy()[:, None])
    parts += [ds["omega_b_rad_s"].to_numpy(), ds["w_b_m_s2"].to_numpy()]
    parts.append(ds["flags"].to_numpy()[:, None].astype(np.float64))
    np.savetxt(
        path,
        np.hstack(parts),
        delimiter=",",
        header=",".join(truth.CSV_COLUMNS),
        comments="",
        fmt="%.17g",
    )


def test_replay_reads_back_a_trajectory_csv(tmp_path: Path) -> None:
    times_s = np.linspace(0.0, 60.0, 6001)
    original = truth.sample("coning", times_s, half_angle_rad=0.05, frequency_hz=0.5)
    path = tmp_path / "trajectory.csv"
    write_csv(original, path)
    replay = truth.Replay.from_csv(path)
    ds = truth.sample(replay)
    for name in ("r_i_m", "w_b_m_s2", "omega_b_rad_s", "yaw_rad", "height_m"):
        np.testing.assert_array_equal(ds[name].to_numpy(), original[name].to_numpy())
    np.testing.assert_allclose(ds["q_ib"].to_numpy(), original["q_ib"].to_numpy(), atol=1e-15)
    # ω̇ is differentiated numerically (central differences inside): the error is h²/6 times the
    # third derivative of ω, whose amplitude is Ω⁴ sin θ for coning.
    error = np.abs(ds["omega_dot_b_rad_s2"].to_numpy() - original["omega_dot_b_rad_s2"].to_numpy())
    h_s, rate = times_s[1] - times_s[0], 2.0 * math.pi * 0.5
    bound = h_s**2 / 6.0 * rate**4 * math.sin(0.05)
    assert 0.5 * bound < error[1:-1].max() < 1.01 * bound
    picked = truth.sample(replay, times_s[[10, 20]])
    np.testing.assert_array_equal(picked["t_s"].to_numpy(), times_s[[10, 20]])
    with pytest.raises(InvalidInputError, match="not a time of the replayed file"):
        truth.sample(replay, [0.005])
    path.write_text("t_s,r_i_x_m\n0,1\n")
    with pytest.raises(InvalidInputError, match="lacks the columns"):
        truth.Replay.from_csv(path)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: truth.sample("coning", [0.0], half_angle_deg=1.0), "half_angle_deg"),
        (lambda: truth.sample("coning", [0.0], frequency_hz=float("nan")), "frequency_hz"),
        (lambda: truth.sample("manoeuvre", [0.0], speed_m_s=-1.0), "speed_m_s"),
        (lambda: truth.sample("orbit", [0.0]), "kind_or_trajectory"),  # type: ignore[arg-type]
        (lambda: truth.sample("static"), "t_s is required"),
        (lambda: truth.sample("static", [0.0, float("inf")]), r"t_s\[1\]"),
        (lambda: truth.sample("static", [0.0], gravity_model="flat"), "gravity_model"),  # type: ignore[arg-type]
        (
            lambda: truth.sample("static", [0.0], launch_site=earth.LaunchSite(1.7, 0.0)),
            "launch_site.latitude_rad",
        ),
        (
            lambda: truth.sample(
                truth.Waypoints(np.array([0.0, 1.0]), np.zeros((2, 3)), np.zeros((2, 3))), [0.0]
            ),
            "at least 3",
        ),
        (
            lambda: truth.sample(
                truth.Waypoints(np.array([0.0, 2.0, 1.0]), np.zeros((3, 3)), np.zeros((3, 3))),
                [0.0],
            ),
            "strictly increase",
        ),
        (
            lambda: truth.sample("static", [0.0], x_l_m=1.0),
            "parameter 'x_l_m' of trajectory kind 'static' is renamed to 'r_l_x_m'",
        ),
    ],
)
def test_bad_input_is_refused_by_name(call: Callable[[], object], message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        call()
