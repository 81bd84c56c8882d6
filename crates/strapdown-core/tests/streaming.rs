//! The streaming compensator against the batch call, its latency, ω̇ on quadratic motion, and
//! the forward model's independence of the output rate (spec sections 4 and 11).

mod common;

use proptest::prelude::*;
use strapdown_core::compensation::{
    latency_samples, recover_part, sample_interval, Level, RecoveredSlices, StreamingCompensator,
};
use strapdown_core::flags;
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::Vec3;

fn table2(t: f64) -> ([f64; 3], [f64; 3]) {
    (
        [
            0.1 * (0.8 * t).sin(),
            0.07 * t.sin(),
            0.13 * (0.2 * t).sin(),
        ],
        [
            0.05 * (2.0 * t).sin(),
            0.1 * (1.1 * t).sin(),
            (0.6 * t).sin(),
        ],
    )
}

fn angles(
    block: &SensorBlock,
    physics: Level,
    motion: &impl Fn(f64) -> Motion,
    t_s: &[f64],
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let (beta, phi, _) = common::forward_angles(block, physics, motion, t_s);
    (beta, phi)
}

#[test]
fn streaming_gives_the_batch_numbers_with_the_documented_latency() {
    let block = SensorBlock::paper();
    for rate_hz in [1000.0, 100_000.0] {
        let n = 400;
        let t_s: Vec<f64> = (0..n).map(|i| 2.0 + i as f64 / rate_hz).collect();
        let (beta, phi): (Vec<_>, Vec<_>) = t_s.iter().map(|&t| table2(t)).unzip();
        for level in Level::ALL {
            let common::Recovered {
                omega,
                omega_dot,
                w,
                flags: sample_flags,
            } = common::recovered(&block, level, &t_s, &beta, &phi);
            // The batch call uses the mean interval of the stamps; so must the stream.
            let interval_s = sample_interval(&t_s).expect("even stamps");
            let mut compensator =
                StreamingCompensator::new(&block, level, interval_s).expect("valid block");
            let latency = compensator.latency_samples();
            assert_eq!(latency, latency_samples(level, 1.0 / rate_hz));
            // One stencil stage for ω⁽⁰⁾, and at `full` one before it for the angles.
            let stages = if level == Level::Full { 2 } else { 1 };
            let expected_latency = stages * 2 * if rate_hz > 1e4 { 10 } else { 1 };
            assert_eq!(latency, expected_latency);
            let mut out = Vec::new();
            for index in 0..n {
                let sample = compensator.push(t_s[index], &beta[index].into(), &phi[index].into());
                match sample {
                    None => assert!(index < latency),
                    Some(sample) => {
                        // Sample index − latency comes out with sample index.
                        assert_eq!(sample.t_s, t_s[index - latency]);
                        out.push(sample);
                    }
                }
            }
            while let Some(sample) = compensator.finish() {
                out.push(sample);
            }
            assert_eq!(out.len(), n);
            for (index, sample) in out.iter().enumerate() {
                assert_eq!(<[f64; 3]>::from(sample.omega_b_rad_s), omega[index]);
                assert_eq!(
                    <[f64; 3]>::from(sample.omega_dot_b_rad_s2),
                    omega_dot[index]
                );
                assert_eq!(<[f64; 3]>::from(sample.w_b_m_s2), w[index]);
                assert_eq!(sample.flags, sample_flags[index]);
                let edge = index < latency || index >= n - latency;
                assert_eq!(sample.flags & flags::EDGE_WINDOW != 0, edge, "{index}");
            }
            // The compensator is ready for a new run after `finish`.
            assert!(compensator
                .push(t_s[0], &beta[0].into(), &phi[0].into())
                .is_none());
        }
    }
}

/// A run split into parts that overlap by one latency gives the whole run's numbers, bit for bit.
#[test]
fn parts_with_one_latency_of_overlap_reproduce_the_whole_run() {
    let block = SensorBlock::paper();
    let n = 1000;
    let t_s: Vec<f64> = (0..n).map(|i| i as f64 / 20_000.0).collect();
    let (mut beta, phi): (Vec<_>, Vec<_>) = t_s.iter().map(|&t| table2(t + 1.0)).unzip();
    beta[333][1] = f64::NAN;
    let interval_s = sample_interval(&t_s).expect("even");
    for level in Level::ALL {
        let run = |window: core::ops::Range<usize>, keep: core::ops::Range<usize>| {
            let m = keep.len();
            let (mut omega, mut omega_dot, mut w, mut sample_flags) = (
                vec![[0.0; 3]; m],
                vec![[0.0; 3]; m],
                vec![[0.0; 3]; m],
                vec![0; m],
            );
            recover_part(
                &block,
                level,
                interval_s,
                (&t_s, &beta, &phi),
                window,
                keep,
                RecoveredSlices {
                    omega_b_rad_s: &mut omega,
                    omega_dot_b_rad_s2: &mut omega_dot,
                    w_b_m_s2: &mut w,
                    flags: &mut sample_flags,
                },
            )
            .expect("valid part");
            (omega, omega_dot, w, sample_flags)
        };
        let whole = run(0..n, 0..n);
        let overlap = latency_samples(level, interval_s);
        for (start, end) in [(0_usize, 330_usize), (330, 337), (337, 1000)] {
            let window = start.saturating_sub(overlap)..(end + overlap).min(n);
            let part = run(window, start..end);
            for row in 0..end - start {
                let same = |a: [f64; 3], b: [f64; 3]| {
                    a.iter()
                        .zip(b)
                        .all(|(x, y)| x == &y || (x.is_nan() && y.is_nan()))
                };
                assert!(same(part.0[row], whole.0[start + row]), "{level:?} {row}");
                assert!(same(part.1[row], whole.1[start + row]));
                assert!(same(part.2[row], whole.2[start + row]));
                assert_eq!(part.3[row], whole.3[start + row]);
            }
        }
    }
}

