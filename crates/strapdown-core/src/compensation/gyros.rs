//! Block 1: ω and ω̇ from the gyro angles β (spec section 4, the paper's eq. 3 and its `full`
//! extension).
//!
//! With output axis k, input axis i and third axis j ([`input_and_third_axis`]), gyro k obeys
//! G_k(ω) = H(ω_i cos β + ω_j sin β) + Q[(ω_i² − ω_j²) sin β cos β − ω_i ω_j cos 2β]
//! = C β (+ b β̇ + B β̈ at `full`) + B ω̇_k. The three equations are solved together for ω by
//! Newton's method from the solution of their linear part (closed form, determinant
//! H_X H_Y H_Z (cX cY cZ + sX sY sZ)).
//!
//! ω̇ enters only through the small term B ω̇_k (B/H ≈ 2e-4 s). ω⁽⁰⁾, the solution without it
//! ([`Gyros::provisional_rate`]), goes through one five-point stencil (the driver's), which
//! gives ω̇⁽⁰⁾ and ω̈⁽⁰⁾ (and β̇). With J the Jacobian of the gyro equations the B ω̇ term moves ω
//! by δ = J⁻¹ B ω̇⁽⁰⁾ to first order, and its derivative follows from J δ = B ω̇⁽⁰⁾ by the
//! product rule: δ̇ = J⁻¹ (B ω̈⁽⁰⁾ − J̇ δ), with J̇ in closed form from β̇ and ω̇⁽⁰⁾. Then
//! ω̇ = ω̇⁽⁰⁾ + δ̇ and ω is the solution with B ω̇ ([`Gyros::final_rate`]).

use super::{
    cross_coupled_solve, FINAL_TOLERANCE, MAX_NEWTON_ITERATIONS, PROVISIONAL_TOLERANCE,
    STOP_TOLERANCE,
};
use crate::flags;
use crate::math::fast_sin_cos;
use crate::sensors::{input_and_third_axis, SensorBlock, INSTRUMENT_OF_AXIS};
use crate::{Mat3, Vec3};

/// The constants of the gyro of one output axis, in the form the solves need.
#[derive(Debug, Clone, Copy)]
struct GyroAxis {
    inertia: f64,
    q: f64,
    h: f64,
    inv_h: f64,
    spring: f64,
    damping: f64,
    /// |angle| (rad) from which it counts as at the stop: the stop less [`STOP_TOLERANCE`].
    stop_threshold: f64,
}

/// The three gyros, by output axis.
#[derive(Debug, Clone)]
pub(super) struct Gyros {
    axes: [GyroAxis; 3],
    /// max_k |Q_k| (kg·m²): |G''(a, b)_k| ≤ 4 |Q_k| |a|∞ |b|∞ for the second derivative G'' of
    /// the gyro equations (constant: they are quadratic in ω).
    largest_q: f64,
}

/// What a sample carries through the driver's stages for block 1.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct GyroState {
    /// β by body axis (rad).
    pub(super) beta: Vec3,
    /// The gyro equations' coefficients at this sample's β, by output axis.
    rows: [GyroRow; 3],
    /// The right-hand side without B ω̇_k: C β (+ b β̇ + B β̈ at `full`), N·m.
    torque: Vec3,
    /// ω⁽⁰⁾, the solution without B ω̇ (rad/s); at `naive`, ω.
    pub(super) omega: Vec3,
    /// The linear solution, where the stored Jacobian is evaluated (rad/s).
    anchor: Vec3,
    /// Inverse of the Jacobian at the linear solution, within (Q/H) 3e-4 |ω| of that at ω⁽⁰⁾
    /// (s/(kg·m²)).
    inverse: Mat3,
    /// Its induced ∞-norm (largest row sum of |·|).
    inverse_norm: f64,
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
    fn new(axis: &GyroAxis, s: f64, c: f64) -> Self {
        Self {
            h_cos: axis.h * c,
            h_sin: axis.h * s,
            q_sin_cos: axis.q * s * c,
            q_cos_2: axis.q * (c * c - s * s),
        }
    }
}

