"""Sites, frames and conventions of the field (issue 13, items 1 and 6; docs/conventions.md).

Independent truth: pymap3d for geodetic ↔ ECEF ↔ ENU/NED and the azimuth of a launch direction
(``aer2ecef``), scipy's ``Rotation`` for the aerospace z-y-x angles, and the closed form of a
vehicle at rest on the rotating Earth (ω_ib = ω_e, specific force = −(gravitation − centripetal)).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pymap3d
import pytest
from scipy.spatial.transform import Rotation

from strapdown import earth, frames, outputs
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.navigation import NavigationConfig, navigate
from strapdown.scenario import GeodeticInitial, builtin_text, parse_scenario
from strapdown.simulation import simulate

WGS84 = pymap3d.Ellipsoid.from_name("wgs84")
SITES = [(52.5, 13.4, 35.0, 0.0), (-33.9, 18.4, 1200.0, 37.0), (0.0, -170.0, -20.0, 250.0)]


@pytest.mark.parametrize(("lat_deg", "lon_deg", "h_m", "az_deg"), SITES)
def test_a_geodetic_launch_frame_is_north_up_east_turned_by_the_azimuth(
    lat_deg: float, lon_deg: float, h_m: float, az_deg: float
) -> None:
    site = earth.GeodeticSite.from_degrees(lat_deg, lon_deg, h_m, azimuth_deg=az_deg)
    # O is the geodetic point.
    origin = earth.launch_to_planetocentric([0.0, 0.0, 0.0], site)
    expected = pymap3d.geodetic2ecef(lat_deg, lon_deg, h_m, ell=WGS84)
    np.testing.assert_allclose(origin, expected, rtol=0, atol=1e-8)
    # x_L is horizontal at the azimuth (pymap3d's azimuth is clockwise from north), y_L is up
    # along the normal (elevation 90°), z_L is x_L turned 90° clockwise.
    for point_l, (az, el) in [
        ([100.0, 0.0, 0.0], (az_deg, 0.0)),
        ([0.0, 100.0, 0.0], (0.0, 90.0)),
        ([0.0, 0.0, 100.0], (az_deg + 90.0, 0.0)),
    ]:
        ours = earth.launch_to_planetocentric(point_l, site)
        theirs = pymap3d.aer2ecef(az, el, 100.0, lat_deg, lon_deg, h_m, ell=WGS84)
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8)


def test_the_paper_site_keeps_its_geocentric_up() -> None:
    frame = earth.launch_frame(earth.KHARKIV)
    up = frame.m_lp[:, 1]
    np.testing.assert_allclose(up, frame.r_o_p_m / np.linalg.norm(frame.r_o_p_m), atol=1e-15)


def test_body_axes_matrices_take_frd_and_flu_to_the_papers_axes() -> None:
    assert frames.BODY_AXES == ("paper", "frd", "flu")
    for name in frames.BODY_AXES:
        m = frames.body_axes_matrix(name)
        np.testing.assert_array_equal(m @ m.T, np.eye(3))
        assert np.linalg.det(m) == 1.0
    # Paper axes: forward, up, right. FRD down is paper −y; FLU left is paper −z.
    np.testing.assert_array_equal(frames.body_axes_matrix("frd") @ [0, 0, 1], [0, -1, 0])
    np.testing.assert_array_equal(frames.body_axes_matrix("frd") @ [0, 1, 0], [0, 0, 1])
    np.testing.assert_array_equal(frames.body_axes_matrix("flu") @ [0, 1, 0], [0, 0, -1])
    np.testing.assert_array_equal(frames.body_axes_matrix("flu") @ [0, 0, 1], [0, 1, 0])
    with pytest.raises(InvalidInputError, match="body_axes must be one of"):
        frames.body_axes_matrix("ned")  # type: ignore[arg-type]


def test_heading_pitch_roll_are_scipys_aerospace_zyx_angles() -> None:
    angles = (math.radians(123.0), math.radians(10.0), math.radians(-20.0))
    # scipy's intrinsic "ZYX" is body-to-NED (active); C_FRD,NED is its transpose.
    c_ned_frd = Rotation.from_euler("ZYX", angles).as_matrix()
    np.testing.assert_allclose(frames.c_frd_ned(*angles), c_ned_frd.T, atol=1e-15)
    assert frames.heading_pitch_roll(c_ned_frd.T) == pytest.approx(angles, abs=1e-14)
    west = frames.heading_pitch_roll(Rotation.from_euler("ZYX", [-math.pi / 2, 0, 0]).as_matrix().T)
    assert west[0] == pytest.approx(1.5 * math.pi)  # heading in [0, 2π)
    np.testing.assert_allclose(
        frames.c_ecef_ned(0.3, 1.1) @ [0.0, 0.0, 1.0],
        -np.array(pymap3d.enu2uvw(0.0, 0.0, 1.0, 0.3, 1.1, deg=False)),
        atol=1e-15,
    )


def _at_rest_imu(
    lat_deg: float, lon_deg: float, h_m: float, hpr_rad: tuple[float, float, float], samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """FRD rates and specific forces of a vehicle at rest on the rotating Earth in the J2 field,
    the local-level axes from pymap3d and the attitude from scipy."""
    r = np.array(pymap3d.geodetic2ecef(lat_deg, lon_deg, h_m, ell=WGS84))
    omega = np.array([0.0, 0.0, earth.EARTH_RATE_RAD_S])
    f_ecef = np.cross(omega, np.cross(omega, r)) - earth.gravity(r, "j2", "wgs84")

    def ned(v: np.ndarray) -> np.ndarray:
        e, n, u = pymap3d.uvw2enu(*v, lat_deg, lon_deg)
        return np.array([n, e, -u])

    c_frd_ned = Rotation.from_euler("ZYX", hpr_rad).as_matrix().T
    t_s = np.arange(samples) * 0.01
    gyro = np.tile(c_frd_ned @ ned(omega), (samples, 1))
    accel = np.tile(c_frd_ned @ ned(f_ecef), (samples, 1))
    return t_s, gyro, accel


def _rest_config(lat_deg: float, lon_deg: float, h_m: float, **fields: object) -> NavigationConfig:
    return NavigationConfig(
        launch_site=earth.GeodeticSite.from_degrees(lat_deg, lon_deg, h_m, azimuth_deg=20.0),
        gravity_model="j2",
        earth_rotation=True,
        **fields,  # type: ignore[arg-type]
    )


def test_a_static_attitude_given_in_ned_is_reproduced_to_1e_9_rad() -> None:
    hpr = (math.radians(123.0), math.radians(10.0), math.radians(-20.0))
    t_s, gyro, accel = _at_rest_imu(47.0, 8.5, 400.0, hpr, 3000)
    config = _rest_config(47.0, 8.5, 400.0, initial_attitude_local_rad=hpr, body_axes="frd")
    result = navigate(t_s, gyro, accel, config)
    for name, truth in zip(
        ("local_heading_rad", "local_pitch_rad", "local_roll_rad"), hpr, strict=True
    ):
        error = np.max(np.abs(result[name].values - truth))
        assert error < 1e-9, (name, error)
    # The same data in FLU axes gives the same run.
    flu = frames.body_axes_matrix("flu").T @ frames.body_axes_matrix("frd")
    other = navigate(
        t_s,
        gyro @ flu.T,
        accel @ flu.T,
        _rest_config(47.0, 8.5, 400.0, initial_attitude_local_rad=hpr, body_axes="flu"),
    )
    np.testing.assert_array_equal(other["r_p_m"].values, result["r_p_m"].values)


# WGS-84 normal gravity on the ellipsoid, Somigliana's closed form (NIMA TR8350.2, eq. 4-1).
_GAMMA_E_M_S2 = 9.7803253359
_SOMIGLIANA_K = 0.00193185265241
_E2 = 6.69437999013e-3


def test_at_rest_for_an_hour_on_the_rotating_wgs84_earth_with_normal_gravity() -> None:
    """The issue's closed form: 1 h at 100 Hz at rest on the ellipsoid, the specific force the
    Somigliana normal gravity along the ellipsoid normal (on the ellipsoid, normal gravity is
    normal to it by construction) and the Earth rate, navigated with ``wgs84-normal``: the
    geodetic position drifts less than 1 cm and the NED velocity stays under 1e-5 m/s."""
    lat_deg, lon_deg = 58.0, 56.0
    hpr = (math.radians(300.0), math.radians(3.0), math.radians(-2.0))
    sin2 = math.sin(math.radians(lat_deg)) ** 2
    gamma = _GAMMA_E_M_S2 * (1 + _SOMIGLIANA_K * sin2) / math.sqrt(1 - _E2 * sin2)
    lat = math.radians(lat_deg)
    omega_ned = earth.EARTH_RATE_RAD_S * np.array([math.cos(lat), 0.0, -math.sin(lat)])
    c_frd_ned = Rotation.from_euler("ZYX", hpr).as_matrix().T
    samples = 360_001
    t_s = np.arange(samples) * 0.01
    gyro = np.tile(c_frd_ned @ omega_ned, (samples, 1))
    accel = np.tile(c_frd_ned @ np.array([0.0, 0.0, -gamma]), (samples, 1))
    config = NavigationConfig(
        launch_site=earth.GeodeticSite.from_degrees(lat_deg, lon_deg, 0.0, azimuth_deg=20.0),
        gravity_model="wgs84-normal",
        earth_rotation=True,
        initial_attitude_local_rad=hpr,
        body_axes="frd",
        decimation=6000,
    )
    result = navigate(t_s, gyro, accel, config)
    assert result["t_s"].values[-1] == pytest.approx(3600.0)
    v_ned = np.stack([result[k].values for k in ("v_north_m_s", "v_east_m_s", "v_down_m_s")])
    assert np.max(np.abs(v_ned)) < 1e-5
    x, y, z = pymap3d.geodetic2ecef(lat_deg, lon_deg, 0.0, ell=WGS84)
    drift_m = np.linalg.norm(result["r_p_m"].values - [x, y, z], axis=1)
    assert np.max(drift_m) < 0.01
    lat_rad, lon_rad, h = pymap3d.ecef2geodetic(*result["r_p_m"].values[-1], ell=WGS84, deg=False)
    assert float(result["geodetic_latitude_rad"][-1]) == pytest.approx(lat_rad, abs=1e-12)
    assert float(result["geodetic_longitude_rad"][-1]) == pytest.approx(lon_rad, abs=1e-12)
    assert float(result["geodetic_height_m"][-1]) == pytest.approx(h, abs=1e-6)


@pytest.mark.parametrize("form", ["ned", "enu", "ecef"])
def test_an_earth_relative_initial_velocity_comes_back_in_ned_and_ecef(form: str) -> None:
    lat_deg, lon_deg, h_m = -33.9, 18.4, 1200.0
    v_ned = np.array([120.0, -35.0, 4.0])
    v_ecef = np.array(pymap3d.enu2uvw(v_ned[1], v_ned[0], -v_ned[2], lat_deg, lon_deg))
    given = {"ned": v_ned, "enu": v_ned[[1, 0, 2]] * [1, 1, -1], "ecef": v_ecef}[form]
    config = NavigationConfig(
        launch_site=earth.GeodeticSite.from_degrees(lat_deg, lon_deg, h_m, azimuth_deg=-45.0),
        earth_rotation=True,
        gravity_model="j2",
        **{f"initial_velocity_{form}_m_s": tuple(given)},  # type: ignore[arg-type]
    )
    first = navigate([0.0, 0.01], np.zeros((2, 3)), np.zeros((2, 3)), config).isel(time=0)
    np.testing.assert_allclose(first["v_rel_p_m_s"].values, v_ecef, rtol=0, atol=1e-9)
    ours = [float(first[k]) for k in ("v_north_m_s", "v_east_m_s", "v_down_m_s")]
    np.testing.assert_allclose(ours, v_ned, rtol=0, atol=1e-9)


def test_local_level_needs_a_biaxial_ellipsoid_and_each_group_takes_one_form() -> None:
    with pytest.raises(InvalidInputError, match="initial_attitude_local_rad is relative to local"):
        navigate(
            [0.0, 0.01],
            np.zeros((2, 3)),
            np.zeros((2, 3)),
            NavigationConfig(initial_attitude_local_rad=(0.0, 0.0, 0.0)),
        )
    with pytest.raises(InvalidInputError, match=r"initial_velocity_i_m_s and initial_velocity_ned"):
        NavigationConfig(initial_velocity_i_m_s=(0, 0, 0), initial_velocity_ned_m_s=(0, 0, 0))
    with pytest.raises(InvalidInputError, match=r"initial_euler_rad .* initial_attitude_local_rad"):
        NavigationConfig(initial_euler_rad=(0.1, 0, 0), initial_attitude_local_rad=(0, 0, 0))
    with pytest.raises(InvalidInputError, match=r"launch_site\.ellipsoid must be biaxial"):
        earth.GeodeticSite.from_degrees(50.0, 36.25, ellipsoid="krasovsky_triaxial")
    with pytest.raises(InvalidInputError, match="differs from the geodetic launch site"):
        NavigationConfig(launch_site=earth.GeodeticSite(0.5, 0.5), ellipsoid="krasovsky_1940")
    with pytest.raises(InvalidInputError, match="body_axes must be one of"):
        NavigationConfig(body_axes="nwu")  # type: ignore[arg-type]
    site = earth.GeodeticSite(0.5, 0.5)
    assert NavigationConfig(launch_site=site).shape is earth.WGS84
    assert earth.site_from_attributes(site.attributes()) == site


def test_triaxial_results_leave_the_local_level_columns_out_and_csv_writes_the_rest(
    tmp_path: Path,
) -> None:
    paper = navigate([0.0, 0.01], np.zeros((2, 3)), np.zeros((2, 3)))
    assert "local_heading_rad" not in paper
    assert "r_p_m" in paper
    geodetic = navigate(
        [0.0, 0.01],
        np.zeros((2, 3)),
        np.zeros((2, 3)),
        NavigationConfig(launch_site=earth.GeodeticSite(0.5, 0.5)),
    )
    outputs.write_csv(geodetic, tmp_path / "trajectory.csv")
    header = (tmp_path / "trajectory.csv").read_text(encoding="ascii").splitlines()[0].split(",")
    for column in (
        "geodetic_latitude_rad",
        "geodetic_longitude_rad",
        "geodetic_height_m",
        "v_north_m_s",
        "v_east_m_s",
        "v_down_m_s",
        "local_heading_rad",
        "local_pitch_rad",
        "local_roll_rad",
        "r_p_x_m",
        "v_rel_p_z_m_s",
    ):
        assert column in header
    assert header[-2:] == ["flags", "instrument_flags"]


GEODETIC_INITIAL = """
[initial]
latitude_deg = 58.0
longitude_deg = 56.0
height_m = 150.0
ellipsoid = "wgs84"
velocity_ned_m_s = [10.0, 0.0, 0.0]
heading_deg = 30.0
pitch_deg = 2.0
roll_deg = -1.0
"""


def _paper_with(initial: str, launch: bool = False) -> str:
    text = builtin_text("paper").replace('ellipsoid = "krasovsky_triaxial"', "")
    start, end = text.index("[launch]"), text.index("[earth]")
    text = text[:start] + text[end:]
    start, end = text.index("[initial]"), text.index("# The instruments")
    text = text[:start] + initial + "\n" + text[end:]
    if launch:
        text += "\n[launch]\nlatitude_deg = 50.0\nlongitude_deg = 36.25\n"
    return text


def test_a_scenario_takes_the_geodetic_initial_keys() -> None:
    scenario = parse_scenario(_paper_with(GEODETIC_INITIAL))
    assert isinstance(scenario.initial, GeodeticInitial)
    assert scenario.ellipsoid == "wgs84"
    site = scenario.launch_site()
    assert isinstance(site, earth.GeodeticSite)
    assert site.latitude_deg == pytest.approx(58.0)
    fields = scenario.initial.navigation_fields()
    assert fields["initial_velocity_ned_m_s"] == (10.0, 0.0, 0.0)
    assert fields["initial_attitude_local_rad"] == pytest.approx(
        tuple(map(math.radians, (30.0, 2.0, -1.0)))
    )
    NavigationConfig(**fields)


@pytest.mark.parametrize(
    ("initial", "launch", "message"),
    [
        (GEODETIC_INITIAL, True, r"\[launch\] and \[initial\] latitude_deg"),
        ("[initial]\nheading_deg = 10.0\n", False, "initial.latitude_deg: required key is missing"),
        (
            GEODETIC_INITIAL.replace('"wgs84"', '"krasovsky_triaxial"'),
            False,
            "initial.ellipsoid = 'krasovsky_triaxial': must be one of",
        ),
        (
            GEODETIC_INITIAL.replace("heading_deg", "headnig_deg"),
            False,
            "initial.headnig_deg: unknown key .*allowed keys here: .*heading_deg",
        ),
        (GEODETIC_INITIAL.replace("150.0", "-2e5"), False, "initial.height_m = -200000.0"),
        ("[initial]\nyaw_deg = 0.0\n", False, "launch: required table is missing"),
    ],
)
def test_bad_initial_tables_name_the_key(initial: str, launch: bool, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(_paper_with(initial, launch))


def test_a_geodetic_scenario_runs_from_its_local_start() -> None:
    text = _paper_with(GEODETIC_INITIAL).replace("duration_s = 60.0", "duration_s = 0.05")
    result = simulate(parse_scenario(text))
    first = result.isel(time=0)
    assert float(first["geodetic_latitude_rad"]) == pytest.approx(math.radians(58.0), abs=1e-12)
    assert float(first["geodetic_height_m"]) == pytest.approx(150.0, abs=1e-6)
    assert float(first["local_heading_rad"]) == pytest.approx(math.radians(30.0), abs=1e-12)
    assert float(first["v_north_m_s"]) == pytest.approx(10.0, abs=1e-9)
    assert result.attrs["launch_latitude_kind"] == "geodetic"
