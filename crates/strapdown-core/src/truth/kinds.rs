//! The built-in truth trajectories: closed forms in time with analytic derivatives.

use super::jet::{euler_kinematics, Jet};
use super::{check_finite, Environment, Kinematics, TruthError};
use crate::attitude::c_ib_from_euler;
use crate::earth::frames::r3;
use crate::math::{atan, sin_cos};
use crate::{Mat3, Vec3};
use core::f64::consts::{PI, TAU};

/// Standard gravity g₀ (m/s²), used only to size the manoeuvre's coordinated bank.
const STANDARD_GRAVITY_M_S2: f64 = 9.806_65;

/// `value` if it is finite and positive (or zero, when `zero_allowed`), else the error naming
/// `parameter`.
fn check_sign(
    parameter: &'static str,
    value: f64,
    unit: &'static str,
    zero_allowed: bool,
) -> Result<f64, TruthError> {
    if value.is_finite() && (value > 0.0 || (zero_allowed && value == 0.0)) {
        Ok(value)
    } else {
        Err(TruthError::OutOfRange {
            parameter,
            value,
            unit,
            allowed: if zero_allowed {
                "non-negative and finite"
            } else {
                "positive and finite"
            },
        })
    }
}

/// The horizontal unit vectors (L axes) along azimuth A (east of north) and 90° to its right.
fn track_axes(azimuth_rad: f64) -> (Vec3, Vec3) {
    let (s, c) = sin_cos(azimuth_rad);
    (Vec3::new(c, 0.0, s), Vec3::new(-s, 0.0, c))
}

const UP_L: Vec3 = Vec3::new(0.0, 1.0, 0.0);

/// At rest on the Earth: a fixed launch-frame position and attitude, carried along by the Earth's
/// rotation. With rotation off it is fixed in I too.
///
/// With r_P0 = r_O + M_LP x_L and R3(α) of spec section 1: r_I(t) = M_LPᵀ (R3(ω_e t)ᵀ r_P0 − r_O),
/// v_I = M_LPᵀ R3ᵀ (ω_e × r_P0), r̈_I = M_LPᵀ R3ᵀ (ω_e × (ω_e × r_P0)); C_IB(t) = C₀ M_LPᵀ R3(ω_e t)
/// M_LP with C₀ the Euler matrix of the pose in L; ω_b = C₀ M_LPᵀ ω_e, ω̇_b = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticPose {
    c_lb0: Mat3,
    r_l_m: Vec3,
}

impl StaticPose {
    /// At launch-frame position `r_l_m` (m) with yaw, pitch, roll `euler_rad` (rad) relative to L.
    pub fn new(r_l_m: Vec3, euler_rad: [f64; 3]) -> Result<Self, TruthError> {
        for (argument, value) in [("r_l_m", r_l_m.as_slice()), ("euler_rad", &euler_rad[..])] {
            for &x in value {
                check_finite(argument, x)?;
            }
        }
        Ok(Self {
            c_lb0: c_ib_from_euler(euler_rad[0], euler_rad[1], euler_rad[2]),
            r_l_m,
        })
    }

    pub(super) fn kinematics(&self, environment: &Environment, t_s: f64) -> Kinematics {
        let site = &environment.site;
        let omega_e_p = environment.rotation.omega_p_rad_s();
        let r_p0_m = site.launch_to_planetocentric(&self.r_l_m);
        let earth_turn = r3(environment.rotation.rate_rad_s * t_s);
        let to_i = |v_p: Vec3| site.m_lp.tr_mul(&earth_turn.tr_mul(&v_p));
        let omega_cross_r = omega_e_p.cross(&r_p0_m);
        Kinematics {
            c_ib: self.c_lb0 * site.m_lp.transpose() * earth_turn * site.m_lp,
            omega_b_rad_s: self.c_lb0 * site.m_lp.tr_mul(&omega_e_p),
            omega_dot_b_rad_s2: Vec3::zeros(),
            r_i_m: site
                .m_lp
                .tr_mul(&(earth_turn.tr_mul(&r_p0_m) - site.r_o_p_m)),
            v_i_m_s: to_i(omega_cross_r),
            a_i_m_s2: to_i(omega_e_p.cross(&omega_cross_r)),
        }
    }
}

/// Classical coning at the origin of I: the body-to-inertial quaternion
/// q(t) = (cos(θ/2), 0, sin(θ/2) cos Ωt, sin(θ/2) sin Ωt), so x_B sweeps a cone of half-angle θ
/// about x_I at the rate Ω. ω_b and ω̇_b follow from q̇ = ½ q ⊗ ω_b, i.e. ω_b = 2 vec(q* ⊗ q̇) and
/// ω̇_b = 2 vec(q* ⊗ q̈), both evaluated from the analytic q̇, q̈.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coning {
    half_angle_rad: f64,
    rate_rad_s: f64,
}

