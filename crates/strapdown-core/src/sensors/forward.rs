//! Forward physics of the sensor block (spec section 3): from the body motion (ω, ω̇, W as
//! functions of time) to the six deflection angles.
//!
//! Every moving element obeys `J ẍ + c ẋ + K x + F sgn ẋ = T(t, x)` with
//!
//! - gyro (output axis k): J = B, c = b, K = C, F = 0,
//!   T = H(ω_i cos x + ω_j sin x) + Q[(ω_i² − ω_j²) sin x cos x − ω_i ω_j cos 2x] − B ω̇_k;
//! - accelerometer: J = I, c = k_D, K = k_Y, F = Q_co,
//!   T = m L (W_i cos x + W_j sin x) + D[(ω_j² − ω_i²) sin x cos x + ω_i ω_j cos 2x] − I ω̇_k.
//!
//! The `full` physics integrates these by the three-stage Radau IIA method (order 5, L-stable;
//! Hairer & Wanner, Solving ODEs II, IV.5), its stage equations solved by simplified Newton
//! iteration from stages extrapolated from the previous step, with steps of at most
//! `max_step_s` (default one per 1 kHz sample). Being L-stable, its step is bounded by how fast
//! the motion changes, not by the instruments' natural periods. While an element's own free
//! motion rings (after the start, or leaving a stop or the friction band) it takes
//! [`FINE_STEPS`] steps per step until that motion has decayed by 1e-12. The angles do not
//! depend on the output rate beyond the integration error. It starts on the slow manifold of
//! the initial motion (the steady-state angle, corrected for its rate) unless asked to start at
//! rest. Dry friction has a proper stuck phase: when ẋ reverses within a step the element stops
//! there and stays stuck while |T − K x| ≤ F. The stops clamp the angle (the element rests at
//! the stop, ẋ = 0, until the torque turns it back)
//! and flag the sample `SATURATED`.
//!
//! The `paper` and `naive` physics are the algebraic models the corresponding compensation levels
//! invert: the steady state `K x = T` without the accelerometers' D-term, and `x = H ω_i / C`,
//! `x = m L W_i / k_Y`.
//!
//! At every level the reading is the angle plus the pick-off's zero offset (`pickoff_bias_rad`
//! of the instrument, issue 15), which the compensation subtracts again; the state, the stops
//! and the friction band are those of the angle itself.

use super::{input_and_third_axis, Level, SensorBlock, SensorError, INSTRUMENT_OF_AXIS};
use crate::flags;
use crate::math::{sin_cos, sqrt};
use crate::Vec3;
use core::cell::Cell;

/// The body motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Body rate ω (rad/s), body axes.
    pub omega_b_rad_s: Vec3,
    /// Its derivative ω̇ (rad/s²), body axes.
    pub omega_dot_b_rad_s2: Vec3,
    /// Apparent acceleration W (m/s²), body axes.
    pub w_b_m_s2: Vec3,
}

/// The physics the forward model uses; the same three choices as the compensation levels.
pub type Physics = Level;

/// How the `full` forward model starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// On the slow manifold of the initial motion: no start-up transient (to first order).
    #[default]
    SteadyState,
    /// At rest at zero deflection: the instruments' start-up transient is simulated.
    Rest,
}

/// Default largest integration sub-step (s): 1 ms, one Radau step per 1 kHz sample. The method
/// is L-stable, so the step is bounded by how fast the motion changes, not by the instruments'
/// natural periods (1.3 ms for the accelerometers, 7.9 ms for the gyros of the paper).
pub const DEFAULT_MAX_STEP_S: f64 = 1e-3;

/// Most integration sub-steps one `full` forward run may take (about a minute of computing), so
/// that a run cannot hang on a tiny `max_step_s`.
pub const MAX_SUB_STEPS: f64 = 1e8;

/// Motion given as samples on a time grid: ω by cubic Hermite interpolation with ω̇ (ω̇ between
/// samples is the derivative of that cubic), W by cubic Lagrange interpolation through the four
/// nearest samples.
///
/// The forward model asks for many times within one sample interval in a row, so the interval
/// last used (its index, 1/h and the Lagrange denominators) is kept and reused.
#[derive(Debug, Clone)]
pub struct SampledMotion<'a> {
    t_s: &'a [f64],
    omega_b_rad_s: &'a [[f64; 3]],
    omega_dot_b_rad_s2: &'a [[f64; 3]],
    w_b_m_s2: &'a [[f64; 3]],
    interval: Cell<Interval>,
}

/// What [`SampledMotion::at`] needs of one sample interval, computed once per interval.
#[derive(Debug, Clone, Copy)]
struct Interval {
    /// Index of its first sample (`usize::MAX` before the first use).
    index: usize,
    /// 1 / (t_{i+1} − t_i) (1/s).
    inverse_h: f64,
    /// First of the (up to) four samples of the W cubic.
    first: usize,
    /// Their count (1 to 4).
    count: usize,
    /// 1 / ∏_{l≠m} (t_m − t_l) for each of them.
    inverse_denominator: [f64; 4],
}

const NO_INTERVAL: Interval = Interval {
    index: usize::MAX,
    inverse_h: 0.0,
    first: 0,
    count: 0,
    inverse_denominator: [0.0; 4],
};

impl<'a> SampledMotion<'a> {
    /// Checks that the arrays have the length of `t_s` (strictly increasing, at least one sample).
    pub fn new(
        t_s: &'a [f64],
        omega_b_rad_s: &'a [[f64; 3]],
        omega_dot_b_rad_s2: &'a [[f64; 3]],
        w_b_m_s2: &'a [[f64; 3]],
    ) -> Result<Self, SensorError> {
        check_times(t_s)?;
        for (argument, len) in [
            ("omega_b_rad_s", omega_b_rad_s.len()),
            ("omega_dot_b_rad_s2", omega_dot_b_rad_s2.len()),
            ("w_b_m_s2", w_b_m_s2.len()),
        ] {
            if len != t_s.len() {
                return Err(SensorError::LengthMismatch {
                    argument,
                    len,
                    expected: t_s.len(),
                });
            }
        }
        Ok(Self {
            t_s,
            omega_b_rad_s,
            omega_dot_b_rad_s2,
            w_b_m_s2,
            interval: Cell::new(NO_INTERVAL),
        })
    }

