//! Truth trajectories against independent references: the textbook coning rates, finite
//! differences of the attitude and of the position, the gravitation evaluated directly from the
//! Earth model, the rest state in P, and the spline's knots and polynomial reproduction.

use core::f64::consts::{PI, TAU};
use proptest::prelude::*;
use strapdown_core::attitude::{c_ib_from_euler, euler_from_c_ib};
use strapdown_core::earth::{
    EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite, EARTH_RATE_RAD_S,
};
use strapdown_core::flags;
use strapdown_core::truth::{
    euler_kinematics, sample_batch, Coning, Environment, Jet, Kinematics, Launch, Manoeuvre,
    ManoeuvreParameters, StaticPose, Trajectory, TruthBatch, TruthError, Waypoints,
};
use strapdown_core::{Mat3, Vec3};

const G0_M_S2: f64 = 9.806_65;

fn environment(rotation: EarthRotation) -> Environment {
    let ellipsoid = Ellipsoid::krasovsky_triaxial();
    Environment {
        site: LaunchSite::new(50f64.to_radians(), 36.25f64.to_radians(), &ellipsoid).unwrap(),
        rotation,
        gravity: GravityField::new(GravityModel::MacCullagh, 0.0).unwrap(),
    }
}

fn kin(trajectory: &Trajectory<'_>, env: &Environment, t_s: f64) -> Kinematics {
    trajectory.kinematics(env, t_s).unwrap()
}

/// ω_b from the central difference of C_IB: Ċ_IB = −[ω×] C_IB, so [ω×] = −Ċ C_IBᵀ.
fn omega_from_attitude(trajectory: &Trajectory<'_>, env: &Environment, t_s: f64, h_s: f64) -> Vec3 {
    let c_dot =
        (kin(trajectory, env, t_s + h_s).c_ib - kin(trajectory, env, t_s - h_s).c_ib) / (2.0 * h_s);
    let skew: Mat3 = -c_dot * kin(trajectory, env, t_s).c_ib.transpose();
    Vec3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)])
}

fn central<F: Fn(&Kinematics) -> Vec3>(
    trajectory: &Trajectory<'_>,
    env: &Environment,
    t_s: f64,
    h_s: f64,
    field: F,
) -> Vec3 {
    (field(&kin(trajectory, env, t_s + h_s)) - field(&kin(trajectory, env, t_s - h_s)))
        / (2.0 * h_s)
}

fn assert_close(label: &str, got: &Vec3, want: &Vec3, tolerance: f64) {
    let error = (got - want).norm();
    assert!(
        error <= tolerance * (1.0 + want.norm()),
        "{label}: got {got:?}, want {want:?}, |error| = {error:e}"
    );
}

/// Every derivative a trajectory reports agrees with the central difference of the quantity it
/// is the derivative of. Central differences with step h err by about h²/6 times the next
/// derivative plus 1e-16 |x|/h of rounding; `tolerance` is chosen per trajectory above both.
fn assert_derivatives_consistent(
    trajectory: &Trajectory<'_>,
    env: &Environment,
    times_s: &[f64],
    tolerance: f64,
) {
    let h_s = 1e-4;
    for &t in times_s {
        let k = kin(trajectory, env, t);
        assert_close(
            &format!("omega at {t} s"),
            &omega_from_attitude(trajectory, env, t, h_s),
            &k.omega_b_rad_s,
            tolerance,
        );
        assert_close(
            &format!("omega_dot at {t} s"),
            &central(trajectory, env, t, h_s, |k| k.omega_b_rad_s),
            &k.omega_dot_b_rad_s2,
            tolerance,
        );
        assert_close(
            &format!("v at {t} s"),
            &central(trajectory, env, t, h_s, |k| k.r_i_m),
            &k.v_i_m_s,
            tolerance,
        );
        assert_close(
            &format!("a at {t} s"),
            &central(trajectory, env, t, h_s, |k| k.v_i_m_s),
            &k.a_i_m_s2,
            tolerance,
        );
        // W = C_IB (r̈ − g) with g taken straight from the Earth model at r_P.
        let r_p_m = env
            .rotation
            .inertial_to_planetocentric(&env.site, &k.r_i_m, t);
        let g_i = env.rotation.m_ip(&env.site, t).transpose()
            * env.gravity.gravitation_p(&r_p_m).unwrap();
        let sample = trajectory.sample(env, t).unwrap();
        assert_close(
            &format!("W at {t} s"),
            &sample.w_b_m_s2,
            &(k.c_ib * (k.a_i_m_s2 - g_i)),
            1e-14,
        );
        let c = k.c_ib;
        assert!((c * c.transpose() - Mat3::identity()).norm() < 1e-13);
        assert!((c.determinant() - 1.0).abs() < 1e-13);
    }
}

