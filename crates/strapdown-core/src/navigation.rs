//! Block 4: acceleration, velocity and position in the launch-centred inertial frame I (spec
//! sections 1 and 6), with the gravity of block 7 evaluated where the vehicle is.
//!
//! The navigation equation (the paper's eqs. 13–14) is `dV_I/dt = C_IBᵀ W + g_I(r_I, t)`,
//! `dr_I/dt = V_I`. One step from sample k−1 to sample k (spacing h) is second order:
//! - the specific-force velocity increment in the body axes of sample k−1, with the rate and the
//!   specific force taken linear over the interval and the body rotation θ(τ) = ∫ω to first
//!   order: `Δv_B = ∫(I + [θ×]) W dτ`, whose closed form [`specific_force_increment_b`] holds the
//!   rotation and sculling terms; `ΔV_I = C_IB(k−1)ᵀ Δv_B`;
//! - gravity once per step at the mid-interval position extrapolated from the state at k−1,
//!   `r + (h/2) V + (h²/8) a`, and at the mid-interval time;
//! - the position by the trapezoidal rule, `r_k = r_{k−1} + (h/2)(V_{k−1} + V_k)`.
//!
//! Gravity in I: the position goes to P by `EarthRotation` (with rotation off, I and L coincide
//! and P is fixed to them), gravitation is evaluated in P and rotated back to I.

use thiserror::Error;

use crate::earth::frames::r3;
use crate::earth::{EarthError, EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite};
use crate::{Mat3, Vec3};

/// Why a navigation computation was refused or stopped. Each variant names the argument at fault
/// and carries the value with its unit.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum NavigationError {
    /// The Earth model refused a parameter (launch site, ellipsoid).
    #[error(transparent)]
    Earth(#[from] EarthError),
    /// A sample or parameter was NaN or infinite.
    #[error("{argument} must be finite, got {value}")]
    NonFinite {
        /// The name of the argument.
        argument: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Sample times must increase strictly.
    #[error("t_s must increase strictly: {t_s} s follows {previous_t_s} s")]
    TimeNotIncreasing {
        /// The previous sample time (s).
        previous_t_s: f64,
        /// The offending sample time (s).
        t_s: f64,
    },
    /// The initial position is below the radius limit (inside the Earth) or beyond
    /// [`MAX_RADIUS_M`].
    #[error("initial_r_l_m is {radius_m} m from the Earth's centre, outside the valid range from min_radius_m = {min_radius_m} m to {max} m (the Earth's sphere of influence)", max = MAX_RADIUS_M)]
    InitialPositionInsideEarth {
        /// Its distance from the Earth's centre (m).
        radius_m: f64,
        /// The limit (m).
        min_radius_m: f64,
    },
    /// The radius limit itself was not a positive finite length.
    #[error("min_radius_m must be a positive length in metres below {max} m, got {value_m} m", max = MAX_RADIUS_M)]
    BadRadiusLimit {
        /// The offending limit (m).
        value_m: f64,
    },
    /// The compensation could not recover ω or W of a sample (a singular system or bad input,
    /// see the flags), so navigation cannot go on.
    #[error("the sample at t = {t_s} s could not be compensated (flags {flags:#x}: singular system or invalid angles), so navigation cannot go on; the samples before it are kept")]
    Unrecoverable {
        /// Time of the sample (s).
        t_s: f64,
        /// Its flags ([`crate::flags`]).
        flags: u32,
    },
    /// An output of a sample (the total acceleration, the attitude, a coordinate) came out
    /// non-finite although its inputs were finite: the body rate or specific force is beyond
    /// what f64 arithmetic carries. The state is that of the sample; the rows before are valid.
    #[error("the outputs at t = {t_s} s are not finite ({column} = {value}): the body rate or specific force is too large for f64 arithmetic; the samples before it are kept")]
    NonFiniteOutput {
        /// Time of the sample (s).
        t_s: f64,
        /// The first output column that is not finite.
        column: &'static str,
        /// Its first non-finite value.
        value: f64,
    },
    /// A quantity relative to local level (NED, ENU) was asked of a triaxial ellipsoid, where
    /// this crate defines no geodetic vertical.
    #[error("{argument} is relative to local level (north, east, down), defined here only on a biaxial ellipsoid (a = b); this one has a = {a_m} m, b = {b_m} m: choose a biaxial ellipsoid such as wgs84, or give the attitude and velocity in the launch and inertial frames")]
    LocalLevelUndefined {
        /// The configuration field that needed local level.
        argument: &'static str,
        /// Equatorial semi-axis a (m).
        a_m: f64,
        /// Equatorial semi-axis b (m).
        b_m: f64,
    },
    /// Two configuration fields that say the same thing were both given.
    #[error("give at most one of {first} and {second}")]
    Conflicting {
        /// One field.
        first: &'static str,
        /// The other field.
        second: &'static str,
    },
    /// A reference height was given to a run without vertical aiding.
    #[error(
        "height_m was given but vertical aiding is off; set vertical_aiding in the configuration"
    )]
    AidingOff,
    /// The vertical aiding's time constant was not a positive finite time.
    #[error("vertical_aiding.time_constant_s must be a positive finite time in seconds, got {value_s} s")]
    BadTimeConstant {
        /// The offending time constant (s).
        value_s: f64,
    },
    /// The computed position went below the radius limit, beyond [`MAX_RADIUS_M`] or stopped
    /// being finite: the run
    /// diverged. The state is that of the last good sample.
    #[error("the run diverged at t = {t_s} s: the position is {radius_m} m from the Earth's centre, outside the valid range from min_radius_m = {min_radius_m} m to {max} m (the Earth's sphere of influence), or not finite; the samples before it are kept", max = MAX_RADIUS_M)]
    Diverged {
        /// Time of the sample that failed (s).
        t_s: f64,
        /// Its distance from the Earth's centre (m), NaN if the position was not finite.
        radius_m: f64,
        /// The limit (m).
        min_radius_m: f64,
    },
}

