//! Block 2: the apparent acceleration W from the accelerometer angles φ, ω and ω̇ (spec section
//! 4, the paper's eq. 4 and its `full` extension).
//!
//! Pendulum k (output axis k, input axis i, third axis j) obeys
//! m L (W_i cos φ + W_j sin φ) = k_Y φ + I ω̇_k, to which `full` adds the torques
//! k_D φ̇ + I φ̈ + Q_co sgn φ̇ − D[(ω_j² − ω_i²) sin φ cos φ + ω_i ω_j cos 2φ]. With P_k the
//! right-hand side over m L the three equations are linear in W and solved in closed form
//! (Δ = cX cY cZ + sX sY sZ of φ).
//!
//! **Dry friction.** A pendulum with Q_co > 0 whose |φ̇| is below the node spacing times Q_co/I
//! counts as stuck (`FRICTION_BAND`): the friction torque is then anywhere in ±Q_co, so W along
//! its input axis is known only to about ±Q_co/(m L), spread a little by the coupling of the
//! three equations (at most 1.04 Q_co/(m L) on simulated stick-slip in the tests); the value
//! given is the band's centre.

use super::{cross_coupled_solve, STOP_TOLERANCE};
use crate::flags;
use crate::math::fast_sin_cos;
use crate::sensors::{input_and_third_axis, Level, SensorBlock, INSTRUMENT_OF_AXIS};
use crate::Vec3;

/// The constants of the accelerometer of one output axis, in the form the solve needs.
#[derive(Debug, Clone, Copy)]
struct AccelerometerAxis {
    /// 1/(m L) (1/(kg·m)).
    inv_ml: f64,
    inertia: f64,
    d: f64,
    spring: f64,
    damping: f64,
    friction: f64,
    /// |φ̇| (rad/s) below which the pendulum counts as stuck (`FRICTION_BAND`): the node spacing
    /// times Q_co/I, the jump of φ̈ when friction grips, about the error that jump puts into
    /// the stencil's φ̇ next to it; 0 without friction.
    stuck_rate: f64,
    /// |angle| (rad) from which it counts as at the stop: the stop less [`STOP_TOLERANCE`].
    stop_threshold: f64,
}

/// The three accelerometers, by output axis.
#[derive(Debug, Clone)]
pub(super) struct Accelerometers {
    axes: [AccelerometerAxis; 3],
}

/// What a sample carries through the driver's stages for block 2.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct AccelerometerState {
    /// φ by body axis (rad).
    pub(super) phi: Vec3,
    /// φ̇ (rad/s) and φ̈ (rad/s²) from the angle stencils; zero below `full`.
    pub(super) phi_dot: Vec3,
    pub(super) phi_ddot: Vec3,
    /// Which pendulums (by output axis) are stuck by dry friction at this sample (`full`).
    stuck: [bool; 3],
}

impl Accelerometers {
    /// The accelerometers of `block` (validated by the caller) for nodes `node_spacing_s` apart
    /// in the angle stencils.
    pub(super) fn new(block: &SensorBlock, node_spacing_s: f64) -> Self {
        Self {
            axes: core::array::from_fn(|k| {
                let a = block.accelerometers[INSTRUMENT_OF_AXIS[k]];
                AccelerometerAxis {
                    inv_ml: 1.0 / (a.mass_kg * a.arm_m),
                    inertia: a.inertia_kg_m2,
                    d: a.d_kg_m2,
                    spring: a.spring_rate_n_m_rad,
                    damping: a.damping_n_m_s_rad,
                    friction: a.friction_n_m,
                    stuck_rate: node_spacing_s * a.friction_n_m / a.inertia_kg_m2,
                    stop_threshold: a.stop_rad * (1.0 - STOP_TOLERANCE),
                }
            }),
        }
    }

    /// The per-instrument `SATURATED` bits (`flags::ELEMENT_SATURATED`) of the angles of
    /// `phi_rad` (by body axis) at their pendulum's stop (within [`STOP_TOLERANCE`]) or beyond; 0 if
    /// none is.
    #[inline(always)]
    pub(super) fn saturated(&self, phi_rad: &Vec3) -> u32 {
        let mut saturated = 0;
        for k in 0..3 {
            if phi_rad[k].abs() >= self.axes[k].stop_threshold {
                saturated |= flags::ELEMENT_SATURATED[k + 3];
            }
        }
        saturated
    }

    /// Marks the pendulums stuck by friction at this sample's φ̇ (`full`); returns
    /// `FRICTION_BAND` and the stuck pendulums' `PENDULUM_STUCK` bits if one is.
    #[inline(always)]
    pub(super) fn mark_stuck(&self, state: &mut AccelerometerState) -> u32 {
        let mut sample_flags = 0;
        for k in 0..3 {
            // A zero threshold (no friction) never holds.
            state.stuck[k] = state.phi_dot[k].abs() < self.axes[k].stuck_rate;
            if state.stuck[k] {
                sample_flags |= flags::FRICTION_BAND | flags::PENDULUM_STUCK[k];
            }
        }
        sample_flags
    }

    /// `naive`: W_i = k_Y φ / (m L).
    #[inline(always)]
    pub(super) fn naive(&self, state: &AccelerometerState) -> Vec3 {
        let mut w = Vec3::zeros();
        for k in 0..3 {
            let (i, _) = input_and_third_axis(k);
            let axis = &self.axes[k];
            w[i] = axis.spring * state.phi[k] * axis.inv_ml;
        }
        w
    }

    /// W from the three equations at `level` (`paper` or `full`), linear in W, closed-form
    /// solution, with `SINGULAR` where Δ is too small.
    #[inline(always)]
    pub(super) fn solve(
        &self,
        level: Level,
        state: &AccelerometerState,
        omega: &Vec3,
        omega_dot: &Vec3,
    ) -> (Vec3, u32) {
        let nan = Vec3::repeat(f64::NAN);
        let mut torque = Vec3::zeros();
        let (mut sin_phi, mut cos_phi) = (Vec3::zeros(), Vec3::zeros());
        for k in 0..3 {
            let axis = &self.axes[k];
            let phi = state.phi[k];
            let (s, c) = fast_sin_cos(phi);
            (sin_phi[k], cos_phi[k]) = (s, c);
            let mut p = axis.spring * phi + axis.inertia * omega_dot[k];
            if level == Level::Full {
                let (i, j) = input_and_third_axis(k);
                let (wi, wj) = (omega[i], omega[j]);
                let centrifugal = (wj * wj - wi * wi) * s * c + wi * wj * (c * c - s * s);
                let rate = state.phi_dot[k];
                p += axis.inertia * state.phi_ddot[k] + axis.damping * rate - axis.d * centrifugal;
                // A stuck pendulum's friction torque is anywhere in ±Q_co: its W is given at the
                // band's centre.
                if axis.friction > 0.0 && !state.stuck[k] {
                    p += axis.friction * rate.signum();
                }
            }
            torque[k] = p * axis.inv_ml;
        }
        match cross_coupled_solve(&cos_phi, &sin_phi, &torque) {
            Some(w) => (w, 0),
            // Δ of finite angles is finite: a NaN one is already flagged `INVALID_INPUT`.
            None if state.phi.iter().all(|phi| phi.is_finite()) => (nan, flags::SINGULAR),
            None => (nan, 0),
        }
    }
}