/// ω quadratic in time: the ω̇ estimate is exact to the solver precision (spec section 4).
#[test]
fn omega_dot_is_exact_for_quadratic_motion() {
    let block = SensorBlock::paper();
    let motion = |t: f64| Motion {
        omega_b_rad_s: Vec3::new(
            0.1 + 0.2 * t - 0.05 * t * t,
            -0.3 + 0.1 * t * t,
            0.2 - 0.4 * t,
        ),
        omega_dot_b_rad_s2: Vec3::new(0.2 - 0.1 * t, 0.2 * t, -0.4),
        w_b_m_s2: Vec3::new(9.8, 0.5 * t, -1.0 + 0.2 * t * t),
    };
    for rate_hz in [100.0, 1000.0, 100_000.0] {
        let n = 600;
        let t_s: Vec<f64> = (0..n).map(|i| i as f64 / rate_hz).collect();
        let (beta, phi) = angles(&block, Level::Paper, &motion, &t_s);
        let mut compensator =
            StreamingCompensator::new(&block, Level::Paper, 1.0 / rate_hz).expect("valid");
        let (mut worst_omega, mut worst_omega_dot) = (0.0_f64, 0.0_f64);
        for index in 0..n {
            if let Some(sample) =
                compensator.push(t_s[index], &beta[index].into(), &phi[index].into())
            {
                if sample.flags == 0 {
                    let truth = motion(sample.t_s);
                    worst_omega_dot = worst_omega_dot
                        .max((sample.omega_dot_b_rad_s2 - truth.omega_dot_b_rad_s2).amax());
                    worst_omega =
                        worst_omega.max((sample.omega_b_rad_s - truth.omega_b_rad_s).amax());
                }
            }
        }
        println!("{rate_hz} Hz: |ω error| {worst_omega:.1e} rad/s, |ω̇ error| {worst_omega_dot:.1e} rad/s²");
        // What is left comes from the variation of the gyro Jacobian with β along the motion.
        assert!(worst_omega < 1e-12, "{rate_hz} Hz: {worst_omega:e}");
        assert!(worst_omega_dot < 1e-8, "{rate_hz} Hz: {worst_omega_dot:e}");
    }
}

#[test]
fn full_forward_model_does_not_depend_on_the_output_rate() {
    let block = SensorBlock::paper();
    let motion = |t: f64| Motion {
        omega_b_rad_s: Vec3::new(0.3 * (0.8 * t).sin(), 0.2 * (1.1 * t).cos(), 0.1),
        omega_dot_b_rad_s2: Vec3::new(0.24 * (0.8 * t).cos(), -0.22 * (1.1 * t).sin(), 0.0),
        w_b_m_s2: Vec3::new(9.8 + (3.0 * t).sin(), (2.0 * t).cos(), -1.0),
    };
    let fine: Vec<f64> = (0..2001).map(|i| i as f64 / 1000.0).collect();
    let coarse: Vec<f64> = fine.iter().step_by(8).copied().collect();
    let (beta_fine, phi_fine) = angles(&block, Level::Full, &motion, &fine);
    let (beta_coarse, phi_coarse) = angles(&block, Level::Full, &motion, &coarse);
    for (index, fine_index) in (0..fine.len()).step_by(8).enumerate() {
        for axis in 0..3 {
            assert!((beta_coarse[index][axis] - beta_fine[fine_index][axis]).abs() < 1e-12);
            assert!((phi_coarse[index][axis] - phi_fine[fine_index][axis]).abs() < 1e-11);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any constant motion inside the stops round-trips through the paper physics and the paper
    /// inversion to solver precision.
    #[test]
    fn constant_motion_round_trips_at_paper_level(
        omega in prop::array::uniform3(-3.0_f64..3.0),
        w in prop::array::uniform3(-15.0_f64..15.0),
    ) {
        let block = SensorBlock::paper();
        let motion = |_t: f64| Motion {
            omega_b_rad_s: Vec3::from(omega),
            omega_dot_b_rad_s2: Vec3::zeros(),
            w_b_m_s2: Vec3::from(w),
        };
        let t_s: Vec<f64> = (0..12).map(|i| i as f64 * 1e-3).collect();
        let (beta, phi) = angles(&block, Level::Paper, &motion, &t_s);
        let mut compensator = StreamingCompensator::new(&block, Level::Paper, 1e-3).expect("valid");
        let mut outputs = Vec::new();
        for index in 0..t_s.len() {
            outputs.extend(compensator.push(t_s[index], &beta[index].into(), &phi[index].into()));
        }
        while let Some(sample) = compensator.finish() {
            outputs.push(sample);
        }
        prop_assert_eq!(outputs.len(), t_s.len());
        for sample in outputs {
            prop_assert!((sample.omega_b_rad_s - Vec3::from(omega)).amax() < 1e-11);
            prop_assert!((sample.w_b_m_s2 - Vec3::from(w)).amax() < 1e-10);
            prop_assert!(sample.omega_dot_b_rad_s2.amax() < 1e-9);
        }
    }
}
