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
//! The `full` physics integrates these by the classical Runge–Kutta method with sub-steps of at
//! most `max_step_s`, so the angles do not depend on the output rate beyond the integration
//! error. It starts on the slow manifold of the initial motion (the steady-state angle, corrected
//! for its rate) unless asked to start at rest. Dry friction has a proper stuck phase: when ẋ
//! reverses within a sub-step the element stops there and stays stuck while |T − K x| ≤ F. The
//! stops clamp the angle (the element rests at the stop, ẋ = 0, until the torque turns it back)
//! and flag the sample `SATURATED`.
//!
//! The `paper` and `naive` physics are the algebraic models the corresponding compensation levels
//! invert: the steady state `K x = T` without the accelerometers' D-term, and `x = H ω_i / C`,
//! `x = m L W_i / k_Y`.

use super::{input_and_third_axis, SensorBlock, SensorError, INSTRUMENT_OF_AXIS};
use crate::compensation::Level;
use crate::flags;
use crate::math::sin_cos;
use crate::Vec3;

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

/// Default largest integration sub-step (s): 1/20 of the accelerometers' natural period and
/// 1/25 of the gyros' 1/ω_n for the paper's instruments.
pub const DEFAULT_MAX_STEP_S: f64 = 5e-5;

/// Most integration sub-steps one `full` forward run may take (about a minute of computing), so
/// that a run cannot hang on a tiny `max_step_s`.
pub const MAX_SUB_STEPS: f64 = 1e8;

/// Motion given as samples on a time grid: ω by cubic Hermite interpolation with ω̇ (ω̇ between
/// samples is the derivative of that cubic), W by cubic Lagrange interpolation through the four
/// nearest samples.
#[derive(Debug, Clone, Copy)]
pub struct SampledMotion<'a> {
    t_s: &'a [f64],
    omega_b_rad_s: &'a [[f64; 3]],
    omega_dot_b_rad_s2: &'a [[f64; 3]],
    w_b_m_s2: &'a [[f64; 3]],
}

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
        })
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
        let i = self
            .t_s
            .partition_point(|&t| t <= t_s)
            .saturating_sub(1)
            .min(n - 2);
        let (t0, t1) = (self.t_s[i], self.t_s[i + 1]);
        let h = t1 - t0;
        let s = (t_s - t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d01, d11) = (
            (6.0 * s2 - 6.0 * s) / h,
            3.0 * s2 - 4.0 * s + 1.0,
            (-6.0 * s2 + 6.0 * s) / h,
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
        let first = i.saturating_sub(1).min(n.saturating_sub(4));
        let last = (first + 3).min(n - 1);
        let mut w = Vec3::zeros();
        for m in first..=last {
            let mut weight = 1.0;
            for l in first..=last {
                if l != m {
                    weight *= (t_s - self.t_s[l]) / (self.t_s[m] - self.t_s[l]);
                }
            }
            w += weight * Vec3::from(self.w_b_m_s2[m]);
        }
        Motion {
            omega_b_rad_s: h00 * w0 + h10 * h * wd0 + h01 * w1 + h11 * h * wd1,
            omega_dot_b_rad_s2: d00 * w0 + d10 * wd0 + d01 * w1 + d11 * wd1,
            w_b_m_s2: w,
        }
    }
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
}