fn default_manoeuvre() -> Manoeuvre {
    Manoeuvre::new(&ManoeuvreParameters::default()).unwrap()
}

#[test]
fn coning_matches_the_textbook_closed_form() {
    // Savage, Strapdown Analytics, §7.1.1: for q = (cos θ/2, 0, sin θ/2 cos Ωt, sin θ/2 sin Ωt),
    // ω = Ω (−2 sin²(θ/2), −sin θ sin Ωt, sin θ cos Ωt).
    let (theta, f_hz) = (0.1, 2.5);
    let omega = TAU * f_hz;
    let trajectory = Trajectory::Coning(Coning::new(theta, f_hz).unwrap());
    let env = environment(EarthRotation::OFF);
    for i in 0..50 {
        let t = 0.0137 * i as f64;
        let k = kin(&trajectory, &env, t);
        let (s, c) = (omega * t).sin_cos();
        let want = Vec3::new(
            -2.0 * (theta / 2.0).sin().powi(2),
            -theta.sin() * s,
            theta.sin() * c,
        ) * omega;
        let want_dot = Vec3::new(0.0, -theta.sin() * c, -theta.sin() * s) * omega * omega;
        assert_close("coning omega", &k.omega_b_rad_s, &want, 1e-14);
        assert_close("coning omega_dot", &k.omega_dot_b_rad_s2, &want_dot, 1e-14);
        // The body x axis (row 0 of C_IB in I) stays at θ from x_I.
        assert!((k.c_ib[(0, 0)] - theta.cos()).abs() < 1e-14);
    }
}

#[test]
fn every_kind_is_derivative_consistent() {
    let times: Vec<f64> = (1..12).map(|i| 9.7 * i as f64 + 0.3).collect();
    for rotation in [EarthRotation::OFF, EarthRotation::ON] {
        let env = environment(rotation);
        let static_pose = StaticPose::new(Vec3::new(10.0, 2.0, -3.0), [0.3, -0.2, 0.1]).unwrap();
        assert_derivatives_consistent(&Trajectory::Static(static_pose), &env, &times, 1e-8);
        let coning = Coning::new(0.05, 1.3).unwrap();
        assert_derivatives_consistent(&Trajectory::Coning(coning), &env, &times, 1e-7);
        let launch = Launch::new(0.6).unwrap();
        assert_derivatives_consistent(&Trajectory::Launch(launch), &env, &times, 1e-8);
        let manoeuvre_times: Vec<f64> = (1..60).map(|i| 9.9 * i as f64 + 0.05).collect();
        assert_derivatives_consistent(
            &Trajectory::Manoeuvre(default_manoeuvre()),
            &env,
            &manoeuvre_times,
            1e-7,
        );
    }
}

