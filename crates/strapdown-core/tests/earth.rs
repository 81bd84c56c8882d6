//! Checks of the Earth model against the physics of spec section 11 and closed forms
//! independent of the implementation: gravity is the gradient of its potential, degenerate
//! figures reduce to the simpler ones, frames are orthonormal and right-handed, and every
//! coordinate transform round-trips.

use core::f64::consts::{FRAC_PI_2, PI};
use proptest::prelude::*;
use std::sync::Arc;
use strapdown_core::earth::frames::{m_local_to_p, r3};
use strapdown_core::earth::gravity::{
    PAPER_EARTH_MASS_KG, PAPER_GRAVITATIONAL_CONSTANT, PAPER_MOMENTS_KG_M2, WGS84_A_M,
    WGS84_GM_M3_S2, WGS84_J2,
};
use strapdown_core::earth::{
    EarthError, EarthRotation, Ellipsoid, Geodetic, GravityField, GravityModel, LaunchSite,
    Planetocentric, SphericalHarmonics, EARTH_RATE_RAD_S,
};
use strapdown_core::{Mat3, Vec3};

const ALL_MODELS: [GravityModel; 6] = [
    GravityModel::MacCullagh,
    GravityModel::PaperPrinted,
    GravityModel::J2,
    GravityModel::Central,
    GravityModel::Wgs84Normal,
    GravityModel::ZonalJ6,
];

fn sample_points() -> Vec<Vec3> {
    let mut points = Vec::new();
    for &(lat_deg, lon_deg, radius_m) in &[
        (50.0, 36.25, 6.37e6),
        (0.0, 0.0, 6.4e6),
        (-33.0, 151.0, 6.9e6),
        (89.0, -120.0, 6.36e6),
        (12.0, 95.0, 4.2e7),
    ] {
        let (lat, lon) = (f64::to_radians(lat_deg), f64::to_radians(lon_deg));
        points.push(radius_m * Vec3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()));
    }
    points
}

fn assert_orthonormal_right_handed(m: &Mat3) {
    let defect = (m.transpose() * m - Mat3::identity()).abs().max();
    assert!(defect < 1e-15, "MᵀM − I has an entry of {defect}");
    assert!(
        (m.determinant() - 1.0).abs() < 1e-15,
        "det = {}",
        m.determinant()
    );
}

/// Asserts that `field`'s gravitation at `r` is the central difference quotient of its potential.
fn assert_gradient_of_potential(field: &GravityField, r: Vec3, label: &str) {
    let g = field.gravitation_p(&r).unwrap();
    let h = 1.0; // m; the potential's curvature makes the O(h²) error ~1e-12 m/s²
    let mut gradient = Vec3::zeros();
    for axis in 0..3 {
        let mut step = Vec3::zeros();
        step[axis] = h;
        gradient[axis] =
            (field.potential_m2_s2(&(r + step)) - field.potential_m2_s2(&(r - step))) / (2.0 * h);
    }
    // The difference quotient of U ~ 6e7 m²/s² has round-off ~1e-8 m²/s² / 2 m.
    let error = (g - gradient).norm();
    assert!(error < 2e-8, "{label}: |g − ∇U| = {error} at {r:?}");
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    for model in ALL_MODELS {
        for a_axis_deg in [0.0, -14.9, 75.0] {
            let field = GravityField::new(model, f64::to_radians(a_axis_deg)).unwrap();
            for r in sample_points() {
                assert_gradient_of_potential(&field, r, &format!("{model:?} λa={a_axis_deg}"));
            }
        }
    }
    // The spherical harmonics of EGM96 to degree 12, near and on the polar axis too (where the
    // east term's 1/cos φ is folded into the sum).
    let egm96 = SphericalHarmonics::from_gfc(
        include_str!("../../../tests/reference/egm96_to12.gfc"),
        None,
    )
    .unwrap();
    let field = GravityField::from_harmonics(Arc::new(egm96));
    let near_axis = [
        Vec3::new(3.0e3, -2.0e3, 6.357e6),
        Vec3::new(0.0, 0.0, -6.36e6),
    ];
    for r in sample_points().into_iter().chain(near_axis) {
        assert_gradient_of_potential(&field, r, "EGM96 to degree 12");
    }
}

