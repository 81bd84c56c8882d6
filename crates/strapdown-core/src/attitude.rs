//! Block 3: attitude from the body rate (spec sections 1 and 5).
//!
//! The state is the attitude of the body B relative to the launch-centred inertial frame I. Its
//! matrix `c_ib` maps I-components to body components and obeys Poisson's equation (the paper's
//! eq. 7), `Ċ_IB = −[ω×] C_IB`, with ω the body rate in body axes.
//!
//! Two integrators, selectable so they can be compared:
//! - [`AttitudeMethod::RotationVector`] (default): the body-to-inertial quaternion is advanced by
//!   the rotation vector of each sample interval. The rate is taken linear between two samples
//!   ω₀, ω₁ (spacing h); the Bortz equation then gives, to second order in the rotation,
//!   `φ = h (ω₀ + ω₁)/2 + (h²/12) ω₀ × ω₁`, the two-sample coning term written with rate samples.
//!   The quaternion is normalised every step. Under classical coning of half-angle α at
//!   frequency Ω its error is a drift about the cone axis, led by `−Ω sin²α (Ωh)²/12` rad/s: the
//!   trapezoidal integral of rate samples shrinks the coning rate by `(x/2) cot(x/2)`, x = Ωh,
//!   which outweighs the per-step coning residue `(7/720) sin²α x⁵` (derivation and check in the
//!   tests). Inputs that are angle increments would avoid the first term; rate samples cannot.
//! - [`AttitudeMethod::Poisson`]: the plain matrix form of eq. (7), `C ← (I − S + S²/2) C` with
//!   `S = [Δθ×]`, `Δθ = h (ω₀ + ω₁)/2`, no coning term, re-orthonormalised every step.
//!
//! Euler angles follow section 1: `C_IB = R_x(γ) R_z(ϑ) R_y(ψ)`, yaw ψ about y (up), pitch ϑ
//! about the new z, roll γ about x_B. At |ϑ| within [`GIMBAL_LOCK_MARGIN_RAD`] of 90° yaw and roll
//! are not separable; there roll is reported as 0, yaw carries their sum (or difference) and the
//! sample is flagged [`crate::flags::GIMBAL_LOCK`].

use crate::math::{atan2, fast_atan2, sin_cos, sqrt};
use crate::{Mat3, Vec3};
use nalgebra::{Quaternion, UnitQuaternion};

/// Pitch closer than this to ±90° (rad) counts as gimbal lock.
pub const GIMBAL_LOCK_MARGIN_RAD: f64 = 1e-6;

/// Which integrator of Poisson's equation to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AttitudeMethod {
    /// Quaternion update through the rotation vector with two-sample coning compensation.
    #[default]
    RotationVector,
    /// The plain Poisson-matrix update of eq. (7) with re-orthonormalisation.
    Poisson,
}

impl AttitudeMethod {
    /// The method's name as used by the Python API and scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::RotationVector => "rotation-vector",
            Self::Poisson => "poisson",
        }
    }

    /// The method of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::RotationVector, Self::Poisson]
            .into_iter()
            .find(|method| method.name() == name)
    }
}

/// Yaw ψ, pitch ϑ and roll γ (rad) of section 1, and whether pitch is at gimbal lock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerAngles {
    /// Yaw ψ (rad), rotation about the launch-frame up axis, in (−π, π].
    pub yaw_rad: f64,
    /// Pitch ϑ (rad), in [−π/2, π/2].
    pub pitch_rad: f64,
    /// Roll γ (rad), in (−π, π]; 0 at gimbal lock.
    pub roll_rad: f64,
    /// |ϑ| is within [`GIMBAL_LOCK_MARGIN_RAD`] of π/2.
    pub gimbal_lock: bool,
}

impl EulerAngles {
    /// (yaw, pitch, roll) in radians.
    pub fn to_array(&self) -> [f64; 3] {
        [self.yaw_rad, self.pitch_rad, self.roll_rad]
    }
}

/// `C_IB = R_x(γ) R_z(ϑ) R_y(ψ)` (maps I-components to body components) for yaw ψ, pitch ϑ and
/// roll γ in radians (spec section 1).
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

