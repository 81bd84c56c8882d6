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
//! **Flags.** `SATURATED` (an angle at or beyond its stop), `SINGULAR` (gyro determinant or Δ
//! below [`SINGULARITY_TOLERANCE`]; outputs NaN), `NOT_CONVERGED` (Newton), `INVALID_INPUT`
//! (a NaN angle or a bad time stamp in the stencil; outputs NaN), `FRICTION_BAND` (at `full`, a
//! pendulum with Q_co > 0 stuck, |φ̇| below the node spacing times Q_co/I, or a stuck one within
//! the stencils' reach, where they straddle the jump of φ̈ by Q_co/I when friction grips: the
//! friction torque is anywhere in ±Q_co, so W along its input axis is known only to about
//! ±Q_co/(m L), spread a little by the coupling of the three equations (at most 1.04 Q_co/(m L)
//! on simulated stick-slip in the tests); the value given is the band's centre), `EDGE_WINDOW`.

pub mod stencil;

use crate::flags;
use crate::math::fast_sin_cos;
use crate::sensors::{input_and_third_axis, SensorBlock, SensorError, INSTRUMENT_OF_AXIS};
use crate::{Mat3, Vec3};
use stencil::{stride_for, Derived, Differentiator};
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
/// Relative tolerance on the sampling interval before a time stamp counts as uneven.
pub const INTERVAL_TOLERANCE: f64 = 1e-6;

/// Which instrument model is inverted (spec section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Level {
    /// ω_i = C β/H and W_i = k_Y φ/(m L): what known schemes do.
    Naive,
    /// The paper's steady-state equations (its eqs. 3 and 4).
    Paper,
    /// Every term of spec section 3.
    Full,
}

impl Level {
    /// All levels, from the simplest.
    pub const ALL: [Level; 3] = [Level::Naive, Level::Paper, Level::Full];

    /// `"naive"`, `"paper"` or `"full"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Naive => "naive",
            Self::Paper => "paper",
            Self::Full => "full",
        }
    }

    /// The level of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|level| level.name() == name)
    }

    /// Differentiation stages of the streaming compensator at this level: one for ω⁽⁰⁾ (at
    /// `naive`, ω), and at `full` one before it for the angles.
    pub const fn stages(self) -> usize {
        match self {
            Self::Naive | Self::Paper => 1,
            Self::Full => 2,
        }
    }
}