#[test]
fn static_truth_stays_fixed_in_the_planetocentric_frame() {
    let env = environment(EarthRotation::ON);
    let r_l_m = Vec3::new(100.0, 20.0, -50.0);
    let trajectory = Trajectory::Static(StaticPose::new(r_l_m, [0.4, 0.1, -0.2]).unwrap());
    let r_p0 = env.site.launch_to_planetocentric(&r_l_m);
    let c_ib0 = c_ib_from_euler(0.4, 0.1, -0.2);
    for t in [0.0, 60.0, 3600.0, 43_082.0, 86_164.0] {
        let k = kin(&trajectory, &env, t);
        let r_p = env
            .rotation
            .inertial_to_planetocentric(&env.site, &k.r_i_m, t);
        assert!(
            (r_p - r_p0).norm() < 1e-8,
            "drift {} m at {t} s",
            (r_p - r_p0).norm()
        );
        let v_rel = env
            .rotation
            .earth_relative_velocity_p_m_s(&env.site, &k.r_i_m, &k.v_i_m_s, t);
        assert!(
            v_rel.norm() < 1e-9,
            "Earth-relative speed {} m/s",
            v_rel.norm()
        );
        // The attitude relative to P does not change: C_PB = C_IB · (I → P)ᵀ is constant.
        let c_pb = k.c_ib * env.rotation.m_ip(&env.site, t).transpose();
        assert!((c_pb - c_ib0 * env.site.m_lp.transpose()).norm() < 1e-12);
        assert!((k.omega_b_rad_s.norm() - EARTH_RATE_RAD_S).abs() < 1e-18);
    }
    // A level pose feels gravity minus the centripetal term, ≈ 9.81 m/s², along +y_B (up).
    let level = Trajectory::Static(StaticPose::new(Vec3::zeros(), [0.0; 3]).unwrap());
    let w = level.sample(&env, 10.0).unwrap().w_b_m_s2;
    assert!(w.y > 9.78 && w.y < 9.83, "{w:?}");
    assert!(w.x.abs() < 0.1 && w.z.abs() < 0.1, "{w:?}");
}

#[test]
fn launch_rises_vertically_and_its_specific_force_peaks_near_5_g() {
    let env = environment(EarthRotation::OFF);
    let trajectory = Trajectory::Launch(Launch::new(0.0).unwrap());
    let start = trajectory.sample(&env, 0.0).unwrap();
    assert!(start.kinematics.v_i_m_s.norm() == 0.0 && start.kinematics.r_i_m.norm() == 0.0);
    assert!(
        (start.kinematics.c_ib[(0, 1)] - 1.0).abs() < 1e-15,
        "x_B starts vertical"
    );
    let mut peak = (0.0_f64, 0.0_f64);
    for i in 0..=1200 {
        let t = 0.1 * i as f64;
        let sample = trajectory.sample(&env, t).unwrap();
        let k = &sample.kinematics;
        let g_number = sample.w_b_m_s2.norm() / G0_M_S2;
        if g_number > peak.0 {
            peak = (g_number, t);
        }
        if t > 0.0 {
            // Zero angle of attack: x_B along the velocity.
            let along = k.v_i_m_s.normalize();
            let x_b = k.c_ib.row(0).transpose();
            assert!(
                (x_b - along).norm() < 1e-12,
                "x_B off the velocity at {t} s"
            );
        }
    }
    assert!(
        (4.9..=5.1).contains(&peak.0),
        "peak {} g at {} s",
        peak.0,
        peak.1
    );
    assert!(peak.1 > 110.0);
    let lift_off = start.w_b_m_s2.norm() / G0_M_S2;
    assert!((1.3..1.5).contains(&lift_off), "lift-off {lift_off} g");
    // Burn-out state from the profile's polynomials, integrated by hand (azimuth 0: downrange is
    // north): altitude p₀T²/2 + p₁T³/3 + p₂T⁴/4 = 53 395.2 m, downrange q₀T⁴/4 + q₁T⁵/5 =
    // 53 200.2816 m, speed 2010.573 m/s, flight-path angle 24.967°; 64.988° at 60 s.
    let end = kin(&trajectory, &env, 120.0);
    assert_close(
        "burn-out position",
        &end.r_i_m,
        &Vec3::new(53_200.281_6, 53_395.2, 0.0),
        1e-14,
    );
    assert!((end.v_i_m_s.norm() - 2_010.573_233_033_644).abs() < 1e-9);
    let pitch_at = |t: f64| {
        euler_from_c_ib(&kin(&trajectory, &env, t).c_ib)
            .pitch_rad
            .to_degrees()
    };
    assert!((pitch_at(120.0) - 24.966_518_635_031_18).abs() < 1e-9);
    assert!((pitch_at(60.0) - 64.988_232_489_089_33).abs() < 1e-9);
    assert!(matches!(
        trajectory.kinematics(&env, 120.5),
        Err(TruthError::TimeOutsideSpan { .. })
    ));
}

