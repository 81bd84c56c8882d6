//! Geodetic launch sites, local-level initial states and outputs, and body-axis conventions
//! against closed forms (docs/conventions.md): points on the equator and at the pole where the
//! NED axes are known by inspection, and round trips of the heading/pitch/roll angles.

use strapdown_core::attitude::{
    c_frd_ned_from_heading_pitch_roll, heading_pitch_roll_from_c_frd_ned, BodyAxes,
};
use strapdown_core::computer::{
    output_column, EarthVelocity, LaunchKind, NavigationComputer, NavigationConfig, OUTPUT_WIDTH,
};
use strapdown_core::earth::{EarthRotation, Ellipsoid, GravityModel, LatitudeKind, LaunchSite};
use strapdown_core::navigation::NavigationError;
use strapdown_core::{Mat3, Vec3};

const A_WGS84_M: f64 = 6_378_137.0;

fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
    (a - b).abs().max() <= tol
}

#[test]
fn a_geodetic_site_on_the_equator_has_the_frame_seen_by_inspection() {
    // At latitude 0, longitude 0 the normal is X_P, north Z_P, east Y_P; O is at a + h on X_P.
    let e = Ellipsoid::wgs84();
    let site = LaunchSite::geodetic(0.0, 0.0, 100.0, 0.0, &e).unwrap();
    assert_eq!(site.kind, LatitudeKind::Geodetic);
    assert!((site.r_o_p_m - Vec3::new(A_WGS84_M + 100.0, 0.0, 0.0)).norm() < 1e-9);
    // Columns x_L (north), y_L (up), z_L (east) in P.
    let expected = Mat3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0);
    assert!(close(&site.m_lp, &expected, 1e-15), "{}", site.m_lp);
    // Azimuth 90°: x_L points east, z_L = x_L × y_L south.
    let turned = LaunchSite::geodetic(0.0, 0.0, 0.0, 90f64.to_radians(), &e).unwrap();
    let expected = Mat3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    assert!(close(&turned.m_lp, &expected, 1e-15), "{}", turned.m_lp);
    assert!((turned.m_lp.determinant() - 1.0).abs() < 1e-15);
}

#[test]
fn a_geodetic_site_up_is_the_ellipsoid_normal_not_the_radius() {
    // At 45° geodetic latitude the normal makes 45° with the equator; the radius does not.
    let e = Ellipsoid::wgs84();
    let lat = 45f64.to_radians();
    let site = LaunchSite::geodetic(lat, 0.0, 0.0, 0.0, &e).unwrap();
    let up = site.m_lp.column(1).into_owned();
    assert!((up - Vec3::new(lat.cos(), 0.0, lat.sin())).norm() < 1e-15);
    let radial = site.r_o_p_m.normalize();
    // The deflection between them is about f sin 2φ ≈ 0.192° at 45°.
    let angle_deg = up.dot(&radial).acos().to_degrees();
    assert!((angle_deg - 0.1924).abs() < 1e-3, "{angle_deg}");
}

#[test]
fn a_geodetic_site_needs_a_biaxial_ellipsoid() {
    let error = LaunchSite::geodetic(0.5, 0.5, 0.0, 0.0, &Ellipsoid::krasovsky_triaxial());
    assert!(error.is_err());
}

#[test]
fn heading_pitch_roll_round_trip_and_the_ned_matrix_is_the_aerospace_one() {
    // Heading 90° alone: forward = east, right = south, down = down.
    let c = c_frd_ned_from_heading_pitch_roll(90f64.to_radians(), 0.0, 0.0);
    let expected = Mat3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    assert!(close(&c, &expected, 1e-15), "{c}");
    for &(h, p, r) in &[
        (0.3, -0.2, 0.1),
        (5.9, 1.2, -3.0),
        (3.2, -1.5, 2.9),
        (0.0, 0.0, 0.0),
    ] {
        let (h2, p2, r2) =
            heading_pitch_roll_from_c_frd_ned(&c_frd_ned_from_heading_pitch_roll(h, p, r));
        assert!((h2 - h).abs() < 1e-12 && (p2 - p).abs() < 1e-12 && (r2 - r).abs() < 1e-12);
    }
    // A negative heading comes back in [0, 2π).
    let (h, ..) =
        heading_pitch_roll_from_c_frd_ned(&c_frd_ned_from_heading_pitch_roll(-0.5, 0.0, 0.0));
    assert!((h - (std::f64::consts::TAU - 0.5)).abs() < 1e-12);
}