/// Latency (samples) of a [`StreamingCompensator`] at `level` for samples `sample_interval_s`
/// apart: 2·stride per differentiation stage, stride = [`stencil::stride_for`] (1 up to 10 kHz,
/// so 2, 2 or 4 samples; at 100 kHz 20, 20 or 40 samples, i.e. 0.2–0.4 ms).
pub fn latency_samples(level: Level, sample_interval_s: f64) -> usize {
    level.stages() * stencil::HALF_WIDTH * stride_for(sample_interval_s)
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
    #[error("t_s must be evenly spaced: t_s[{index}] - t_s[{index} - 1] = {interval_s} s, the mean interval is {expected_s} s")]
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

/// The constants of one output axis's gyro and accelerometer, in the form the solves need.
#[derive(Debug, Clone, Copy)]
struct AxisModel {
    gyro_inertia: f64,
    gyro_q: f64,
    gyro_h: f64,
    inv_gyro_h: f64,
    gyro_spring: f64,
    gyro_damping: f64,
    gyro_stop: f64,
    /// 1/(m L) of the accelerometer (1/(kg·m)).
    inv_ml: f64,
    acc_inertia: f64,
    acc_d: f64,
    acc_spring: f64,
    acc_damping: f64,
    acc_friction: f64,
    /// |φ̇| (rad/s) below which the pendulum counts as stuck (`FRICTION_BAND`): the node spacing
    /// times Q_co/I, the jump of φ̈ when friction grips, about the error that jump puts into
    /// the stencil's φ̇ next to it; 0 without friction.
    acc_stuck_rate: f64,
    acc_stop: f64,
}

/// Per-sample quantities carried through the stages of the streaming compensator.
#[derive(Debug, Clone, Copy, Default)]
struct Pending {
    t_s: f64,
    beta: Vec3,
    phi: Vec3,
    phi_dot: Vec3,
    phi_ddot: Vec3,
    /// Which pendulums (by output axis) are stuck by dry friction at this sample.
    stuck: [bool; 3],
    /// The gyro equations' coefficients at this sample's β, by output axis.
    gyro_rows: [GyroRow; 3],
    /// The gyros' right-hand side without B ω̇_k: C β (+ b β̇ + B β̈ at `full`), N·m.
    gyro_torque: Vec3,
    /// ω⁽⁰⁾, the solution without B ω̇ (rad/s).
    omega: Vec3,
    /// The linear solution, where the stored Jacobian is evaluated (rad/s).
    gyro_anchor: Vec3,
    /// Inverse of the gyro system's Jacobian at the linear solution, within (Q/H) 3e-4 |ω| of
    /// that at ω⁽⁰⁾ (s/(kg·m²)).
    gyro_inverse: Mat3,
    /// Its induced ∞-norm (largest row sum of |·|).
    gyro_inverse_norm: f64,
}

/// The coefficients of one gyro equation at the sample's β (output axis k, input axis i, third
/// axis j): G_k(ω) = h_cos ω_i + h_sin ω_j + q_sin_cos (ω_i² − ω_j²) − q_cos_2 ω_i ω_j, i.e.
/// H cos β, H sin β, Q sin β cos β and Q cos 2β, computed once per sample for every solve.
#[derive(Debug, Clone, Copy, Default)]
struct GyroRow {
    h_cos: f64,
    h_sin: f64,
    q_sin_cos: f64,
    q_cos_2: f64,
}

impl GyroRow {
    /// The row of the gyro of `axis` at sin β = `s`, cos β = `c`.
    #[inline(always)]
    fn new(axis: &AxisModel, s: f64, c: f64) -> Self {
        Self {
            h_cos: axis.gyro_h * c,
            h_sin: axis.gyro_h * s,
            q_sin_cos: axis.gyro_q * s * c,
            q_cos_2: axis.gyro_q * (c * c - s * s),
        }
    }
}

/// The recovery of ω, ω̇ and W one sample at a time, with a fixed latency of
/// [`StreamingCompensator::latency_samples`] samples and nothing allocated per sample.
///
/// Feed samples with [`push`](Self::push); after the last one call [`finish`](Self::finish)
/// until it returns `None` to get the tail. The compensator is then ready for a new run.
#[derive(Debug, Clone)]
pub struct StreamingCompensator {
    model: Model,
    /// The samples in flight, by sample number modulo [`SAMPLES_IN_FLIGHT`]; the stages refer to
    /// them by number, so nothing larger than a few floats moves between stages.
    samples: [Pending; SAMPLES_IN_FLIGHT],
    pushed: usize,
    angles: Differentiator<usize, 6>,
    /// ω⁽⁰⁾ (at `naive`, ω) and β, for ω̇⁽⁰⁾, ω̈⁽⁰⁾ and β̇.
    provisional: Differentiator<usize, 6>,
    previous_t_s: Option<f64>,
    /// Whether to run the copy compiled for AVX2 ([`avx2_available`]): the same operations in
    /// three-operand instructions, so the same numbers.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    avx2: bool,
}

/// Most samples inside a compensator at once: two stages of latency 2·[`stencil::MAX_STRIDE`]
/// plus the one being pushed.
const SAMPLES_IN_FLIGHT: usize = 2 * stencil::HALF_WIDTH * stencil::MAX_STRIDE + 1;

/// What the solves need to know of the instruments and the level.
#[derive(Debug, Clone)]
struct Model {
    level: Level,
    sample_interval_s: f64,
    axes: [AxisModel; 3],
    /// max_k |Q_k| of the gyros (kg·m²): |G''(a, b)_k| ≤ 4 |Q_k| |a|∞ |b|∞ for the second
    /// derivative G'' of the gyro equations (constant: they are quadratic in ω).
    largest_gyro_q: f64,
}

/// Whether this CPU runs code compiled for AVX2, which the compensator switches to at run time:
/// its three-operand instructions take ~15 % of the instructions off a compensated sample. Rust
/// never fuses a·b + c on its own, so both copies do the same roundings and give the same bits
/// (a test compares them). Only with `std` (which detects the feature) on x86-64.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
fn avx2_available() -> bool {
    std::is_x86_feature_detected!("avx2")
}

fn to_array(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl StreamingCompensator {
    /// A compensator for `block` at `level`, for samples `sample_interval_s` (s) apart.
    pub fn new(
        block: &SensorBlock,
        level: Level,
        sample_interval_s: f64,
    ) -> Result<Self, CompensationError> {
        block.validate()?;
        if !(sample_interval_s.is_finite() && sample_interval_s > 0.0) {
            return Err(CompensationError::BadSampleInterval {
                value_s: sample_interval_s,
            });
        }
        let axes = core::array::from_fn(|k| {
            let g = block.gyros[INSTRUMENT_OF_AXIS[k]];
            let a = block.accelerometers[INSTRUMENT_OF_AXIS[k]];
            AxisModel {
                gyro_inertia: g.inertia_kg_m2,
                gyro_q: g.q_kg_m2,
                gyro_h: g.angular_momentum_kg_m2_s,
                inv_gyro_h: 1.0 / g.angular_momentum_kg_m2_s,
                gyro_spring: g.spring_rate_n_m_rad,
                gyro_damping: g.damping_n_m_s_rad,
                gyro_stop: g.stop_rad,
                inv_ml: 1.0 / (a.mass_kg * a.arm_m),
                acc_inertia: a.inertia_kg_m2,
                acc_d: a.d_kg_m2,
                acc_spring: a.spring_rate_n_m_rad,
                acc_damping: a.damping_n_m_s_rad,
                acc_friction: a.friction_n_m,
                acc_stuck_rate: stride_for(sample_interval_s) as f64
                    * sample_interval_s
                    * a.friction_n_m
                    / a.inertia_kg_m2,
                acc_stop: a.stop_rad,
            }
        });
        let stride = stride_for(sample_interval_s);
        Ok(Self {
            model: Model {
                level,
                sample_interval_s,
                axes,
                largest_gyro_q: axes
                    .iter()
                    .map(|axis| axis.gyro_q.abs())
                    .fold(0.0, f64::max),
            },
            samples: [Pending::default(); SAMPLES_IN_FLIGHT],
            pushed: 0,
            angles: Differentiator::new(sample_interval_s, stride),
            provisional: Differentiator::new(sample_interval_s, stride),
            previous_t_s: None,
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            avx2: avx2_available(),
        })
    }

    /// The level this compensator inverts.
    pub fn level(&self) -> Level {
        self.model.level
    }

    /// The sampling interval it expects (s).
    pub fn sample_interval_s(&self) -> f64 {
        self.model.sample_interval_s
    }

    /// Samples between a push and the output for that sample (see [`latency_samples`]).
    pub fn latency_samples(&self) -> usize {
        latency_samples(self.model.level, self.model.sample_interval_s)
    }

    /// Takes the sample at `t_s` (s), angles ordered by body axis: `beta_rad` = (β_X, β_Y, β_Z),
    /// `phi_rad` = (φ_X, φ_Y, φ_Z) (rad). Returns the sample `latency_samples()` earlier once
    /// there is one. A NaN angle or a time stamp off the sampling grid flags `INVALID_INPUT`.
    #[inline]
    pub fn push(&mut self, t_s: f64, beta_rad: &Vec3, phi_rad: &Vec3) -> Option<CompensatedSample> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU has AVX2.
            return unsafe { self.push_avx2(t_s, beta_rad, phi_rad) };
        }
        self.push_sample(t_s, beta_rad, phi_rad)
    }

    /// [`push`](Self::push) compiled for AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn push_avx2(
        &mut self,
        t_s: f64,
        beta_rad: &Vec3,
        phi_rad: &Vec3,
    ) -> Option<CompensatedSample> {
        self.push_sample(t_s, beta_rad, phi_rad)
    }

    #[inline(always)]
    fn push_sample(
        &mut self,
        t_s: f64,
        beta_rad: &Vec3,
        phi_rad: &Vec3,
    ) -> Option<CompensatedSample> {
        let model = &self.model;
        let mut sample_flags = 0;
        let on_grid = match self.previous_t_s {
            None => t_s.is_finite(),
            Some(previous) => {
                let interval = t_s - previous;
                (interval - model.sample_interval_s).abs()
                    <= INTERVAL_TOLERANCE * model.sample_interval_s
            }
        };
        // A NaN stamp stands for the expected one, so the samples after it are judged normally.
        self.previous_t_s = match self.previous_t_s {
            Some(previous) if !t_s.is_finite() => Some(previous + model.sample_interval_s),
            _ if !t_s.is_finite() => None,
            _ => Some(t_s),
        };
        let finite = beta_rad.iter().chain(phi_rad.iter()).all(|x| x.is_finite());
        if !(on_grid && finite) {
            sample_flags |= flags::INVALID_INPUT;
        }
        for k in 0..3 {
            let axis = &model.axes[k];
            if beta_rad[k].abs() >= axis.gyro_stop || phi_rad[k].abs() >= axis.acc_stop {
                sample_flags |= flags::SATURATED;
            }
        }
        let number = self.pushed;
        self.pushed += 1;
        // The other fields are all written by the stages before they are read.
        let slot = &mut self.samples[number % SAMPLES_IN_FLIGHT];
        (slot.t_s, slot.beta, slot.phi) = (t_s, *beta_rad, *phi_rad);
        if model.level == Level::Full {
            let value = [
                beta_rad.x, beta_rad.y, beta_rad.z, phi_rad.x, phi_rad.y, phi_rad.z,
            ];
            let derived = self.angles.push(number, value, sample_flags)?;
            self.after_angles(derived)
        } else {
            self.after_angles(Derived {
                payload: number,
                value: [0.0; 6],
                first: [0.0; 6],
                second: [0.0; 6],
                flags: sample_flags,
            })
        }
    }

    /// After the last [`push`](Self::push): the samples still inside the compensator, one per
    /// call, then `None` (and the compensator is empty, ready for a new run).
    pub fn finish(&mut self) -> Option<CompensatedSample> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU has AVX2.
            return unsafe { self.finish_avx2() };
        }
        self.finish_sample()
    }

    /// [`finish`](Self::finish) compiled for AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn finish_avx2(&mut self) -> Option<CompensatedSample> {
        self.finish_sample()
    }

    #[inline(always)]
    fn finish_sample(&mut self) -> Option<CompensatedSample> {
        loop {
            if let Some(derived) = self.angles.drain() {
                if let Some(out) = self.after_angles(derived) {
                    return Some(out);
                }
                continue;
            }
            if let Some(derived) = self.provisional.drain() {
                return Some(self.after_provisional(derived));
            }
            self.previous_t_s = None;
            self.pushed = 0;
            return None;
        }
    }

    /// Stage 1: the angles and their derivatives are known; solve ω⁽⁰⁾ without B ω̇.
    #[inline(always)]
    fn after_angles(&mut self, derived: Derived<usize, 6>) -> Option<CompensatedSample> {
        let model = &self.model;
        let pending = &mut self.samples[derived.payload % SAMPLES_IN_FLIGHT];
        let mut sample_flags = derived.flags;
        let beta_dot = Vec3::new(derived.first[0], derived.first[1], derived.first[2]);
        let beta_ddot = Vec3::new(derived.second[0], derived.second[1], derived.second[2]);
        pending.phi_dot = Vec3::new(derived.first[3], derived.first[4], derived.first[5]);
        pending.phi_ddot = Vec3::new(derived.second[3], derived.second[4], derived.second[5]);
        if model.level == Level::Full {
            for k in 0..3 {
                // A zero threshold (no friction) never holds.
                pending.stuck[k] = pending.phi_dot[k].abs() < model.axes[k].acc_stuck_rate;
                if pending.stuck[k] {
                    sample_flags |= flags::FRICTION_BAND;
                }
            }
        }
        if model.level == Level::Naive {
            for k in 0..3 {
                let (i, _) = input_and_third_axis(k);
                let axis = &model.axes[k];
                pending.omega[i] = axis.gyro_spring * pending.beta[k] / axis.gyro_h;
            }
        } else {
            let (mut sin_beta, mut cos_beta, mut torque_over_h) =
                (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
            for k in 0..3 {
                let axis = &model.axes[k];
                let (s, c) = fast_sin_cos(pending.beta[k]);
                (sin_beta[k], cos_beta[k]) = (s, c);
                pending.gyro_rows[k] = GyroRow::new(axis, s, c);
                pending.gyro_torque[k] = axis.gyro_spring * pending.beta[k]
                    + (axis.gyro_damping * beta_dot[k] + axis.gyro_inertia * beta_ddot[k]);
                torque_over_h[k] = pending.gyro_torque[k] * axis.inv_gyro_h;
            }
            let linear = cross_coupled_solve(&cos_beta, &sin_beta, &torque_over_h);
            // The linear solution is within Q|ω|/H ≈ 3e-4 of ω⁽⁰⁾; the Jacobian there makes
            // every later iteration (this solve's and the final one's, which moves ω by only
            // B ω̇ / H) Newton-fast from the start.
            let jacobian_inverse =
                linear.and_then(|linear| Model::gyro_jacobian_inverse(pending, &linear));
            match (linear, jacobian_inverse) {
                (Some(linear), Some(inverse)) => {
                    pending.gyro_anchor = linear;
                    pending.gyro_inverse = inverse;
                    pending.gyro_inverse_norm = (0..3)
                        .map(|row| inverse.row(row).abs().sum())
                        .fold(0.0, f64::max);
                    let (omega, solve_flags) = model.solve_gyros(
                        pending,
                        &pending.gyro_torque,
                        linear,
                        PROVISIONAL_TOLERANCE,
                        sample_flags,
                    );
                    pending.omega = omega;
                    sample_flags |= solve_flags;
                }
                _ => {
                    pending.omega = Vec3::repeat(f64::NAN);
                    pending.gyro_inverse = Mat3::repeat(f64::NAN);
                    if sample_flags & flags::INVALID_INPUT == 0 {
                        sample_flags |= flags::SINGULAR;
                    }
                }
            }
        }
        let value = [
            pending.omega.x,
            pending.omega.y,
            pending.omega.z,
            pending.beta.x,
            pending.beta.y,
            pending.beta.z,
        ];
        let derived = self
            .provisional
            .push(derived.payload, value, sample_flags)?;
        Some(self.after_provisional(derived))
    }

    /// Stage 2: ω̇⁽⁰⁾, ω̈⁽⁰⁾ and β̇ are known; ω̇, then the final ω and W (or finish a `naive`
    /// sample, whose ω̇ is ω̇⁽⁰⁾).
    #[inline(always)]
    fn after_provisional(&self, derived: Derived<usize, 6>) -> CompensatedSample {
        let model = &self.model;
        let pending = &self.samples[derived.payload % SAMPLES_IN_FLIGHT];
        let provisional_rate = Vec3::new(derived.first[0], derived.first[1], derived.first[2]);
        if model.level == Level::Naive {
            let mut w = Vec3::zeros();
            for k in 0..3 {
                let (i, _) = input_and_third_axis(k);
                let axis = &model.axes[k];
                w[i] = axis.acc_spring * pending.phi[k] * axis.inv_ml;
            }
            return CompensatedSample {
                t_s: pending.t_s,
                omega_b_rad_s: pending.omega,
                omega_dot_b_rad_s2: provisional_rate,
                w_b_m_s2: w,
                flags: derived.flags,
            };
        }
        let provisional_acceleration =
            Vec3::new(derived.second[0], derived.second[1], derived.second[2]);
        let beta_dot = Vec3::new(derived.first[3], derived.first[4], derived.first[5]);
        let inverse = &pending.gyro_inverse;
        let shift = inverse * model.gyro_inertia_times(&provisional_rate);
        let jacobian_rate_times_shift =
            Model::gyro_jacobian_rate_times(pending, &provisional_rate, &beta_dot, &shift);
        let omega_dot = provisional_rate
            + inverse
                * (model.gyro_inertia_times(&provisional_acceleration) - jacobian_rate_times_shift);
        let rhs = pending.gyro_torque + model.gyro_inertia_times(&omega_dot);
        let start = pending.omega + inverse * model.gyro_inertia_times(&omega_dot);
        let (omega, solve_flags) =
            model.solve_gyros(pending, &rhs, start, FINAL_TOLERANCE, derived.flags);
        let (w, accelerometer_flags) = model.solve_accelerometers(pending, &omega, &omega_dot);
        CompensatedSample {
            t_s: pending.t_s,
            omega_b_rad_s: omega,
            omega_dot_b_rad_s2: omega_dot,
            w_b_m_s2: w,
            flags: derived.flags | solve_flags | accelerometer_flags,
        }
    }
}

