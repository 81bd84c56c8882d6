//! Exact reference motions ("truth trajectories") that the sensor model, the compensation and the
//! navigation computer are tested against (spec sections 1, 6 and 7).
//!
//! A trajectory is a smooth function of time in the launch-centred inertial frame I. At any t it
//! gives the attitude C_IB, the body rate ω_b and its derivative ω̇_b, and the position r_I,
//! velocity v_I and acceleration r̈_I, all from closed forms or a spline with analytic
//! derivatives (no finite differences). The apparent acceleration (specific force) follows as
//! W_b = C_IB (r̈_I − g_I), with g_I the gravitation of the chosen field at the position, taken
//! into P through the Earth's rotation and the launch site and rotated back to I.
//!
//! | kind | motion |
//! |---|---|
//! | [`StaticPose`] | at rest on the (rotating) Earth, fixed in P |
//! | [`Coning`] | classical coning of the body x axis at a fixed point of I |
//! | [`Launch`] | vertical rise, pitch-over and gravity turn, specific force 1.4 g to 5 g in 120 s |
//! | [`Manoeuvre`] | aircraft-like flight: S-turns with coordinated bank, climbs, an aileron roll |
//! | [`Waypoints`] | a user's knots of (time, position, Euler angles), splined C² |

pub mod jet;
mod kinds;
pub mod waypoints;

pub use jet::{euler_kinematics, Jet};
pub use kinds::{Coning, Launch, Manoeuvre, ManoeuvreParameters, StaticPose, LAUNCH_DURATION_S};
pub use waypoints::Waypoints;

use crate::attitude::euler_from_c_ib;
use crate::earth::{EarthError, EarthRotation, GravityField, LaunchSite};
use crate::flags;
use crate::math::cos;
use crate::{Mat3, Vec3};
use nalgebra::{Rotation3, UnitQuaternion};
use thiserror::Error;

/// Why a truth trajectory could not be built or evaluated. Each variant names the argument.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum TruthError {
    /// A parameter or input was NaN or infinite.
    #[error("{argument} must be finite, got {value}")]
    NonFinite {
        /// The name of the argument.
        argument: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter outside its allowed range.
    #[error("{parameter} must be {allowed}, got {value} {unit}")]
    OutOfRange {
        /// The name of the parameter.
        parameter: &'static str,
        /// The offending value.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// What is allowed, in words.
        allowed: &'static str,
    },
    /// A time outside the span on which the trajectory is defined.
    #[error("t_s = {t_s} s is outside the trajectory's span [{start_s}, {end_s}] s")]
    TimeOutsideSpan {
        /// The offending time (s).
        t_s: f64,
        /// First time of the span (s).
        start_s: f64,
        /// Last time of the span (s).
        end_s: f64,
    },
    /// Fewer waypoints than the spline needs.
    #[error("waypoints need at least 3 knots, got {count}")]
    TooFewWaypoints {
        /// The number of knots given.
        count: usize,
    },
    /// Arrays that must have one row per knot or sample have different lengths.
    #[error("{argument} has {len} rows but {expected} are needed")]
    LengthMismatch {
        /// The name of the argument.
        argument: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// Knot times that do not strictly increase.
    #[error(
        "waypoint times must strictly increase: t_s[{index}] = {t_s} s follows {previous_t_s} s"
    )]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// Its time (s).
        t_s: f64,
        /// The time of the knot before it (s).
        previous_t_s: f64,
    },
    /// The position left the domain of the Earth model (at the Earth's centre).
    #[error(transparent)]
    Earth(#[from] EarthError),
}

pub(crate) fn check_finite(argument: &'static str, value: f64) -> Result<f64, TruthError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TruthError::NonFinite { argument, value })
    }
}

/// Where and in which field a trajectory flies: the launch site that ties I to P, the Earth's
/// rotation and the gravitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// The launch point and the launch frame L (I at t = 0).
    pub site: LaunchSite,
    /// The rotation of P relative to I.
    pub rotation: EarthRotation,
    /// The gravitation of spec section 7.
    pub gravity: GravityField,
}

