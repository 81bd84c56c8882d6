//! Per-sample flags: one `u32` bit set shared by every block, so a sample's flags can be carried
//! from the sensors through compensation and navigation to the output files unchanged.

/// An angle was at an instrument's stop (forward model), at it within
/// `compensation::STOP_TOLERANCE` or beyond it (inversion), or the inversion's derivative
/// stencils reached such a sample.
pub const SATURATED: u32 = 1 << 0;
/// The gyro system's determinant or the accelerometers' Δ was too close to zero.
pub const SINGULAR: u32 = 1 << 1;
/// The Newton solve of the gyro system did not converge.
pub const NOT_CONVERGED: u32 = 1 << 2;
/// An input sample was NaN or infinite; the sample's outputs are not valid.
pub const INVALID_INPUT: u32 = 1 << 3;
/// A pendulum was stuck by dry friction, or one was within the compensation's stencils' reach:
/// W along its input axis is known only to about ±Q_co/(m L).
pub const FRICTION_BAND: u32 = 1 << 4;
/// The derivative estimate used a one-sided window (the first or last samples of a batch).
pub const EDGE_WINDOW: u32 = 1 << 5;
/// A pendulum had no restoring stiffness: the specific force along its arm and the centrifugal
/// term outweighed its spring, k_Y + m L (W_i sin φ − W_j cos φ) − D[(ω_j² − ω_i²) cos 2φ
/// − 2 ω_i ω_j sin 2φ] ≤ 0 (spec section 3, "Static stability"), so its equilibrium was unstable.
pub const UNSTABLE_PENDULUM: u32 = 1 << 6;
/// Pitch within 1e-6 rad of ±90°: yaw and roll are not separable there.
pub const GIMBAL_LOCK: u32 = 1 << 8;
/// The position went below the centre-distance limit or otherwise left the valid domain.
pub const DIVERGED: u32 = 1 << 9;