/// The solution x of the three equations c_k x_i + s_k x_j = p_k (k = 0, 1, 2; (i, j) =
/// [`input_and_third_axis`]`(k)`), the form both triads' equations take: with determinant
/// Δ = c_0 c_1 c_2 + s_0 s_1 s_2, or `None` when Δ is not finite or |Δ| is below
/// [`SINGULARITY_TOLERANCE`].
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

impl Model {
    /// (B_k ω̇_k) by output axis k (N·m).
    fn gyro_inertia_times(&self, omega_dot: &Vec3) -> Vec3 {
        Vec3::from_fn(|k, _| self.axes[k].gyro_inertia * omega_dot[k])
    }

    /// Residual G(ω) − rhs of the gyro equations,
    /// G_k(ω) = H(ω_i cos β + ω_j sin β) + Q[(ω_i² − ω_j²) sin β cos β − ω_i ω_j cos 2β].
    #[inline(always)]
    fn gyro_residual(pending: &Pending, omega: &Vec3, rhs: &Vec3) -> Vec3 {
        Vec3::from_fn(|k, _| {
            let (i, j) = input_and_third_axis(k);
            let row = &pending.gyro_rows[k];
            let (wi, wj) = (omega[i], omega[j]);
            let linear = row.h_cos * wi + (row.h_sin * wj - rhs[k]);
            row.q_sin_cos * (wi * wi - wj * wj) + (linear - row.q_cos_2 * wi * wj)
        })
    }