    /// The interval `[t_i, t_{i+1}]` that holds `t_s` (the end intervals extended), from the
    /// cache when it is the last one used.
    fn interval_of(&self, t_s: f64) -> Interval {
        let n = self.t_s.len();
        let cached = self.interval.get();
        let i = cached.index;
        if i < n - 1 && (i == 0 || self.t_s[i] <= t_s) && (i == n - 2 || t_s < self.t_s[i + 1]) {
            return cached;
        }
        // The forward model walks the grid forward: the next interval is the likely one.
        let next = i.wrapping_add(1);
        let index =
            if next < n - 1 && self.t_s[next] <= t_s && (next == n - 2 || t_s < self.t_s[next + 1])
            {
                next
            } else {
                self.t_s
                    .partition_point(|&t| t <= t_s)
                    .saturating_sub(1)
                    .min(n - 2)
            };
        let first = index.saturating_sub(1).min(n.saturating_sub(4));
        let last = (first + 3).min(n - 1);
        let mut inverse_denominator = [0.0; 4];
        for m in first..=last {
            let mut denominator = 1.0;
            for l in first..=last {
                if l != m {
                    denominator *= self.t_s[m] - self.t_s[l];
                }
            }
            inverse_denominator[m - first] = 1.0 / denominator;
        }
        let interval = Interval {
            index,
            inverse_h: 1.0 / (self.t_s[index + 1] - self.t_s[index]),
            first,
            count: last + 1 - first,
            inverse_denominator,
        };
        self.interval.set(interval);
        interval
    }

    /// The interpolated motion at `t_s` (s); outside the grid the end intervals are extended.
    pub fn at(&self, t_s: f64) -> Motion {
        let n = self.t_s.len();
        if n == 1 {
            return Motion {
                omega_b_rad_s: Vec3::from(self.omega_b_rad_s[0]),
                omega_dot_b_rad_s2: Vec3::from(self.omega_dot_b_rad_s2[0]),
                w_b_m_s2: Vec3::from(self.w_b_m_s2[0]),
            };
        }
        let interval = self.interval_of(t_s);
        let i = interval.index;
        let h = self.t_s[i + 1] - self.t_s[i];
        let s = (t_s - self.t_s[i]) * interval.inverse_h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d01, d11) = (
            (6.0 * s2 - 6.0 * s) * interval.inverse_h,
            3.0 * s2 - 4.0 * s + 1.0,
            (-6.0 * s2 + 6.0 * s) * interval.inverse_h,
            3.0 * s2 - 2.0 * s,
        );
        let (w0, w1) = (
            Vec3::from(self.omega_b_rad_s[i]),
            Vec3::from(self.omega_b_rad_s[i + 1]),
        );
        let (wd0, wd1) = (
            Vec3::from(self.omega_dot_b_rad_s2[i]),
            Vec3::from(self.omega_dot_b_rad_s2[i + 1]),
        );
        // Lagrange weights ∏_{l≠m} (t − t_l) / ∏_{l≠m} (t_m − t_l), the denominators cached.
        let (first, count) = (interval.first, interval.count);
        let mut offsets = [0.0; 4];
        for (offset, &t) in offsets.iter_mut().zip(&self.t_s[first..first + count]) {
            *offset = t_s - t;
        }
        let mut w = Vec3::zeros();
        for m in 0..count {
            let mut weight = interval.inverse_denominator[m];
            for (l, offset) in offsets[..count].iter().enumerate() {
                if l != m {
                    weight *= offset;
                }
            }
            w += weight * Vec3::from(self.w_b_m_s2[first + m]);
        }
        Motion {
            omega_b_rad_s: h00 * w0 + h10 * h * wd0 + h01 * w1 + h11 * h * wd1,
            omega_dot_b_rad_s2: d00 * w0 + d10 * wd0 + d01 * w1 + d11 * wd1,
            w_b_m_s2: w,
        }
    }
}

/// Each turn's entries finite and its rows orthonormal within 1e-9 (a rotation's matrix).
fn check_turns(turns: &Turns) -> Result<(), SensorError> {
    for c in turns.iter().flatten() {
        for (r, row) in c.iter().enumerate() {
            for (q, other) in c.iter().enumerate() {
                let dot = row[0] * other[0] + row[1] * other[1] + row[2] * other[2];
                let expected = if r == q { 1.0 } else { 0.0 };
                // Not close also for a NaN entry.
                let close = (dot - expected).abs() <= 1e-9;
                if !close {
                    return Err(SensorError::BadArgument {
                        argument: "turns",
                        requirement: "rotation matrices (finite, orthonormal rows within 1e-9)",
                        value: dot,
                        unit: "(a row's dot product)",
                    });
                }
            }
        }
    }
    Ok(())
}

fn check_times(t_s: &[f64]) -> Result<(), SensorError> {
    for (index, &t) in t_s.iter().enumerate() {
        if !t.is_finite() {
            return Err(SensorError::BadArgument {
                argument: "t_s",
                requirement: "finite",
                value: t,
                unit: "s",
            });
        }
        if index > 0 && t <= t_s[index - 1] {
            return Err(SensorError::NotIncreasing {
                index,
                t_s: t,
                previous_s: t_s[index - 1],
            });
        }
    }
    Ok(())
}

/// One moving element in the generic form of the module note.
#[derive(Debug, Clone, Copy)]
struct Element {
    /// Body axis of the output (hinge) axis.
    axis: usize,
    /// Its input axis i and third axis j.
    input_axis: usize,
    third_axis: usize,
    is_gyro: bool,
    inertia: f64,
    damping: f64,
    spring: f64,
    friction: f64,
    stop: f64,
    /// H (gyro) or m L (accelerometer).
    gain: f64,
    /// Q (gyro) or −D (accelerometer): the coefficient of [(ω_i² − ω_j²) sin x cos x − ω_i ω_j cos 2x].
    centrifugal: f64,
    /// The pick-off's zero offset, added to the angle in the reading only.
    pickoff_bias: f64,
}

impl Element {
    /// T(t, x) and dT/dx, with the centrifugal term only when `with_centrifugal`.
    #[inline]
    fn torque(&self, motion: &Motion, x: f64, with_centrifugal: bool) -> (f64, f64) {
        let (s, c) = sin_cos(x);
        self.torque_sc(motion, s, c, with_centrifugal)
    }

