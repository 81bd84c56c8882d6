//! The navigation computer against closed-form motions (spec section 11): a vehicle at rest on
//! the rotating Earth, a circular path under a constant body-frame specific force in a central
//! field, the measured convergence order, divergence and chunked runs.

mod common;

use strapdown_core::attitude::AttitudeMethod;
use strapdown_core::computer::{
    Decimator, NavigationComputer, NavigationConfig, OutputRow, OUTPUT_WIDTH,
};
use strapdown_core::earth::{EarthRotation, GravityField, GravityModel};
use strapdown_core::navigation::NavigationError;
use strapdown_core::Vec3;

fn rest_inputs(config: &NavigationConfig) -> (Vec3, Vec3) {
    // At rest on the ground with the body along L: the body turns with the Earth at the constant
    // rate ω_e (in L axes), and the specific force is the centripetal acceleration minus gravity,
    // constant in body axes.
    let computer = NavigationComputer::new(config).unwrap();
    let earth = computer.earth();
    let omega_p = earth.rotation.omega_p_rad_s();
    let r_o_p = earth.site.r_o_p_m;
    let g_p = earth.field.gravitation_p(&r_o_p).unwrap();
    let a_p = omega_p.cross(&omega_p.cross(&r_o_p));
    let m_lp = earth.site.m_lp;
    (m_lp.tr_mul(&omega_p), m_lp.tr_mul(&(a_p - g_p)))
}

#[test]
fn vehicle_at_rest_on_the_rotating_earth_stays_at_rest_for_an_hour() {
    // 100 Hz here to keep the debug-build test short; tests/test_navigation.py runs the same
    // case at 1 kHz through the release build.
    let config = NavigationConfig {
        earth_rotation: EarthRotation::ON,
        ..NavigationConfig::default()
    };
    let (omega_b, w_b) = rest_inputs(&config);
    let mut computer = NavigationComputer::new(&config).unwrap();
    let h = 1e-2;
    let steps = 360_000;
    for k in 0..=steps {
        computer.step_rates(k as f64 * h, &omega_b, &w_b).unwrap();
    }
    let t = steps as f64 * h;
    let earth = computer.earth().clone();
    let state = *computer.state();
    let r_p = earth.r_p_m(&state.r_i_m, t);
    let drift_m = (r_p - earth.site.r_o_p_m).norm();
    let v_rel =
        earth
            .rotation
            .earth_relative_velocity_p_m_s(&earth.site, &state.r_i_m, &state.v_i_m_s, t);
    println!(
        "rest on the rotating Earth, 1 h at 100 Hz: position drift {drift_m:e} m, velocity {:e} m/s",
        v_rel.norm()
    );
    assert!(drift_m < 1e-3, "drift {drift_m} m after 1 h");
    assert!(v_rel.norm() < 1e-6, "Earth-relative velocity {v_rel:?}");
    // Attitude: the body turned with the Earth by ω_e t about the polar axis.
    let out = computer.output().unwrap();
    assert!(out.planetocentric.height_m.abs() < 1e-3);
    let expected_c_ib = nalgebra::Rotation3::from_scaled_axis(omega_b * t)
        .into_inner()
        .transpose();
    assert!((state.c_ib - expected_c_ib).amax() < 1e-10);
}

/// A circular path of radius R about the Earth's centre at rate n, in the plane of up and north
/// at the launch point, starting `height_m` above it, the body turning with the path: ω_B is
/// constant, and so is W_B = (K_g/R² − n²R) along the initial up direction.
struct CircularPath {
    config: NavigationConfig,
    centre_i_m: Vec3,
    radius_m: f64,
    rate_rad_s: f64,
    omega_b_rad_s: Vec3,
    w_b_m_s2: Vec3,
}

impl CircularPath {
    fn new(height_m: f64, rate_rad_s: f64) -> Self {
        let mut config = NavigationConfig {
            gravity_model: GravityModel::Central,
            initial_r_l_m: Vec3::new(0.0, height_m, 0.0),
            ..NavigationConfig::default()
        };
        let computer = NavigationComputer::new(&config).unwrap();
        let site = computer.earth().site;
        let centre_i_m = -site.m_lp.tr_mul(&site.r_o_p_m);
        let e_up = (config.initial_r_l_m - centre_i_m).normalize();
        let e_north = Vec3::new(1.0, 0.0, 0.0);
        let radius_m = (config.initial_r_l_m - centre_i_m).norm();
        let axis = e_up.cross(&e_north);
        let k_g = GravityField::new(GravityModel::Central, 0.0)
            .unwrap()
            .k_g_m3_s2;
        let w_magnitude = k_g / (radius_m * radius_m) - rate_rad_s * rate_rad_s * radius_m;
        config.initial_velocity_i_m_s = Some(e_north * (rate_rad_s * radius_m));
        Self {
            config,
            centre_i_m,
            radius_m,
            rate_rad_s,
            omega_b_rad_s: axis * rate_rad_s,
            w_b_m_s2: e_up * w_magnitude,
        }
    }