    /// The inverse of the Jacobian dG/dω of the gyro equations at `omega`, or `None` if it is
    /// singular. Row k of the Jacobian has entries only in the columns of its input and third
    /// axes, so its diagonal is zero and the adjugate has one product per entry and the
    /// determinant two terms.
    #[inline(always)]
    fn gyro_jacobian_inverse(pending: &Pending, omega: &Vec3) -> Option<Mat3> {
        // entry[k] = (J_ki, J_kj) with (i, j) = (k + 1, k + 2) mod 3.
        let entry = |k: usize| {
            let (i, j) = input_and_third_axis(k);
            let row = &pending.gyro_rows[k];
            let (wi, wj) = (omega[i], omega[j]);
            let twice_q_sin_cos = 2.0 * row.q_sin_cos;
            (
                twice_q_sin_cos * wi + (row.h_cos - row.q_cos_2 * wj),
                (row.h_sin - row.q_cos_2 * wi) - twice_q_sin_cos * wj,
            )
        };
        let ((a01, a02), (a12, a10), (a20, a21)) = (entry(0), entry(1), entry(2));
        let determinant = a01 * a12 * a20 + a02 * a10 * a21;
        if !(determinant.is_finite() && determinant != 0.0) {
            return None;
        }
        let scale = 1.0 / determinant;
        #[rustfmt::skip]
        let adjugate = Mat3::new(
            -a12 * a21, a02 * a21, a01 * a12,
            a12 * a20, -a02 * a20, a02 * a10,
            a10 * a21, a01 * a20, -a01 * a10,
        );
        Some(adjugate * scale)
    }

