//! The batch form of blocks 1 and 2 (spec section 4): [`recover`] runs a
//! [`StreamingCompensator`] over a whole run held in slices, so it gives the streaming numbers;
//! [`recover_part`] does it for part of a run, so that a long run can be split between threads.

use super::INTERVAL_TOLERANCE;
use super::{CompensatedSample, CompensationError, StreamingCompensator};
use crate::sensors::{Level, SensorBlock};
use crate::Vec3;

fn to_array(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Output slices of [`recover`], one row per sample.
#[derive(Debug)]
pub struct RecoveredSlices<'a> {
    /// ω (rad/s), body axes.
    pub omega_b_rad_s: &'a mut [[f64; 3]],
    /// ω̇ (rad/s²), body axes.
    pub omega_dot_b_rad_s2: &'a mut [[f64; 3]],
    /// W (m/s²), body axes.
    pub w_b_m_s2: &'a mut [[f64; 3]],
    /// Bits of [`crate::flags`].
    pub flags: &'a mut [u32],
}

/// The mean sampling interval of `t_s` (s), after checking that the stamps are finite, strictly
/// increasing and evenly spaced (within [`INTERVAL_TOLERANCE`]). One sample gives 1 s, which then
/// matters to nothing.
pub fn sample_interval(t_s: &[f64]) -> Result<f64, CompensationError> {
    for (index, &value_s) in t_s.iter().enumerate() {
        if !value_s.is_finite() {
            return Err(CompensationError::NonFiniteTime { index, value_s });
        }
    }
    let n = t_s.len();
    if n < 2 {
        return Ok(1.0);
    }
    let expected_s = (t_s[n - 1] - t_s[0]) / (n - 1) as f64;
    for index in 1..n {
        let interval_s = t_s[index] - t_s[index - 1];
        if interval_s <= 0.0 {
            return Err(CompensationError::NotIncreasing {
                index,
                t_s: t_s[index],
                previous_s: t_s[index - 1],
            });
        }
        if (interval_s - expected_s).abs() > INTERVAL_TOLERANCE * expected_s {
            return Err(CompensationError::UnevenTime {
                index,
                interval_s,
                expected_s,
            });
        }
    }
    Ok(expected_s)
}

/// Batch recovery of ω, ω̇ and W at `level` from the angles sampled at `t_s` (s; strictly
/// increasing, evenly spaced): `beta_rad`, `phi_rad` (N rows, by body axis, rad). Writes N rows
/// into `out`. Runs a [`StreamingCompensator`] over the samples, so it gives the same numbers.
pub fn recover(
    block: &SensorBlock,
    level: Level,
    t_s: &[f64],
    beta_rad: &[[f64; 3]],
    phi_rad: &[[f64; 3]],
    out: RecoveredSlices<'_>,
) -> Result<(), CompensationError> {
    let n = t_s.len();
    recover_part(
        block,
        level,
        sample_interval(t_s)?,
        (t_s, beta_rad, phi_rad),
        0..n,
        0..n,
        out,
    )
}

/// [`recover`] over part of a run, so that a long run can be split between threads: the samples
/// `window` of `(t_s, beta_rad, phi_rad)` go through a compensator for `sample_interval_s` (the
/// whole run's, from [`sample_interval`]) and the outputs of the samples `keep` (inside
/// `window`) are written to `out` (`keep.len()` rows). A kept sample at least
/// [`latency_samples`](super::latency_samples) away from both ends of `window` (or at an end of
/// the run) gets exactly the numbers of the whole-run call: the compensation has no memory
/// beyond its stencils.
pub fn recover_part(
    block: &SensorBlock,
    level: Level,
    sample_interval_s: f64,
    (t_s, beta_rad, phi_rad): (&[f64], &[[f64; 3]], &[[f64; 3]]),
    window: core::ops::Range<usize>,
    keep: core::ops::Range<usize>,
    out: RecoveredSlices<'_>,
) -> Result<(), CompensationError> {
    let n = t_s.len();
    let lengths = [
        ("beta_rad", beta_rad.len(), n),
        ("phi_rad", phi_rad.len(), n),
        ("omega_b_rad_s", out.omega_b_rad_s.len(), keep.len()),
        (
            "omega_dot_b_rad_s2",
            out.omega_dot_b_rad_s2.len(),
            keep.len(),
        ),
        ("w_b_m_s2", out.w_b_m_s2.len(), keep.len()),
        ("flags", out.flags.len(), keep.len()),
    ];
    for (argument, len, expected) in lengths {
        if len != expected {
            return Err(CompensationError::LengthMismatch {
                argument,
                len,
                expected,
            });
        }
    }
    if !(window.start <= keep.start && keep.end <= window.end && window.end <= n) {
        return Err(CompensationError::BadPart {
            keep_start: keep.start,
            keep_end: keep.end,
            window_start: window.start,
            window_end: window.end,
            len: n,
        });
    }
    let mut compensator = StreamingCompensator::new(block, level, sample_interval_s)?;
    let mut index = window.start;
    let mut write = |sample: CompensatedSample| {
        if keep.contains(&index) {
            let row = index - keep.start;
            out.omega_b_rad_s[row] = to_array(&sample.omega_b_rad_s);
            out.omega_dot_b_rad_s2[row] = to_array(&sample.omega_dot_b_rad_s2);
            out.w_b_m_s2[row] = to_array(&sample.w_b_m_s2);
            out.flags[row] = sample.flags;
        }
        index += 1;
    };
    for sample in window.start..window.end {
        let (beta, phi) = (Vec3::from(beta_rad[sample]), Vec3::from(phi_rad[sample]));
        if let Some(out) = compensator.push(t_s[sample], &beta, &phi) {
            write(out);
        }
    }
    while let Some(sample) = compensator.finish() {
        write(sample);
    }
    Ok(())
}