impl Coning {
    /// Coning of half-angle `half_angle_rad` (rad, in [0, π]) at `frequency_hz` (Hz, finite).
    pub fn new(half_angle_rad: f64, frequency_hz: f64) -> Result<Self, TruthError> {
        if !(half_angle_rad.is_finite() && (0.0..=PI).contains(&half_angle_rad)) {
            return Err(TruthError::OutOfRange {
                parameter: "half_angle_rad",
                value: half_angle_rad,
                unit: "rad",
                allowed: "within [0, pi]",
            });
        }
        check_finite("frequency_hz", frequency_hz)?;
        Ok(Self {
            half_angle_rad,
            rate_rad_s: TAU * frequency_hz,
        })
    }

    pub(super) fn kinematics(&self, t_s: f64) -> Kinematics {
        let (s_half, c_half) = sin_cos(0.5 * self.half_angle_rad);
        let (s_wt, c_wt) = sin_cos(self.rate_rad_s * t_s);
        let w = self.rate_rad_s;
        let q = [c_half, 0.0, s_half * c_wt, s_half * s_wt];
        let q_dot = [0.0, 0.0, -s_half * w * s_wt, s_half * w * c_wt];
        let q_ddot = [0.0, 0.0, -s_half * w * w * c_wt, -s_half * w * w * s_wt];
        let c_bi = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ))
        .to_rotation_matrix()
        .into_inner();
        Kinematics {
            c_ib: c_bi.transpose(),
            omega_b_rad_s: conjugate_product_vector(&q, &q_dot) * 2.0,
            omega_dot_b_rad_s2: conjugate_product_vector(&q, &q_ddot) * 2.0,
            r_i_m: Vec3::zeros(),
            v_i_m_s: Vec3::zeros(),
            a_i_m_s2: Vec3::zeros(),
        }
    }
}

/// The vector part of q* ⊗ p for quaternions (w, x, y, z).
fn conjugate_product_vector(q: &[f64; 4], p: &[f64; 4]) -> Vec3 {
    let q_vec = Vec3::new(-q[1], -q[2], -q[3]);
    let p_vec = Vec3::new(p[1], p[2], p[3]);
    p_vec * q[0] + q_vec * p[0] + q_vec.cross(&p_vec)
}

/// Duration of the launch profile (s); it is defined on [0, `LAUNCH_DURATION_S`].
pub const LAUNCH_DURATION_S: f64 = 120.0;

// The ascent in the vertical plane of the launch azimuth: vertical velocity t·P(t), downrange
// velocity t·Q(t) with P = p₀ + p₁t + p₂t², Q = q₀t² + q₁t³. The common factor t makes the
// vehicle start from rest while the flight-path angle atan2(P, Q) stays smooth at t = 0 (it is
// exactly vertical there and tips over as t²). The coefficients were fitted so that the specific
// force is 1.4 g at lift-off and 5.0 g at burn-out (120 s), with the flight-path angle 65° at
// 60 s and 25° at burn-out: 53 km altitude, 53 km downrange, 2 km/s.
const LAUNCH_P: [f64; 3] = [4.0, 9.40e-2, -5.70e-4];
const LAUNCH_Q: [f64; 2] = [9.12e-4, 1.19e-6];

/// A launch-vehicle ascent from the launch point: vertical rise, pitch-over and gravity turn in
/// the vertical plane of the launch azimuth, the body x axis along the velocity relative to the
/// pad (zero angle of attack, as in a gravity turn), no roll, over [0, 120] s. The trajectory is
/// kinematic: its flight-path angle is the fitted polynomial program above, not a solution of the
/// gravity-turn equation V ϑ̇ = −g cos ϑ, which a truth reference does not need. With Earth rotation on, the pad's
/// initial inertial velocity is added, so the vehicle starts at rest on the rotating Earth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Launch {
    azimuth_rad: f64,
}

impl Launch {
    /// An ascent towards azimuth `azimuth_rad` (rad, east of north).
    pub fn new(azimuth_rad: f64) -> Result<Self, TruthError> {
        Ok(Self {
            azimuth_rad: check_finite("azimuth_rad", azimuth_rad)?,
        })
    }