    /// J̇ δ, the rate of change of the gyro Jacobian (see
    /// [`gyro_jacobian_inverse`](Self::gyro_jacobian_inverse))
    /// along the motion (β̇ = `beta_dot`, ω̇ = `omega_dot`, at the sample's ω⁽⁰⁾) applied to δ.
    /// With ċ = −s β̇, ṡ = c β̇, (s c)˙ = cos 2β β̇ and (cos 2β)˙ = −4 s c β̇ by output axis k:
    /// J̇_ki = −H s β̇ + Q(2 ω̇_i s c + 2 ω_i cos 2β β̇ − ω̇_j cos 2β + 4 ω_j s c β̇),
    /// J̇_kj = H c β̇ + Q(−2 ω̇_j s c − 2 ω_j cos 2β β̇ − ω̇_i cos 2β + 4 ω_i s c β̇).
    #[inline(always)]
    fn gyro_jacobian_rate_times(
        pending: &Pending,
        omega_dot: &Vec3,
        beta_dot: &Vec3,
        delta: &Vec3,
    ) -> Vec3 {
        let omega = &pending.omega;
        Vec3::from_fn(|k, _| {
            let (i, j) = input_and_third_axis(k);
            let row = &pending.gyro_rows[k];
            let (wi, wj, wi_dot, wj_dot) = (omega[i], omega[j], omega_dot[i], omega_dot[j]);
            let rate = beta_dot[k];
            let along_input = row.q_sin_cos * (4.0 * wj * rate + 2.0 * wi_dot)
                + (row.q_cos_2 * (2.0 * wi * rate - wj_dot) - row.h_sin * rate);
            let along_third = row.q_sin_cos * (4.0 * wi * rate - 2.0 * wj_dot)
                + (row.h_cos * rate - row.q_cos_2 * (2.0 * wj * rate + wi_dot));
            along_input * delta[i] + along_third * delta[j]
        })
    }