impl Environment {
    /// Gravitation g_I (m/s², I axes) at I-position `r_i_m` (m) and time `t_s` (s): the field is
    /// evaluated at r_P(t) = R3(ω_e t)(r_O + M_LP r_I) and rotated back to I.
    pub fn gravitation_i(&self, r_i_m: &Vec3, t_s: f64) -> Result<Vec3, TruthError> {
        let r_p_m = self
            .rotation
            .inertial_to_planetocentric(&self.site, r_i_m, t_s);
        let g_p_m_s2 = self.gravity.gravitation_p(&r_p_m)?;
        Ok(self.rotation.m_ip(&self.site, t_s).tr_mul(&g_p_m_s2))
    }
}

/// The motion at one instant, without gravity: attitude, rates and translation, all in I or B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Maps I components to body components.
    pub c_ib: Mat3,
    /// Body rate relative to I, body axes (rad/s).
    pub omega_b_rad_s: Vec3,
    /// Time derivative of `omega_b_rad_s`, body axes (rad/s²).
    pub omega_dot_b_rad_s2: Vec3,
    /// Position of the sensor block's reference point, I axes (m).
    pub r_i_m: Vec3,
    /// Velocity relative to I, I axes (m/s).
    pub v_i_m_s: Vec3,
    /// Acceleration relative to I, r̈_I, I axes (m/s²).
    pub a_i_m_s2: Vec3,
}

/// The full truth at one instant: the motion, the gravitation there and the specific force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    /// Attitude, rates, position, velocity and acceleration.
    pub kinematics: Kinematics,
    /// Gravitation at the position, I axes (m/s²).
    pub g_i_m_s2: Vec3,
    /// Apparent acceleration W_b = C_IB (r̈_I − g_I), body axes (m/s²).
    pub w_b_m_s2: Vec3,
}

/// One truth trajectory of any kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trajectory<'a> {
    /// At rest on the Earth.
    Static(StaticPose),
    /// Classical coning.
    Coning(Coning),
    /// Launch-vehicle ascent.
    Launch(Launch),
    /// Aircraft-like flight.
    Manoeuvre(Manoeuvre),
    /// A C² spline through user knots.
    Waypoints(Waypoints<'a>),
}

impl Trajectory<'_> {
    /// The motion at time `t_s` (s).
    pub fn kinematics(
        &self,
        environment: &Environment,
        t_s: f64,
    ) -> Result<Kinematics, TruthError> {
        check_finite("t_s", t_s)?;
        match self {
            Self::Static(pose) => Ok(pose.kinematics(environment, t_s)),
            Self::Coning(coning) => Ok(coning.kinematics(t_s)),
            Self::Launch(launch) => launch.kinematics(environment, t_s),
            Self::Manoeuvre(manoeuvre) => Ok(manoeuvre.kinematics(environment, t_s)),
            Self::Waypoints(waypoints) => waypoints.kinematics(t_s),
        }
    }

    /// The motion, the gravitation and the specific force at time `t_s` (s).
    pub fn sample(&self, environment: &Environment, t_s: f64) -> Result<TruthSample, TruthError> {
        let kinematics = self.kinematics(environment, t_s)?;
        let g_i_m_s2 = environment.gravitation_i(&kinematics.r_i_m, t_s)?;
        Ok(TruthSample {
            w_b_m_s2: kinematics.c_ib * (kinematics.a_i_m_s2 - g_i_m_s2),
            kinematics,
            g_i_m_s2,
        })
    }
}

/// Output slices of [`sample_batch`], one row per time; the caller owns the memory.
#[derive(Debug)]
pub struct TruthBatch<'o> {
    /// Attitude quaternion (w, x, y, z) whose rotation matrix is C_IB; its sign is kept
    /// continuous from sample to sample.
    pub q_ib: &'o mut [[f64; 4]],
    /// Yaw, pitch, roll (rad) of C_IB (spec section 1).
    pub euler_rad: &'o mut [[f64; 3]],
    /// ω_b (rad/s, body axes).
    pub omega_b_rad_s: &'o mut [[f64; 3]],
    /// ω̇_b (rad/s², body axes).
    pub omega_dot_b_rad_s2: &'o mut [[f64; 3]],
    /// r_I (m).
    pub r_i_m: &'o mut [[f64; 3]],
    /// v_I (m/s).
    pub v_i_m_s: &'o mut [[f64; 3]],
    /// r̈_I (m/s²), the total acceleration a_I = C_IBᵀ W + g_I.
    pub a_i_m_s2: &'o mut [[f64; 3]],
    /// W_b (m/s², body axes).
    pub w_b_m_s2: &'o mut [[f64; 3]],
    /// Per-sample flags ([`flags::GIMBAL_LOCK`] where the Euler angles are not separable).
    pub flags: &'o mut [u32],
}

