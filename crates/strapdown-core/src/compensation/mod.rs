//! Blocks 1 and 2: the kinematic-algorithmic recovery of the body rate ω, its derivative ω̇ and
//! the apparent acceleration W from the deflection angles β and φ (spec section 4).
//!
//! Three [`Level`]s of instrument model are inverted:
//!
//! | level | gyros | accelerometers |
//! |---|---|---|
//! | `naive` | ω_i = C β / H | W_i = k_Y φ / (m L) |
//! | `paper` | H(ω_i cos β + ω_j sin β) + Q[…] = C β + B ω̇_k (eq. 3) | m L (W_i cos φ + W_j sin φ) = k_Y φ + I ω̇_k (eq. 4) |
//! | `full` | adds b β̇ + B β̈ | adds k_D φ̇ + I φ̈ + Q_co sgn φ̇ − D[(ω_j² − ω_i²) sin φ cos φ + ω_i ω_j cos 2φ] |
//!
//! The code is split by block: `gyros.rs` (block 1: ω and ω̇), `accelerometers.rs` (block 2:
//! W), [`stencil`] (the derivatives), `streaming.rs` (the [`StreamingCompensator`] that drives
//! a sample through them) and `batch.rs` ([`recover`] over slices).
//!
//! **Gyros.** The three gyro equations are solved together for ω by Newton's method from the
//! solution of their linear part, which has the same closed form as the accelerometers' (below;
//! determinant H_X H_Y H_Z (cX cY cZ + sX sY sZ)).
//!
//! **ω̇.** It enters only through the small term B ω̇_k (B/H ≈ 2e-4 s). Integrating the
//! equations for ω̇ (the paper's eq. 5) is unstable; instead ω⁽⁰⁾, the solution without the
//! B ω̇ term, goes through one five-point stencil, which gives ω̇⁽⁰⁾ and ω̈⁽⁰⁾ (and β̇). With J
//! the Jacobian of the gyro equations, the B ω̇ term moves ω by δ = J⁻¹ B ω̇⁽⁰⁾ to first order,
//! and its derivative follows from J δ = B ω̇⁽⁰⁾ by the product rule:
//! δ̇ = J⁻¹ (B ω̈⁽⁰⁾ − J̇ δ), with J̇ in closed form from β̇ and ω̇⁽⁰⁾. Then ω̇ = ω̇⁽⁰⁾ + δ̇ and
//! ω is the solution with B ω̇. A stencil is a finite impulse response (no feedback), so the
//! estimate is stable at every sampling rate. With A ≈ B/H the error left in ω̇ is of order
//! A² d³ω/dt³ (plus (Q/H) A² ω̇ ω̈ from the nonlinearity) and in ω of order A³ d³ω/dt³, far
//! below the solver precision on smooth motion; both vanish for quadratic motion.
//!
//! **Accelerometers.** With P_k the instrument's modelled torque over m L, the three equations are
//! linear in W and solved in closed form (Δ = cX cY cZ + sX sY sZ of φ).
//!
//! **Derivatives of the angles** (`full`) come from the same five-point stencils
//! ([`stencil`]), whose nodes are spread over several samples above 10 kHz so round-off in β̈
//! stays small. The [`StreamingCompensator`] has a fixed latency of 2·stride samples per
//! differentiation stage ([`latency_samples`]): up to 10 kHz 2 (`naive`, whose ω̇ is the
//! derivative of its ω, and `paper`) and 4 (`full`, which first differentiates the angles)
//! samples. The first and last 2·stride samples of every stage use one-sided stencils (flag
//! `EDGE_WINDOW`). The batch [`recover`] runs the streaming compensator, so both give the same
//! numbers.
//!
//! **Flags.** `SATURATED` (an angle within [`STOP_TOLERANCE`] of its stop or beyond, or one
//! within the stencils' reach), `SINGULAR` (gyro determinant or Δ
//! below [`SINGULARITY_TOLERANCE`]; outputs NaN), `NOT_CONVERGED` (Newton), `INVALID_INPUT`
//! (a NaN angle or a bad time stamp in the stencil; outputs NaN), `FRICTION_BAND` (at `full`, a
//! pendulum with Q_co > 0 stuck, |φ̇| below the node spacing times Q_co/I, or a stuck one within
//! the stencils' reach, where they straddle the jump of φ̈ by Q_co/I when friction grips: the
//! friction torque is anywhere in ±Q_co, so W along its input axis is known only to about
//! ±Q_co/(m L), spread a little by the coupling of the three equations (at most 1.04 Q_co/(m L)
//! on simulated stick-slip in the tests); the value given is the band's centre), `EDGE_WINDOW`.

mod accelerometers;
mod batch;
mod gyros;
pub mod stencil;
mod streaming;

pub use crate::sensors::Level;
pub use batch::{recover, recover_part, sample_interval, RecoveredSlices};
pub use streaming::StreamingCompensator;

use crate::sensors::SensorError;
use crate::Vec3;
use stencil::stride_for;
use thiserror::Error;