    /// Solves G(ω) = rhs from `start` by quasi-Newton iterations with the sample's stored
    /// inverse M⁻¹ of the Jacobian J(y) at the anchor y, near ω⁽⁰⁾; Newton's method takes over
    /// if they stall. The iteration stops when the error left after a step is below
    /// `relative_tolerance` (1 + |ω|) rad/s, by either of two bounds:
    ///
    /// - a priori: G is quadratic, so a step s from x leaves the residual
    ///   G''(y − x, s) + ½ G''(s, s), at most 4 Q (|x − y| + |s|/2) |s|, and the error is the
    ///   residual through the Jacobian at the midpoint of ω and the solution, whose inverse is
    ///   within 2‖M⁻¹‖ while κ(|x − y| + |s|) ≤ 1/4, κ = 4 Q ‖M⁻¹‖: error ≤
    ///   2κ (|x − y| + |s|/2) |s|. Both the provisional and the final solve usually stop after
    ///   their first step on it;
    /// - from the second step on, the contraction ratio of the steps.
    #[inline(always)]
    fn solve_gyros(
        &self,
        pending: &Pending,
        rhs: &Vec3,
        start: Vec3,
        relative_tolerance: f64,
        sample_flags: u32,
    ) -> (Vec3, u32) {
        if sample_flags & (flags::INVALID_INPUT | flags::SINGULAR) != 0 {
            return (Vec3::repeat(f64::NAN), 0);
        }
        // The start is within a few 1e-4 of ω, close enough to set the scale. Sizes are 1-norms,
        // bounds on the ∞-norms that propagate NaN.
        let tolerance = relative_tolerance * (1.0 + start.amax());
        let size_of = |v: &Vec3| v.x.abs() + v.y.abs() + v.z.abs();
        let inverse = &pending.gyro_inverse;
        let curvature = 4.0 * self.largest_gyro_q * pending.gyro_inverse_norm;
        let mut omega = start;
        let mut previous_step = f64::INFINITY;
        for _ in 0..MAX_NEWTON_ITERATIONS {
            let step = inverse * Self::gyro_residual(pending, &omega, rhs);
            let from_anchor = size_of(&(omega - pending.gyro_anchor));
            omega -= step;
            let size = size_of(&step);
            if curvature * (from_anchor + size) <= 0.25
                && 2.0 * curvature * (from_anchor + 0.5 * size) * size <= tolerance
            {
                return (omega, 0);
            }
            // From the second step on, the contraction ratio bounds what is left:
            // ratio·size/(1 − ratio).
            let ratio = size / previous_step;
            let settled = previous_step.is_finite() && ratio < 0.5;
            if size <= tolerance || (settled && 2.0 * ratio * size <= tolerance) {
                return (omega, 0);
            }
            if ratio > 0.25 {
                break;
            }
            previous_step = size;
        }
        for _ in 0..MAX_NEWTON_ITERATIONS {
            let Some(jacobian_inverse) = Self::gyro_jacobian_inverse(pending, &omega) else {
                return (Vec3::repeat(f64::NAN), flags::SINGULAR);
            };
            let step = jacobian_inverse * Self::gyro_residual(pending, &omega, rhs);
            omega -= step;
            if size_of(&step) <= tolerance {
                return (omega, 0);
            }
        }
        (omega, flags::NOT_CONVERGED)
    }