#[test]
fn manoeuvre_follows_its_closed_form() {
    let env = environment(EarthRotation::OFF);
    let parameters = ManoeuvreParameters::default();
    let trajectory = Trajectory::Manoeuvre(default_manoeuvre());
    // After whole turn and climb periods the lateral and height offsets are back to zero.
    let t = 600.0;
    let k = kin(&trajectory, &env, t);
    assert_close(
        "position at 600 s",
        &k.r_i_m,
        &Vec3::new(200.0 * t, 1000.0, 0.0),
        1e-12,
    );
    // Peak lateral offset 2B half a turn period in, and peak climb 2C half a climb period in.
    assert!(
        (kin(&trajectory, &env, 60.0).r_i_m.z - 2.0 * parameters.turn_amplitude_m).abs() < 1e-9
    );
    assert!(
        (kin(&trajectory, &env, 100.0).r_i_m.y - 1000.0 - 2.0 * parameters.climb_amplitude_m).abs()
            < 1e-9
    );
    // The aileron roll adds exactly one turn of roll between 300 s and 320 s, while the
    // coordinated bank (period 120 s) is the same at 300 s and 420 s.
    let roll_at = |t: f64| euler_from_c_ib(&kin(&trajectory, &env, t).c_ib).roll_rad;
    assert!((roll_at(300.0) - roll_at(420.0)).abs() < 1e-12);
    let roll_mid = roll_at(310.0) - roll_at(430.0);
    assert!(
        (roll_mid.abs() - PI).abs() < 1e-9,
        "half the roll done at mid-time: {roll_mid}"
    );
    // x_B along the velocity all the way.
    for i in 0..600 {
        let k = kin(&trajectory, &env, i as f64 + 0.5);
        assert!((k.c_ib.row(0).transpose() - k.v_i_m_s.normalize()).norm() < 1e-12);
    }
    // ω̇ is continuous where the roll starts and ends.
    for edge in [300.0, 320.0] {
        let before = kin(&trajectory, &env, edge - 1e-7).omega_dot_b_rad_s2;
        let after = kin(&trajectory, &env, edge + 1e-7).omega_dot_b_rad_s2;
        assert!((before - after).norm() < 1e-6, "ω̇ jumps at {edge} s");
    }
}

fn knots() -> (Vec<f64>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let t: Vec<f64> = vec![0.0, 1.0, 2.5, 3.0, 4.5, 7.0];
    let r = t
        .iter()
        .map(|&t| [10.0 * t, 3.0 * t.sin(), 100.0 + t * t])
        .collect();
    let e = t
        .iter()
        .map(|&t| [0.2 * t, 0.1 * (0.7 * t).cos(), -0.3 * t])
        .collect();
    (t, r, e)
}