    /// T and dT/dx at the angle whose sine and cosine are `s`, `c`.
    #[inline]
    fn torque_sc(&self, motion: &Motion, s: f64, c: f64, with_centrifugal: bool) -> (f64, f64) {
        let (i, j) = (self.input_axis, self.third_axis);
        let omega = &motion.omega_b_rad_s;
        let input = if self.is_gyro {
            omega
        } else {
            &motion.w_b_m_s2
        };
        let mut torque = self.gain * (input[i] * c + input[j] * s)
            - self.inertia * motion.omega_dot_b_rad_s2[self.axis];
        let mut slope = self.gain * (input[j] * c - input[i] * s);
        if with_centrifugal {
            let (wi, wj) = (omega[i], omega[j]);
            let (sc, cos_2) = (s * c, c * c - s * s);
            let bracket = (wi * wi - wj * wj) * sc - wi * wj * cos_2;
            let bracket_slope = (wi * wi - wj * wj) * cos_2 + 4.0 * wi * wj * sc;
            torque += self.centrifugal * bracket;
            slope += self.centrifugal * bracket_slope;
        }
        (torque, slope)
    }

    /// The steady-state angle: the root of g(x) = T(t, x) − K x within the stops, by Newton's
    /// method from the linear solution, safeguarded by bisection on the bracket [−stop, stop]. If
    /// g does not change sign there, the element rests at the stop it is pushed against (and the
    /// second value is true).
    fn steady_angle(&self, motion: &Motion, with_centrifugal: bool) -> (f64, bool) {
        let g = |x: f64| {
            let (torque, slope) = self.torque(motion, x, with_centrifugal);
            (torque - self.spring * x, slope - self.spring)
        };
        let (mut lo, mut hi) = (-self.stop, self.stop);
        let (g_lo, g_hi) = (g(lo).0, g(hi).0);
        if !(g_lo.is_finite() && g_hi.is_finite()) {
            // The motion overflows the equation; the caller reports the non-finite angle.
            return (f64::NAN, false);
        }
        if g_hi > 0.0 {
            return (hi, true);
        }
        if g_lo < 0.0 {
            return (lo, true);
        }
        let (i, _) = input_and_third_axis(self.axis);
        let input = if self.is_gyro {
            motion.omega_b_rad_s[i]
        } else {
            motion.w_b_m_s2[i]
        };
        let linear =
            (self.gain * input - self.inertia * motion.omega_dot_b_rad_s2[self.axis]) / self.spring;
        let mut x = linear.clamp(lo, hi);
        for _ in 0..100 {
            let (value, slope) = g(x);
            if value == 0.0 {
                break;
            }
            // g(lo) ≥ 0 ≥ g(hi): keep the root bracketed.
            if value > 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let newton = x - value / slope;
            let next = if (lo..=hi).contains(&newton) {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = next - x;
            x = next;
            if step.abs() <= 1e-15 * (1.0 + x.abs()) {
                break;
            }
        }
        (x, false)
    }

    /// Time (s) in which the element's free motion about zero decays by 1e-12: ln 10¹² / σ with
    /// σ the slowest decay rate of J λ² + c λ + K = 0 (infinite without damping).
    fn settling_s(&self) -> f64 {
        let (a, b) = (self.damping / self.inertia, self.spring / self.inertia);
        let discriminant = a * a - 4.0 * b;
        let slowest = if discriminant <= 0.0 {
            0.5 * a
        } else {
            0.5 * (a - sqrt(discriminant))
        };
        // ln 10¹² = 27.63.
        if slowest > 0.0 {
            27.631_021_115_928_547 / slowest
        } else {
            f64::INFINITY
        }
    }

    /// The torque that would move the element from rest at x: T − K x.
    fn torque_at_rest(&self, motion: &Motion, x: f64) -> f64 {
        self.torque(motion, x, true).0 - self.spring * x
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    /// Moving; friction opposes `direction` (±1) for the current sub-step.
    Free { direction: f64 },
    /// Held by dry friction.
    Stuck,
    /// Resting against the stop on this side (±1).
    AtStop { side: f64 },
}

#[derive(Debug, Clone, Copy)]
struct ElementState {
    x: f64,
    v: f64,
    mode: Mode,
}

/// The `full` forward model, advanced from one output time to the next.
#[derive(Debug, Clone)]
pub struct SensorSimulator {
    /// Gyros by body axis X, Y, Z, then accelerometers by body axis.
    elements: [Element; 6],
    states: [ElementState; 6],
    t_s: f64,
    max_step_s: f64,
    touched_stop: [bool; 6],
    /// Each element's last Radau step, to predict the next one's stage accelerations.
    history: [Option<History>; 6],
    /// Until when (s) each element takes [`FINE_STEPS`] steps per step: its start or last event
    /// plus its settling time.
    fine_until_s: [f64; 6],
    /// Each element's settling time (s): its free motion decays by 1e-12 (infinite undamped).
    settling_s: [f64; 6],
    /// Each element's misalignment: the matrix C that turns body components into the
    /// instrument's (v_instrument = C v_body), `None` when aligned.
    turns: Turns,
}

/// Per element (gyros by body axis X, Y, Z, then accelerometers), the matrix C (rows) that
/// turns the body motion's components into those of the instrument's misaligned axes, or
/// `None` for an aligned element.
pub type Turns = [Option<[[f64; 3]; 3]>; 6];

/// No misalignment.
pub const ALIGNED: Turns = [None; 6];

/// C v for the rows of C.
#[inline]
fn turn_vector(c: &[[f64; 3]; 3], v: &Vec3) -> Vec3 {
    Vec3::new(
        c[0][0] * v[0] + c[0][1] * v[1] + c[0][2] * v[2],
        c[1][0] * v[0] + c[1][1] * v[1] + c[1][2] * v[2],
        c[2][0] * v[0] + c[2][1] * v[1] + c[2][2] * v[2],
    )
}

/// The motion in the axes turned by C: ω, ω̇ and W each C v.
#[inline]
fn turned(c: &[[f64; 3]; 3], motion: &Motion) -> Motion {
    Motion {
        omega_b_rad_s: turn_vector(c, &motion.omega_b_rad_s),
        omega_dot_b_rad_s2: turn_vector(c, &motion.omega_dot_b_rad_s2),
        w_b_m_s2: turn_vector(c, &motion.w_b_m_s2),
    }
}

/// The motion element `e` feels.
#[inline]
fn felt(turns: &Turns, e: usize, motion: &Motion) -> Motion {
    match &turns[e] {
        Some(c) => turned(c, motion),
        None => *motion,
    }
}

/// Steps a step is cut into while an element's free motion (a start-up transient, the
/// release from a stop or the friction band) has not died out. 12 keeps `launch` and
/// `manoeuvre` within 2.4e-14 and 6.7e-16 rad of the reference (the same as 16) and the
/// start-up transient from rest within the accuracy tests' 1e-11 rad of `solve_ivp`.
pub const FINE_STEPS: usize = 12;

/// What one Radau step leaves for the next: its length, the accelerations ẍ at its start and
/// its three nodes (to predict the next step's), the last stage angle at its end with its sine,
/// cosine and torque slope, and the Newton matrix's inverse with the stiffness it was made for.
#[derive(Debug, Clone, Copy)]
struct History {
    h: f64,
    accelerations: [f64; 4],
    end: (f64, f64, f64),
    end_slope: f64,
    stiffness: f64,
    inverse: [[f64; 3]; 3],
}

/// A Newton matrix is made again when the stiffness K − T_x has changed by more than this
/// fraction since it was made (the iteration converges to the same step either way).
const STIFFNESS_CHANGE: f64 = 1e-3;

/// One output sample of the forward model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// (β_X, β_Y, β_Z) (rad).
    pub beta_rad: Vec3,
    /// (φ_X, φ_Y, φ_Z) (rad).
    pub phi_rad: Vec3,
    /// β_X, β_Y, β_Z, φ_X, φ_Y, φ_Z at (or during the last interval at) a stop.
    pub saturated: [bool; 6],
    /// `SATURATED` if any is, `FRICTION_BAND` if a pendulum is stuck by friction.
    pub flags: u32,
}

fn elements_of(block: &SensorBlock) -> [Element; 6] {
    core::array::from_fn(|e| {
        let axis = e % 3;
        let (input_axis, third_axis) = input_and_third_axis(axis);
        let n = INSTRUMENT_OF_AXIS[axis];
        if e < 3 {
            let g = &block.gyros[n];
            Element {
                axis,
                input_axis,
                third_axis,
                is_gyro: true,
                inertia: g.inertia_kg_m2,
                damping: g.damping_n_m_s_rad,
                spring: g.spring_rate_n_m_rad,
                friction: 0.0,
                stop: g.stop_rad,
                gain: g.angular_momentum_kg_m2_s,
                centrifugal: g.q_kg_m2,
                pickoff_bias: g.pickoff_bias_rad,
            }
        } else {
            let a = &block.accelerometers[n];
            Element {
                axis,
                input_axis,
                third_axis,
                is_gyro: false,
                inertia: a.inertia_kg_m2,
                damping: a.damping_n_m_s_rad,
                spring: a.spring_rate_n_m_rad,
                friction: a.friction_n_m,
                stop: a.stop_rad,
                gain: a.mass_kg * a.arm_m,
                centrifugal: -a.d_kg_m2,
                pickoff_bias: a.pickoff_bias_rad,
            }
        }
    })
}

impl SensorSimulator {
    /// A simulator of `block` starting at `t0_s` (s) in the motion `motion`, with integration
    /// sub-steps of at most `max_step_s` (s).
    pub fn new<M: Fn(f64) -> Motion>(
        block: &SensorBlock,
        motion: &M,
        t0_s: f64,
        max_step_s: f64,
        start: Start,
    ) -> Result<Self, SensorError> {
        Self::new_turned(block, motion, t0_s, max_step_s, start, &ALIGNED)
    }