/// The spec's spherical form of MacCullagh's field (section 7), written independently.
fn spherical_maccullagh(k_g: f64, k_1: f64, k_2: f64, a_axis_rad: f64, r_p: &Vec3) -> Vec3 {
    let r = r_p.norm();
    let lat = (r_p.z / r).asin();
    let lon = r_p.y.atan2(r_p.x);
    let lon_f = lon - a_axis_rad;
    let r4 = r.powi(4);
    let g_up = -k_g / r.powi(2) + k_1 * (3.0 * lat.sin().powi(2) - 1.0) / r4
        - 3.0 * k_2 * lat.cos().powi(2) * (2.0 * lon_f).cos() / r4;
    let g_north = -(k_1 + k_2 * (2.0 * lon_f).cos()) * (2.0 * lat).sin() / r4;
    let g_east = -2.0 * k_2 * lat.cos() * (2.0 * lon_f).sin() / r4;
    m_local_to_p(lat, lon) * Vec3::new(g_north, g_up, g_east)
}

#[test]
fn cartesian_field_equals_the_spec_spherical_formula() {
    let f = PAPER_GRAVITATIONAL_CONSTANT;
    let [a, b, c] = PAPER_MOMENTS_KG_M2;
    let k_g = f * PAPER_EARTH_MASS_KG;
    let k_1 = 3.0 * f * (2.0 * c - a - b) / 4.0;
    let k_2 = 3.0 * f * (b - a) / 4.0;
    for a_axis_deg in [0.0, 30.0, -100.0] {
        let a_axis = f64::to_radians(a_axis_deg);
        let field = GravityField::new(GravityModel::MacCullagh, a_axis).unwrap();
        for r in sample_points() {
            let expected = spherical_maccullagh(k_g, k_1, k_2, a_axis, &r);
            let error = (field.gravitation_p(&r).unwrap() - expected).norm();
            assert!(error < 1e-13, "λa={a_axis_deg}: error {error} at {r:?}");
        }
    }
}

#[test]
fn printed_coefficients_are_those_the_spec_quotes() {
    let field = GravityField::new(GravityModel::PaperPrinted, 0.0).unwrap();
    // Spec section 7: K_1 = 1.30147e25 and K_2 = 1.3215e25 as printed in the paper's eq. (19).
    assert!((field.k_1_m5_s2 / 1.30147e25 - 1.0).abs() < 1e-4);
    assert!((field.k_2_m5_s2 / 1.3215e25 - 1.0).abs() < 1e-4);
    // The printed longitude term at the surface is ±0.024 m/s² (spec), about 130× MacCullagh's.
    let correct = GravityField::new(GravityModel::MacCullagh, 0.0).unwrap();
    let ratio = field.k_2_m5_s2 / correct.k_2_m5_s2;
    assert!((125.0..135.0).contains(&ratio), "ratio {ratio}");
    let surface_term = 3.0 * field.k_2_m5_s2 / 6.378e6_f64.powi(4);
    assert!((surface_term - 0.024).abs() < 0.001, "{surface_term}");
}

#[test]
fn paper_moments_imply_the_earth_j2() {
    let [a, b, c] = PAPER_MOMENTS_KG_M2;
    let j2 = (c - (a + b) / 2.0) / (PAPER_EARTH_MASS_KG * 6_378_137.0_f64.powi(2));
    assert!((j2 - 1.082e-3).abs() < 5e-6, "J2 = {j2}");
}