#[test]
fn waypoints_pass_through_their_knots_and_are_c2() {
    let (t, r, e) = knots();
    let env = environment(EarthRotation::OFF);
    let trajectory = Trajectory::Waypoints(Waypoints::new(&t, &r, &e).unwrap());
    for (i, &t_knot) in t.iter().enumerate() {
        let k = kin(&trajectory, &env, t_knot);
        assert_close("knot position", &k.r_i_m, &Vec3::from(r[i]), 1e-14);
        assert!((k.c_ib - c_ib_from_euler(e[i][0], e[i][1], e[i][2])).norm() < 1e-14);
    }
    for &t_knot in &t[1..t.len() - 1] {
        let before = kin(&trajectory, &env, t_knot - 1e-9);
        let after = kin(&trajectory, &env, t_knot + 1e-9);
        assert!(
            (before.a_i_m_s2 - after.a_i_m_s2).norm() < 1e-6,
            "a jumps at {t_knot}"
        );
        assert!((before.omega_dot_b_rad_s2 - after.omega_dot_b_rad_s2).norm() < 1e-6);
    }
    let inner: Vec<f64> = (1..20).map(|i| 0.35 * i as f64).collect();
    assert_derivatives_consistent(&trajectory, &env, &inner, 1e-6);
    assert!(matches!(
        trajectory.kinematics(&env, 7.01),
        Err(TruthError::TimeOutsideSpan { .. })
    ));
}

#[test]
fn waypoints_reproduce_quadratic_motion_exactly() {
    let t: Vec<f64> = vec![0.0, 0.4, 1.0, 2.2, 3.0];
    let r: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| [1.0 + 2.0 * t - 0.5 * t * t, 3.0 * t * t, -t])
        .collect();
    let e: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| [0.1 * t * t, 0.2 - 0.05 * t, 0.3 * t])
        .collect();
    let env = environment(EarthRotation::OFF);
    let trajectory = Trajectory::Waypoints(Waypoints::new(&t, &r, &e).unwrap());
    for i in 0..=30 {
        let tt = 0.1 * i as f64;
        let k = kin(&trajectory, &env, tt);
        assert_close(
            "r",
            &k.r_i_m,
            &Vec3::new(1.0 + 2.0 * tt - 0.5 * tt * tt, 3.0 * tt * tt, -tt),
            1e-13,
        );
        assert_close("v", &k.v_i_m_s, &Vec3::new(2.0 - tt, 6.0 * tt, -1.0), 1e-13);
        assert_close("a", &k.a_i_m_s2, &Vec3::new(-1.0, 6.0, 0.0), 1e-12);
        let (_, omega, omega_dot) = euler_kinematics(
            Jet::new(0.1 * tt * tt, 0.2 * tt, 0.2),
            Jet::new(0.2 - 0.05 * tt, -0.05, 0.0),
            Jet::new(0.3 * tt, 0.3, 0.0),
        );
        assert_close("omega", &k.omega_b_rad_s, &omega, 1e-13);
        assert_close("omega_dot", &k.omega_dot_b_rad_s2, &omega_dot, 1e-12);
    }
}

#[test]
fn bad_parameters_are_rejected_by_name() {
    let (t, r, e) = knots();
    let too_few = Waypoints::new(&t[..2], &r[..2], &e[..2]);
    assert_eq!(too_few, Err(TruthError::TooFewWaypoints { count: 2 }));
    let mut shuffled = t.clone();
    shuffled.swap(2, 3);
    assert!(matches!(
        Waypoints::new(&shuffled, &r, &e),
        Err(TruthError::NotIncreasing { index: 3, .. })
    ));
    assert!(matches!(
        Waypoints::new(&t, &r[..5], &e),
        Err(TruthError::LengthMismatch {
            argument: "r_i_m",
            ..
        })
    ));
    let mut nan_r = r.clone();
    nan_r[1][2] = f64::NAN;
    assert!(matches!(
        Waypoints::new(&t, &nan_r, &e),
        Err(TruthError::NonFinite {
            argument: "r_i_m",
            ..
        })
    ));
    assert!(matches!(
        Coning::new(-0.1, 1.0),
        Err(TruthError::OutOfRange {
            parameter: "half_angle_rad",
            ..
        })
    ));
    assert!(matches!(
        Coning::new(0.1, f64::INFINITY),
        Err(TruthError::NonFinite {
            argument: "frequency_hz",
            ..
        })
    ));
    assert!(matches!(
        Launch::new(f64::NAN),
        Err(TruthError::NonFinite {
            argument: "azimuth_rad",
            ..
        })
    ));
    let slow = ManoeuvreParameters {
        speed_m_s: 0.0,
        ..Default::default()
    };
    let error = Manoeuvre::new(&slow).unwrap_err();
    assert_eq!(
        error.to_string(),
        "speed_m_s must be positive and finite, got 0 m/s"
    );
    let env = environment(EarthRotation::OFF);
    let coning = Trajectory::Coning(Coning::new(0.1, 1.0).unwrap());
    assert!(matches!(
        coning.sample(&env, f64::NAN),
        Err(TruthError::NonFinite {
            argument: "t_s",
            ..
        })
    ));
}