/// The body-axis conventions of input data. Every one has x forward (the paper's longitudinal
/// axis); they differ in the other two.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyAxes {
    /// The paper's: x longitudinal (forward), y normal (up when level), z transverse (right).
    Paper,
    /// Forward, right, down (aerospace; pyins and most IMU data sheets).
    Frd,
    /// Forward, left, up (ROS REP 103 and ENU-based tools).
    Flu,
}

impl BodyAxes {
    /// Every convention, in the order of [`Self::name`]'s list.
    pub const ALL: [Self; 3] = [Self::Paper, Self::Frd, Self::Flu];

    /// The convention's name: `paper`, `frd` or `flu`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Frd => "frd",
            Self::Flu => "flu",
        }
    }

    /// The convention called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|axes| axes.name() == name)
    }

    /// Maps components in these axes to components in the paper's body axes (x forward, y up,
    /// z right): a proper rotation whose entries are 0 and ±1, so applying it is exact.
    pub fn c_paper_body(self) -> Mat3 {
        match self {
            Self::Paper => Mat3::identity(),
            // up = −down, right = right.
            Self::Frd => Mat3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
            // up = up, right = −left.
            Self::Flu => Mat3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0),
        }
    }
}

/// `C_FRD,NED` (NED components to forward-right-down body components) of the aerospace z-y-x
/// angles: heading ψ about down (clockwise from north seen from above), then pitch θ about the new
/// right axis (nose up positive), then roll φ about forward (right side down positive):
/// `C = R1(φ) R2(θ) R3(ψ)` with passive elementary rotations.
pub fn c_frd_ned_from_heading_pitch_roll(heading_rad: f64, pitch_rad: f64, roll_rad: f64) -> Mat3 {
    let (s_psi, c_psi) = sin_cos(heading_rad);
    let (s_theta, c_theta) = sin_cos(pitch_rad);
    let (s_phi, c_phi) = sin_cos(roll_rad);
    Mat3::new(
        c_theta * c_psi,
        c_theta * s_psi,
        -s_theta,
        s_phi * s_theta * c_psi - c_phi * s_psi,
        s_phi * s_theta * s_psi + c_phi * c_psi,
        s_phi * c_theta,
        c_phi * s_theta * c_psi + s_phi * s_psi,
        c_phi * s_theta * s_psi - s_phi * c_psi,
        c_phi * c_theta,
    )
}

/// Heading in [0, 2π), pitch in [−π/2, π/2] and roll in (−π, π] (rad) of an orthonormal
/// `C_FRD,NED`; inverse of [`c_frd_ned_from_heading_pitch_roll`] away from pitch ±90°.
pub fn heading_pitch_roll_from_c_frd_ned(c_frd_ned: &Mat3) -> (f64, f64, f64) {
    let c = c_frd_ned;
    let horizontal = sqrt(c[(0, 0)] * c[(0, 0)] + c[(0, 1)] * c[(0, 1)]);
    let pitch_rad = atan2(-c[(0, 2)], horizontal);
    let mut heading_rad = atan2(c[(0, 1)], c[(0, 0)]);
    if heading_rad < 0.0 {
        heading_rad += core::f64::consts::TAU;
        if heading_rad >= core::f64::consts::TAU {
            heading_rad = 0.0;
        }
    }
    let roll_rad = atan2(c[(1, 2)], c[(2, 2)]);
    (heading_rad, pitch_rad, roll_rad)
}