#[test]
fn equal_equatorial_moments_remove_the_longitude_terms() {
    let moments = [8.0102e37, 8.0102e37, 8.0365e37];
    let field = GravityField::from_moments(6.6742e-11, 5.9742e24, moments, 0.4);
    for lon_deg in [0.0, 45.0, 90.0, 200.0] {
        let lon = f64::to_radians(lon_deg);
        let lat = f64::to_radians(35.0);
        let r = 6.4e6 * Vec3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
        let local = m_local_to_p(lat, lon).transpose() * field.gravitation_p(&r).unwrap();
        assert!(local.z.abs() < 1e-15, "east component {}", local.z);
        // Zonal field: north and up components do not depend on longitude.
        let reference = m_local_to_p(lat, 0.0).transpose()
            * field
                .gravitation_p(&(6.4e6 * Vec3::new(lat.cos(), 0.0, lat.sin())))
                .unwrap();
        assert!((local - reference).norm() < 1e-14);
    }
}

#[test]
fn equal_moments_give_the_central_field() {
    let field = GravityField::from_moments(6.6742e-11, 5.9742e24, [8e37; 3], 0.0);
    let k_g = 6.6742e-11 * 5.9742e24;
    for r in sample_points() {
        let expected = -k_g * r / r.norm().powi(3);
        let error = (field.gravitation_p(&r).unwrap() - expected).norm();
        assert!(error < 1e-15 * expected.norm(), "{error}");
    }
}

#[test]
fn j2_field_at_the_equator_and_pole_matches_the_closed_form() {
    let field = GravityField::new(GravityModel::J2, 0.0).unwrap();
    let (gm, j2, a) = (WGS84_GM_M3_S2, WGS84_J2, WGS84_A_M);
    let equator = field.gravitation_p(&Vec3::new(a, 0.0, 0.0)).unwrap();
    let expected_equator = gm / (a * a) * (1.0 + 1.5 * j2);
    assert!((equator.x + expected_equator).abs() < 1e-12);
    let c = 6_356_752.314_245;
    let pole = field.gravitation_p(&Vec3::new(0.0, 0.0, c)).unwrap();
    let expected_pole = gm / (c * c) * (1.0 - 3.0 * j2 * (a / c).powi(2));
    assert!((pole.z + expected_pole).abs() < 1e-12);
}

#[test]
fn gravity_refuses_the_centre_and_non_finite_positions() {
    let field = GravityField::new(GravityModel::MacCullagh, 0.0).unwrap();
    assert!(matches!(
        field.gravitation_p(&Vec3::zeros()),
        Err(EarthError::AtCentre {
            argument: "r_p_m",
            ..
        })
    ));
    assert!(matches!(
        field.gravitation_p(&Vec3::new(f64::NAN, 1.0, 2.0)),
        Err(EarthError::NonFinite {
            argument: "r_p_m",
            ..
        })
    ));
}

#[test]
fn biaxial_radius_is_the_ellipse_radius_and_equal_axes_give_a_sphere() {
    let (a, c) = (6_378_245.0, 6_356_863.019);
    let biaxial = Ellipsoid::triaxial(a, a, c, 0.3).unwrap();
    for lat_deg in [-90.0, -45.0, 0.0, 12.5, 50.0, 90.0] {
        let lat = f64::to_radians(lat_deg);
        let ellipse = a * c / ((c * lat.cos()).powi(2) + (a * lat.sin()).powi(2)).sqrt();
        for lon_deg in [0.0, 77.0, -160.0] {
            let r = biaxial.surface_radius_m(lat, f64::to_radians(lon_deg));
            assert!((r - ellipse).abs() < 1e-8, "{r} vs {ellipse}");
        }
    }
    let sphere = Ellipsoid::sphere(6.371e6).unwrap();
    assert!((sphere.surface_radius_m(0.7, 2.0) - 6.371e6).abs() < 1e-8);
}

