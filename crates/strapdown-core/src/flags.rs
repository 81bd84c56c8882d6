//! Per-sample flags: one `u32` bit set shared by every block, so a sample's flags can be carried
//! from the sensors through compensation and navigation to the output files unchanged.
//!
//! Bits 0–15 say what happened to the sample; bits 16–24 ([`INSTRUMENT_BITS`]) say to which
//! instrument (issue 12): saturated, per output angle β_X, β_Y, β_Z, φ_X, φ_Y, φ_Z, and stuck by
//! friction, per pendulum φ_X, φ_Y, φ_Z. An instrument bit is set exactly when its sample-kind
//! bit (`SATURATED`, `FRICTION_BAND`) is set for that instrument, by the same test; the bindings
//! hand the two halves out as two outputs, `flags` and `instrument_flags`.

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

/// The gyro reading β_X (G2, output axis X) was at its stop.
pub const GYRO_X_SATURATED: u32 = 1 << 16;
/// The gyro reading β_Y (G3, output axis Y) was at its stop.
pub const GYRO_Y_SATURATED: u32 = 1 << 17;
/// The gyro reading β_Z (G1, output axis Z) was at its stop.
pub const GYRO_Z_SATURATED: u32 = 1 << 18;
/// The pendulum reading φ_X (A2, hinge axis X) was at its stop.
pub const ACCEL_X_SATURATED: u32 = 1 << 19;
/// The pendulum reading φ_Y (A3, hinge axis Y) was at its stop.
pub const ACCEL_Y_SATURATED: u32 = 1 << 20;
/// The pendulum reading φ_Z (A1, hinge axis Z) was at its stop.
pub const ACCEL_Z_SATURATED: u32 = 1 << 21;
/// The pendulum of φ_X was stuck by friction (or within the stencils' reach of it).
pub const ACCEL_X_STUCK: u32 = 1 << 22;
/// The pendulum of φ_Y was stuck by friction (or within the stencils' reach of it).
pub const ACCEL_Y_STUCK: u32 = 1 << 23;
/// The pendulum of φ_Z was stuck by friction (or within the stencils' reach of it).
pub const ACCEL_Z_STUCK: u32 = 1 << 24;

/// The saturation bit of each element, in the order of the readings: β_X, β_Y, β_Z, φ_X, φ_Y,
/// φ_Z.
pub const ELEMENT_SATURATED: [u32; 6] = [
    GYRO_X_SATURATED,
    GYRO_Y_SATURATED,
    GYRO_Z_SATURATED,
    ACCEL_X_SATURATED,
    ACCEL_Y_SATURATED,
    ACCEL_Z_SATURATED,
];
/// The stuck bit of each pendulum, by body axis X, Y, Z of its angle φ.
pub const PENDULUM_STUCK: [u32; 3] = [ACCEL_X_STUCK, ACCEL_Y_STUCK, ACCEL_Z_STUCK];
/// Every per-instrument bit: the high half of the word that the bindings output as
/// `instrument_flags`.
pub const INSTRUMENT_BITS: u32 = 0x01FF_0000;

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-instrument bits are distinct, fill exactly [`INSTRUMENT_BITS`] and stay clear of
    /// the per-sample kinds, so splitting the word loses nothing.
    #[test]
    fn instrument_bits_partition_the_high_half() {
        let all = ELEMENT_SATURATED.iter().chain(PENDULUM_STUCK.iter());
        let union = all.clone().fold(0, |acc, bit| {
            assert_eq!(acc & bit, 0, "bit {bit:#x} twice");
            acc | bit
        });
        assert_eq!(union, INSTRUMENT_BITS);
        let kinds = SATURATED
            | SINGULAR
            | NOT_CONVERGED
            | INVALID_INPUT
            | FRICTION_BAND
            | EDGE_WINDOW
            | UNSTABLE_PENDULUM
            | GIMBAL_LOCK
            | DIVERGED;
        assert_eq!(kinds & INSTRUMENT_BITS, 0);
    }
}