impl Gyros {
    /// The gyros of `block` (validated by the caller), by output axis.
    pub(super) fn new(block: &SensorBlock) -> Self {
        let axes: [GyroAxis; 3] = core::array::from_fn(|k| {
            let g = block.gyros[INSTRUMENT_OF_AXIS[k]];
            GyroAxis {
                inertia: g.inertia_kg_m2,
                q: g.q_kg_m2,
                h: g.angular_momentum_kg_m2_s,
                inv_h: 1.0 / g.angular_momentum_kg_m2_s,
                spring: g.spring_rate_n_m_rad,
                damping: g.damping_n_m_s_rad,
                stop_threshold: g.stop_rad * (1.0 - STOP_TOLERANCE),
            }
        });
        Self {
            largest_q: axes.iter().map(|axis| axis.q.abs()).fold(0.0, f64::max),
            axes,
        }
    }

    /// The per-instrument `SATURATED` bits (`flags::ELEMENT_SATURATED`) of the angles of
    /// `beta_rad` (by body axis) at their gyro's stop (within [`STOP_TOLERANCE`]) or beyond; 0 if
    /// none is.
    #[inline(always)]
    pub(super) fn saturated(&self, beta_rad: &Vec3) -> u32 {
        let mut saturated = 0;
        for k in 0..3 {
            if beta_rad[k].abs() >= self.axes[k].stop_threshold {
                saturated |= flags::ELEMENT_SATURATED[k];
            }
        }
        saturated
    }

    /// `naive`: ω_i = C β / H, written into `state.omega`.
    #[inline(always)]
    pub(super) fn naive_rate(&self, state: &mut GyroState) {
        for k in 0..3 {
            let (i, _) = input_and_third_axis(k);
            let axis = &self.axes[k];
            state.omega[i] = axis.spring * state.beta[k] / axis.h;
        }
    }