/// Fails with [`NavigationError::NonFinite`] unless every component of `v` is finite.
pub fn check_finite_vec(argument: &'static str, v: &Vec3) -> Result<(), NavigationError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(NavigationError::NonFinite { argument, value }),
        None => Ok(()),
    }
}

/// The Earth as the navigation computer sees it: launch site, figure, gravity field, rotation and
/// the radius below which a run counts as diverged.
#[derive(Debug, Clone, PartialEq)]
pub struct EarthModel {
    /// The launch point and launch-frame axes.
    pub site: LaunchSite,
    /// The figure of the Earth (coordinates and height).
    pub ellipsoid: Ellipsoid,
    /// The gravity field.
    pub field: GravityField,
    /// The rotation of P relative to I.
    pub rotation: EarthRotation,
    /// Positions closer than this to the Earth's centre (m) stop the run as diverged.
    pub min_radius_m: f64,
    /// The launch point seen from the Earth's centre, in I axes (m): `M_LPᵀ r_O`. Distances from
    /// the centre are `|r_I + r_O,I|`, since M_LP and R3 keep lengths.
    r_o_i_m: Vec3,
}

/// Positions farther than this from the Earth's centre (m) stop the run as diverged: about the
/// radius of the Earth's Hill sphere (1.5·10⁹ m), beyond which the Sun's pull dominates and a
/// gravity model of the Earth alone is meaningless. It also keeps |r|² far from overflow.
pub const MAX_RADIUS_M: f64 = 1.5e9;

/// The default divergence limit: this far (m) below the ellipsoid's polar semi-axis.
pub const DEFAULT_DEPTH_LIMIT_M: f64 = 100_000.0;

impl EarthModel {
    /// The Earth model of a launch at geocentric latitude `launch_latitude_rad` and east longitude
    /// `launch_longitude_rad` on `ellipsoid`, with gravity `model` (its a-axis taken from the
    /// ellipsoid) and `rotation`. `min_radius_m` defaults to the polar semi-axis less
    /// [`DEFAULT_DEPTH_LIMIT_M`].
    pub fn new(
        launch_latitude_rad: f64,
        launch_longitude_rad: f64,
        ellipsoid: Ellipsoid,
        model: GravityModel,
        rotation: EarthRotation,
        min_radius_m: Option<f64>,
    ) -> Result<Self, NavigationError> {
        let field = GravityField::new(model, ellipsoid.a_axis_longitude_rad())?;
        Self::with_field(
            launch_latitude_rad,
            launch_longitude_rad,
            ellipsoid,
            field,
            rotation,
            min_radius_m,
        )
    }