/// The Euler angles of section 1 of an orthonormal `c_ib` (I to body).
pub fn euler_from_c_ib(c_ib: &Mat3) -> EulerAngles {
    // Plain squares: the entries of an orthonormal matrix are at most 1, and at the gimbal-lock
    // margin their squares are still 1e-12, far from underflow.
    let cos_pitch = sqrt(c_ib[(0, 0)] * c_ib[(0, 0)] + c_ib[(0, 2)] * c_ib[(0, 2)]);
    let pitch_rad = fast_atan2(c_ib[(0, 1)], cos_pitch);
    if cos_pitch > GIMBAL_LOCK_MARGIN_RAD {
        return EulerAngles {
            yaw_rad: fast_atan2(-c_ib[(0, 2)], c_ib[(0, 0)]),
            pitch_rad,
            roll_rad: fast_atan2(-c_ib[(2, 1)], c_ib[(1, 1)]),
            gimbal_lock: false,
        };
    }
    // With cos ϑ = 0 the second row is (∓cos(ψ ± γ), 0, sin(ψ ± γ)); roll is set to 0.
    let yaw_rad = if pitch_rad > 0.0 {
        fast_atan2(c_ib[(1, 2)], -c_ib[(1, 0)])
    } else {
        fast_atan2(-c_ib[(1, 2)], c_ib[(1, 0)])
    };
    EulerAngles {
        yaw_rad,
        pitch_rad,
        roll_rad: 0.0,
        gimbal_lock: true,
    }
}

/// The rotation vector (rad, body axes) of one sample interval of length `h_s` (s) between the
/// body-rate samples `omega0_b_rad_s` and `omega1_b_rad_s` (rad/s): `h (ω₀ + ω₁)/2 + (h²/12)
/// ω₀ × ω₁`, exact to second order in the rotation for a rate linear over the interval.
#[inline]
pub fn rotation_vector_rad(omega0_b_rad_s: &Vec3, omega1_b_rad_s: &Vec3, h_s: f64) -> Vec3 {
    (omega0_b_rad_s + omega1_b_rad_s) * (0.5 * h_s)
        + omega0_b_rad_s.cross(omega1_b_rad_s) * (h_s * h_s * (1.0 / 12.0))
}

/// The coning (and sculling) coefficient of an increment interval of `h_s` seconds that follows
/// one of `h_prev_s` seconds: `h² / (6 h_p (h + h_p))`, 1/12 for equal intervals. It is exact for
/// a rate (and a specific force) linear over the two intervals, fitted to their mean values
/// `Δθ_p/h_p` and `Δθ/h` (the "previous-sample" form of the two-sample algorithm: Savage, Strapdown
/// Analytics, 2000; "Strapdown inertial navigation integration algorithm design", JGCD 1998),
/// generalised to unequal intervals.
#[inline]
pub fn coning_coefficient(h_prev_s: f64, h_s: f64) -> f64 {
    h_s * h_s / (6.0 * h_prev_s * (h_s + h_prev_s))
}

/// The rotation vector (rad, body axes) of an interval from its angle increment `dtheta_b_rad`
/// and the previous interval's `dtheta_prev_b_rad` (both rad, ∫ω over the interval):
/// `Δθ + c Δθ_p × Δθ` with `c` of [`coning_coefficient`] (1/12 at a fixed rate). The two-sample
/// coning correction of Savage (Strapdown Analytics) and Ignagni (JGCD 1990, the algorithm with
/// one sample and the previous one): exact to second order in the rotation for a rate linear over
/// the two intervals. Under classical coning (half-angle α, frequency Ω, x = Ωh) its residual is
/// `sin²α [sin²(x/2) sin x / 3 − (x − sin x)/2]` rad per interval about the cone axis, led by
/// `−sin²α x⁵/60`: a drift rate of `−Ω sin²α x⁴/60`, fourth order in Ωh (the test
/// `increment_coning_drift_matches_the_closed_form` derives and checks it).
#[inline]
pub fn increment_rotation_vector_rad(
    dtheta_prev_b_rad: &Vec3,
    dtheta_b_rad: &Vec3,
    coning: f64,
) -> Vec3 {
    dtheta_b_rad + dtheta_prev_b_rad.cross(dtheta_b_rad) * coning
}