    pub(super) fn kinematics(
        &self,
        environment: &Environment,
        t_s: f64,
    ) -> Result<Kinematics, TruthError> {
        if !(0.0..=LAUNCH_DURATION_S).contains(&t_s) {
            return Err(TruthError::TimeOutsideSpan {
                t_s,
                start_s: 0.0,
                end_s: LAUNCH_DURATION_S,
            });
        }
        let t = t_s;
        let [p0, p1, p2] = LAUNCH_P;
        let [q0, q1] = LAUNCH_Q;
        let p = Jet::new(p0 + p1 * t + p2 * t * t, p1 + 2.0 * p2 * t, 2.0 * p2);
        let q = Jet::new(
            q0 * t * t + q1 * t * t * t,
            2.0 * q0 * t + 3.0 * q1 * t * t,
            2.0 * q0 + 6.0 * q1 * t,
        );
        let up_m = p0 * t * t / 2.0 + p1 * t * t * t / 3.0 + p2 * t * t * t * t / 4.0;
        let downrange_m = q0 * t * t * t * t / 4.0 + q1 * t * t * t * t * t / 5.0;
        let (along, _) = track_axes(self.azimuth_rad);
        let pad_velocity_i_m_s = environment
            .rotation
            .ground_velocity_i_m_s(&environment.site, &Vec3::zeros());
        let (c_ib, omega_b_rad_s, omega_dot_b_rad_s2) = euler_kinematics(
            Jet::constant(-self.azimuth_rad),
            Jet::atan2(p, q),
            Jet::constant(0.0),
        );
        Ok(Kinematics {
            c_ib,
            omega_b_rad_s,
            omega_dot_b_rad_s2,
            r_i_m: along * downrange_m + UP_L * up_m + pad_velocity_i_m_s * t,
            v_i_m_s: (along * q.value + UP_L * p.value) * t + pad_velocity_i_m_s,
            a_i_m_s2: along * (q.value + t * q.rate) + UP_L * (p.value + t * p.rate),
        })
    }
}

/// Aircraft-like flight: along-track speed V on a heading H, S-turns of lateral amplitude B and
/// angular frequency Ω_t (z = B (1 − cos Ω_t t)), climbs and descents of amplitude C and angular
/// frequency Ω_c (height h₀ + C (1 − cos Ω_c t)), the body x axis along the velocity, banked into
/// the turns (γ = atan(B Ω_t²/g₀) cos Ω_t t, the coordinated bank at the turn's peak) plus one
/// 360° aileron roll that follows a C³ septic smooth step. With Earth rotation on, the initial
/// ground velocity of the start point is added.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manoeuvre {
    speed_m_s: f64,
    heading_rad: f64,
    altitude_m: f64,
    turn_amplitude_m: f64,
    turn_rate_rad_s: f64,
    climb_amplitude_m: f64,
    climb_rate_rad_s: f64,
    roll_start_s: f64,
    roll_duration_s: f64,
    bank_amplitude_rad: f64,
}

/// Parameters of [`Manoeuvre`], in the units their names carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManoeuvreParameters {
    /// Along-track speed V (m/s), positive.
    pub speed_m_s: f64,
    /// Heading H of the mean track (rad, east of north).
    pub heading_rad: f64,
    /// Initial height above the launch point along y_L (m).
    pub altitude_m: f64,
    /// Lateral amplitude B of the S-turns (m), non-negative.
    pub turn_amplitude_m: f64,
    /// Period 2π/Ω_t of the S-turns (s), positive.
    pub turn_period_s: f64,
    /// Amplitude C of the climbs (m), non-negative.
    pub climb_amplitude_m: f64,
    /// Period 2π/Ω_c of the climbs (s), positive.
    pub climb_period_s: f64,
    /// Start of the aileron roll (s).
    pub roll_start_s: f64,
    /// Duration of the aileron roll (s), positive.
    pub roll_duration_s: f64,
}

impl Default for ManoeuvreParameters {
    fn default() -> Self {
        Self {
            speed_m_s: 200.0,
            heading_rad: 0.0,
            altitude_m: 1000.0,
            turn_amplitude_m: 2000.0,
            turn_period_s: 120.0,
            climb_amplitude_m: 300.0,
            climb_period_s: 200.0,
            roll_start_s: 300.0,
            roll_duration_s: 20.0,
        }
    }
}