    /// As [`EarthModel::new`], with a gravity field built by the caller (e.g. spherical
    /// harmonics read from a file).
    pub fn with_field(
        launch_latitude_rad: f64,
        launch_longitude_rad: f64,
        ellipsoid: Ellipsoid,
        field: GravityField,
        rotation: EarthRotation,
        min_radius_m: Option<f64>,
    ) -> Result<Self, NavigationError> {
        let site = LaunchSite::new(launch_latitude_rad, launch_longitude_rad, &ellipsoid)?;
        Self::at_site(site, ellipsoid, field, rotation, min_radius_m)
    }

    /// The Earth model of a launch at `site` (planetocentric or geodetic, built on `ellipsoid`),
    /// with the gravity field `field`, otherwise as [`Self::with_field`].
    pub fn at_site(
        site: LaunchSite,
        ellipsoid: Ellipsoid,
        field: GravityField,
        rotation: EarthRotation,
        min_radius_m: Option<f64>,
    ) -> Result<Self, NavigationError> {
        if !rotation.rate_rad_s.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "earth_rate_rad_s",
                value: rotation.rate_rad_s,
            });
        }
        let min_radius_m = min_radius_m.unwrap_or(ellipsoid.c_m() - DEFAULT_DEPTH_LIMIT_M);
        if !(min_radius_m > 0.0 && min_radius_m < MAX_RADIUS_M) {
            return Err(NavigationError::BadRadiusLimit {
                value_m: min_radius_m,
            });
        }
        Ok(Self {
            site,
            ellipsoid,
            field,
            rotation,
            min_radius_m,
            r_o_i_m: site.m_lp.tr_mul(&site.r_o_p_m),
        })
    }

    /// `R3(ω_e t)`: maps components in P at t = 0 to those in P at `t_s`; the identity (without
    /// trigonometry) when rotation is off.
    #[inline]
    pub fn earth_turn(&self, t_s: f64) -> Mat3 {
        if self.rotation.rate_rad_s == 0.0 {
            Mat3::identity()
        } else {
            r3(self.rotation.rate_rad_s * t_s)
        }
    }

    /// Planetocentric position (m) at `t_s` of the I-position `r_i_m` (m).
    #[inline]
    pub fn r_p_m(&self, r_i_m: &Vec3, t_s: f64) -> Vec3 {
        self.earth_turn(t_s) * self.site.launch_to_planetocentric(r_i_m)
    }

    /// Gravitation in I (m/s²) at the planetocentric position `r_p_m` (m) of the time whose
    /// [`Self::earth_turn`] is `turn`, unchecked: the caller keeps the position finite and above
    /// the radius limit.
    #[inline]
    pub fn gravitation_i_unchecked(&self, r_p_m: &Vec3, turn: &Mat3) -> Vec3 {
        let g_p_m_s2 = self.field.gravitation_p_unchecked(r_p_m);
        self.site.m_lp.tr_mul(&turn.tr_mul(&g_p_m_s2))
    }

    /// Gravitation in I (m/s²) at the I-position `r_i_m` (m) and time `t_s`; fails with
    /// [`NavigationError::Diverged`] if the position is not finite or below the radius limit.
    #[inline]
    pub fn gravitation_i_m_s2(&self, r_i_m: &Vec3, t_s: f64) -> Result<Vec3, NavigationError> {
        self.gravitation_i_m_s2_by(GravityField::gravitation_p_unchecked, r_i_m, t_s)
    }

    /// [`Self::gravitation_i_m_s2`] with the field evaluated by `gravitation_p` (m/s², P axes):
    /// [`GravityField::gravitation_p_unchecked`], or the quadratic kernel alone for a field known
    /// to be quadratic (see [`Translation::step_by`]).
    #[inline(always)]
    pub(crate) fn gravitation_i_m_s2_by(
        &self,
        gravitation_p: impl Fn(&GravityField, &Vec3) -> Vec3,
        r_i_m: &Vec3,
        t_s: f64,
    ) -> Result<Vec3, NavigationError> {
        let from_centre_i_m = r_i_m + self.r_o_i_m;
        self.check_centre_distance(&from_centre_i_m, t_s)?;
        let r_unturned_m = self.site.m_lp * from_centre_i_m;
        if self.rotation.rate_rad_s == 0.0 {
            let g_p_m_s2 = gravitation_p(&self.field, &r_unturned_m);
            return Ok(self.site.m_lp.tr_mul(&g_p_m_s2));
        }
        let turn = self.earth_turn(t_s);
        let g_p_m_s2 = gravitation_p(&self.field, &(turn * r_unturned_m));
        Ok(self.site.m_lp.tr_mul(&turn.tr_mul(&g_p_m_s2)))
    }

    /// The unit vector (I axes) from the Earth's centre through the I-position `r_i_m` (m): the
    /// local up of the vertical aiding.
    #[inline]
    pub fn up_i(&self, r_i_m: &Vec3) -> Vec3 {
        (r_i_m + self.r_o_i_m).normalize()
    }

    /// Distance (m) of the I-position `r_i_m` from the Earth's centre.
    #[inline]
    pub fn centre_distance_m(&self, r_i_m: &Vec3) -> f64 {
        (r_i_m + self.r_o_i_m).norm()
    }

    /// Fails with [`NavigationError::Diverged`] unless the I-position `r_i_m` at `t_s` is finite
    /// and from `min_radius_m` to [`MAX_RADIUS_M`] from the centre.
    #[inline]
    pub fn check_radius(&self, r_i_m: &Vec3, t_s: f64) -> Result<(), NavigationError> {
        self.check_centre_distance(&(r_i_m + self.r_o_i_m), t_s)
    }

    #[inline]
    fn check_centre_distance(&self, from_centre_m: &Vec3, t_s: f64) -> Result<(), NavigationError> {
        // Squared, to spare the square root on the hot path; written so that NaN fails too. The
        // upper bound keeps |r|² (and gravity's r⁻³) clear of overflow: without it a position
        // beyond 1e154 m had |r|² = ∞, passed, and gave a NaN gravity in a row flagged 0.
        let squared = from_centre_m.norm_squared();
        if squared >= self.min_radius_m * self.min_radius_m
            && squared <= MAX_RADIUS_M * MAX_RADIUS_M
        {
            Ok(())
        } else {
            Err(NavigationError::Diverged {
                t_s,
                radius_m: from_centre_m.norm(),
                min_radius_m: self.min_radius_m,
            })
        }
    }
}