    /// As [`SensorSimulator::new`], each element feeling the motion in its own misaligned axes
    /// `turns` (see [`Turns`]).
    pub fn new_turned<M: Fn(f64) -> Motion>(
        block: &SensorBlock,
        motion: &M,
        t0_s: f64,
        max_step_s: f64,
        start: Start,
        turns: &Turns,
    ) -> Result<Self, SensorError> {
        block.validate()?;
        check_turns(turns)?;
        if !(max_step_s.is_finite() && max_step_s > 0.0) {
            return Err(SensorError::BadArgument {
                argument: "max_step_s",
                requirement: "> 0 and finite",
                value: max_step_s,
                unit: "s",
            });
        }
        let elements = elements_of(block);
        let at_rest = ElementState {
            x: 0.0,
            v: 0.0,
            mode: Mode::Free { direction: 0.0 },
        };
        let mut states = [at_rest; 6];
        if start == Start::SteadyState {
            // Slow manifold to first order: x = x_s − c ẋ_s / K_eff, ẋ = ẋ_s, with x_s the
            // steady-state angle and ẋ_s its rate (one-sided second-order difference).
            let delta_s = 1e-4;
            let m0 = motion(t0_s);
            let m1 = motion(t0_s + delta_s);
            let m2 = motion(t0_s + 2.0 * delta_s);
            for (e, (state, element)) in states.iter_mut().zip(&elements).enumerate() {
                let (m0, m1, m2) = (
                    felt(turns, e, &m0),
                    felt(turns, e, &m1),
                    felt(turns, e, &m2),
                );
                let (x0, saturated) = element.steady_angle(&m0, true);
                if saturated {
                    let side = x0.signum();
                    *state = ElementState {
                        x: x0,
                        v: 0.0,
                        mode: Mode::AtStop { side },
                    };
                    continue;
                }
                if element.friction > 0.0 {
                    // At its steady angle the net torque is zero, inside the friction band: the
                    // pendulum starts stuck there.
                    *state = ElementState {
                        x: x0,
                        v: 0.0,
                        mode: Mode::Stuck,
                    };
                    continue;
                }
                let x1 = element.steady_angle(&m1, true).0;
                let x2 = element.steady_angle(&m2, true).0;
                let rate = (-3.0 * x0 + 4.0 * x1 - x2) / (2.0 * delta_s);
                let slope = element.torque(&m0, x0, true).1;
                let x = x0 - element.damping * rate / (element.spring - slope);
                *state = if x.abs() > element.stop {
                    // Motion too fast for the first-order correction to stay inside the stops.
                    ElementState {
                        x: element.stop.copysign(x),
                        v: 0.0,
                        mode: Mode::AtStop { side: x.signum() },
                    }
                } else {
                    ElementState {
                        x,
                        v: rate,
                        mode: Mode::Free { direction: 0.0 },
                    }
                };
            }
        }
        let mut simulator = Self {
            elements,
            states,
            t_s: t0_s,
            max_step_s,
            touched_stop: [false; 6],
            history: [None; 6],
            fine_until_s: [f64::NEG_INFINITY; 6],
            settling_s: elements.map(|element| element.settling_s()),
            turns: *turns,
        };
        for e in 0..6 {
            simulator.fine_until_s[e] = t0_s + simulator.settling_s[e];
        }
        let m0 = motion(t0_s);
        for e in 0..6 {
            simulator.settle(e, &felt(turns, e, &m0));
        }
        Ok(simulator)
    }