    fn r_i_m_at(&self, t_s: f64) -> Vec3 {
        let angle = self.rate_rad_s * t_s;
        let e_up = (self.config.initial_r_l_m - self.centre_i_m) / self.radius_m;
        self.centre_i_m
            + (e_up * angle.cos() + Vec3::new(1.0, 0.0, 0.0) * angle.sin()) * self.radius_m
    }

    /// Position error (m) at `duration_s` with step `h_s`.
    fn error_m(&self, h_s: f64, duration_s: f64, method: AttitudeMethod) -> f64 {
        let config = NavigationConfig {
            attitude_method: method,
            ..self.config
        };
        let mut computer = NavigationComputer::new(&config).unwrap();
        let steps = (duration_s / h_s).round() as usize;
        for k in 0..=steps {
            computer
                .step_rates(k as f64 * h_s, &self.omega_b_rad_s, &self.w_b_m_s2)
                .unwrap();
        }
        (computer.state().r_i_m - self.r_i_m_at(steps as f64 * h_s)).norm()
    }
}

#[test]
fn constant_specific_force_in_a_central_field_follows_the_circle() {
    let path = CircularPath::new(300e3, 2e-3);
    let error_m = path.error_m(1e-2, 600.0, AttitudeMethod::RotationVector);
    println!("circular path, 600 s at 100 Hz: position error {error_m:e} m");
    assert!(error_m < 1e-3, "error {error_m} m");
}

#[test]
fn position_error_converges_at_second_order() {
    let path = CircularPath::new(300e3, 2e-2);
    for method in [AttitudeMethod::RotationVector, AttitudeMethod::Poisson] {
        let errors: Vec<f64> = [0.2, 0.1, 0.05]
            .iter()
            .map(|&h| path.error_m(h, 200.0, method))
            .collect();
        let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        println!("{method:?}: errors {errors:?} m, orders {orders:?}");
        for order in orders {
            assert!((1.9..2.2).contains(&order), "{method:?}: order {order}");
        }
    }
}

#[test]
fn free_fall_into_the_earth_stops_and_keeps_the_samples_before() {
    let config = NavigationConfig::default();
    let mut computer = NavigationComputer::new(&config).unwrap();
    let mut decimator = Decimator::new(10);
    let n = 300_000;
    let h = 1e-3;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
    let zeros = vec![[0.0; 3]; n];
    let mut rows: Vec<OutputRow> = vec![[0.0; OUTPUT_WIDTH]; decimator.outputs_in(n)];
    let mut flags = vec![0u32; rows.len()];
    let error = computer
        .run_rates(&mut decimator, &t, &zeros, &zeros, &mut rows, &mut flags)
        .unwrap_err();
    // Falling from the surface with W = 0: down by 100 km (the default limit below c) after
    // about sqrt(2 · 1e5 / 9.8) ≈ 143 s, the exact time depending on where the launch point is.
    let NavigationError::Diverged { t_s, radius_m, .. } = error.error else {
        panic!("expected divergence, got {:?}", error.error)
    };
    assert!((130.0..160.0).contains(&t_s), "diverged at {t_s} s");
    assert!(radius_m < computer.earth().min_radius_m);
    assert_eq!(error.written, error.sample.div_ceil(10));
    let last = &rows[error.written - 1];
    assert!(last[0] < t_s && last[0] > t_s - 0.011);
    // The state is that of the last good sample.
    assert_eq!(computer.state().t_s, t[error.sample - 1]);
}

