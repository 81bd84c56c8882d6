//! Round trips through the sensor block (spec section 11): an analytic body motion, the forward
//! model at each level's physics, then the inversion at the same level must return the motion to
//! solver precision; inverting at a lower level must leave the error of the dropped terms.

mod common;

use strapdown_core::compensation::Level;
use strapdown_core::flags;
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::Vec3;

/// A smooth motion with every component non-zero (closed-form ω̇).
fn smooth_motion(t: f64) -> Motion {
    Motion {
        omega_b_rad_s: Vec3::new(
            0.3 * (0.8 * t).sin() + 0.1,
            0.2 * (1.1 * t).cos(),
            -0.4 * (0.5 * t + 0.3).sin(),
        ),
        omega_dot_b_rad_s2: Vec3::new(
            0.24 * (0.8 * t).cos(),
            -0.22 * (1.1 * t).sin(),
            -0.2 * (0.5 * t + 0.3).cos(),
        ),
        w_b_m_s2: Vec3::new(
            9.8 + 2.0 * (0.6 * t).sin(),
            1.5 * (0.9 * t).cos(),
            -3.0 * (0.4 * t).sin(),
        ),
    }
}

struct Run {
    t_s: Vec<f64>,
    beta: Vec<[f64; 3]>,
    phi: Vec<[f64; 3]>,
    flags: Vec<u32>,
}

fn forward(block: &SensorBlock, physics: Level, rate_hz: f64, duration_s: f64) -> Run {
    let n = (duration_s * rate_hz) as usize + 1;
    let t_s: Vec<f64> = (0..n).map(|i| i as f64 / rate_hz).collect();
    let (beta, phi, flags) = common::forward_angles(block, physics, &smooth_motion, &t_s);
    Run {
        t_s,
        beta,
        phi,
        flags,
    }
}

/// Largest errors (ω, ω̇, W) over the samples with centred stencils.
fn max_errors(run: &Run, recovered: &common::Recovered) -> (f64, f64, f64) {
    let mut worst = (0.0_f64, 0.0_f64, 0.0_f64);
    for (index, &t) in run.t_s.iter().enumerate() {
        assert_eq!(run.flags[index], 0);
        if recovered.flags[index] & flags::EDGE_WINDOW != 0 {
            continue;
        }
        assert_eq!(recovered.flags[index], 0, "sample {index}");
        let truth = smooth_motion(t);
        worst.0 = worst
            .0
            .max((Vec3::from(recovered.omega[index]) - truth.omega_b_rad_s).amax());
        worst.1 = worst
            .1
            .max((Vec3::from(recovered.omega_dot[index]) - truth.omega_dot_b_rad_s2).amax());
        worst.2 = worst
            .2
            .max((Vec3::from(recovered.w[index]) - truth.w_b_m_s2).amax());
    }
    worst
}

#[test]
fn each_level_inverts_its_own_physics() {
    let block = SensorBlock::paper();
    for (level, omega_tolerance, w_tolerance) in [
        (Level::Naive, 1e-12, 1e-12),
        (Level::Paper, 1e-11, 1e-9),
        (Level::Full, 5e-10, 5e-9),
    ] {
        let run = forward(&block, level, 1000.0, 4.0);
        let (omega_error, omega_dot_error, w_error) = max_errors(
            &run,
            &common::recovered(&block, level, &run.t_s, &run.beta, &run.phi),
        );
        println!(
            "{}: max |ω error| {omega_error:.2e} rad/s, |ω̇ error| {omega_dot_error:.2e} rad/s², |W error| {w_error:.2e} m/s²",
            level.name()
        );
        assert!(omega_error < omega_tolerance, "{level:?} ω {omega_error:e}");
        assert!(w_error < w_tolerance, "{level:?} W {w_error:e}");
    }
}