    /// The current reading (and clears the record of stops touched since the last one).
    pub fn reading(&mut self) -> Reading {
        let mut reading = Reading::default();
        for e in 0..6 {
            let state = &self.states[e];
            let axis = e % 3;
            if e < 3 {
                reading.beta_rad[axis] = state.x + self.elements[e].pickoff_bias;
            } else {
                reading.phi_rad[axis] = state.x + self.elements[e].pickoff_bias;
                if state.mode == Mode::Stuck {
                    reading.flags |= flags::FRICTION_BAND | flags::PENDULUM_STUCK[axis];
                }
            }
            let saturated = self.touched_stop[e] || matches!(state.mode, Mode::AtStop { .. });
            reading.saturated[e] = saturated;
            if saturated {
                reading.flags |= flags::SATURATED | flags::ELEMENT_SATURATED[e];
            }
        }
        self.touched_stop = [false; 6];
        reading
    }

    /// Integrates to `t_s` (s, after the current time) and returns the reading there.
    pub fn advance_to<M: Fn(f64) -> Motion>(&mut self, motion: &M, t_s: f64) -> Reading {
        let span = t_s - self.t_s;
        // A span that exceeds a whole number of steps by rounding only (1 ms from the
        // difference of two sample times) takes that whole number: sub-steps may exceed
        // `max_step_s` by 1e-6 of it.
        let ratio = span / self.max_step_s - 1e-6;
        // ⌈ratio⌉ without float rounding functions (no_std); at least one step.
        let truncated = ratio as usize;
        let steps = (truncated + usize::from((truncated as f64) < ratio)).max(1);
        let h = span / steps as f64;
        let t_start = self.t_s;
        let mut m0 = motion(t_start);
        for step in 0..steps {
            let t = t_start + step as f64 * h;
            let nodes = radau_nodes(motion, t, h);
            // The fine steps' nodes, made by the first element that needs them and shared
            // by the aligned ones.
            let mut fine_nodes = None;
            for e in 0..6 {
                match self.turns[e] {
                    None => self.step(e, motion, t, h, &m0, &nodes, &mut fine_nodes),
                    Some(c) => {
                        let motion_e = |time: f64| turned(&c, &motion(time));
                        let nodes_e = nodes.map(|node| turned(&c, &node));
                        self.step(e, &motion_e, t, h, &turned(&c, &m0), &nodes_e, &mut None);
                    }
                }
            }
            m0 = nodes[2];
        }
        self.t_s = t_s;
        self.reading()
    }

    /// Decides the mode of element `e` at rest (stuck, at a stop, or free to move) from the
    /// torque at the current state.
    fn settle(&mut self, e: usize, motion: &Motion) {
        let element = self.elements[e];
        let state = &mut self.states[e];
        let moving = state.v != 0.0;
        match state.mode {
            Mode::Free { .. } if moving => {
                state.mode = Mode::Free {
                    direction: state.v.signum(),
                };
            }
            Mode::AtStop { side } => {
                let torque = element.torque_at_rest(motion, state.x);
                if torque * side < -element.friction {
                    state.mode = Mode::Free {
                        direction: torque.signum(),
                    };
                }
            }
            _ => {
                let torque = element.torque_at_rest(motion, state.x);
                state.mode = if torque.abs() <= element.friction && element.friction > 0.0 {
                    Mode::Stuck
                } else {
                    Mode::Free {
                        direction: torque.signum(),
                    }
                };
            }
        }
    }

    /// One sub-step of element `e` of length h from t (the motion at t and at the Radau nodes
    /// given); while the element's free motion from its start or its last event (leaving a stop
    /// or the friction band, a reversal) has not died out, as [`FINE_STEPS`] shorter steps,
    /// their nodes taken from `fine_nodes` (made there when `None`: the same for every element).
    #[allow(clippy::too_many_arguments)]
    fn step<M: Fn(f64) -> Motion>(
        &mut self,
        e: usize,
        motion: &M,
        t: f64,
        h: f64,
        m0: &Motion,
        nodes: &[Motion; 3],
        fine_nodes: &mut Option<[[Motion; 3]; FINE_STEPS]>,
    ) {
        if t >= self.fine_until_s[e] {
            self.free_step(e, motion, t, h, m0, nodes);
            return;
        }
        let fine = h / FINE_STEPS as f64;
        let table = fine_nodes.get_or_insert_with(|| {
            core::array::from_fn(|k| radau_nodes(motion, t + k as f64 * fine, fine))
        });
        let mut m_start = *m0;
        for (k, nodes_k) in table.iter().enumerate() {
            let t_k = t + k as f64 * fine;
            self.free_step(e, motion, t_k, fine, &m_start, nodes_k);
            m_start = nodes_k[2];
        }
    }

    /// One Radau step of element `e` and then its friction reversal and its stops.
    fn free_step<M: Fn(f64) -> Motion>(
        &mut self,
        e: usize,
        motion: &M,
        t: f64,
        h: f64,
        m0: &Motion,
        nodes: &[Motion; 3],
    ) {
        let was_free = matches!(self.states[e].mode, Mode::Free { .. });
        self.settle(e, m0);
        let Mode::Free { direction } = self.states[e].mode else {
            self.history[e] = None;
            return;
        };
        if !was_free {
            self.fine_until_s[e] = t + self.settling_s[e];
        }
        let start = self.states[e];
        let element = self.elements[e];
        let previous = self.history[e].filter(|history| history.h == h);
        let stepped = radau_newton(
            &element, h, m0, nodes, start.x, start.v, direction, previous,
        );
        let (x, v) = match stepped {
            Ok((x, v, history)) => {
                self.history[e] = Some(history);
                (x, v)
            }
            Err(_) => {
                self.history[e] = None;
                radau(
                    &element, motion, t, h, m0, nodes, start.x, start.v, direction,
                )
            }
        };
        let reversed = element.friction > 0.0 && v * direction < 0.0;
        if reversed {
            self.history[e] = None;
            self.fine_until_s[e] = t + self.settling_s[e];
        }
        if reversed {
            // The element stops within the step: find where ẋ = 0 (linear in ẋ), integrate
            // to there, and decide whether friction holds it.
            let fraction = (start.v / (start.v - v)).clamp(0.0, 1.0);
            let h_stop = fraction * h;
            let to_stop = radau_nodes(motion, t, h_stop);
            let (x_stop, _) = radau(
                &element, motion, t, h_stop, m0, &to_stop, start.x, start.v, direction,
            );
            self.states[e] = ElementState {
                x: x_stop,
                v: 0.0,
                mode: Mode::Stuck,
            };
            let m_b = to_stop[2];
            self.settle_after_stop(e, &m_b);
            if let Mode::Free { direction } = self.states[e].mode {
                let rest = h - h_stop;
                let after = radau_nodes(motion, t + h_stop, rest);
                let (x, v) = radau(
                    &element,
                    motion,
                    t + h_stop,
                    rest,
                    &m_b,
                    &after,
                    x_stop,
                    0.0,
                    direction,
                );
                self.states[e].x = x;
                self.states[e].v = v;
            }
        } else {
            self.states[e].x = x;
            self.states[e].v = v;
        }
        let state = &mut self.states[e];
        if state.x.abs() > element.stop {
            let side = state.x.signum();
            *state = ElementState {
                x: element.stop * side,
                v: 0.0,
                mode: Mode::AtStop { side },
            };
            self.touched_stop[e] = true;
        }
    }