/// Owned output rows for [`sample_batch`], `n` samples (flags `n_flags`, to test a mismatch).
struct Buffers {
    q: Vec<[f64; 4]>,
    rows: [Vec<[f64; 3]>; 7],
    flags: Vec<u32>,
}

impl Buffers {
    fn new(n: usize, n_flags: usize) -> Self {
        Self {
            q: vec![[0.0; 4]; n],
            rows: core::array::from_fn(|_| vec![[0.0; 3]; n]),
            flags: vec![u32::MAX; n_flags],
        }
    }

    fn run(
        &mut self,
        trajectory: &Trajectory<'_>,
        env: &Environment,
        times: &[f64],
    ) -> Result<(), (usize, TruthError)> {
        let out = TruthBatch::from_rows(
            &mut self.q,
            self.rows.each_mut().map(|row| row.as_mut_slice()),
            &mut self.flags,
        );
        sample_batch(trajectory, env, times, out)
    }
}

#[test]
fn batch_fills_every_row_and_keeps_the_quaternion_continuous() {
    let env = environment(EarthRotation::ON);
    let trajectory = Trajectory::Manoeuvre(default_manoeuvre());
    let times: Vec<f64> = (0..700).map(|i| 290.0 + 0.05 * i as f64).collect();
    let mut buffers = Buffers::new(times.len(), times.len());
    buffers.run(&trajectory, &env, &times).unwrap();
    let q = &buffers.q;
    for (i, &t) in times.iter().enumerate() {
        let sample = trajectory.sample(&env, t).unwrap();
        let quaternion = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[i][0], q[i][1], q[i][2], q[i][3],
        ));
        assert!(
            (quaternion.to_rotation_matrix().into_inner() - sample.kinematics.c_ib).norm() < 1e-13
        );
        assert_eq!(Vec3::from(buffers.rows[6][i]), sample.w_b_m_s2);
        assert_eq!(buffers.flags[i], 0);
        if i > 0 {
            let dot: f64 = q[i].iter().zip(&q[i - 1]).map(|(x, y)| x * y).sum();
            assert!(dot > 0.99, "quaternion sign flipped at row {i}");
        }
    }
    // The launch starts exactly vertical: gimbal lock flagged there only.
    let launch = Trajectory::Launch(Launch::new(0.0).unwrap());
    let mut buffers = Buffers::new(2, 2);
    buffers.run(&launch, &env, &[0.0, 1.0]).unwrap();
    assert_eq!(buffers.flags, [flags::GIMBAL_LOCK, 0]);
    let error = Buffers::new(2, 1)
        .run(&launch, &env, &[0.0, 1.0])
        .unwrap_err();
    assert_eq!(
        error,
        (
            0,
            TruthError::LengthMismatch {
                argument: "flags",
                len: 1,
                expected: 2
            }
        )
    );
}