#[test]
fn bad_samples_are_refused_with_their_name() {
    let mut computer = NavigationComputer::new(&NavigationConfig::default()).unwrap();
    let w = Vec3::new(0.0, 9.8, 0.0);
    computer.step_rates(0.0, &Vec3::zeros(), &w).unwrap();
    let error = computer.step_rates(0.0, &Vec3::zeros(), &w).unwrap_err();
    assert!(matches!(error, NavigationError::TimeNotIncreasing { .. }));
    assert!(error.to_string().contains("t_s must increase"));
    let error = computer
        .step_rates(1.0, &Vec3::new(f64::NAN, 0.0, 0.0), &w)
        .unwrap_err();
    assert!(error.to_string().contains("omega_b_rad_s"));
    let bad_start = NavigationConfig {
        initial_r_l_m: Vec3::new(0.0, -1e6, 0.0),
        ..NavigationConfig::default()
    };
    let error = NavigationComputer::new(&bad_start).unwrap_err();
    assert!(error.to_string().contains("initial_r_l_m"));
}

#[test]
fn chunked_runs_equal_one_run() {
    let config = NavigationConfig::default();
    let n = 1000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-2).collect();
    let omega: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| [0.1 * t.sin(), 0.05, -0.02 * t])
        .collect();
    let w: Vec<[f64; 3]> = t.iter().map(|&t| [1.0, 9.9 + t.cos(), 0.3]).collect();
    let run = |chunk: usize| {
        let mut computer = NavigationComputer::new(&config).unwrap();
        let mut decimator = Decimator::new(7);
        let mut all_rows = Vec::new();
        let mut start = 0;
        while start < n {
            let end = (start + chunk).min(n);
            let count = decimator.outputs_in(end - start);
            let mut rows = vec![[0.0; OUTPUT_WIDTH]; count];
            let mut flags = vec![0u32; count];
            let written = computer
                .run_rates(
                    &mut decimator,
                    &t[start..end],
                    &omega[start..end],
                    &w[start..end],
                    &mut rows,
                    &mut flags,
                )
                .unwrap();
            assert_eq!(written, count);
            all_rows.extend(rows);
            start = end;
        }
        all_rows
    };
    // Bit for bit (the geodetic columns are NaN on the triaxial ellipsoid, so compare bits).
    let bits = |rows: Vec<OutputRow>| -> Vec<Vec<u64>> {
        rows.iter()
            .map(|row| row.iter().map(|x| x.to_bits()).collect())
            .collect()
    };
    let whole = bits(run(n));
    assert_eq!(whole.len(), n.div_ceil(7));
    assert_eq!(bits(run(33)), whole);
    assert_eq!(bits(run(1)), whole);
}

#[test]
fn angles_in_chain_follows_the_circle_like_rates_in() {
    // The circular path's constant ω and W through the `paper` forward model (algebraic), then
    // back through the `paper` compensation inside the chain: the same path to solver precision.
    use strapdown_core::compensation::Level;
    use strapdown_core::computer::AnglesComputer;
    use strapdown_core::sensors::{Motion, SensorBlock};
    let path = CircularPath::new(300e3, 2e-3);
    let block = SensorBlock::paper();
    let rate_hz = 100.0;
    let n = 20_001;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / rate_hz).collect();
    let motion = |_t: f64| Motion {
        omega_b_rad_s: path.omega_b_rad_s,
        omega_dot_b_rad_s2: Vec3::zeros(),
        w_b_m_s2: path.w_b_m_s2,
    };
    let (beta, phi, _) = common::forward_angles(&block, Level::Paper, &motion, &t);
    let mut chain = AnglesComputer::new(&path.config, &block, Level::Paper, 1.0 / rate_hz).unwrap();
    let mut decimator = Decimator::new(1000);
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; decimator.outputs_in(n)];
    let mut flags = vec![0u32; rows.len()];
    let written = chain
        .run_angles(&mut decimator, &t, &beta, &phi, &mut rows, &mut flags)
        .unwrap();
    let tail = chain
        .finish(&mut decimator, &mut rows[written..], &mut flags[written..])
        .unwrap();
    assert_eq!(written + tail, rows.len());
    let last = rows[rows.len() - 1];
    assert_eq!(last[0], t[n - 1]);
    let r_i = Vec3::new(last[7], last[8], last[9]);
    let error_m = (r_i - path.r_i_m_at(t[n - 1])).norm();
    let rates_error_m = path.error_m(1.0 / rate_hz, t[n - 1], AttitudeMethod::RotationVector);
    println!("angles in: error {error_m:e} m, rates in: {rates_error_m:e} m");
    assert!(
        (error_m - rates_error_m).abs() < 1e-6,
        "{error_m} vs {rates_error_m}"
    );
}