    fn settle_after_stop(&mut self, e: usize, motion: &Motion) {
        let element = self.elements[e];
        let state = &mut self.states[e];
        let torque = element.torque_at_rest(motion, state.x);
        if torque.abs() > element.friction {
            state.mode = Mode::Free {
                direction: torque.signum(),
            };
        }
    }
}

/// √6, for the Radau IIA coefficients.
const SQRT_6: f64 = 2.449_489_742_783_178;

/// Nodes c of the three-stage Radau IIA method (order 5, L-stable, stiffly accurate).
const RADAU_C: [f64; 3] = [(4.0 - SQRT_6) / 10.0, (4.0 + SQRT_6) / 10.0, 1.0];

/// Its coefficients A (Hairer & Wanner, Solving ODEs II, table 5.6).
const RADAU_A: [[f64; 3]; 3] = [
    [
        (88.0 - 7.0 * SQRT_6) / 360.0,
        (296.0 - 169.0 * SQRT_6) / 1800.0,
        (-2.0 + 3.0 * SQRT_6) / 225.0,
    ],
    [
        (296.0 + 169.0 * SQRT_6) / 1800.0,
        (88.0 + 7.0 * SQRT_6) / 360.0,
        (-2.0 - 3.0 * SQRT_6) / 225.0,
    ],
    [(16.0 - SQRT_6) / 36.0, (16.0 + SQRT_6) / 36.0, 1.0 / 9.0],
];

/// A·A: the stage angles are x + c h ẋ + h² (A·A) ẍ_stages.
const RADAU_A2: [[f64; 3]; 3] = square(RADAU_A);

const fn square(a: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    let mut i = 0;
    while i < 3 {
        let mut j = 0;
        while j < 3 {
            out[i][j] = a[i][0] * a[0][j] + a[i][1] * a[1][j] + a[i][2] * a[2][j];
            j += 1;
        }
        i += 1;
    }
    out
}

/// Most simplified-Newton iterations of one Radau step before it is split in two.
const NEWTON_ITERATIONS: usize = 12;

/// Deepest halving of a Radau step whose Newton iteration does not converge.
const MAX_SPLITS: u32 = 16;

/// The motion at the Radau nodes t + c h.
#[inline]
fn radau_nodes<M: Fn(f64) -> Motion>(motion: &M, t: f64, h: f64) -> [Motion; 3] {
    [
        motion(t + RADAU_C[0] * h),
        motion(t + RADAU_C[1] * h),
        motion(t + h),
    ]
}

/// −1/3!, 1/5!, …, 1/11!: the Taylor coefficients of sin d beyond d.
const SIN_TAYLOR: [f64; 5] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];

/// −1/2!, 1/4!, …, 1/12!: those of cos d beyond 1.
const COS_TAYLOR: [f64; 6] = [
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
];

/// Largest |x − x0| (rad) for which [`sin_cos_near`] takes the short series.
const SHORT_TAYLOR_RAD: f64 = 1e-3;

/// sin and cos of x from those of a nearby x0 (`s0`, `c0`): by the Taylor series of the
/// difference when it is below 0.05 rad (exact to rounding), else directly.
#[inline]
fn sin_cos_near(x: f64, x0: f64, s0: f64, c0: f64) -> (f64, f64) {
    let d = x - x0;
    if d.abs() > 0.05 {
        return sin_cos(x);
    }
    let d2 = d * d;
    // Horner in d² with the coefficients ±1/n! as constants (no divisions).
    let [s3, s5, s7, s9, s11] = SIN_TAYLOR;
    let [c2, c4, c6, c8, c10, c12] = COS_TAYLOR;
    let (sin_d, cos_d) = if d.abs() <= SHORT_TAYLOR_RAD {
        // The usual case, a change within one step: sin d to d^5/5!, cos d to d^6/6!; the
        // rest is below 2e-25 for |d| ≤ 1e-3.
        (
            d * (1.0 + d2 * (s3 + d2 * s5)),
            1.0 + d2 * (c2 + d2 * (c4 + d2 * c6)),
        )
    } else {
        // sin d to d^11/11!, cos d to d^12/12!: the rest is below 1e-22 for |d| ≤ 0.05.
        (
            d * (1.0 + d2 * (s3 + d2 * (s5 + d2 * (s7 + d2 * (s9 + d2 * s11))))),
            1.0 + d2 * (c2 + d2 * (c4 + d2 * (c6 + d2 * (c8 + d2 * (c10 + d2 * c12))))),
        )
    };
    (s0 * cos_d + c0 * sin_d, c0 * cos_d - s0 * sin_d)
}

/// One step of (x, ẋ) over h from t by the three-stage Radau IIA method, the motion at t and
/// at the nodes given; the stage equations are solved by simplified Newton iteration with the
/// torque's slope at the start. A step whose iteration does not converge is done as two halves.
#[allow(clippy::too_many_arguments)]
fn radau<M: Fn(f64) -> Motion>(
    element: &Element,
    motion: &M,
    t: f64,
    h: f64,
    m0: &Motion,
    nodes: &[Motion; 3],
    x: f64,
    v: f64,
    direction: f64,
) -> (f64, f64) {
    radau_or_split(element, motion, t, h, m0, nodes, x, v, direction, 0)
}

