//! Second-order jets (value, first and second time derivative) and the Euler-angle kinematics
//! built on them (spec section 1).
//!
//! A trajectory given by smooth functions of time carries each quantity as a [`Jet`]; the
//! arithmetic below propagates the derivatives exactly (forward-mode differentiation), so the
//! body rate ω and its derivative ω̇ follow analytically from the Euler-angle programs, without
//! finite differences.

use crate::math::{atan2, sin_cos, sqrt};
use crate::{Mat3, Vec3};
use core::ops::{Add, Mul};

/// A scalar function of time at one instant: its value and its first two time derivatives
/// (units: those of the value, per second and per second squared).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    /// The value.
    pub value: f64,
    /// First time derivative (per s).
    pub rate: f64,
    /// Second time derivative (per s²).
    pub accel: f64,
}

impl Jet {
    /// The jet of a function with these value and derivatives.
    pub const fn new(value: f64, rate: f64, accel: f64) -> Self {
        Self { value, rate, accel }
    }

    /// A constant.
    pub const fn constant(value: f64) -> Self {
        Self::new(value, 0.0, 0.0)
    }

    /// `self · factor` for a constant factor.
    pub fn scale(self, factor: f64) -> Self {
        Self::new(self.value * factor, self.rate * factor, self.accel * factor)
    }

    /// `sqrt(self)`; the caller keeps the value positive.
    pub fn sqrt(self) -> Self {
        let root = sqrt(self.value);
        let rate = self.rate / (2.0 * root);
        Self::new(root, rate, (self.accel - 2.0 * rate * rate) / (2.0 * root))
    }

    /// `atan2(y, x)` of two jets; the caller keeps (x, y) away from the origin.
    pub fn atan2(y: Self, x: Self) -> Self {
        let numerator = x.value * y.rate - y.value * x.rate;
        let numerator_rate = x.value * y.accel - y.value * x.accel;
        let denominator = x.value * x.value + y.value * y.value;
        let denominator_rate = 2.0 * (x.value * x.rate + y.value * y.rate);
        Self::new(
            atan2(y.value, x.value),
            numerator / denominator,
            (numerator_rate * denominator - numerator * denominator_rate)
                / (denominator * denominator),
        )
    }
}

impl Add for Jet {
    type Output = Self;

    fn add(self, other: Self) -> Self {
        Self::new(
            self.value + other.value,
            self.rate + other.rate,
            self.accel + other.accel,
        )
    }
}

/// The product rule (Leibniz) to second order.
impl Mul for Jet {
    type Output = Self;

    fn mul(self, other: Self) -> Self {
        Self::new(
            self.value * other.value,
            self.rate * other.value + self.value * other.rate,
            self.accel * other.value + 2.0 * self.rate * other.rate + self.value * other.accel,
        )
    }
}

/// The spec's attitude matrix C_IB = R_x(γ) R_z(ϑ) R_y(ψ) (I components to body components) of
/// yaw ψ, pitch ϑ and roll γ (rad).
pub fn c_ib_from_euler(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> Mat3 {
    let (s_psi, c_psi) = sin_cos(yaw_rad);
    let (s_theta, c_theta) = sin_cos(pitch_rad);
    let (s_gamma, c_gamma) = sin_cos(roll_rad);
    Mat3::new(
        c_psi * c_theta,
        s_theta,
        -s_psi * c_theta,
        s_gamma * s_psi - c_gamma * c_psi * s_theta,
        c_gamma * c_theta,
        s_gamma * c_psi + c_gamma * s_psi * s_theta,
        c_gamma * s_psi + s_gamma * c_psi * s_theta,
        -s_gamma * c_theta,
        c_gamma * c_psi - s_gamma * s_psi * s_theta,
    )
}

/// Yaw, pitch and roll (rad) of the attitude matrix `c_ib`: pitch in [−π/2, π/2], yaw and roll
/// in (−π, π]. Near pitch ±90° yaw and roll are not separable and the split is arbitrary.
pub fn euler_from_c_ib(c_ib: &Mat3) -> [f64; 3] {
    let (c_00, c_02) = (c_ib[(0, 0)], c_ib[(0, 2)]);
    [
        atan2(-c_02, c_00),
        atan2(c_ib[(0, 1)], sqrt(c_00 * c_00 + c_02 * c_02)),
        atan2(-c_ib[(2, 1)], c_ib[(1, 1)]),
    ]
}

/// Attitude, body rate ω_b (rad/s) and its derivative ω̇_b (rad/s²) of an attitude given by
/// Euler-angle jets (rad, rad/s, rad/s²). Inverts the spec's Euler rates (section 1):
/// ω_X = γ̇ + ψ̇ sin ϑ, ω_Y = ψ̇ cos ϑ cos γ + ϑ̇ sin γ, ω_Z = −ψ̇ cos ϑ sin γ + ϑ̇ cos γ; this
/// direction has no singularity at ϑ = ±90°.
pub fn euler_kinematics(yaw: Jet, pitch: Jet, roll: Jet) -> (Mat3, Vec3, Vec3) {
    let (s_theta, c_theta) = sin_cos(pitch.value);
    let (s_gamma, c_gamma) = sin_cos(roll.value);
    let (psi_dot, theta_dot, gamma_dot) = (yaw.rate, pitch.rate, roll.rate);
    let omega_b_rad_s = Vec3::new(
        gamma_dot + psi_dot * s_theta,
        psi_dot * c_theta * c_gamma + theta_dot * s_gamma,
        -psi_dot * c_theta * s_gamma + theta_dot * c_gamma,
    );
    // u = ψ̇ cos ϑ is the yaw rate projected normal to x_B; differentiate it once and rotate.
    let u = psi_dot * c_theta;
    let u_dot = yaw.accel * c_theta - psi_dot * theta_dot * s_theta;
    let omega_dot_b_rad_s2 = Vec3::new(
        roll.accel + yaw.accel * s_theta + psi_dot * theta_dot * c_theta,
        u_dot * c_gamma - u * gamma_dot * s_gamma
            + pitch.accel * s_gamma
            + theta_dot * gamma_dot * c_gamma,
        -u_dot * s_gamma - u * gamma_dot * c_gamma + pitch.accel * c_gamma
            - theta_dot * gamma_dot * s_gamma,
    );
    (
        c_ib_from_euler(yaw.value, pitch.value, roll.value),
        omega_b_rad_s,
        omega_dot_b_rad_s2,
    )
}