/// The velocity increment (m/s, body axes at the start of the interval) of the specific force
/// over one interval of `h_s` seconds, with ω and W linear between the samples
/// (`omega0/1_b_rad_s` in rad/s, `w0/1_b_m_s2` in m/s²):
/// `h (W₀ + W₁)/2 + h² [ω₀×W₀/2 + ω₀×ΔW/3 + Δω×W₀/6 + Δω×ΔW/8]`, the last bracket being the
/// rotation and sculling terms `∫θ×W dτ` with `θ(τ) = ∫₀^τ ω`.
#[inline]
pub fn specific_force_increment_b(
    omega0_b_rad_s: &Vec3,
    omega1_b_rad_s: &Vec3,
    w0_b_m_s2: &Vec3,
    w1_b_m_s2: &Vec3,
    h_s: f64,
) -> Vec3 {
    // The bracket expanded over ω₀, ω₁, W₀, W₁ and gathered by ω, two cross products for four:
    // ω₀ × (W₀/8 + 5W₁/24) + ω₁ × (W₀/24 + W₁/8).
    let rotation_and_sculling = omega0_b_rad_s
        .cross(&(w0_b_m_s2 * 0.125 + w1_b_m_s2 * (5.0 / 24.0)))
        + omega1_b_rad_s.cross(&(w0_b_m_s2 * (1.0 / 24.0) + w1_b_m_s2 * 0.125));
    (w0_b_m_s2 + w1_b_m_s2) * (0.5 * h_s) + rotation_and_sculling * (h_s * h_s)
}