/// The unit quaternion of the rotation by the rotation vector `phi_rad` (rad), accurate at every
/// angle including the smallest.
#[inline]
pub fn quaternion_from_rotation_vector(phi_rad: &Vec3) -> UnitQuaternion<f64> {
    let angle2 = phi_rad.norm_squared();
    // cos(x/2) and sin(x/2)/x by their series below x ≈ 0.032 rad (x² < 1e-3), where the first
    // left-out terms, x⁸/10321920 and x⁸/185794560, are under 1e-19; this spares the
    // trigonometry on the hot path and keeps the digits the closed form loses at small x.
    let (scalar, vector_scale) = if angle2 < 1e-3 {
        // Products with the reciprocals: a division costs several multiplications.
        let x2 = angle2;
        (
            1.0 - x2 * 0.125 * (1.0 - x2 * (1.0 / 48.0) * (1.0 - x2 * (1.0 / 120.0))),
            0.5 * (1.0
                - x2 * (1.0 / 24.0) * (1.0 - x2 * (1.0 / 80.0) * (1.0 - x2 * (1.0 / 168.0)))),
        )
    } else {
        let angle = sqrt(angle2);
        let (s, c) = sin_cos(0.5 * angle);
        (c, s / angle)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(
        scalar,
        vector_scale * phi_rad.x,
        vector_scale * phi_rad.y,
        vector_scale * phi_rad.z,
    ))
}

/// `[v×]`, the matrix of the cross product `v × ·`.
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The attitude state and its integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeIntegrator {
    method: AttitudeMethod,
    /// Body-to-inertial quaternion (rotation-vector method), normalised.
    q_bi: UnitQuaternion<f64>,
    /// I-to-body matrix; the state itself for the Poisson method, derived from `q_bi` otherwise.
    c_ib: Mat3,
}

impl AttitudeIntegrator {
    /// Starts from the orthonormal matrix `c_ib` (I to body).
    pub fn new(method: AttitudeMethod, c_ib: &Mat3) -> Self {
        let q_ib = UnitQuaternion::from_rotation_matrix(
            &nalgebra::Rotation3::from_matrix_unchecked(*c_ib),
        );
        Self {
            method,
            q_bi: q_ib.inverse(),
            c_ib: *c_ib,
        }
    }

    /// The integrator in use.
    pub fn method(&self) -> AttitudeMethod {
        self.method
    }

    /// `C_IB`, mapping I-components to body components.
    #[inline]
    pub fn c_ib(&self) -> &Mat3 {
        &self.c_ib
    }

    /// The quaternion whose rotation matrix is `C_IB` (I to body), scalar first, w ≥ 0.
    pub fn q_ib(&self) -> UnitQuaternion<f64> {
        let q = match self.method {
            AttitudeMethod::RotationVector => self.q_bi.inverse(),
            AttitudeMethod::Poisson => UnitQuaternion::from_rotation_matrix(
                &nalgebra::Rotation3::from_matrix_unchecked(self.c_ib),
            ),
        };
        if q.w < 0.0 {
            UnitQuaternion::new_unchecked(-q.into_inner())
        } else {
            q
        }
    }

    /// Advances the attitude over one interval of `h_s` seconds between the body-rate samples
    /// `omega0_b_rad_s` and `omega1_b_rad_s` (rad/s, body axes).
    #[inline]
    pub fn step(&mut self, omega0_b_rad_s: &Vec3, omega1_b_rad_s: &Vec3, h_s: f64) {
        match self.method {
            AttitudeMethod::RotationVector => {
                self.rotate(&rotation_vector_rad(omega0_b_rad_s, omega1_b_rad_s, h_s));
            }
            AttitudeMethod::Poisson => {
                self.poisson(&((omega0_b_rad_s + omega1_b_rad_s) * (0.5 * h_s)));
            }
        }
    }

    /// Advances the attitude over one interval by the angle increment `dtheta_b_rad` (rad, body
    /// axes, ∫ω over the interval) with the previous interval's increment `dtheta_prev_b_rad`
    /// and the coning coefficient `coning` of [`coning_coefficient`]: the rotation vector
    /// [`increment_rotation_vector_rad`] for [`AttitudeMethod::RotationVector`], the increment
    /// itself (no coning term) for [`AttitudeMethod::Poisson`].
    #[inline]
    pub fn step_increment(&mut self, dtheta_prev_b_rad: &Vec3, dtheta_b_rad: &Vec3, coning: f64) {
        match self.method {
            AttitudeMethod::RotationVector => {
                self.rotate(&increment_rotation_vector_rad(
                    dtheta_prev_b_rad,
                    dtheta_b_rad,
                    coning,
                ));
            }
            AttitudeMethod::Poisson => self.poisson(dtheta_b_rad),
        }
    }

