//! The truth trajectories drive the sensor block's forward model, and the inversion returns the
//! truth: the `full` level to the precision of the forward integration and its derivative
//! stencils, `naive` with the methodological error that the paper's method removes. This ties
//! the reference motions to the sensor branch's physics on motions with rolls, turns and the
//! launch's growing specific force.

mod common;

use strapdown_core::compensation::Level;
use strapdown_core::earth::{EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite};
use strapdown_core::flags;
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::truth::{
    Environment, Launch, Manoeuvre, ManoeuvreParameters, Trajectory, TruthSample,
};
use strapdown_core::Vec3;

fn environment() -> Environment {
    let ellipsoid = Ellipsoid::krasovsky_triaxial();
    Environment {
        site: LaunchSite::new(50f64.to_radians(), 36.25f64.to_radians(), &ellipsoid).unwrap(),
        rotation: EarthRotation::ON,
        gravity: GravityField::new(GravityModel::MacCullagh, 0.0).unwrap(),
    }
}

/// Largest errors (ω in rad/s, W in m/s²) of recovering the truth over `[start_s, start_s + 2]`
/// at 1 kHz with `level`, skipping the samples whose derivative stencils are one-sided.
fn round_trip(trajectory: &Trajectory<'_>, start_s: f64, level: Level) -> (f64, f64) {
    let env = environment();
    let truth = |t: f64| -> TruthSample { trajectory.sample(&env, t).expect("inside the span") };
    let motion = |t: f64| {
        let sample = truth(t);
        Motion {
            omega_b_rad_s: sample.kinematics.omega_b_rad_s,
            omega_dot_b_rad_s2: sample.kinematics.omega_dot_b_rad_s2,
            w_b_m_s2: sample.w_b_m_s2,
        }
    };
    let n = 2001;
    let t_s: Vec<f64> = (0..n).map(|i| start_s + i as f64 * 1e-3).collect();
    let block = SensorBlock::paper();
    let (beta, phi, sensor_flags) = common::forward_angles(&block, Level::Full, &motion, &t_s);
    assert!(sensor_flags.iter().all(|&f| f == 0), "a sensor saturated");
    let common::Recovered {
        omega,
        w,
        flags: recovered_flags,
        ..
    } = common::recovered(&block, level, &t_s, &beta, &phi);
    let mut worst = (0.0_f64, 0.0_f64);
    for (index, &t) in t_s.iter().enumerate() {
        if recovered_flags[index] & flags::EDGE_WINDOW != 0 {
            continue;
        }
        assert_eq!(recovered_flags[index], 0, "sample {index}");
        let sample = truth(t);
        worst.0 = worst
            .0
            .max((Vec3::from(omega[index]) - sample.kinematics.omega_b_rad_s).amax());
        worst.1 = worst.1.max((Vec3::from(w[index]) - sample.w_b_m_s2).amax());
    }
    worst
}

#[test]
fn full_compensation_recovers_the_truth_and_naive_does_not() {
    let manoeuvre = Trajectory::Manoeuvre(Manoeuvre::new(&ManoeuvreParameters::default()).unwrap());
    let launch = Trajectory::Launch(Launch::new(0.3).unwrap());
    // The manoeuvre window holds the start of the aileron roll (300 s); the launch window the
    // steepest part of the pitch-over.
    for (name, trajectory, start_s) in [("manoeuvre", &manoeuvre, 298.0), ("launch", &launch, 40.0)]
    {
        let (full_omega, full_w) = round_trip(trajectory, start_s, Level::Full);
        let (naive_omega, naive_w) = round_trip(trajectory, start_s, Level::Naive);
        println!(
            "{name}: full |ω err| {full_omega:.2e} rad/s, |W err| {full_w:.2e} m/s²; naive {naive_omega:.2e} rad/s, {naive_w:.2e} m/s²"
        );
        assert!(
            full_omega < 1e-7 && full_w < 1e-5,
            "{name}: full {full_omega:e}, {full_w:e}"
        );
        assert!(naive_omega > 100.0 * full_omega && naive_w > 100.0 * full_w);
    }
}