/// The velocity increment (m/s, body axes at the start of the interval) of an interval from its
/// increments `dtheta_b_rad` (rad, ∫ω) and `dv_b_m_s` (m/s, ∫W) and the previous interval's
/// `dtheta_prev_b_rad`, `dv_prev_b_m_s`, with `coning` from
/// [`crate::attitude::coning_coefficient`] (1/12 at a fixed rate):
/// `Δv + ½ Δθ × Δv + c (Δθ_p × Δv + Δv_p × Δθ)`, the rotation term and the two-sample sculling
/// correction (Savage, Strapdown Analytics; Ignagni 1998). Like [`specific_force_increment_b`]
/// it is `∫(I + [θ×]) W dτ` exactly for ω and W linear over the two intervals.
#[inline]
pub fn increment_velocity_b(
    dtheta_prev_b_rad: &Vec3,
    dtheta_b_rad: &Vec3,
    dv_prev_b_m_s: &Vec3,
    dv_b_m_s: &Vec3,
    coning: f64,
) -> Vec3 {
    dv_b_m_s
        + dtheta_b_rad.cross(dv_b_m_s) * 0.5
        + (dtheta_prev_b_rad.cross(dv_b_m_s) + dv_prev_b_m_s.cross(dtheta_b_rad)) * coning
}

/// Vertical channel aiding (docs/model.md, "Vertical channel aiding"): a third-order damping
/// loop that pulls the computed height towards a reference height (a known height, or a
/// barometric one per sample).
///
/// Unaided, a height error δh grows under the vertical gravity gradient,
/// `δḧ = ω_s² δh` with `ω_s² = 2g/r`, as `cosh(t/τ_s)`, `τ_s = √(r/2g)` ≈ 570 s at the surface.
/// The loop feeds the height error `e = h − h_ref` back into position, velocity and an estimate
/// `b` of the vertical acceleration error, all along the local up (the geocentric radius):
/// `ḣ = v − k₁ e`, `v̇ = a − k₂ e − b`, `ḃ = k₃ e`. The error's characteristic polynomial is
/// `s³ + k₁ s² + (k₂ − ω_s²) s + k₃`; the gains place its three roots at `−1/τ` for the loop's
/// time constant τ: `k₁ = 3/τ`, `k₂ = 3/τ² + ω_s²`, `k₃ = 1/τ³`. A reference error d reaches
/// the height through `H(s) = (k₁ s² + k₂ s + k₃)/(s + 1/τ)³`, and a constant accelerometer
/// error is estimated by `b` and leaves no height error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalAiding {
    /// Time constant τ of the loop (s): its three poles sit at −1/τ.
    pub time_constant_s: f64,
    /// A known height (m) to hold, `None` for the initial height of the run; a per-sample
    /// reference (barometric) replaces it sample by sample.
    pub known_height_m: Option<f64>,
}

/// The state of the vertical loop inside a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalLoop {
    k1_1_s: f64,
    k2_1_s2: f64,
    k3_1_s3: f64,
    /// Estimate of the vertical acceleration error (m/s², up).
    pub bias_up_m_s2: f64,
    /// The reference height of the next correction (m).
    pub reference_height_m: f64,
}

impl VerticalLoop {
    /// The loop of `aiding` for a run whose vertical gravity gradient is `omega_s2_1_s2`
    /// (2g/r, 1/s²) and whose initial height is `initial_height_m` (m).
    pub fn new(
        aiding: &VerticalAiding,
        omega_s2_1_s2: f64,
        initial_height_m: f64,
    ) -> Result<Self, NavigationError> {
        let tau = aiding.time_constant_s;
        if !(tau.is_finite() && tau > 0.0) {
            return Err(NavigationError::BadTimeConstant { value_s: tau });
        }
        let reference_height_m = aiding.known_height_m.unwrap_or(initial_height_m);
        if !reference_height_m.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "vertical_aiding.height_m",
                value: reference_height_m,
            });
        }
        let p = 1.0 / tau;
        Ok(Self {
            k1_1_s: 3.0 * p,
            k2_1_s2: 3.0 * p * p + omega_s2_1_s2,
            k3_1_s3: p * p * p,
            bias_up_m_s2: 0.0,
            reference_height_m,
        })
    }

    /// Corrects `translation` after a step of `h_s` seconds whose computed height is
    /// `height_m` (m), along the unit up vector `up_i` (I axes).
    #[inline]
    pub fn correct(&mut self, translation: &mut Translation, height_m: f64, up_i: &Vec3, h_s: f64) {
        let e_m = height_m - self.reference_height_m;
        translation.r_i_m -= up_i * (self.k1_1_s * e_m * h_s);
        translation.v_i_m_s -= up_i * ((self.k2_1_s2 * e_m + self.bias_up_m_s2) * h_s);
        self.bias_up_m_s2 += self.k3_1_s3 * e_m * h_s;
    }
}