/// Gyro determinant factor |cX cY cZ + sX sY sZ| and accelerometer Δ below which a sample is
/// flagged `SINGULAR`: the solve would amplify errors in the angles more than a millionfold.
pub const SINGULARITY_TOLERANCE: f64 = 1e-6;
/// Relative tolerance of the final gyro solve: ω to 1e-14 (1 + |ω|) rad/s.
pub const FINAL_TOLERANCE: f64 = 1e-14;
/// Relative tolerance of the provisional solve ω⁽⁰⁾, which only feeds the small B ω̇ term
/// through a derivative: its error, smooth in time, changes ω̇ by far less than the stencils do.
pub const PROVISIONAL_TOLERANCE: f64 = 1e-12;
/// Newton iterations allowed before a sample is flagged `NOT_CONVERGED`.
pub const MAX_NEWTON_ITERATIONS: usize = 12;
/// Relative distance from a stop within which an angle counts as at the stop (`SATURATED`): an
/// angle held at the stop and read with noise stays flagged. 5e-5 rad on the paper's 0.5 rad
/// gyro stops, 50 times the pick-off noise of `docs/results`' inaccurate instruments.
pub const STOP_TOLERANCE: f64 = 1e-4;
/// Relative tolerance on the sampling interval before a time stamp counts as uneven.
pub const INTERVAL_TOLERANCE: f64 = 1e-6;

/// Latency (samples) of a [`StreamingCompensator`] at `level` for samples `sample_interval_s`
/// apart: 2·stride per differentiation stage, stride = [`stencil::stride_for`] (1 up to 10 kHz,
/// so 2, 2 or 4 samples; at 100 kHz 20, 20 or 40 samples, i.e. 0.2–0.4 ms).
pub fn latency_samples(level: Level, sample_interval_s: f64) -> usize {
    stages(level) * stencil::HALF_WIDTH * stride_for(sample_interval_s)
}

/// Differentiation stages of the streaming compensator at `level`: one for ω⁽⁰⁾ (at `naive`,
/// ω), and at `full` one before it for the angles.
const fn stages(level: Level) -> usize {
    match level {
        Level::Naive | Level::Paper => 1,
        Level::Full => 2,
    }
}

/// Why a compensation was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum CompensationError {
    /// The sensor block is invalid.
    #[error(transparent)]
    Sensor(#[from] SensorError),
    /// The sampling interval is not a positive finite duration.
    #[error("sample_interval_s must be positive and finite, got {value_s} s")]
    BadSampleInterval {
        /// The offending interval (s).
        value_s: f64,
    },
    /// A time stamp is NaN or infinite.
    #[error("t_s[{index}] must be finite, got {value_s} s")]
    NonFiniteTime {
        /// Index of the sample.
        index: usize,
        /// The offending time stamp (s).
        value_s: f64,
    },
    /// Time stamps that do not increase.
    #[error("t_s must increase strictly: t_s[{index}] = {t_s} s follows {previous_s} s")]
    NotIncreasing {
        /// Index of the sample.
        index: usize,
        /// Its time stamp (s).
        t_s: f64,
        /// The one before (s).
        previous_s: f64,
    },
    /// Time stamps that are not evenly spaced.
    #[error("t_s must be evenly spaced: t_s[{index}] - t_s[{previous}] = {interval_s} s, the mean interval is {expected_s} s", previous = .index.saturating_sub(1))]
    UnevenTime {
        /// Index of the sample.
        index: usize,
        /// The interval ending there (s).
        interval_s: f64,
        /// The mean interval of the run (s).
        expected_s: f64,
    },
    /// Arrays of different lengths.
    #[error("{argument} has {len} samples but {expected} are needed")]
    LengthMismatch {
        /// The argument's name.
        argument: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A part of a run that does not lie inside its window, or a window beyond the run.
    #[error("recover_part: keep {keep_start}..{keep_end} must lie inside window {window_start}..{window_end}, inside 0..{len}")]
    BadPart {
        /// Start of the kept samples.
        keep_start: usize,
        /// End of the kept samples (exclusive).
        keep_end: usize,
        /// Start of the window.
        window_start: usize,
        /// End of the window (exclusive).
        window_end: usize,
        /// Samples in the run.
        len: usize,
    },
}

/// One recovered sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CompensatedSample {
    /// Time stamp of the sample (s).
    pub t_s: f64,
    /// Body rate ω (rad/s), body axes.
    pub omega_b_rad_s: Vec3,
    /// Its derivative ω̇ (rad/s²), body axes.
    pub omega_dot_b_rad_s2: Vec3,
    /// Apparent acceleration (specific force) W of the block's reference point (m/s²), body axes.
    pub w_b_m_s2: Vec3,
    /// Bits of [`crate::flags`].
    pub flags: u32,
}

/// The solution x of the three equations c_k x_i + s_k x_j = p_k (k = 0, 1, 2; (i, j) =
/// [`input_and_third_axis`](crate::sensors::input_and_third_axis)`(k)`), the form both triads'
/// equations take: with determinant Δ = c_0 c_1 c_2 + s_0 s_1 s_2, or `None` when Δ is not
/// finite or |Δ| is below [`SINGULARITY_TOLERANCE`].
#[inline(always)]
fn cross_coupled_solve(c: &Vec3, s: &Vec3, p: &Vec3) -> Option<Vec3> {
    let delta = c.x * c.y * c.z + s.x * s.y * s.z;
    if !(delta.is_finite() && delta.abs() >= SINGULARITY_TOLERANCE) {
        return None;
    }
    Some(
        Vec3::new(
            c.x * c.y * p.z + (s.x * s.z * p.y - s.z * c.y * p.x),
            s.x * s.y * p.z + (c.y * c.z * p.x - s.x * c.z * p.y),
            (s.y * s.z * p.x + c.x * c.z * p.y) - c.x * s.y * p.z,
        ) * (1.0 / delta),
    )
}