#[test]
fn triaxial_radius_hits_each_semi_axis() {
    let e = Ellipsoid::triaxial(
        6_378_351.3,
        6_378_137.7,
        6_356_863.0,
        f64::to_radians(-15.0),
    )
    .unwrap();
    let la = e.a_axis_longitude_rad();
    assert!((e.surface_radius_m(0.0, la) - 6_378_351.3).abs() < 1e-8);
    let b_lon = la + FRAC_PI_2;
    assert!((e.surface_radius_m(0.0, b_lon) - 6_378_137.7).abs() < 1e-8);
    assert!((e.surface_radius_m(FRAC_PI_2, 1.0) - 6_356_863.0).abs() < 1e-8);
}

#[test]
fn impossible_ellipsoids_are_refused() {
    assert!(matches!(
        Ellipsoid::triaxial(-1.0, 1.0, 1.0, 0.0),
        Err(EarthError::BadAxis { axis: "a_m", .. })
    ));
    assert!(matches!(
        Ellipsoid::triaxial(1.0, 0.0, 1.0, 0.0),
        Err(EarthError::BadAxis { axis: "b_m", .. })
    ));
    assert!(matches!(
        Ellipsoid::triaxial(1.0, 1.0, f64::INFINITY, 0.0),
        Err(EarthError::BadAxis { axis: "c_m", .. })
    ));
    assert!(matches!(
        Ellipsoid::biaxial(6e6, 0.5),
        Err(EarthError::BadFlattening { .. })
    ));
    assert!(matches!(
        Ellipsoid::krasovsky_triaxial().geodetic(&Vec3::new(7e6, 0.0, 0.0)),
        Err(EarthError::NotBiaxial { .. })
    ));
}

#[test]
fn frames_are_orthonormal_and_right_handed() {
    for (lat, lon) in [
        (0.0, 0.0),
        (0.87, 0.63),
        (-1.2, 3.0),
        (FRAC_PI_2 - 1e-4, -2.0),
    ] {
        let m = m_local_to_p(lat, lon);
        assert_orthonormal_right_handed(&m);
        // Column 1 (up) is the radial direction; column 0 (north) has a positive polar part.
        let up = m.column(1);
        assert!((up.z - f64::sin(lat)).abs() < 1e-15);
        assert!(m.column(0).z > 0.0);
    }
    for angle in [0.0, 1.0, -2.5] {
        assert_orthonormal_right_handed(&r3(angle));
    }
}

#[test]
fn the_launch_point_is_on_the_surface_and_up_is_radial() {
    let e = Ellipsoid::krasovsky_triaxial();
    let site = LaunchSite::new(f64::to_radians(50.0), f64::to_radians(36.25), &e).unwrap();
    let coordinates = e.planetocentric(&site.r_o_p_m).unwrap();
    assert!(coordinates.height_m.abs() < 1e-8);
    assert!((coordinates.latitude_rad - f64::to_radians(50.0)).abs() < 1e-15);
    let up = site.m_lp.column(1).into_owned();
    assert!((up - site.r_o_p_m.normalize()).norm() < 1e-15);
    // 100 m up the launch-frame y axis is 100 m of planetocentric height.
    let above = site.launch_to_planetocentric(&Vec3::new(0.0, 100.0, 0.0));
    assert!((e.planetocentric(&above).unwrap().height_m - 100.0).abs() < 1e-8);
}