impl Element {
    /// T(t, x) and dT/dx, with the centrifugal term only when `with_centrifugal`.
    #[inline]
    fn torque(&self, motion: &Motion, x: f64, with_centrifugal: bool) -> (f64, f64) {
        let (i, j) = input_and_third_axis(self.axis);
        let omega = &motion.omega_b_rad_s;
        let input = if self.is_gyro {
            omega
        } else {
            &motion.w_b_m_s2
        };
        let (s, c) = sin_cos(x);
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

    /// ẍ while moving with friction sign `direction` (±1).
    #[inline]
    fn acceleration(&self, motion: &Motion, x: f64, v: f64, direction: f64) -> f64 {
        let (torque, _) = self.torque(motion, x, true);
        (torque - self.spring * x - self.damping * v - self.friction * direction) / self.inertia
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
}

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
        let n = INSTRUMENT_OF_AXIS[axis];
        if e < 3 {
            let g = &block.gyros[n];
            Element {
                axis,
                is_gyro: true,
                inertia: g.inertia_kg_m2,
                damping: g.damping_n_m_s_rad,
                spring: g.spring_rate_n_m_rad,
                friction: 0.0,
                stop: g.stop_rad,
                gain: g.angular_momentum_kg_m2_s,
                centrifugal: g.q_kg_m2,
            }
        } else {
            let a = &block.accelerometers[n];
            Element {
                axis,
                is_gyro: false,
                inertia: a.inertia_kg_m2,
                damping: a.damping_n_m_s_rad,
                spring: a.spring_rate_n_m_rad,
                friction: a.friction_n_m,
                stop: a.stop_rad,
                gain: a.mass_kg * a.arm_m,
                centrifugal: -a.d_kg_m2,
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
        block.validate()?;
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
            for (state, element) in states.iter_mut().zip(&elements) {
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
        };
        for e in 0..6 {
            simulator.settle(e, &motion(t0_s));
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
                reading.beta_rad[axis] = state.x;
            } else {
                reading.phi_rad[axis] = state.x;
                if state.mode == Mode::Stuck {
                    reading.flags |= flags::FRICTION_BAND;
                }
            }
            let saturated = self.touched_stop[e] || matches!(state.mode, Mode::AtStop { .. });
            reading.saturated[e] = saturated;
            if saturated {
                reading.flags |= flags::SATURATED;
            }
        }
        self.touched_stop = [false; 6];
        reading
    }

    /// Integrates to `t_s` (s, after the current time) and returns the reading there.
    pub fn advance_to<M: Fn(f64) -> Motion>(&mut self, motion: &M, t_s: f64) -> Reading {
        let span = t_s - self.t_s;
        let ratio = span / self.max_step_s;
        // ⌈ratio⌉ without float rounding functions (no_std); at least one step.
        let truncated = ratio as usize;
        let steps = (truncated + usize::from((truncated as f64) < ratio)).max(1);
        let h = span / steps as f64;
        let t_start = self.t_s;
        for step in 0..steps {
            let t = t_start + step as f64 * h;
            self.step(motion, t, h);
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

    /// One Runge–Kutta sub-step of length h from t for every free element, then the friction
    /// reversals and the stops.
    fn step<M: Fn(f64) -> Motion>(&mut self, motion: &M, t: f64, h: f64) {
        let m0 = motion(t);
        for e in 0..6 {
            self.settle(e, &m0);
        }
        let m_half = motion(t + 0.5 * h);
        let m1 = motion(t + h);
        let before = self.states;
        for (e, start) in before.iter().enumerate() {
            let Mode::Free { direction } = self.states[e].mode else {
                continue;
            };
            let element = self.elements[e];
            let (x, v) = rk4(
                &element,
                [&m0, &m_half, &m1],
                start.x,
                start.v,
                h,
                direction,
            );
            let reversed = element.friction > 0.0 && v * direction < 0.0;
            if reversed {
                // The element stops within the step: find where ẋ = 0 (linear in ẋ), integrate
                // to there, and decide whether friction holds it.
                let fraction = (start.v / (start.v - v)).clamp(0.0, 1.0);
                let h_stop = fraction * h;
                let (m_a, m_b) = (motion(t + 0.5 * h_stop), motion(t + h_stop));
                let (x_stop, _) = rk4(
                    &element,
                    [&m0, &m_a, &m_b],
                    start.x,
                    start.v,
                    h_stop,
                    direction,
                );
                self.states[e] = ElementState {
                    x: x_stop,
                    v: 0.0,
                    mode: Mode::Stuck,
                };
                self.settle_after_stop(e, &m_b);
                if let Mode::Free { direction } = self.states[e].mode {
                    let rest = h - h_stop;
                    let (m_c, m_d) = (motion(t + h_stop + 0.5 * rest), motion(t + h));
                    let (x, v) = rk4(&element, [&m_b, &m_c, &m_d], x_stop, 0.0, rest, direction);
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

/// One classical Runge–Kutta step of (x, ẋ) over h with the motion at t, t + h/2 and t + h.
#[inline]
fn rk4(
    element: &Element,
    [m0, m_half, m1]: [&Motion; 3],
    x: f64,
    v: f64,
    h: f64,
    direction: f64,
) -> (f64, f64) {
    let a1 = element.acceleration(m0, x, v, direction);
    let (x2, v2) = (x + 0.5 * h * v, v + 0.5 * h * a1);
    let a2 = element.acceleration(m_half, x2, v2, direction);
    let (x3, v3) = (x + 0.5 * h * v2, v + 0.5 * h * a2);
    let a3 = element.acceleration(m_half, x3, v3, direction);
    let (x4, v4) = (x + h * v3, v + h * a3);
    let a4 = element.acceleration(m1, x4, v4, direction);
    (
        x + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
        v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
    )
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
    block.validate()?;
    check_times(t_s)?;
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
            let mut simulator = SensorSimulator::new(block, motion, t0, max_step_s, start)?;
            write(0, simulator.reading());
            for (index, &t) in t_s.iter().enumerate().skip(1) {
                write(index, simulator.advance_to(motion, t));
            }
        }
        Level::Paper | Level::Naive => {
            let elements = elements_of(block);
            for (index, &t) in t_s.iter().enumerate() {
                write(index, algebraic_reading(&elements, &motion(t), physics));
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

fn algebraic_reading(elements: &[Element; 6], motion: &Motion, physics: Physics) -> Reading {
    let mut reading = Reading::default();
    for (e, element) in elements.iter().enumerate() {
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
            reading.beta_rad[e] = x;
        } else {
            reading.phi_rad[e - 3] = x;
        }
        reading.saturated[e] = saturated;
        if saturated {
            reading.flags |= flags::SATURATED;
        }
    }
    reading
}