impl<'o> TruthBatch<'o> {
    /// The outputs from the quaternion rows, the seven (N, 3) row slices in the order of the
    /// fields (`euler_rad`, `omega_b_rad_s`, `omega_dot_b_rad_s2`, `r_i_m`, `v_i_m_s`,
    /// `a_i_m_s2`, `w_b_m_s2`) and the flags.
    pub fn from_rows(
        q_ib: &'o mut [[f64; 4]],
        rows: [&'o mut [[f64; 3]]; 7],
        flags: &'o mut [u32],
    ) -> Self {
        let [euler_rad, omega_b_rad_s, omega_dot_b_rad_s2, r_i_m, v_i_m_s, a_i_m_s2, w_b_m_s2] =
            rows;
        Self {
            q_ib,
            euler_rad,
            omega_b_rad_s,
            omega_dot_b_rad_s2,
            r_i_m,
            v_i_m_s,
            a_i_m_s2,
            w_b_m_s2,
            flags,
        }
    }
}

/// The unit quaternion (w, x, y, z) whose rotation matrix is `c_ib`, of the sign that lies
/// nearer `previous_wxyz`, so a sequence of attitudes gives a continuous quaternion sequence.
pub fn quaternion_near(c_ib: &Mat3, previous_wxyz: &[f64; 4]) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*c_ib));
    let wxyz = [q.w, q.i, q.j, q.k];
    let dot: f64 = wxyz.iter().zip(previous_wxyz).map(|(a, b)| a * b).sum();
    if dot < 0.0 {
        wxyz.map(|x| -x)
    } else {
        wxyz
    }
}

/// Pitch closer than this to ±90° (rad) sets [`flags::GIMBAL_LOCK`]; the spec's threshold.
const GIMBAL_LOCK_MARGIN_RAD: f64 = 1e-6;

/// Samples `trajectory` at every time of `t_s` (s) into `out`. Every slice of `out` must have the
/// length of `t_s`. Stops at the first failing sample and returns its index with the error.
pub fn sample_batch(
    trajectory: &Trajectory<'_>,
    environment: &Environment,
    t_s: &[f64],
    out: TruthBatch<'_>,
) -> Result<(), (usize, TruthError)> {
    let n = t_s.len();
    for (argument, len) in [
        ("q_ib", out.q_ib.len()),
        ("euler_rad", out.euler_rad.len()),
        ("omega_b_rad_s", out.omega_b_rad_s.len()),
        ("omega_dot_b_rad_s2", out.omega_dot_b_rad_s2.len()),
        ("r_i_m", out.r_i_m.len()),
        ("v_i_m_s", out.v_i_m_s.len()),
        ("a_i_m_s2", out.a_i_m_s2.len()),
        ("w_b_m_s2", out.w_b_m_s2.len()),
        ("flags", out.flags.len()),
    ] {
        if len != n {
            return Err((
                0,
                TruthError::LengthMismatch {
                    argument,
                    len,
                    expected: n,
                },
            ));
        }
    }
    let mut previous_q = [1.0, 0.0, 0.0, 0.0];
    for (index, &t) in t_s.iter().enumerate() {
        let sample = trajectory
            .sample(environment, t)
            .map_err(|error| (index, error))?;
        let k = &sample.kinematics;
        let q_wxyz = quaternion_near(&k.c_ib, &previous_q);
        previous_q = q_wxyz;
        let euler = euler_from_c_ib(&k.c_ib).to_array();
        out.q_ib[index] = q_wxyz;
        out.euler_rad[index] = euler;
        out.omega_b_rad_s[index] = k.omega_b_rad_s.into();
        out.omega_dot_b_rad_s2[index] = k.omega_dot_b_rad_s2.into();
        out.r_i_m[index] = k.r_i_m.into();
        out.v_i_m_s[index] = k.v_i_m_s.into();
        out.a_i_m_s2[index] = k.a_i_m_s2.into();
        out.w_b_m_s2[index] = sample.w_b_m_s2.into();
        out.flags[index] = if cos(euler[1]) < GIMBAL_LOCK_MARGIN_RAD {
            flags::GIMBAL_LOCK
        } else {
            0
        };
    }
    Ok(())
}