#[test]
fn a_point_moving_with_the_ground_velocity_is_at_rest_in_p() {
    let e = Ellipsoid::krasovsky_triaxial();
    let site = LaunchSite::new(0.87, 0.63, &e).unwrap();
    let rotation = EarthRotation::ON;
    let x0 = Vec3::new(10.0, 2.0, -3.0);
    let v = rotation.ground_velocity_i_m_s(&site, &x0);
    // |ω_e × r| at latitude 50°: ω_e r cos φ ≈ 298 m/s.
    let expected_speed = EARTH_RATE_RAD_S * site.r_o_p_m.xy().norm();
    assert!((v.norm() - expected_speed).abs() < 1e-3);
    let dt = 1e-3;
    let r_before = rotation.inertial_to_planetocentric(&site, &(x0 - v * dt), -dt);
    let r_after = rotation.inertial_to_planetocentric(&site, &(x0 + v * dt), dt);
    // A straight line in I leaves the rotating ground at second order: ω_e² r dt² ~ 3e-8 m.
    assert!((r_after - r_before).norm() < 1e-7);
    let relative = rotation.earth_relative_velocity_p_m_s(&site, &x0, &v, 0.0);
    assert!(relative.norm() < 1e-9, "{relative:?}");
}

fn ellipsoids() -> [Ellipsoid; 3] {
    [
        Ellipsoid::krasovsky_triaxial(),
        Ellipsoid::triaxial(6_378_351.3, 6_378_137.7, 6_356_863.0, 1.1).unwrap(),
        Ellipsoid::wgs84(),
    ]
}

proptest! {
    #[test]
    fn planetocentric_round_trips(
        lat in -FRAC_PI_2..FRAC_PI_2,
        lon in (1e-12 - PI)..PI,
        height in -1.0e5f64..4.0e7,
        which in 0usize..3,
    ) {
        let e = ellipsoids()[which];
        let r = e.from_planetocentric(&Planetocentric {
            latitude_rad: lat, longitude_rad: lon, height_m: height,
        }).unwrap();
        let back = e.planetocentric(&r).unwrap();
        prop_assert!((back.latitude_rad - lat).abs() < 1e-12);
        prop_assert!((back.longitude_rad - lon).abs() < 1e-12);
        prop_assert!((back.height_m - height).abs() < 1e-7 * (1.0 + height.abs() / 1e7));
        let r_again = e.from_planetocentric(&back).unwrap();
        prop_assert!((r_again - r).norm() < 1e-7);
    }

    #[test]
    fn geodetic_round_trips(
        lat in -FRAC_PI_2..FRAC_PI_2,
        lon in (1e-12 - PI)..PI,
        height in -6.0e6f64..4.0e7,
    ) {
        let e = Ellipsoid::wgs84();
        let r = e.from_geodetic(&Geodetic {
            latitude_rad: lat, longitude_rad: lon, height_m: height,
        }).unwrap();
        prop_assume!(r.norm() > 1e3);
        let back = e.geodetic(&r).unwrap();
        // The geodetic latitude of a point near the centre is ill-conditioned; compare positions.
        let r_again = e.from_geodetic(&back).unwrap();
        prop_assert!((r_again - r).norm() < 1e-6, "{} m", (r_again - r).norm());
        if height > -6.0e6 + 1.0e6 {
            prop_assert!((back.latitude_rad - lat).abs() < 1e-11);
            prop_assert!((back.height_m - height).abs() < 1e-6);
        }
    }

    #[test]
    fn launch_and_inertial_frames_round_trip(
        lat in -1.5f64..1.5,
        lon in -3.1f64..3.1,
        x in -1.0e6f64..1.0e6, y in -1.0e5f64..1.0e6, z in -1.0e6f64..1.0e6,
        t in 0.0f64..86400.0,
    ) {
        let e = Ellipsoid::krasovsky_triaxial();
        let site = LaunchSite::new(lat, lon, &e).unwrap();
        let x_l = Vec3::new(x, y, z);
        let r = site.launch_to_planetocentric(&x_l);
        prop_assert!((site.planetocentric_to_launch(&r) - x_l).norm() < 1e-8);
        let rotation = EarthRotation::ON;
        let r_t = rotation.inertial_to_planetocentric(&site, &x_l, t);
        prop_assert!((r_t.norm() - r.norm()).abs() < 1e-6);
        prop_assert!((rotation.planetocentric_to_inertial(&site, &r_t, t) - x_l).norm() < 1e-8);
    }
}