#[allow(clippy::too_many_arguments)]
fn radau_or_split<M: Fn(f64) -> Motion>(
    element: &Element,
    motion: &M,
    t: f64,
    h: f64,
    m0: &Motion,
    nodes: &[Motion; 3],
    x: f64,
    v: f64,
    direction: f64,
    depth: u32,
) -> (f64, f64) {
    let accept = depth >= MAX_SPLITS;
    match radau_newton(element, h, m0, nodes, x, v, direction, None) {
        Ok((x, v, _)) => return (x, v),
        Err(end) if accept => return end,
        Err(_) => {}
    }
    let half = 0.5 * h;
    let first = radau_nodes(motion, t, half);
    let (x_mid, v_mid) = radau_or_split(
        element,
        motion,
        t,
        half,
        m0,
        &first,
        x,
        v,
        direction,
        depth + 1,
    );
    let second = radau_nodes(motion, t + half, h - half);
    radau_or_split(
        element,
        motion,
        t + half,
        h - half,
        &first[2],
        &second,
        x_mid,
        v_mid,
        direction,
        depth + 1,
    )
}

/// Weights that extrapolate the cubic through a step's accelerations at 0, c₁, c₂, 1 to the
/// next step's nodes 1 + c_i (steps of equal length).
const EXTRAPOLATION: [[f64; 4]; 3] = extrapolation_weights();

const fn extrapolation_weights() -> [[f64; 4]; 3] {
    let p = [0.0, RADAU_C[0], RADAU_C[1], 1.0];
    let mut out = [[0.0; 4]; 3];
    let mut i = 0;
    while i < 3 {
        let q = 1.0 + RADAU_C[i];
        let mut m = 0;
        while m < 4 {
            let mut weight = 1.0;
            let mut l = 0;
            while l < 4 {
                if l != m {
                    weight *= (q - p[l]) / (p[m] - p[l]);
                }
                l += 1;
            }
            out[i][m] = weight;
            m += 1;
        }
        i += 1;
    }
    out
}

/// The stage accelerations predicted from the previous step's.
fn extrapolated(previous: &[f64; 4]) -> [f64; 3] {
    EXTRAPOLATION.map(|row| {
        row[0] * previous[0] + row[1] * previous[1] + row[2] * previous[2] + row[3] * previous[3]
    })
}

/// One step of (x, ẋ) over h by the three-stage Radau IIA method, the motion at t and at the
/// nodes given: the stage equations solved by simplified Newton iteration, started from the
/// stages extrapolated from the `previous` step of the same length (else from the acceleration
/// at the start). `Ok` with the end (x, ẋ) and what the next step needs, `Err` with the end of
/// the last iterate if the iteration did not converge.
#[allow(clippy::too_many_arguments)]
fn radau_newton(
    element: &Element,
    h: f64,
    m0: &Motion,
    nodes: &[Motion; 3],
    x: f64,
    v: f64,
    direction: f64,
    previous: Option<History>,
) -> Result<(f64, f64, History), (f64, f64)> {
    let (j, c, k) = (element.inertia, element.damping, element.spring);
    let drive =
        |torque: f64, xi: f64, vi: f64| torque - k * xi - c * vi - element.friction * direction;
    let h2 = h * h;
    let stage = |accelerations: &[f64; 3], i: usize| {
        let (a2, a1) = (&RADAU_A2[i], &RADAU_A[i]);
        let mut xi = x + RADAU_C[i] * h * v;
        let mut vi = v;
        for m in 0..3 {
            xi += h2 * a2[m] * accelerations[m];
            vi += h * a1[m] * accelerations[m];
        }
        (xi, vi)
    };
    // The start: from the previous step's end, else evaluated.
    let (a0, base, slope0, guess) = match previous {
        Some(history) => (
            history.accelerations[3],
            history.end,
            history.end_slope,
            extrapolated(&history.accelerations),
        ),
        None => {
            let (s0, c0) = sin_cos(x);
            let (torque0, slope0) = element.torque_sc(m0, s0, c0, true);
            let a0 = drive(torque0, x, v) / j;
            (a0, (x, s0, c0), slope0, [a0; 3])
        }
    };
    let stiffness = k - slope0;
    let reused = previous.filter(|history| {
        (stiffness - history.stiffness).abs() <= STIFFNESS_CHANGE * history.stiffness.abs()
    });
    let (stiffness, inverse) = match reused {
        Some(history) => (history.stiffness, history.inverse),
        None => match newton_inverse(element, h, stiffness) {
            Some(inverse) => (stiffness, inverse),
            None => return Err(stage(&guess, 2)),
        },
    };
    let tolerance = 4e-16 * x.abs() + 1e-17;
    let mut accelerations = guess;
    let mut end = base;
    let mut end_slope = slope0;
    for _ in 0..NEWTON_ITERATIONS {
        let mut residual = [0.0; 3];
        for (i, r) in residual.iter_mut().enumerate() {
            let (xi, vi) = stage(&accelerations, i);
            let (si, ci) = sin_cos_near(xi, base.0, base.1, base.2);
            let (torque, slope) = element.torque_sc(&nodes[i], si, ci, true);
            *r = j * accelerations[i] - drive(torque, xi, vi);
            if i == 2 {
                (end, end_slope) = ((xi, si, ci), slope);
            }
        }
        let mut largest = 0.0_f64;
        for (a, row) in accelerations.iter_mut().zip(&inverse) {
            let delta = row[0] * residual[0] + row[1] * residual[1] + row[2] * residual[2];
            *a -= delta;
            largest = largest.max(delta.abs());
        }
        if !largest.is_finite() {
            break;
        }
        let converged = h2 * largest <= tolerance;
        if converged {
            let (x1, v1) = stage(&accelerations, 2);
            let [a1, a2, a3] = accelerations;
            let history = History {
                h,
                accelerations: [a0, a1, a2, a3],
                end,
                end_slope,
                stiffness,
                inverse,
            };
            return Ok((x1, v1, history));
        }
    }
    Err(stage(&accelerations, 2))
}