/// Position and velocity in I, and the total acceleration of the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Translation {
    /// Position in I (m).
    pub r_i_m: Vec3,
    /// Velocity in I (m/s).
    pub v_i_m_s: Vec3,
    /// Gravity of the last step, at its mid-interval position (m/s², I axes); used to extrapolate
    /// the next mid-interval position.
    pub g_last_i_m_s2: Vec3,
}

impl Translation {
    /// Starts at `r_i_m` (m) with `v_i_m_s` (m/s) at time `t_s`; checks the position against the
    /// radius limit of `earth`.
    pub fn new(
        earth: &EarthModel,
        r_i_m: &Vec3,
        v_i_m_s: &Vec3,
        t_s: f64,
    ) -> Result<Self, NavigationError> {
        check_finite_vec("initial_r_l_m", r_i_m)?;
        check_finite_vec("initial_velocity_i_m_s", v_i_m_s)?;
        let g_i_m_s2 = earth
            .gravitation_i_m_s2(r_i_m, t_s)
            .map_err(|error| match error {
                NavigationError::Diverged { radius_m, .. } => {
                    NavigationError::InitialPositionInsideEarth {
                        radius_m,
                        min_radius_m: earth.min_radius_m,
                    }
                }
                other => other,
            })?;
        Ok(Self {
            r_i_m: *r_i_m,
            v_i_m_s: *v_i_m_s,
            g_last_i_m_s2: g_i_m_s2,
        })
    }

    /// Advances from `t0_s` by `h_s` with the specific-force increment `dv_f_i_m_s` (m/s, I axes)
    /// and the specific force at the start, `f0_i_m_s2` (m/s², I axes). On divergence the state
    /// is left as it was.
    #[inline]
    pub fn step(
        &mut self,
        earth: &EarthModel,
        dv_f_i_m_s: &Vec3,
        f0_i_m_s2: &Vec3,
        t0_s: f64,
        h_s: f64,
    ) -> Result<(), NavigationError> {
        self.step_by(
            GravityField::gravitation_p_unchecked,
            earth,
            dv_f_i_m_s,
            f0_i_m_s2,
            t0_s,
            h_s,
        )
    }