    /// ω⁽⁰⁾, the solution without B ω̇, into `state.omega`, from β (in `state`), β̇ and β̈ (zero
    /// below `full`); stores the rows, the torque and the Jacobian inverse the final solve
    /// uses. Returns the flags to add to `sample_flags`.
    #[inline(always)]
    pub(super) fn provisional_rate(
        &self,
        state: &mut GyroState,
        beta_dot: &Vec3,
        beta_ddot: &Vec3,
        sample_flags: u32,
    ) -> u32 {
        let (mut sin_beta, mut cos_beta, mut torque_over_h) =
            (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        for k in 0..3 {
            let axis = &self.axes[k];
            let (s, c) = fast_sin_cos(state.beta[k]);
            (sin_beta[k], cos_beta[k]) = (s, c);
            state.rows[k] = GyroRow::new(axis, s, c);
            state.torque[k] = axis.spring * state.beta[k]
                + (axis.damping * beta_dot[k] + axis.inertia * beta_ddot[k]);
            torque_over_h[k] = state.torque[k] * axis.inv_h;
        }
        let linear = cross_coupled_solve(&cos_beta, &sin_beta, &torque_over_h);
        // The linear solution is within Q|ω|/H ≈ 3e-4 of ω⁽⁰⁾; the Jacobian there makes every
        // later iteration (this solve's and the final one's, which moves ω by only B ω̇ / H)
        // Newton-fast from the start.
        let jacobian_inverse = linear.and_then(|linear| jacobian_inverse(state, &linear));
        let (Some(linear), Some(inverse)) = (linear, jacobian_inverse) else {
            state.omega = Vec3::repeat(f64::NAN);
            state.inverse = Mat3::repeat(f64::NAN);
            return if sample_flags & flags::INVALID_INPUT == 0 {
                flags::SINGULAR
            } else {
                0
            };
        };
        state.anchor = linear;
        state.inverse = inverse;
        state.inverse_norm = (0..3)
            .map(|row| inverse.row(row).abs().sum())
            .fold(0.0, f64::max);
        let (omega, solve_flags) = self.solve(
            state,
            &state.torque,
            linear,
            PROVISIONAL_TOLERANCE,
            sample_flags,
        );
        state.omega = omega;
        solve_flags
    }

    /// ω̇ and the final ω with B ω̇ from ω̇⁽⁰⁾ (`provisional_rate`), ω̈⁽⁰⁾
    /// (`provisional_acceleration`) and β̇, with the flags the solve adds.
    #[inline(always)]
    pub(super) fn final_rate(
        &self,
        state: &GyroState,
        provisional_rate: &Vec3,
        provisional_acceleration: &Vec3,
        beta_dot: &Vec3,
        sample_flags: u32,
    ) -> (Vec3, Vec3, u32) {
        let inverse = &state.inverse;
        let shift = inverse * self.inertia_times(provisional_rate);
        let jacobian_rate_times_shift =
            jacobian_rate_times(state, provisional_rate, beta_dot, &shift);
        let omega_dot = provisional_rate
            + inverse * (self.inertia_times(provisional_acceleration) - jacobian_rate_times_shift);
        let rhs = state.torque + self.inertia_times(&omega_dot);
        let start = state.omega + inverse * self.inertia_times(&omega_dot);
        let (omega, solve_flags) = self.solve(state, &rhs, start, FINAL_TOLERANCE, sample_flags);
        (omega, omega_dot, solve_flags)
    }

    /// (B_k ω̇_k) by output axis k (N·m).
    #[inline(always)]
    fn inertia_times(&self, omega_dot: &Vec3) -> Vec3 {
        Vec3::from_fn(|k, _| self.axes[k].inertia * omega_dot[k])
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
    fn solve(
        &self,
        state: &GyroState,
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
        let inverse = &state.inverse;
        let curvature = 4.0 * self.largest_q * state.inverse_norm;
        let mut omega = start;
        let mut previous_step = f64::INFINITY;
        for _ in 0..MAX_NEWTON_ITERATIONS {
            let step = inverse * residual(state, &omega, rhs);
            let from_anchor = size_of(&(omega - state.anchor));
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
            let Some(jacobian_inverse) = jacobian_inverse(state, &omega) else {
                return (Vec3::repeat(f64::NAN), flags::SINGULAR);
            };
            let step = jacobian_inverse * residual(state, &omega, rhs);
            omega -= step;
            if size_of(&step) <= tolerance {
                return (omega, 0);
            }
        }
        (omega, flags::NOT_CONVERGED)
    }
}

/// Residual G(ω) − rhs of the gyro equations,
/// G_k(ω) = H(ω_i cos β + ω_j sin β) + Q[(ω_i² − ω_j²) sin β cos β − ω_i ω_j cos 2β].
#[inline(always)]
fn residual(state: &GyroState, omega: &Vec3, rhs: &Vec3) -> Vec3 {
    Vec3::from_fn(|k, _| {
        let (i, j) = input_and_third_axis(k);
        let row = &state.rows[k];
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
fn jacobian_inverse(state: &GyroState, omega: &Vec3) -> Option<Mat3> {
    // entry[k] = (J_ki, J_kj) with (i, j) = (k + 1, k + 2) mod 3.
    let entry = |k: usize| {
        let (i, j) = input_and_third_axis(k);
        let row = &state.rows[k];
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

/// J̇ δ, the rate of change of the gyro Jacobian (see [`jacobian_inverse`]) along the motion
/// (β̇ = `beta_dot`, ω̇ = `omega_dot`, at the sample's ω⁽⁰⁾) applied to δ. With ċ = −s β̇,
/// ṡ = c β̇, (s c)˙ = cos 2β β̇ and (cos 2β)˙ = −4 s c β̇ by output axis k:
/// J̇_ki = −H s β̇ + Q(2 ω̇_i s c + 2 ω_i cos 2β β̇ − ω̇_j cos 2β + 4 ω_j s c β̇),
/// J̇_kj = H c β̇ + Q(−2 ω̇_j s c − 2 ω_j cos 2β β̇ − ω̇_i cos 2β + 4 ω_i s c β̇).
#[inline(always)]
fn jacobian_rate_times(state: &GyroState, omega_dot: &Vec3, beta_dot: &Vec3, delta: &Vec3) -> Vec3 {
    let omega = &state.omega;
    Vec3::from_fn(|k, _| {
        let (i, j) = input_and_third_axis(k);
        let row = &state.rows[k];
        let (wi, wj, wi_dot, wj_dot) = (omega[i], omega[j], omega_dot[i], omega_dot[j]);
        let rate = beta_dot[k];
        let along_input = row.q_sin_cos * (4.0 * wj * rate + 2.0 * wi_dot)
            + (row.q_cos_2 * (2.0 * wi * rate - wj_dot) - row.h_sin * rate);
        let along_third = row.q_sin_cos * (4.0 * wi * rate - 2.0 * wj_dot)
            + (row.h_cos * rate - row.q_cos_2 * (2.0 * wj * rate + wi_dot));
        along_input * delta[i] + along_third * delta[j]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sin_cos;

    /// The paper's gyros with every Q made large, so that the nonlinear terms are well above
    /// round-off.
    fn strongly_nonlinear_gyros() -> Gyros {
        let mut block = SensorBlock::paper();
        for (gyro, q) in block.gyros.iter_mut().zip([2e-3, -1.5e-3, 1e-3]) {
            gyro.q_kg_m2 = q;
        }
        Gyros::new(&block)
    }

    /// A sample at gyro angles `beta` and provisional rate `omega`.
    fn sample_at(gyros: &Gyros, beta: &Vec3, omega: &Vec3) -> GyroState {
        let mut state = GyroState {
            beta: *beta,
            omega: *omega,
            ..GyroState::default()
        };
        for k in 0..3 {
            let (s, c) = sin_cos(beta[k]);
            state.rows[k] = GyroRow::new(&gyros.axes[k], s, c);
        }
        state
    }

    /// J δ by central differences of the residual, exact for the quadratic G.
    fn jacobian_times(state: &GyroState, delta: &Vec3) -> Vec3 {
        let epsilon = 1e-3;
        let zero = Vec3::zeros();
        let ahead = residual(state, &(state.omega + epsilon * delta), &zero);
        let behind = residual(state, &(state.omega - epsilon * delta), &zero);
        (ahead - behind) / (2.0 * epsilon)
    }

    #[test]
    fn jacobian_inverse_inverts_the_residuals_derivative() {
        let gyros = strongly_nonlinear_gyros();
        let state = sample_at(
            &gyros,
            &Vec3::new(0.3, -0.2, 0.45),
            &Vec3::new(1.5, -2.0, 0.7),
        );
        let inverse = jacobian_inverse(&state, &state.omega).unwrap();
        for column in 0..3 {
            let unit = Vec3::from_fn(|row, _| if row == column { 1.0 } else { 0.0 });
            let recovered = inverse * jacobian_times(&state, &unit);
            assert!((recovered - unit).amax() < 1e-12, "{column}: {recovered}");
        }
    }

    /// J̇ δ against the central difference in time of J(β(t), ω(t)) δ along a straight path.
    #[test]
    fn jacobian_rate_matches_the_jacobians_time_derivative() {
        let gyros = strongly_nonlinear_gyros();
        let (beta, beta_dot) = (Vec3::new(0.3, -0.2, 0.45), Vec3::new(0.8, 1.3, -0.6));
        let (omega, omega_dot) = (Vec3::new(1.5, -2.0, 0.7), Vec3::new(-3.0, 0.9, 2.2));
        // J̇ δ is linear in δ: a δ of order one keeps the differences' round-off small.
        let delta = Vec3::new(2.0, -0.5, 1.0);
        let h = 1e-4;
        let at = |t: f64| sample_at(&gyros, &(beta + t * beta_dot), &(omega + t * omega_dot));
        let expected =
            (jacobian_times(&at(h), &delta) - jacobian_times(&at(-h), &delta)) / (2.0 * h);
        let rate = jacobian_rate_times(&at(0.0), &omega_dot, &beta_dot, &delta);
        assert!(
            (rate - expected).amax() < 1e-6 * expected.amax(),
            "{rate} vs {expected}"
        );
    }
}