/// The inverse of the Newton matrix J·I + s h² A² + c h A of a Radau step with stiffness s.
fn newton_inverse(element: &Element, h: f64, stiffness: f64) -> Option<[[f64; 3]; 3]> {
    let mut matrix = [[0.0; 3]; 3];
    for (row, (a2, a1)) in matrix.iter_mut().zip(RADAU_A2.iter().zip(&RADAU_A)) {
        for (entry, (&a2_ij, &a_ij)) in row.iter_mut().zip(a2.iter().zip(a1)) {
            *entry = stiffness * h * h * a2_ij + element.damping * h * a_ij;
        }
    }
    for (i, row) in matrix.iter_mut().enumerate() {
        row[i] += element.inertia;
    }
    inverse3(&matrix)
}

/// The inverse of a 3×3 matrix, `None` if it is singular.
fn inverse3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cofactor =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adjugate = [
        [
            cofactor(1, 2, 1, 2),
            -cofactor(0, 2, 1, 2),
            cofactor(0, 1, 1, 2),
        ],
        [
            -cofactor(1, 2, 0, 2),
            cofactor(0, 2, 0, 2),
            -cofactor(0, 1, 0, 2),
        ],
        [
            cofactor(1, 2, 0, 1),
            -cofactor(0, 2, 0, 1),
            cofactor(0, 1, 0, 1),
        ],
    ];
    let determinant =
        m[0][0] * adjugate[0][0] + m[0][1] * adjugate[1][0] + m[0][2] * adjugate[2][0];
    if determinant == 0.0 || !determinant.is_finite() {
        return None;
    }
    let scale = 1.0 / determinant;
    Some(adjugate.map(|row| row.map(|value| value * scale)))
}

/// Output slices of [`deflection_angles`], one row per sample.
#[derive(Debug)]
pub struct AngleSlices<'a> {
    /// (β_X, β_Y, β_Z) (rad).
    pub beta_rad: &'a mut [[f64; 3]],
    /// (φ_X, φ_Y, φ_Z) (rad).
    pub phi_rad: &'a mut [[f64; 3]],
    /// β_X, β_Y, β_Z, φ_X, φ_Y, φ_Z at a stop.
    pub saturated: &'a mut [[bool; 6]],
    /// `SATURATED`, `FRICTION_BAND`.
    pub flags: &'a mut [u32],
}

/// The deflection angles of `block` at the times `t_s` (s, strictly increasing) in the body
/// motion `motion`, with `physics` (`Full`: integrated with sub-steps of at most `max_step_s`
/// and started as `start`; `Paper`, `Naive`: the algebraic models).
pub fn deflection_angles<M: Fn(f64) -> Motion>(
    block: &SensorBlock,
    physics: Physics,
    motion: &M,
    t_s: &[f64],
    max_step_s: f64,
    start: Start,
    out: AngleSlices<'_>,
) -> Result<(), SensorError> {
    deflection_angles_turned(
        block, physics, motion, t_s, max_step_s, start, &ALIGNED, out,
    )
}

/// As [`deflection_angles`], each element feeling the motion in its own misaligned axes
/// `turns` (see [`Turns`]): one run for a block of misaligned instruments.
#[allow(clippy::too_many_arguments)]
pub fn deflection_angles_turned<M: Fn(f64) -> Motion>(
    block: &SensorBlock,
    physics: Physics,
    motion: &M,
    t_s: &[f64],
    max_step_s: f64,
    start: Start,
    turns: &Turns,
    out: AngleSlices<'_>,
) -> Result<(), SensorError> {
    block.validate()?;
    check_times(t_s)?;
    check_turns(turns)?;
    let n = t_s.len();
    for (argument, len) in [
        ("beta_rad", out.beta_rad.len()),
        ("phi_rad", out.phi_rad.len()),
        ("saturated", out.saturated.len()),
        ("flags", out.flags.len()),
    ] {
        if len != n {
            return Err(SensorError::LengthMismatch {
                argument,
                len,
                expected: n,
            });
        }
    }
    let mut write = |index: usize, reading: Reading| {
        out.beta_rad[index] = reading.beta_rad.into();
        out.phi_rad[index] = reading.phi_rad.into();
        out.saturated[index] = reading.saturated;
        out.flags[index] = reading.flags;
    };
    match physics {
        Level::Full => {
            let Some(&t0) = t_s.first() else {
                return Ok(());
            };
            let sub_steps = (t_s[n - 1] - t0) / max_step_s;
            if sub_steps > MAX_SUB_STEPS {
                return Err(SensorError::BadArgument {
                    argument: "max_step_s",
                    requirement: "large enough for at most 1e8 sub-steps over the run",
                    value: max_step_s,
                    unit: "s",
                });
            }
            let mut simulator =
                SensorSimulator::new_turned(block, motion, t0, max_step_s, start, turns)?;
            write(0, simulator.reading());
            for (index, &t) in t_s.iter().enumerate().skip(1) {
                write(index, simulator.advance_to(motion, t));
            }
        }
        Level::Paper | Level::Naive => {
            let elements = elements_of(block);
            for (index, &t) in t_s.iter().enumerate() {
                write(
                    index,
                    algebraic_reading(&elements, &motion(t), physics, turns),
                );
            }
        }
    }
    let non_finite = |row: &[f64; 3]| row.iter().any(|x| !x.is_finite());
    match (0..n).find(|&index| non_finite(&out.beta_rad[index]) || non_finite(&out.phi_rad[index]))
    {
        Some(index) => Err(SensorError::NonFiniteAngle {
            index,
            t_s: t_s[index],
        }),
        None => Ok(()),
    }
}

fn algebraic_reading(
    elements: &[Element; 6],
    body_motion: &Motion,
    physics: Physics,
    turns: &Turns,
) -> Reading {
    let mut reading = Reading::default();
    for (e, element) in elements.iter().enumerate() {
        let motion = &felt(turns, e, body_motion);
        let (x, saturated) = if physics == Level::Paper {
            element.steady_angle(motion, element.is_gyro)
        } else {
            let (i, _) = input_and_third_axis(element.axis);
            let input = if element.is_gyro {
                motion.omega_b_rad_s[i]
            } else {
                motion.w_b_m_s2[i]
            };
            let x = element.gain * input / element.spring;
            if x.abs() > element.stop {
                (element.stop.copysign(x), true)
            } else {
                (x, false)
            }
        };
        if e < 3 {
            reading.beta_rad[e] = x + element.pickoff_bias;
        } else {
            reading.phi_rad[e - 3] = x + element.pickoff_bias;
        }
        reading.saturated[e] = saturated;
        if saturated {
            reading.flags |= flags::SATURATED | flags::ELEMENT_SATURATED[e];
        }
    }
    reading
}