proptest! {
    #[test]
    fn euler_angles_round_trip(yaw in -3.1f64..3.1, pitch in -1.5f64..1.5, roll in -3.1f64..3.1) {
        let c = c_ib_from_euler(yaw, pitch, roll);
        prop_assert!((c * c.transpose() - Mat3::identity()).norm() < 1e-14);
        let [y, p, r] = euler_from_c_ib(&c).to_array();
        prop_assert!((y - yaw).abs() < 1e-12 && (p - pitch).abs() < 1e-12 && (r - roll).abs() < 1e-12);
    }

    #[test]
    fn euler_kinematics_match_finite_differences(
        angles in prop::array::uniform3(-1.4f64..1.4),
        rates in prop::array::uniform3(-2.0f64..2.0),
        accels in prop::array::uniform3(-2.0f64..2.0),
    ) {
        // Angles quadratic in time: a(t) = a₀ + ȧ t + ä t²/2, differentiated numerically at t = 0.
        let at = |t: f64| {
            let jet = |i: usize| Jet::new(angles[i] + rates[i] * t + 0.5 * accels[i] * t * t, rates[i] + accels[i] * t, accels[i]);
            euler_kinematics(jet(0), jet(1), jet(2))
        };
        let h = 1e-5;
        let (c, omega, omega_dot) = at(0.0);
        let skew = -(at(h).0 - at(-h).0) / (2.0 * h) * c.transpose();
        let omega_fd = Vec3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
        prop_assert!((omega_fd - omega).norm() < 1e-8, "{omega_fd:?} vs {omega:?}");
        let omega_dot_fd = (at(h).1 - at(-h).1) / (2.0 * h);
        prop_assert!((omega_dot_fd - omega_dot).norm() < 1e-8, "{omega_dot_fd:?} vs {omega_dot:?}");
    }
}

proptest! {
    #[test]
    fn random_waypoints_pass_through_their_knots_with_continuous_acceleration(
        steps in prop::collection::vec(0.1f64..2.0, 3..9),
        seed_values in prop::collection::vec(-50.0f64..50.0, 60),
    ) {
        let mut t_s = vec![0.0];
        for step in &steps {
            t_s.push(t_s[t_s.len() - 1] + step);
        }
        let n = t_s.len();
        let r: Vec<[f64; 3]> = (0..n).map(|i| [seed_values[i], seed_values[i + 10], seed_values[i + 20]]).collect();
        let e: Vec<[f64; 3]> = (0..n).map(|i| [seed_values[i + 30] / 50.0, seed_values[i + 40] / 50.0, seed_values[i + 50] / 50.0]).collect();
        let env = environment(EarthRotation::OFF);
        let trajectory = Trajectory::Waypoints(Waypoints::new(&t_s, &r, &e).unwrap());
        for i in 0..n {
            let k = kin(&trajectory, &env, t_s[i]);
            prop_assert!((k.r_i_m - Vec3::from(r[i])).amax() < 1e-12);
            prop_assert!((k.c_ib - c_ib_from_euler(e[i][0], e[i][1], e[i][2])).amax() < 1e-12);
            if i > 0 && i < n - 1 {
                // Left and right limits at an interior knot: the quintic pieces share a, ω̇
                // exactly, so the one-sided values differ only by ε = 1e-10 s times the jerk (below
                // 1e5 m/s³ for knots 0.1 s apart moving 100 m).
                let (left, right) = (kin(&trajectory, &env, t_s[i] - 1e-10), kin(&trajectory, &env, t_s[i] + 1e-10));
                prop_assert!((left.a_i_m_s2 - right.a_i_m_s2).amax() < 1e-4 * (1.0 + left.a_i_m_s2.amax()));
                prop_assert!((left.omega_dot_b_rad_s2 - right.omega_dot_b_rad_s2).amax() < 1e-4 * (1.0 + left.omega_dot_b_rad_s2.amax()));
            }
        }
    }
}