impl Manoeuvre {
    /// The flight of `parameters`; each is checked and a bad one is named.
    pub fn new(parameters: &ManoeuvreParameters) -> Result<Self, TruthError> {
        let turn_amplitude_m =
            check_sign("turn_amplitude_m", parameters.turn_amplitude_m, "m", true)?;
        let turn_rate_rad_s =
            TAU / check_sign("turn_period_s", parameters.turn_period_s, "s", false)?;
        Ok(Self {
            speed_m_s: check_sign("speed_m_s", parameters.speed_m_s, "m/s", false)?,
            heading_rad: check_finite("heading_rad", parameters.heading_rad)?,
            altitude_m: check_finite("altitude_m", parameters.altitude_m)?,
            turn_amplitude_m,
            turn_rate_rad_s,
            climb_amplitude_m: check_sign(
                "climb_amplitude_m",
                parameters.climb_amplitude_m,
                "m",
                true,
            )?,
            climb_rate_rad_s: TAU
                / check_sign("climb_period_s", parameters.climb_period_s, "s", false)?,
            roll_start_s: check_finite("roll_start_s", parameters.roll_start_s)?,
            roll_duration_s: check_sign("roll_duration_s", parameters.roll_duration_s, "s", false)?,
            bank_amplitude_rad: atan(
                turn_amplitude_m * turn_rate_rad_s * turn_rate_rad_s / STANDARD_GRAVITY_M_S2,
            ),
        })
    }

    /// The harmonic A (1 − cos Ω t) at `t_s`: its value and the jet of its rate (rate,
    /// acceleration, jerk).
    fn harmonic(amplitude: f64, rate: f64, t_s: f64) -> (f64, Jet) {
        let (s, c) = sin_cos(rate * t_s);
        (
            amplitude * (1.0 - c),
            Jet::new(
                amplitude * rate * s,
                amplitude * rate * rate * c,
                -amplitude * rate * rate * rate * s,
            ),
        )
    }

    /// The aileron roll angle (rad) as a jet: 2π S(σ), σ = (t − t₀)/T clamped to [0, 1], with the
    /// septic smooth step S = 35σ⁴ − 84σ⁵ + 70σ⁶ − 20σ⁷ (S′ = 140σ³(1−σ)³,
    /// S″ = 420σ²(1−σ)²(1−2σ)), so roll rate and roll acceleration are continuous.
    fn aileron_roll(&self, t_s: f64) -> Jet {
        let sigma = ((t_s - self.roll_start_s) / self.roll_duration_s).clamp(0.0, 1.0);
        let rest = 1.0 - sigma;
        let s2 = sigma * sigma;
        let step = s2 * s2 * (35.0 - 84.0 * sigma + 70.0 * s2 - 20.0 * s2 * sigma);
        let step_rate = 140.0 * s2 * sigma * rest * rest * rest;
        let step_accel = 420.0 * s2 * rest * rest * (1.0 - 2.0 * sigma);
        let duration = self.roll_duration_s;
        Jet::new(
            TAU * step,
            TAU * step_rate / duration,
            TAU * step_accel / (duration * duration),
        )
    }

    pub(super) fn kinematics(&self, environment: &Environment, t_s: f64) -> Kinematics {
        let (lateral_m, lateral_rate) =
            Self::harmonic(self.turn_amplitude_m, self.turn_rate_rad_s, t_s);
        let (climb_m, climb_rate) =
            Self::harmonic(self.climb_amplitude_m, self.climb_rate_rad_s, t_s);
        let along_rate = Jet::constant(self.speed_m_s);
        let horizontal_speed = (along_rate * along_rate + lateral_rate * lateral_rate).sqrt();
        // Yaw is positive towards the west (spec section 1), so a track to the right (east) of
        // the mean heading lowers it.
        let yaw =
            Jet::atan2(lateral_rate.scale(-1.0), along_rate) + Jet::constant(-self.heading_rad);
        let pitch = Jet::atan2(climb_rate, horizontal_speed);
        let (s_turn, c_turn) = sin_cos(self.turn_rate_rad_s * t_s);
        let w = self.turn_rate_rad_s;
        let bank = Jet::new(c_turn, -w * s_turn, -w * w * c_turn).scale(self.bank_amplitude_rad);
        let (c_ib, omega_b_rad_s, omega_dot_b_rad_s2) =
            euler_kinematics(yaw, pitch, bank + self.aileron_roll(t_s));
        let (along, lateral) = track_axes(self.heading_rad);
        let start_i_m = UP_L * self.altitude_m;
        let ground_velocity_i_m_s = environment
            .rotation
            .ground_velocity_i_m_s(&environment.site, &start_i_m);
        Kinematics {
            c_ib,
            omega_b_rad_s,
            omega_dot_b_rad_s2,
            r_i_m: start_i_m
                + along * (self.speed_m_s * t_s)
                + lateral * lateral_m
                + UP_L * climb_m
                + ground_velocity_i_m_s * t_s,
            v_i_m_s: along * self.speed_m_s
                + lateral * lateral_rate.value
                + UP_L * climb_rate.value
                + ground_velocity_i_m_s,
            a_i_m_s2: lateral * lateral_rate.rate + UP_L * climb_rate.rate,
        }
    }
}