    /// The quaternion update by the rotation vector `phi_rad` (rad, body axes).
    #[inline(always)]
    fn rotate(&mut self, phi_rad: &Vec3) {
        let q = self.q_bi.into_inner() * quaternion_from_rotation_vector(phi_rad).into_inner();
        // The product of two unit quaternions is off unit length by round-off ε only, so one
        // Newton step for 1/|q|, (3 − |q|²)/2, normalises it to O(ε²) without a square root or a
        // division.
        self.q_bi = UnitQuaternion::new_unchecked(q * (0.5 * (3.0 - q.norm_squared())));
        self.c_ib = self.q_bi.to_rotation_matrix().into_inner().transpose();
    }

    /// The Poisson-matrix update by the angle `dtheta_b_rad` (rad, body axes).
    #[inline]
    fn poisson(&mut self, dtheta_b_rad: &Vec3) {
        let s = skew(dtheta_b_rad);
        let c = (Mat3::identity() - s + s * s * 0.5) * self.c_ib;
        // One step of the symmetric (Björck) orthonormalisation; the departure per step is of
        // order |Δθ|³, so one step brings it to round-off.
        self.c_ib = (Mat3::identity() * 3.0 - c * c.transpose()) * c * 0.5;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::atan2;
    use proptest::prelude::*;

    fn angle_between(a: &Mat3, b: &Mat3) -> f64 {
        // Rotation angle of aᵀb, from its trace, via the stable asin form of the skew part.
        let d = a.transpose() * b;
        let skew_part = Vec3::new(
            d[(2, 1)] - d[(1, 2)],
            d[(0, 2)] - d[(2, 0)],
            d[(1, 0)] - d[(0, 1)],
        );
        atan2(0.5 * skew_part.norm(), 0.5 * (d.trace() - 1.0))
    }

    fn elementary(axis: usize, angle: f64) -> Mat3 {
        // Passive rotation about `axis`, as R_x, R_y, R_z of spec section 1.
        let (s, c) = sin_cos(angle);
        match axis {
            0 => Mat3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c),
            1 => Mat3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
            _ => Mat3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0),
        }
    }

    #[test]
    fn rotation_vector_quaternion_matches_the_axis_angle_form_on_both_sides_of_the_series() {
        let axis = Vec3::new(0.3, -0.5, 0.8).normalize();
        for angle in [1e-9, 1e-4, 0.0316, 0.0317, 0.5, 3.0] {
            let ours = quaternion_from_rotation_vector(&(axis * angle)).into_inner();
            let reference =
                UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
                    .into_inner();
            assert!((ours - reference).norm() < 2e-16, "angle {angle}");
        }
    }

    #[test]
    fn euler_matrix_is_the_product_of_elementary_rotations() {
        let (psi, theta, gamma) = (0.7, -0.4, 2.1);
        let product = elementary(0, gamma) * elementary(2, theta) * elementary(1, psi);
        assert!((c_ib_from_euler(psi, theta, gamma) - product).amax() < 1e-15);
    }

    #[test]
    fn positive_yaw_turns_the_nose_from_north_towards_west() {
        // Right-hand rule about up (y): a +90° yaw puts the body x axis, C_IBᵀ e_x, on −east.
        let c = c_ib_from_euler(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let nose_in_i = c.transpose() * Vec3::new(1.0, 0.0, 0.0);
        assert!((nose_in_i - Vec3::new(0.0, 0.0, -1.0)).amax() < 1e-15);
    }

    #[test]
    fn gimbal_lock_is_flagged_and_keeps_the_matrix() {
        for pitch in [core::f64::consts::FRAC_PI_2, -core::f64::consts::FRAC_PI_2] {
            let c = c_ib_from_euler(0.3, pitch, 0.2);
            let e = euler_from_c_ib(&c);
            assert!(e.gimbal_lock);
            assert_eq!(e.roll_rad, 0.0);
            let back = c_ib_from_euler(e.yaw_rad, e.pitch_rad, e.roll_rad);
            assert!((back - c).amax() < 1e-12, "pitch {pitch}");
        }
    }

    #[test]
    fn constant_body_rate_matches_the_closed_form_over_1e5_steps() {
        // Closed form: C_IB(t) = exp(−[ω×] t) C_IB(0), i.e. q_bi(t) = q_bi(0) ⊗ q(ω t).
        let omega = Vec3::new(0.3, -0.2, 0.5);
        let h = 1e-3;
        let steps = 100_000;
        let c0 = c_ib_from_euler(0.4, 0.3, -0.2);
        let mut attitude = AttitudeIntegrator::new(AttitudeMethod::RotationVector, &c0);
        for _ in 0..steps {
            attitude.step(&omega, &omega, h);
        }
        let t = h * steps as f64;
        let turned = nalgebra::Rotation3::from_scaled_axis(omega * t).into_inner();
        let expected = turned.transpose() * c0;
        let error = angle_between(attitude.c_ib(), &expected);
        assert!(error < 1e-12, "attitude error {error:e} rad");
        // Normalised every step: still of unit length to round-off.
        assert!((attitude.q_ib().into_inner().norm() - 1.0).abs() < 1e-15);
    }

    /// Classical coning: the body-to-inertial quaternion (cos α/2, 0, sin α/2 cos Ωt,
    /// sin α/2 sin Ωt) has body rate (−2Ω sin²(α/2), −Ω sin α sin Ωt, Ω sin α cos Ωt).
    fn coning(alpha: f64, big_omega: f64, t: f64) -> (UnitQuaternion<f64>, Vec3) {
        let (s, c) = sin_cos(0.5 * alpha);
        let (s_t, c_t) = sin_cos(big_omega * t);
        let q = UnitQuaternion::new_unchecked(Quaternion::new(c, 0.0, s * c_t, s * s_t));
        let omega = Vec3::new(
            -2.0 * big_omega * s * s,
            -big_omega * crate::math::sin(alpha) * s_t,
            big_omega * crate::math::sin(alpha) * c_t,
        );
        (q, omega)
    }

    #[test]
    fn coning_rates_are_those_of_the_coning_quaternion() {
        // Independent check of the closed form above: ω = 2 Im(q* q̇) by central differences.
        let (alpha, big_omega, t, dt) = (0.1, 3.0, 0.37, 1e-6);
        let (q_minus, _) = coning(alpha, big_omega, t - dt);
        let (q_plus, _) = coning(alpha, big_omega, t + dt);
        let (q, omega) = coning(alpha, big_omega, t);
        let q_dot = (q_plus.into_inner() - q_minus.into_inner()) / (2.0 * dt);
        let rate = (q.into_inner().conjugate() * q_dot).vector() * 2.0;
        assert!((rate - omega).amax() < 1e-8, "{rate:?} vs {omega:?}");
    }

    #[test]
    fn coning_drift_matches_the_algorithm_error() {
        // Theory of this algorithm under coning (see the module note). The trapezoidal integral
        // of rate samples scales the coning rate by κ = (x/2) cot(x/2), x = Ωh, so the computed
        // body follows a coning motion turning at Ω'' = Ω sqrt(cos²α + κ² sin²α) about the cone
        // axis instead of Ω. That motion's per-step coning term would be κ² c, with the exact
        // c = ½ sin²α (x − sin x); the algorithm adds c_alg = sin²α x² sin(x)/12 instead, and the
        // difference accumulates about the cone axis too.
        let (alpha, big_omega) = (1e-3, core::f64::consts::TAU);
        let x = 0.2;
        let h = x / big_omega;
        let steps = 30_000;
        let (q0, mut omega_prev) = coning(alpha, big_omega, 0.0);
        let mut attitude = AttitudeIntegrator::new(
            AttitudeMethod::RotationVector,
            &q0.inverse().to_rotation_matrix().into_inner(),
        );
        for k in 1..=steps {
            let (_, omega) = coning(alpha, big_omega, k as f64 * h);
            attitude.step(&omega_prev, &omega, h);
            omega_prev = omega;
        }
        let t = steps as f64 * h;
        let (q_true, _) = coning(alpha, big_omega, t);
        let q_alg = attitude.q_ib().inverse();
        let drift_rad = (q_true.inverse() * q_alg).scaled_axis().x;
        let (sin, cos) = (crate::math::sin, crate::math::cos);
        let kappa = 0.5 * x / crate::math::tan(0.5 * x);
        let sin2 = sin(alpha) * sin(alpha);
        let cos2 = cos(alpha) * cos(alpha);
        let scale_drift_rad_s = big_omega * (sqrt(cos2 + kappa * kappa * sin2) - 1.0);
        let coning_exact_rad = 0.5 * sin2 * (x - sin(x));
        let coning_algorithm_rad = sin2 * x * x * sin(x) / 12.0;
        let predicted_rad = scale_drift_rad_s * t
            + (coning_algorithm_rad - kappa * kappa * coning_exact_rad) * steps as f64;
        assert!(
            (drift_rad - predicted_rad).abs() < 1e-3 * predicted_rad.abs(),
            "drift {drift_rad:e} rad, predicted {predicted_rad:e} rad"
        );
        // The leading term, −Ω sin²α x²/12 rad/s: the algorithm is second order in Ωh.
        let leading_rad = -big_omega * sin2 * x * x / 12.0 * t;
        assert!((drift_rad - leading_rad).abs() < 0.01 * leading_rad.abs());
    }

    /// The attitude drift (rad, about the cone axis x) after `steps` increment intervals of
    /// x/Ω seconds of classical coning, by the two-sample increment algorithm.
    fn increment_coning_drift(alpha: f64, big_omega: f64, x: f64, steps: usize) -> f64 {
        let h = x / big_omega;
        // Exact increments ∫ω over (t − h, t] of the coning rates of `coning`.
        let dtheta = |t: f64| {
            let (sin, cos) = (crate::math::sin, crate::math::cos);
            let s = sin(0.5 * alpha);
            Vec3::new(
                -2.0 * big_omega * s * s * h,
                sin(alpha) * (cos(big_omega * t) - cos(big_omega * (t - h))),
                sin(alpha) * (sin(big_omega * t) - sin(big_omega * (t - h))),
            )
        };
        let (q0, _) = coning(alpha, big_omega, 0.0);
        let mut attitude = AttitudeIntegrator::new(
            AttitudeMethod::RotationVector,
            &q0.inverse().to_rotation_matrix().into_inner(),
        );
        let mut previous = dtheta(0.0);
        for k in 1..=steps {
            let current = dtheta(k as f64 * h);
            attitude.step_increment(&previous, &current, coning_coefficient(h, h));
            previous = current;
        }
        let (q_true, _) = coning(alpha, big_omega, steps as f64 * h);
        (q_true.inverse() * attitude.q_ib().inverse())
            .scaled_axis()
            .x
    }

    #[test]
    fn increment_coning_drift_matches_the_closed_form() {
        // Classical coning with exact increments: Δθ's cone-plane part is a chord of length
        // 2 sin α sin(x/2) turning by x per interval, so the algorithm's correction about the
        // cone axis is (1/12)|chord|² sin x = sin²α sin²(x/2) sin x / 3 per interval. The
        // exact one (Bortz, ½∫θ×ω over the interval) is sin²α (x − sin x)/2. Their difference
        // is the residual; its series, −sin²α x⁵/60, is Ignagni's (1990) residual of the
        // algorithm (Miller's Ω sin²α (Ωh)⁴/960 for two sub-intervals of h/2). The increments
        // are exact, so no other drift enters.
        let (alpha, big_omega) = (1e-3, core::f64::consts::TAU);
        let sin = crate::math::sin;
        let sin2 = sin(alpha) * sin(alpha);
        let mut rates = [0.0; 2];
        for (rate, x) in rates.iter_mut().zip([0.4, 0.2]) {
            let steps = (6000.0 / x) as usize;
            let drift_rad = increment_coning_drift(alpha, big_omega, x, steps);
            let residual_rad =
                sin2 * (sin(0.5 * x) * sin(0.5 * x) * sin(x) / 3.0 - 0.5 * (x - sin(x)));
            let predicted_rad = residual_rad * steps as f64;
            assert!(
                (drift_rad - predicted_rad).abs() < 1e-3 * predicted_rad.abs(),
                "x {x}: drift {drift_rad:e} rad, predicted {predicted_rad:e} rad"
            );
            let t_s = steps as f64 * x / big_omega;
            *rate = drift_rad / t_s;
            let leading_rad_s = -big_omega * sin2 * x.powi(4) / 60.0;
            assert!(
                (*rate - leading_rad_s).abs() < 0.03 * leading_rad_s.abs(),
                "x {x}: drift rate {rate:e} rad/s, leading term {leading_rad_s:e} rad/s"
            );
        }
        // Fourth order in Ωh: halving the interval divides the drift rate by 16.
        let order = libm::log2(rates[0] / rates[1]);
        assert!((order - 4.0).abs() < 0.05, "order {order}");
    }

    #[test]
    fn poisson_form_follows_constant_rate_to_second_order() {
        // Truncation O(|Δθ|³) per step: error proportional to h² at fixed duration.
        let omega = Vec3::new(0.3, -0.2, 0.5);
        let errors: [f64; 2] = [1e-2, 5e-3].map(|h| {
            let mut attitude = AttitudeIntegrator::new(AttitudeMethod::Poisson, &Mat3::identity());
            let steps = (10.0 / h) as usize;
            for _ in 0..steps {
                attitude.step(&omega, &omega, h);
            }
            let expected = nalgebra::Rotation3::from_scaled_axis(omega * (h * steps as f64))
                .into_inner()
                .transpose();
            angle_between(attitude.c_ib(), &expected)
        });
        let order = libm::log2(errors[0] / errors[1]);
        assert!(
            (order - 2.0).abs() < 0.1,
            "order {order}, errors {errors:?}"
        );
    }

    proptest! {
        #[test]
        fn euler_angles_round_trip(
            yaw in -3.1f64..3.1, pitch in -1.5f64..1.5, roll in -3.1f64..3.1
        ) {
            let c = c_ib_from_euler(yaw, pitch, roll);
            prop_assert!((c * c.transpose() - Mat3::identity()).amax() < 1e-14);
            prop_assert!((c.determinant() - 1.0).abs() < 1e-14);
            let e = euler_from_c_ib(&c);
            prop_assert!(!e.gimbal_lock);
            prop_assert!((e.yaw_rad - yaw).abs() < 1e-12);
            prop_assert!((e.pitch_rad - pitch).abs() < 1e-12);
            prop_assert!((e.roll_rad - roll).abs() < 1e-12);
        }

        #[test]
        fn both_methods_stay_orthonormal(
            wx in -5.0f64..5.0, wy in -5.0f64..5.0, wz in -5.0f64..5.0,
            method in prop_oneof![Just(AttitudeMethod::RotationVector), Just(AttitudeMethod::Poisson)]
        ) {
            let mut attitude = AttitudeIntegrator::new(method, &Mat3::identity());
            let mut omega_prev = Vec3::zeros();
            for k in 0..2000 {
                let s = crate::math::sin(0.01 * k as f64);
                let omega = Vec3::new(wx * s, wy, wz * s * s);
                attitude.step(&omega_prev, &omega, 1e-2);
                omega_prev = omega;
            }
            let c = attitude.c_ib();
            // Björck leaves (3/8)ε² of the Poisson form's per-step defect ε ≈ |Δθ|⁴/4; here
            // |Δθ| ≤ 0.087 rad, so ε ≤ 1.4e-5 and the residue stays below 1e-10.
            prop_assert!((c * c.transpose() - Mat3::identity()).amax() < 1e-10);
            let from_q = attitude.q_ib().to_rotation_matrix().into_inner();
            prop_assert!((from_q - c).amax() < 1e-10);
        }
    }
}