    /// W from the three accelerometer equations, linear in W, closed-form solution.
    #[inline(always)]
    fn solve_accelerometers(
        &self,
        pending: &Pending,
        omega: &Vec3,
        omega_dot: &Vec3,
    ) -> (Vec3, u32) {
        let nan = Vec3::repeat(f64::NAN);
        let mut torque = Vec3::zeros();
        let (mut sin_phi, mut cos_phi) = (Vec3::zeros(), Vec3::zeros());
        for k in 0..3 {
            let axis = &self.axes[k];
            let phi = pending.phi[k];
            let (s, c) = fast_sin_cos(phi);
            (sin_phi[k], cos_phi[k]) = (s, c);
            let mut p = axis.acc_spring * phi + axis.acc_inertia * omega_dot[k];
            if self.level == Level::Full {
                let (i, j) = input_and_third_axis(k);
                let (wi, wj) = (omega[i], omega[j]);
                let centrifugal = (wj * wj - wi * wi) * s * c + wi * wj * (c * c - s * s);
                let rate = pending.phi_dot[k];
                p += axis.acc_inertia * pending.phi_ddot[k] + axis.acc_damping * rate
                    - axis.acc_d * centrifugal;
                // A stuck pendulum's friction torque is anywhere in ±Q_co: its W is given at the
                // band's centre.
                if axis.acc_friction > 0.0 && !pending.stuck[k] {
                    p += axis.acc_friction * rate.signum();
                }
            }
            torque[k] = p * axis.inv_ml;
        }
        match cross_coupled_solve(&cos_phi, &sin_phi, &torque) {
            Some(w) => (w, 0),
            // Δ of finite angles is finite: a NaN one is already flagged `INVALID_INPUT`.
            None if pending.phi.iter().all(|phi| phi.is_finite()) => (nan, flags::SINGULAR),
            None => (nan, 0),
        }
    }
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
/// [`latency_samples`] away from both ends of `window` (or at an end of the run) gets exactly the
/// numbers of the whole-run call: the compensation has no memory beyond its stencils.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sin_cos;

    /// A sample of the paper's block at gyro angles `beta` and provisional rate `omega`, with
    /// every Q made large so that the nonlinear terms are well above round-off.
    fn sample_at(model: &Model, beta: &Vec3, omega: &Vec3) -> Pending {
        let mut pending = Pending {
            beta: *beta,
            omega: *omega,
            ..Pending::default()
        };
        for k in 0..3 {
            let (s, c) = sin_cos(beta[k]);
            pending.gyro_rows[k] = GyroRow::new(&model.axes[k], s, c);
        }
        pending
    }

    fn strongly_nonlinear_model() -> Model {
        let mut block = SensorBlock::paper();
        for (gyro, q) in block.gyros.iter_mut().zip([2e-3, -1.5e-3, 1e-3]) {
            gyro.q_kg_m2 = q;
        }
        StreamingCompensator::new(&block, Level::Paper, 1e-3)
            .unwrap()
            .model
    }

    /// The copy compiled for AVX2 against the plain copy on the same angles, bit for bit, at
    /// every level: Table 2-sized angles, φ_Z out to 2.5 rad (past the stop and past 3π/4,
    /// where sin/cos leave the inlined kernels), friction stick-slip at `full`, a NaN angle and
    /// the one-sided stencils of both ends. Skipped where the CPU has no AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[test]
    fn avx2_and_plain_copies_give_the_same_bits() {
        if !avx2_available() {
            return;
        }
        let mut block = SensorBlock::paper();
        for accelerometer in &mut block.accelerometers {
            accelerometer.friction_n_m = 1e-7;
        }
        let angles = |t: f64| {
            let wave = |amplitude: f64, rate: f64| amplitude * (rate * t).sin();
            (
                Vec3::new(wave(0.12, 1.3), wave(0.05, 0.7), wave(0.09, 2.1)),
                Vec3::new(wave(0.3, 0.9), wave(0.2, 1.7), wave(2.5, 0.4)),
            )
        };
        let bits = |sample: &CompensatedSample| {
            let vectors = [
                sample.omega_b_rad_s,
                sample.omega_dot_b_rad_s2,
                sample.w_b_m_s2,
            ];
            vectors.map(|v| v.map(f64::to_bits))
        };
        for level in Level::ALL {
            let mut avx2 = StreamingCompensator::new(&block, level, 1e-3).unwrap();
            assert!(avx2.avx2);
            let mut plain = avx2.clone();
            plain.avx2 = false;
            let mut compared = 0;
            let mut compare = |a: CompensatedSample, b: CompensatedSample| {
                assert_eq!(a.flags, b.flags, "{level:?} at {} s", a.t_s);
                assert_eq!(bits(&a), bits(&b), "{level:?} at {} s: {a:?} {b:?}", a.t_s);
                compared += 1;
            };
            for k in 0..4000 {
                let t = k as f64 * 1e-3;
                let (mut beta, phi) = angles(t);
                if k == 1234 {
                    beta.y = f64::NAN;
                }
                let outputs = (avx2.push(t, &beta, &phi), plain.push(t, &beta, &phi));
                match outputs {
                    (Some(a), Some(b)) => compare(a, b),
                    (None, None) => {}
                    _ => panic!("{level:?}: one copy returned a sample, the other none"),
                }
            }
            loop {
                match (avx2.finish(), plain.finish()) {
                    (Some(a), Some(b)) => compare(a, b),
                    (None, None) => break,
                    _ => panic!("{level:?}: the copies' tails differ in length"),
                }
            }
            assert_eq!(compared, 4000);
        }
    }