#[test]
fn body_axes_matrices_are_proper_rotations_that_map_down_and_left_as_named() {
    for axes in BodyAxes::ALL {
        let m = axes.c_paper_body();
        assert!(close(&(m * m.transpose()), &Mat3::identity(), 0.0));
        assert_eq!(m.determinant(), 1.0);
        assert_eq!(BodyAxes::from_name(axes.name()), Some(axes));
    }
    // Paper axes: x forward, y up, z right.
    let down_frd = Vec3::new(0.0, 0.0, 1.0);
    assert_eq!(
        BodyAxes::Frd.c_paper_body() * down_frd,
        Vec3::new(0.0, -1.0, 0.0)
    );
    let left_flu = Vec3::new(0.0, 1.0, 0.0);
    assert_eq!(
        BodyAxes::Flu.c_paper_body() * left_flu,
        Vec3::new(0.0, 0.0, -1.0)
    );
}

fn column(name: &str) -> usize {
    output_column(name).expect("an output field")
}

fn geodetic_config(lat_deg: f64, lon_deg: f64, h_m: f64, azimuth_deg: f64) -> NavigationConfig {
    NavigationConfig {
        launch_latitude_rad: lat_deg.to_radians(),
        launch_longitude_rad: lon_deg.to_radians(),
        launch_kind: LaunchKind::Geodetic {
            height_m: h_m,
            azimuth_rad: azimuth_deg.to_radians(),
        },
        ellipsoid: Ellipsoid::wgs84(),
        gravity_model: GravityModel::J2,
        earth_rotation: EarthRotation::ON,
        ..NavigationConfig::default()
    }
}

#[test]
fn a_local_initial_state_comes_back_in_the_local_outputs() {
    let (heading, pitch, roll) = (4.0, 0.4, -0.7);
    let v_ned = Vec3::new(120.0, -35.0, 4.0);
    for azimuth_deg in [0.0, 37.0] {
        let config = NavigationConfig {
            initial_attitude_local_rad: Some([heading, pitch, roll]),
            initial_velocity_earth: Some(EarthVelocity::Ned(v_ned)),
            initial_r_l_m: Vec3::new(300.0, 20.0, -150.0),
            ..geodetic_config(52.0, 13.0, 40.0, azimuth_deg)
        };
        let mut computer = NavigationComputer::new(&config).unwrap();
        computer
            .step_rates(0.0, &Vec3::zeros(), &Vec3::zeros())
            .unwrap();
        let mut row = [0.0; OUTPUT_WIDTH];
        computer.write_output(&mut row).unwrap();
        let at = |name| row[column(name)];
        assert!((at("local_heading_rad") - heading).abs() < 1e-12);
        assert!((at("local_pitch_rad") - pitch).abs() < 1e-12);
        assert!((at("local_roll_rad") - roll).abs() < 1e-12);
        let v = Vec3::new(at("v_north_m_s"), at("v_east_m_s"), at("v_down_m_s"));
        assert!((v - v_ned).norm() < 1e-9, "{v}");
        // ENU of the same velocity gives the same start.
        let enu = NavigationConfig {
            initial_velocity_earth: Some(EarthVelocity::Enu(Vec3::new(v_ned.y, v_ned.x, -v_ned.z))),
            ..config
        };
        let other = NavigationComputer::new(&enu).unwrap();
        assert!((other.state().v_i_m_s - computer.state().v_i_m_s).norm() < 1e-12);
    }
}

#[test]
fn local_level_inputs_on_a_triaxial_ellipsoid_and_two_velocities_are_refused() {
    let config = NavigationConfig {
        initial_attitude_local_rad: Some([0.0; 3]),
        ..NavigationConfig::default()
    };
    assert!(matches!(
        NavigationComputer::new(&config),
        Err(NavigationError::LocalLevelUndefined {
            argument: "initial_attitude_local_rad",
            ..
        })
    ));
    let config = NavigationConfig {
        initial_velocity_earth: Some(EarthVelocity::Ecef(Vec3::zeros())),
        initial_velocity_i_m_s: Some(Vec3::zeros()),
        ..geodetic_config(0.0, 0.0, 0.0, 0.0)
    };
    assert!(matches!(
        NavigationComputer::new(&config),
        Err(NavigationError::Conflicting { .. })
    ));
}

#[test]
fn at_rest_on_a_geodetic_site_the_earth_relative_velocity_is_zero() {
    // No initial velocity: at rest on the ground, whatever the site kind.
    let config = geodetic_config(-33.9, 18.4, 1200.0, 10.0);
    let mut computer = NavigationComputer::new(&config).unwrap();
    computer
        .step_rates(0.0, &Vec3::zeros(), &Vec3::zeros())
        .unwrap();
    let out = computer.output().unwrap();
    assert!(out.v_rel_p_m_s.norm() < 1e-9);
    let g = out.geodetic.unwrap();
    assert!((g.latitude_rad - (-33.9f64).to_radians()).abs() < 1e-14);
    assert!((g.height_m - 1200.0).abs() < 1e-6);
    assert!((out.r_p_m - computer.earth().site.r_o_p_m).norm() < 1e-9);
}