    /// [`Self::step`] with the field evaluated by `gravitation_p`. A caller that knows the field
    /// is quadratic passes [`GravityField::quadratic_gravitation_p`] and gets a step compiled
    /// without the dispatch on the series: the same numbers, but the dispatch inside the step
    /// had made the paper's mechanization step 12 % slower (docs/benchmarks.md).
    #[inline(always)]
    pub(crate) fn step_by(
        &mut self,
        gravitation_p: impl Fn(&GravityField, &Vec3) -> Vec3,
        earth: &EarthModel,
        dv_f_i_m_s: &Vec3,
        f0_i_m_s2: &Vec3,
        t0_s: f64,
        h_s: f64,
    ) -> Result<(), NavigationError> {
        let a0_i_m_s2 = f0_i_m_s2 + self.g_last_i_m_s2;
        let r_mid_i_m = self.r_i_m + self.v_i_m_s * (0.5 * h_s) + a0_i_m_s2 * (0.125 * h_s * h_s);
        let t_mid_s = t0_s + 0.5 * h_s;
        let g_mid_i_m_s2 = earth.gravitation_i_m_s2_by(gravitation_p, &r_mid_i_m, t_mid_s)?;
        let v1_i_m_s = self.v_i_m_s + dv_f_i_m_s + g_mid_i_m_s2 * h_s;
        let r1_i_m = self.r_i_m + (self.v_i_m_s + v1_i_m_s) * (0.5 * h_s);
        earth.check_radius(&r1_i_m, t0_s + h_s)?;
        self.r_i_m = r1_i_m;
        self.v_i_m_s = v1_i_m_s;
        self.g_last_i_m_s2 = g_mid_i_m_s2;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn earth(rotation: EarthRotation) -> EarthModel {
        EarthModel::new(
            0.8726646259971648,
            0.6326818538479445,
            Ellipsoid::krasovsky_triaxial(),
            GravityModel::MacCullagh,
            rotation,
            None,
        )
        .unwrap()
    }

    #[test]
    fn gravity_in_i_is_gravity_in_p_rotated() {
        let model = earth(EarthRotation::ON);
        let r_i = Vec3::new(1000.0, 2000.0, -500.0);
        let t = 1234.0;
        let r_p = model.r_p_m(&r_i, t);
        let g_p = model.field.gravitation_p(&r_p).unwrap();
        let g_i = model.gravitation_i_m_s2(&r_i, t).unwrap();
        let back = model.rotation.m_ip(&model.site, t) * g_i;
        assert!((back - g_p).amax() < 1e-14);
    }

    #[test]
    fn increment_is_exact_to_first_order_in_rotation() {
        // ∫ (I + [θ×]) W by 2000-point midpoint quadrature, θ and W from the same linear laws.
        let (w0, w1) = (Vec3::new(0.1, 9.8, -0.3), Vec3::new(0.4, 9.5, 0.2));
        let (o0, o1) = (Vec3::new(0.5, -0.2, 0.1), Vec3::new(-0.3, 0.6, 0.2));
        let h = 0.05;
        let n = 2000;
        let mut sum = Vec3::zeros();
        for i in 0..n {
            let tau = (i as f64 + 0.5) * h / n as f64;
            let theta = o0 * tau + (o1 - o0) * (tau * tau / (2.0 * h));
            let w = w0 + (w1 - w0) * (tau / h);
            sum += (w + theta.cross(&w)) * (h / n as f64);
        }
        let closed = specific_force_increment_b(&o0, &o1, &w0, &w1, h);
        assert!((closed - sum).amax() < 1e-9, "{closed:?} vs {sum:?}");
    }

    #[test]
    fn increment_velocity_is_the_rate_form_for_linear_rates() {
        // ω and W linear over [−h_p, h]: the increments are their exact integrals, and the
        // two-sample form must give the same ∫(I + [θ×]) W over [0, h] as the closed form of
        // the rate path, for unequal intervals too.
        let (w0, dw) = (Vec3::new(0.1, 9.8, -0.3), Vec3::new(6.0, -6.0, 10.0));
        let (o0, dom) = (Vec3::new(0.5, -0.2, 0.1), Vec3::new(-16.0, 16.0, 2.0));
        for (h_prev, h) in [(0.05, 0.05), (0.03, 0.05)] {
            let integral = |start: Vec3, slope: Vec3, a: f64, b: f64| {
                start * (b - a) + slope * (0.5 * (b * b - a * a))
            };
            let closed = specific_force_increment_b(&o0, &(o0 + dom * h), &w0, &(w0 + dw * h), h);
            let two_sample = increment_velocity_b(
                &integral(o0, dom, -h_prev, 0.0),
                &integral(o0, dom, 0.0, h),
                &integral(w0, dw, -h_prev, 0.0),
                &integral(w0, dw, 0.0, h),
                crate::attitude::coning_coefficient(h_prev, h),
            );
            assert!(
                (closed - two_sample).amax() < 1e-14,
                "h_p {h_prev}: {closed:?} vs {two_sample:?}"
            );
        }
    }

    #[test]
    fn diverged_step_leaves_the_state_unchanged() {
        let model = earth(EarthRotation::OFF);
        let mut translation =
            Translation::new(&model, &Vec3::zeros(), &Vec3::new(0.0, -5e5, 0.0), 0.0).unwrap();
        let before = translation;
        let result = translation.step(&model, &Vec3::zeros(), &Vec3::zeros(), 0.0, 1.0);
        assert!(matches!(result, Err(NavigationError::Diverged { .. })));
        assert_eq!(translation, before);
    }

    #[test]
    fn start_inside_the_earth_is_refused() {
        let model = earth(EarthRotation::OFF);
        let result = Translation::new(&model, &Vec3::new(0.0, -2e5, 0.0), &Vec3::zeros(), 0.0);
        assert!(matches!(
            result,
            Err(NavigationError::InitialPositionInsideEarth { .. })
        ));
    }
}