    /// J δ by central differences of the residual, exact for the quadratic G.
    fn jacobian_times(pending: &Pending, delta: &Vec3) -> Vec3 {
        let epsilon = 1e-3;
        let zero = Vec3::zeros();
        let ahead = Model::gyro_residual(pending, &(pending.omega + epsilon * delta), &zero);
        let behind = Model::gyro_residual(pending, &(pending.omega - epsilon * delta), &zero);
        (ahead - behind) / (2.0 * epsilon)
    }

    #[test]
    fn jacobian_inverse_inverts_the_residuals_derivative() {
        let model = strongly_nonlinear_model();
        let pending = sample_at(
            &model,
            &Vec3::new(0.3, -0.2, 0.45),
            &Vec3::new(1.5, -2.0, 0.7),
        );
        let inverse = Model::gyro_jacobian_inverse(&pending, &pending.omega).unwrap();
        for column in 0..3 {
            let unit = Vec3::from_fn(|row, _| if row == column { 1.0 } else { 0.0 });
            let recovered = inverse * jacobian_times(&pending, &unit);
            assert!((recovered - unit).amax() < 1e-12, "{column}: {recovered}");
        }
    }

    /// J̇ δ against the central difference in time of J(β(t), ω(t)) δ along a straight path.
    #[test]
    fn jacobian_rate_matches_the_jacobians_time_derivative() {
        let model = strongly_nonlinear_model();
        let (beta, beta_dot) = (Vec3::new(0.3, -0.2, 0.45), Vec3::new(0.8, 1.3, -0.6));
        let (omega, omega_dot) = (Vec3::new(1.5, -2.0, 0.7), Vec3::new(-3.0, 0.9, 2.2));
        // J̇ δ is linear in δ: a δ of order one keeps the differences' round-off small.
        let delta = Vec3::new(2.0, -0.5, 1.0);
        let h = 1e-4;
        let at = |t: f64| sample_at(&model, &(beta + t * beta_dot), &(omega + t * omega_dot));
        let expected =
            (jacobian_times(&at(h), &delta) - jacobian_times(&at(-h), &delta)) / (2.0 * h);
        let rate = Model::gyro_jacobian_rate_times(&at(0.0), &omega_dot, &beta_dot, &delta);
        assert!(
            (rate - expected).amax() < 1e-6 * expected.amax(),
            "{rate} vs {expected}"
        );
    }

    /// A bad stamp flags its own sample and the samples whose stencils use it, not the rest of
    /// the run.
    #[test]
    fn a_bad_time_stamp_flags_only_its_neighbourhood() {
        let block = SensorBlock::paper();
        for bad_stamp in [f64::NAN, 0.0105] {
            let mut compensator = StreamingCompensator::new(&block, Level::Paper, 1e-3).unwrap();
            let mut invalid = [false; 40];
            let mut index = 0;
            let mut record = |sample: CompensatedSample| {
                invalid[index] = sample.flags & flags::INVALID_INPUT != 0;
                index += 1;
            };
            for n in 0..40 {
                let t = if n == 20 { bad_stamp } else { n as f64 * 1e-3 };
                let angles = Vec3::new(0.01, 0.02, 0.03);
                if let Some(sample) = compensator.push(t, &angles, &angles) {
                    record(sample);
                }
            }
            while let Some(sample) = compensator.finish() {
                record(sample);
            }
            // One stencil of ±2 samples around the bad one; a shifted stamp also spoils the
            // interval to the next sample.
            let last = if bad_stamp.is_nan() { 22 } else { 23 };
            for (n, &flagged) in invalid.iter().enumerate() {
                assert_eq!(flagged, (18..=last).contains(&n), "{bad_stamp} {n}");
            }
        }
    }
}
