//! The streaming `NavigationComputer`: body rate and specific force in, attitude, velocity,
//! position, coordinates and height out (blocks 3 to 7; spec sections 1, 5, 6 and 8).
//!
//! One sample goes in per call and nothing is allocated. The first sample fixes the start time
//! and the first ω, W; the initial state (attitude from the initial Euler angles, position, and
//! velocity, by default that of a vehicle at rest on the ground) belongs to it. Every later
//! sample advances attitude ([`crate::attitude`]) and translation ([`crate::navigation`]) over
//! the interval from the previous one.
//!
//! The derived outputs of a sample (total acceleration a_I, Euler angles, planetocentric and
//! geodetic coordinates, Earth-relative velocity) cost one more gravity evaluation and some
//! trigonometry, so they are computed only for the samples that are written out
//! ([`NavigationComputer::output`], [`Decimator`]). [`NavigationComputer::run_rates`] runs a
//! slice of samples into caller-owned output rows of the layout [`OUTPUT_FIELDS`].
//!
//! [`AnglesComputer`] is the whole chain, angles in: blocks 1–2 ([`StreamingCompensator`], a
//! fixed latency of a few samples) feeding the navigation computer. A sample the compensation
//! could not recover (NaN outputs flagged `SINGULAR` or `INVALID_INPUT`) stops the run with
//! [`NavigationError::Unrecoverable`]; a position below the radius limit with
//! [`NavigationError::Diverged`]. In both cases the rows written before stay valid.

use nalgebra::UnitQuaternion;
use thiserror::Error;

use crate::attitude::{
    c_frd_ned_from_heading_pitch_roll, c_ib_from_euler, coning_coefficient, euler_from_c_ib,
    heading_pitch_roll_from_c_frd_ned, AttitudeIntegrator, AttitudeMethod, BodyAxes,
};
use crate::compensation::{CompensatedSample, CompensationError, Level, StreamingCompensator};
use crate::earth::frames::m_ned_to_p;
use crate::earth::{EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite};
use crate::flags;
use crate::navigation::{
    check_finite_vec, increment_velocity_b, specific_force_increment_b, EarthModel,
    NavigationError, Translation, VerticalAiding, VerticalLoop,
};
use crate::sensors::SensorBlock;
use crate::{Mat3, Vec3};

/// What kind of launch point `launch_latitude_rad`, `launch_longitude_rad` give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LaunchKind {
    /// The paper's: geocentric latitude, O on the ellipsoid's surface, y_L along the geocentric
    /// radius, x_L north ([`LaunchSite::new`]).
    Planetocentric,
    /// Geodetic latitude on a biaxial ellipsoid, O at `height_m` (m) along the normal, y_L along
    /// the normal, x_L at `azimuth_rad` clockwise from north ([`LaunchSite::geodetic`]).
    Geodetic {
        /// Height of O along the ellipsoid normal (m).
        height_m: f64,
        /// Launch azimuth of x_L, clockwise from north (rad).
        azimuth_rad: f64,
    },
}

/// An initial velocity relative to the Earth (m/s), in the named axes at the initial position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EarthVelocity {
    /// North, east, down (m/s).
    Ned(Vec3),
    /// East, north, up (m/s).
    Enu(Vec3),
    /// Planetocentric (ECEF) axes P (m/s).
    Ecef(Vec3),
}

impl EarthVelocity {
    /// The name of the configuration field it comes from.
    pub fn argument(&self) -> &'static str {
        match self {
            Self::Ned(_) => "initial_velocity_ned_m_s",
            Self::Enu(_) => "initial_velocity_enu_m_s",
            Self::Ecef(_) => "initial_velocity_ecef_m_s",
        }
    }
}

/// Everything a run is configured by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigationConfig {
    /// Latitude of the launch point (rad): geocentric, or geodetic for [`LaunchKind::Geodetic`].
    pub launch_latitude_rad: f64,
    /// East longitude of the launch point (rad).
    pub launch_longitude_rad: f64,
    /// Planetocentric (the paper's) or geodetic launch point.
    pub launch_kind: LaunchKind,
    /// Figure of the Earth.
    pub ellipsoid: Ellipsoid,
    /// Gravity model.
    pub gravity_model: GravityModel,
    /// Rotation of the Earth relative to I ([`EarthRotation::OFF`] as in the paper).
    pub earth_rotation: EarthRotation,
    /// Initial (yaw ψ, pitch ϑ, roll γ) of section 1 (rad), relative to L; not used when
    /// `initial_attitude_local_rad` is given.
    pub initial_euler_rad: [f64; 3],
    /// Initial (heading, pitch, roll) of the vehicle's forward-right-down axes relative to local
    /// level (NED) at the initial position (rad): aerospace z-y-x angles, heading clockwise from
    /// north. Biaxial ellipsoids only. Takes the place of `initial_euler_rad`.
    pub initial_attitude_local_rad: Option<[f64; 3]>,
    /// Initial position in L (= I at t = 0), m.
    pub initial_r_l_m: Vec3,
    /// Initial velocity in I (m/s); `None` for a vehicle at rest on the ground (or moving at
    /// `initial_velocity_earth`).
    pub initial_velocity_i_m_s: Option<Vec3>,
    /// Initial velocity relative to the Earth (NED and ENU on biaxial ellipsoids only); at most
    /// one of it and `initial_velocity_i_m_s`.
    pub initial_velocity_earth: Option<EarthVelocity>,
    /// Attitude integrator.
    pub attitude_method: AttitudeMethod,
    /// Divergence limit (m from the Earth's centre); `None` for the default of
    /// [`EarthModel::new`].
    pub min_radius_m: Option<f64>,
    /// Vertical channel aiding; `None` (the default) for the unaided channel.
    pub vertical_aiding: Option<VerticalAiding>,
}

impl Default for NavigationConfig {
    /// The paper's case (spec section 9): Kharkiv (50.0° N, 36.25° E), Krasovsky's triaxial
    /// ellipsoid, MacCullagh gravity, no Earth rotation, at rest in L with zero Euler angles.
    fn default() -> Self {
        Self {
            launch_latitude_rad: 50.0_f64.to_radians(),
            launch_longitude_rad: 36.25_f64.to_radians(),
            launch_kind: LaunchKind::Planetocentric,
            ellipsoid: Ellipsoid::krasovsky_triaxial(),
            gravity_model: GravityModel::MacCullagh,
            earth_rotation: EarthRotation::OFF,
            initial_euler_rad: [0.0; 3],
            initial_attitude_local_rad: None,
            initial_r_l_m: Vec3::zeros(),
            initial_velocity_i_m_s: None,
            initial_velocity_earth: None,
            attitude_method: AttitudeMethod::RotationVector,
            min_radius_m: None,
            vertical_aiding: None,
        }
    }
}

/// The state after a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Sample time (s).
    pub t_s: f64,
    /// `C_IB` (I to body).
    pub c_ib: Mat3,
    /// Velocity in I (m/s).
    pub v_i_m_s: Vec3,
    /// Position in I (m).
    pub r_i_m: Vec3,
    /// The sample's body rate (rad/s, body axes).
    pub omega_b_rad_s: Vec3,
    /// The sample's specific force (m/s², body axes).
    pub w_b_m_s2: Vec3,
    /// The sample's flags ([`crate::flags`]), from the blocks before navigation.
    pub flags: u32,
}

/// The derived outputs of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavOutput {
    /// Total acceleration `C_IBᵀ W + g_I` (m/s², I axes), the paper's Fig. 3.
    pub a_i_m_s2: Vec3,
    /// Quaternion of `C_IB`, scalar first, w ≥ 0.
    pub q_ib: UnitQuaternion<f64>,
    /// Yaw, pitch, roll (rad) and the gimbal-lock flag.
    pub euler: crate::attitude::EulerAngles,
    /// Planetocentric latitude, longitude (rad) and height (m).
    pub planetocentric: crate::earth::Planetocentric,
    /// Geodetic latitude, longitude (rad) and height (m); `None` on a triaxial ellipsoid.
    pub geodetic: Option<crate::earth::Geodetic>,
    /// Earth-relative velocity (m/s, P axes): `R3(ω_e t) M_LP V_I − ω_e × r_P`.
    pub v_rel_p_m_s: Vec3,
    /// Position in P (ECEF), m.
    pub r_p_m: Vec3,
    /// Velocity and attitude relative to local level; `None` on a triaxial ellipsoid.
    pub local: Option<LocalLevel>,
}

/// Earth-relative velocity and attitude in the local-level (NED) frame at the current position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalLevel {
    /// Earth-relative velocity, north, east, down (m/s).
    pub v_ned_m_s: Vec3,
    /// Heading of the forward axis, clockwise from north, in [0, 2π) (rad).
    pub heading_rad: f64,
    /// Pitch of the forward axis above the horizontal, in [−π/2, π/2] (rad).
    pub pitch_rad: f64,
    /// Roll about the forward axis, right wing down positive, in (−π, π] (rad).
    pub roll_rad: f64,
}

/// The columns of one output row: (name, width, units, frame, meaning), units in the UDUNITS
/// spelling of the result files. Vectors are (x, y, z), the quaternion (w, x, y, z); geodetic
/// columns are NaN on a triaxial ellipsoid.
pub const OUTPUT_FIELDS: [(&str, usize, &str, &str, &str); 24] = [
    ("t_s", 1, "s", "", "sample time"),
    (
        "a_i_m_s2",
        3,
        "m s-2",
        "I",
        "total acceleration C_IB^T W + g_I (the paper's Fig. 3)",
    ),
    ("v_i_m_s", 3, "m s-1", "I", "velocity (the paper's Fig. 4)"),
    ("r_i_m", 3, "m", "I", "position (the paper's Fig. 5)"),
    (
        "q_ib",
        4,
        "1",
        "I to B",
        "quaternion of C_IB (maps I components to body), scalar first",
    ),
    (
        "yaw_rad",
        1,
        "rad",
        "I to B",
        "yaw psi about the launch-frame up axis (spec section 1)",
    ),
    (
        "pitch_rad",
        1,
        "rad",
        "I to B",
        "pitch theta about the new z axis (spec section 1)",
    ),
    (
        "roll_rad",
        1,
        "rad",
        "I to B",
        "roll gamma about x_B (spec section 1)",
    ),
    (
        "latitude_rad",
        1,
        "rad",
        "P",
        "planetocentric (geocentric) latitude",
    ),
    ("longitude_rad", 1, "rad", "P", "east longitude"),
    (
        "height_m",
        1,
        "m",
        "P",
        "planetocentric height |r| - r_s along the geocentric radius",
    ),
    (
        "geodetic_latitude_rad",
        1,
        "rad",
        "P",
        "geodetic latitude (biaxial ellipsoids only)",
    ),
    (
        "geodetic_height_m",
        1,
        "m",
        "P",
        "height along the ellipsoid normal (biaxial only)",
    ),
    (
        "v_rel_p_m_s",
        3,
        "m s-1",
        "P",
        "Earth-relative velocity R3(w_e t) M_LP V_I - w_e x r_P",
    ),
    (
        "omega_b_rad_s",
        3,
        "rad s-1",
        "B",
        "body rate the navigation used",
    ),
    (
        "w_b_m_s2",
        3,
        "m s-2",
        "B",
        "specific force the navigation used",
    ),
    (
        "geodetic_longitude_rad",
        1,
        "rad",
        "P",
        "east longitude (biaxial ellipsoids only)",
    ),
    (
        "r_p_m",
        3,
        "m",
        "P",
        "position in the Earth-fixed frame P (ECEF)",
    ),
    (
        "v_north_m_s",
        1,
        "m s-1",
        "NED",
        "Earth-relative velocity, north (biaxial only)",
    ),
    (
        "v_east_m_s",
        1,
        "m s-1",
        "NED",
        "Earth-relative velocity, east (biaxial only)",
    ),
    (
        "v_down_m_s",
        1,
        "m s-1",
        "NED",
        "Earth-relative velocity, down (biaxial only)",
    ),
    (
        "local_heading_rad",
        1,
        "rad",
        "NED to FRD",
        "heading of the forward axis clockwise from north, [0, 2 pi) (biaxial only)",
    ),
    (
        "local_pitch_rad",
        1,
        "rad",
        "NED to FRD",
        "pitch of the forward axis above local level (biaxial only)",
    ),
    (
        "local_roll_rad",
        1,
        "rad",
        "NED to FRD",
        "roll about the forward axis, right side down positive (biaxial only)",
    ),
];

/// The columns of [`OUTPUT_FIELDS`] defined only on a biaxial ellipsoid (NaN on a triaxial one).
pub const BIAXIAL_ONLY_FIELDS: [&str; 9] = [
    "geodetic_latitude_rad",
    "geodetic_height_m",
    "geodetic_longitude_rad",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "local_heading_rad",
    "local_pitch_rad",
    "local_roll_rad",
];

/// The offset in an output row of the first value of the field `name`, if there is one.
pub fn output_column(name: &str) -> Option<usize> {
    let mut offset = 0;
    for (field, width, ..) in OUTPUT_FIELDS {
        if field == name {
            return Some(offset);
        }
        offset += width;
    }
    None
}

/// True when `column` is one of [`BIAXIAL_ONLY_FIELDS`].
pub fn biaxial_only(column: &str) -> bool {
    BIAXIAL_ONLY_FIELDS.contains(&column)
}

/// The number of `f64` in one output row: the widths of [`OUTPUT_FIELDS`] summed.
pub const OUTPUT_WIDTH: usize = {
    let mut width = 0;
    let mut index = 0;
    while index < OUTPUT_FIELDS.len() {
        width += OUTPUT_FIELDS[index].1;
        index += 1;
    }
    width
};

/// One output row.
pub type OutputRow = [f64; OUTPUT_WIDTH];

/// Picks every `decimation`-th sample for output, starting with the first, and ORs the flags of
/// the samples in between into the next output so that no flag is lost. The final sample of a
/// run is output too, whatever the decimation ([`NavigationComputer::write_final`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimator {
    decimation: usize,
    until_next: usize,
    pending_flags: u32,
    /// The last sample taken was not output.
    skipped_last: bool,
}

impl Decimator {
    /// Every `decimation`-th sample (0 is taken as 1).
    pub fn new(decimation: usize) -> Self {
        Self {
            decimation: decimation.max(1),
            until_next: 0,
            pending_flags: 0,
            skipped_last: false,
        }
    }

    /// How many of the next `samples` samples will be output.
    pub fn outputs_in(&self, samples: usize) -> usize {
        if samples <= self.until_next {
            0
        } else {
            1 + (samples - self.until_next - 1) / self.decimation
        }
    }

    /// Registers a sample with `flags`; returns the flags to write if it is to be output.
    #[inline]
    pub fn take(&mut self, flags: u32) -> Option<u32> {
        self.pending_flags |= flags;
        if self.until_next == 0 {
            self.until_next = self.decimation - 1;
            let out = self.pending_flags;
            self.pending_flags = 0;
            self.skipped_last = false;
            Some(out)
        } else {
            self.until_next -= 1;
            self.skipped_last = true;
            None
        }
    }

    /// If the last sample taken was not output: the flags of the samples taken since the last
    /// output (to write with the final state). `None` if it was output or none was taken.
    pub fn unwritten_flags(&self) -> Option<u32> {
        self.skipped_last.then_some(self.pending_flags)
    }
}

/// A run over a slice that stopped early: `written` rows are valid, sample `sample` failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunError {
    /// Output rows written before the failure.
    pub written: usize,
    /// Index (within the slice) of the sample that failed.
    pub sample: usize,
    /// Why.
    pub error: NavigationError,
}

/// The streaming navigation computer (blocks 3–7).
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationComputer {
    earth: EarthModel,
    attitude: AttitudeIntegrator,
    translation: Translation,
    state: NavState,
    started: bool,
    /// Time of the first sample (s): the instant at which I is L frozen.
    start_t_s: f64,
    /// The vertical aiding loop, if on.
    vertical: Option<VerticalLoop>,
}

impl NavigationComputer {
    /// A computer configured by `config`; fails on a bad launch site, ellipsoid, radius limit or
    /// initial state (non-finite, or inside the Earth), and for
    /// [`GravityModel::SphericalHarmonics`], whose coefficients need
    /// [`NavigationComputer::with_field`].
    pub fn new(config: &NavigationConfig) -> Result<Self, NavigationError> {
        let field = GravityField::new(
            config.gravity_model,
            config.ellipsoid.a_axis_longitude_rad(),
        )?;
        Self::with_field(config, field)
    }

    /// As [`NavigationComputer::new`] with the gravity field `field` (which takes the place of
    /// `config.gravity_model`), e.g. spherical harmonics read from a `.gfc` file.
    pub fn with_field(
        config: &NavigationConfig,
        field: GravityField,
    ) -> Result<Self, NavigationError> {
        let site = match config.launch_kind {
            LaunchKind::Planetocentric => LaunchSite::new(
                config.launch_latitude_rad,
                config.launch_longitude_rad,
                &config.ellipsoid,
            )?,
            LaunchKind::Geodetic {
                height_m,
                azimuth_rad,
            } => LaunchSite::geodetic(
                config.launch_latitude_rad,
                config.launch_longitude_rad,
                height_m,
                azimuth_rad,
                &config.ellipsoid,
            )?,
        };
        let earth = EarthModel::at_site(
            site,
            config.ellipsoid,
            field,
            config.earth_rotation,
            config.min_radius_m,
        )?;
        let r_i_m = config.initial_r_l_m;
        check_finite_vec("initial_r_l_m", &r_i_m)?;
        let c_ib = initial_c_ib(config, &earth, &r_i_m)?;
        let v_i_m_s = initial_velocity_i_m_s(config, &earth, &r_i_m)?;
        let translation = Translation::new(&earth, &r_i_m, &v_i_m_s, 0.0)?;
        let vertical = match &config.vertical_aiding {
            Some(aiding) => {
                // The vertical gradient of a central field of the local gravitation, 2g/r.
                let omega_s2_1_s2 =
                    2.0 * translation.g_last_i_m_s2.norm() / earth.centre_distance_m(&r_i_m);
                let initial_height_m = height_m(&earth, &r_i_m, 0.0)?;
                Some(VerticalLoop::new(aiding, omega_s2_1_s2, initial_height_m)?)
            }
            None => None,
        };
        Ok(Self {
            vertical,
            earth,
            attitude: AttitudeIntegrator::new(config.attitude_method, &c_ib),
            translation,
            state: NavState {
                t_s: 0.0,
                c_ib,
                v_i_m_s,
                r_i_m,
                omega_b_rad_s: Vec3::zeros(),
                w_b_m_s2: Vec3::zeros(),
                flags: 0,
            },
            started: false,
            start_t_s: 0.0,
        })
    }

    /// The Earth model in use.
    pub fn earth(&self) -> &EarthModel {
        &self.earth
    }

    /// The vertical aiding loop, if on (its bias estimate and reference height).
    pub fn vertical_loop(&self) -> Option<&VerticalLoop> {
        self.vertical.as_ref()
    }

    /// Sets the reference height (m; geodetic on a biaxial ellipsoid, planetocentric otherwise)
    /// that the vertical aiding compares with the height after the next sample: a barometric
    /// height, sample by sample. Refused if not finite or if the aiding is off.
    pub fn set_reference_height_m(&mut self, height_m: f64) -> Result<(), NavigationError> {
        if !height_m.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "height_m",
                value: height_m,
            });
        }
        match self.vertical.as_mut() {
            Some(vertical) => {
                vertical.reference_height_m = height_m;
                Ok(())
            }
            None => Err(NavigationError::AidingOff),
        }
    }

    /// Applies the vertical loop's correction to the state just stepped, over its `h_s`
    /// seconds. Cold: kept out of the unaided step's code.
    #[cold]
    #[inline(never)]
    fn aid(&mut self, h_s: f64) -> Result<(), NavigationError> {
        let t_rel_s = self.state.t_s - self.start_t_s;
        let height = height_m(&self.earth, &self.translation.r_i_m, t_rel_s)?;
        let up_i = self.earth.up_i(&self.translation.r_i_m);
        if let Some(vertical) = self.vertical.as_mut() {
            vertical.correct(&mut self.translation, height, &up_i, h_s);
        }
        self.state.r_i_m = self.translation.r_i_m;
        self.state.v_i_m_s = self.translation.v_i_m_s;
        Ok(())
    }

    /// The state after the last sample.
    pub fn state(&self) -> &NavState {
        &self.state
    }

    /// Takes the sample at `t_s` (s) of body rate `omega_b_rad_s` (rad/s) and specific force
    /// `w_b_m_s2` (m/s²), both in body axes, and returns the state after it. Refuses non-finite
    /// samples and times that do not increase; on divergence the state stays that of the last
    /// good sample.
    #[inline]
    pub fn step_rates(
        &mut self,
        t_s: f64,
        omega_b_rad_s: &Vec3,
        w_b_m_s2: &Vec3,
    ) -> Result<&NavState, NavigationError> {
        self.step_flagged(t_s, omega_b_rad_s, w_b_m_s2, 0)
    }

    /// [`Self::step_rates`] for a sample that carries `flags` from the blocks before navigation.
    #[inline]
    pub fn step_flagged(
        &mut self,
        t_s: f64,
        omega_b_rad_s: &Vec3,
        w_b_m_s2: &Vec3,
        flags: u32,
    ) -> Result<&NavState, NavigationError> {
        // One predictable branch a sample chooses between two compiled steps, so that the
        // paper's quadratic field runs without the series' dispatch (and the out-of-line series
        // code) inside its step; both give the same numbers.
        if self.earth.field.is_quadratic() {
            self.step_by(
                GravityField::quadratic_gravitation_p,
                t_s,
                omega_b_rad_s,
                w_b_m_s2,
                flags,
            )
        } else {
            self.step_by(
                GravityField::gravitation_p_unchecked,
                t_s,
                omega_b_rad_s,
                w_b_m_s2,
                flags,
            )
        }
    }

    /// [`Self::step_flagged`] with the field evaluated by `gravitation_p`.
    #[inline(always)]
    fn step_by(
        &mut self,
        gravitation_p: impl Fn(&GravityField, &Vec3) -> Vec3,
        t_s: f64,
        omega_b_rad_s: &Vec3,
        w_b_m_s2: &Vec3,
        flags: u32,
    ) -> Result<&NavState, NavigationError> {
        if !t_s.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "t_s",
                value: t_s,
            });
        }
        let finite = omega_b_rad_s
            .iter()
            .chain(w_b_m_s2.iter())
            .all(|x| x.is_finite());
        if !finite {
            if flags & (flags::SINGULAR | flags::INVALID_INPUT) != 0 {
                return Err(NavigationError::Unrecoverable { t_s, flags });
            }
            check_finite_vec("omega_b_rad_s", omega_b_rad_s)?;
            check_finite_vec("w_b_m_s2", w_b_m_s2)?;
        }
        let mut step_s = 0.0;
        if self.started {
            let h_s = t_s - self.state.t_s;
            if h_s.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
                return Err(NavigationError::TimeNotIncreasing {
                    previous_t_s: self.state.t_s,
                    t_s,
                });
            }
            let c_bi0 = self.attitude.c_ib().transpose();
            let dv_f_i_m_s = c_bi0
                * specific_force_increment_b(
                    &self.state.omega_b_rad_s,
                    omega_b_rad_s,
                    &self.state.w_b_m_s2,
                    w_b_m_s2,
                    h_s,
                );
            let f0_i_m_s2 = c_bi0 * self.state.w_b_m_s2;
            // Time in the Earth model is counted from the first sample.
            let t0_s = self.state.t_s - self.start_t_s;
            self.translation.step_by(
                gravitation_p,
                &self.earth,
                &dv_f_i_m_s,
                &f0_i_m_s2,
                t0_s,
                h_s,
            )?;
            self.attitude
                .step(&self.state.omega_b_rad_s, omega_b_rad_s, h_s);
            step_s = h_s;
        } else {
            self.started = true;
            self.start_t_s = t_s;
        }
        self.state = NavState {
            t_s,
            c_ib: *self.attitude.c_ib(),
            v_i_m_s: self.translation.v_i_m_s,
            r_i_m: self.translation.r_i_m,
            omega_b_rad_s: *omega_b_rad_s,
            w_b_m_s2: *w_b_m_s2,
            flags,
        };
        // After the state, so that the unaided step's code is that of a computer without it.
        if self.vertical.is_some() && step_s > 0.0 {
            self.aid(step_s)?;
        }
        Ok(&self.state)
    }

    /// The Earth turn since the first sample and the planetocentric position (m) of the current
    /// state.
    #[inline]
    fn turn_and_r_p_m(&self) -> (Mat3, Vec3) {
        let turn = self.earth.earth_turn(self.state.t_s - self.start_t_s);
        let r_p_m = turn * self.earth.site.launch_to_planetocentric(&self.state.r_i_m);
        (turn, r_p_m)
    }

    /// The planetocentric latitude, longitude and height of the current state alone (section
    /// 8): what a run that needs only the position pays per sample, against all of
    /// [`Self::output`].
    #[inline]
    pub fn planetocentric(&self) -> Result<crate::earth::Planetocentric, NavigationError> {
        Ok(self
            .earth
            .ellipsoid
            .planetocentric(&self.turn_and_r_p_m().1)?)
    }

    /// The derived outputs of the current state.
    pub fn output(&self) -> Result<NavOutput, NavigationError> {
        let state = &self.state;
        let euler = euler_from_c_ib(&state.c_ib);
        let (turn, r_p_m) = self.turn_and_r_p_m();
        let a_i_m_s2 =
            state.c_ib.tr_mul(&state.w_b_m_s2) + self.earth.gravitation_i_unchecked(&r_p_m, &turn);
        let planetocentric = self.earth.ellipsoid.planetocentric(&r_p_m)?;
        let geodetic = if self.earth.ellipsoid.is_biaxial() {
            Some(self.earth.ellipsoid.geodetic(&r_p_m)?)
        } else {
            None
        };
        // `EarthRotation::earth_relative_velocity_p_m_s`, with the turn and r_P already at hand.
        let v_rel_p_m_s = turn * (self.earth.site.m_lp * state.v_i_m_s)
            - self.earth.rotation.omega_p_rad_s().cross(&r_p_m);
        let local = geodetic.map(|g| {
            let m_ned_p = m_ned_to_p(g.latitude_rad, g.longitude_rad);
            // NED components to FRD body ones: NED → P → I → paper body → FRD.
            let c_i_ned = self.earth.site.m_lp.tr_mul(&turn.tr_mul(&m_ned_p));
            let c_frd_ned = BodyAxes::Frd.c_paper_body().tr_mul(&(state.c_ib * c_i_ned));
            let (heading_rad, pitch_rad, roll_rad) = heading_pitch_roll_from_c_frd_ned(&c_frd_ned);
            LocalLevel {
                v_ned_m_s: m_ned_p.tr_mul(&v_rel_p_m_s),
                heading_rad,
                pitch_rad,
                roll_rad,
            }
        });
        Ok(NavOutput {
            a_i_m_s2,
            q_ib: self.attitude.q_ib(),
            euler,
            planetocentric,
            geodetic,
            v_rel_p_m_s,
            r_p_m,
            local,
        })
    }

    /// Writes the current state and its derived outputs into `row` (layout [`OUTPUT_FIELDS`]);
    /// returns the sample's flags with [`flags::GIMBAL_LOCK`] added where it applies. Fails with
    /// [`NavigationError::NonFiniteOutput`] if a column (but the geodetic ones on a triaxial
    /// ellipsoid, NaN by design) is not finite: no row leaves non-finite numbers unflagged.
    pub fn write_output(&self, row: &mut OutputRow) -> Result<u32, NavigationError> {
        let out = self.output()?;
        let state = &self.state;
        let q = out.q_ib.into_inner();
        let (geodetic_latitude_rad, geodetic_longitude_rad, geodetic_height_m) =
            out.geodetic.map_or((f64::NAN, f64::NAN, f64::NAN), |g| {
                (g.latitude_rad, g.longitude_rad, g.height_m)
            });
        let local = out.local.map_or([f64::NAN; 6], |l| {
            [
                l.v_ned_m_s.x,
                l.v_ned_m_s.y,
                l.v_ned_m_s.z,
                l.heading_rad,
                l.pitch_rad,
                l.roll_rad,
            ]
        });
        let mut columns = row.iter_mut();
        let mut put = |values: &[f64]| {
            // `values` leads the zip so that it does not swallow a column when it runs out.
            for (value, slot) in values.iter().zip(&mut columns) {
                *slot = *value;
            }
        };
        put(&[state.t_s]);
        put(out.a_i_m_s2.as_slice());
        put(state.v_i_m_s.as_slice());
        put(state.r_i_m.as_slice());
        put(&[q.w, q.i, q.j, q.k]);
        put(&[out.euler.yaw_rad, out.euler.pitch_rad, out.euler.roll_rad]);
        put(&[
            out.planetocentric.latitude_rad,
            out.planetocentric.longitude_rad,
            out.planetocentric.height_m,
        ]);
        put(&[geodetic_latitude_rad, geodetic_height_m]);
        put(out.v_rel_p_m_s.as_slice());
        put(state.omega_b_rad_s.as_slice());
        put(state.w_b_m_s2.as_slice());
        put(&[geodetic_longitude_rad]);
        put(out.r_p_m.as_slice());
        put(&local);
        check_row_finite(state.t_s, row, self.earth.ellipsoid.is_biaxial())?;
        let gimbal = if out.euler.gimbal_lock {
            flags::GIMBAL_LOCK
        } else {
            0
        };
        Ok(state.flags | gimbal)
    }

    /// The end of a run whatever the decimation: if `decimator` left the last sample out, writes
    /// the current state into `row` and returns its flags with those of the samples left out
    /// since the last output; `None` (and `row` untouched) if the last sample is already a row.
    /// Changes nothing, so the run may go on.
    pub fn write_final(
        &self,
        decimator: &Decimator,
        row: &mut OutputRow,
    ) -> Result<Option<u32>, NavigationError> {
        match decimator.unwritten_flags() {
            Some(pending) => Ok(Some(self.write_output(row)? | pending)),
            None => Ok(None),
        }
    }

    /// Runs the samples `t_s` (s), `omega_b_rad_s` (rad/s) and `w_b_m_s2` (m/s², both body
    /// axes; all of one length) through the computer, writing the samples `decimator` picks into
    /// `rows` and `row_flags` (each at least `decimator.outputs_in(t_s.len())` long). Returns the
    /// number of rows written, or where and why the run stopped (the rows before stay valid).
    pub fn run_rates(
        &mut self,
        decimator: &mut Decimator,
        t_s: &[f64],
        omega_b_rad_s: &[[f64; 3]],
        w_b_m_s2: &[[f64; 3]],
        rows: &mut [OutputRow],
        row_flags: &mut [u32],
    ) -> Result<usize, RunError> {
        let samples = t_s
            .iter()
            .zip(omega_b_rad_s)
            .zip(w_b_m_s2)
            .map(|((&t, omega), w)| CompensatedSample {
                t_s: t,
                omega_b_rad_s: Vec3::from(*omega),
                w_b_m_s2: Vec3::from(*w),
                ..CompensatedSample::default()
            });
        let mut sink = OutputSink::new(decimator, rows, row_flags);
        for (sample, input) in samples.enumerate() {
            self.run_one(&mut sink, &input, sample)?;
        }
        Ok(sink.written)
    }

    /// [`Self::run_rates`] with a reference height per sample, `height_m` (m, one per sample;
    /// see [`Self::set_reference_height_m`]), for a run with vertical aiding: the correction
    /// after sample k pulls towards `height_m[k]`.
    #[allow(clippy::too_many_arguments)]
    pub fn run_rates_aided(
        &mut self,
        decimator: &mut Decimator,
        t_s: &[f64],
        omega_b_rad_s: &[[f64; 3]],
        w_b_m_s2: &[[f64; 3]],
        height_m: &[f64],
        rows: &mut [OutputRow],
        row_flags: &mut [u32],
    ) -> Result<usize, RunError> {
        let mut sink = OutputSink::new(decimator, rows, row_flags);
        let samples = t_s.iter().zip(omega_b_rad_s).zip(w_b_m_s2).zip(height_m);
        for (sample, (((&t, omega), w), &height)) in samples.enumerate() {
            let written = sink.written;
            self.set_reference_height_m(height)
                .map_err(|error| RunError {
                    written,
                    sample,
                    error,
                })?;
            let input = CompensatedSample {
                t_s: t,
                omega_b_rad_s: Vec3::from(*omega),
                w_b_m_s2: Vec3::from(*w),
                ..CompensatedSample::default()
            };
            self.run_one(&mut sink, &input, sample)?;
        }
        Ok(sink.written)
    }

    fn run_one(
        &mut self,
        sink: &mut OutputSink<'_>,
        input: &CompensatedSample,
        sample: usize,
    ) -> Result<(), RunError> {
        let written = sink.written;
        let fail = |error| RunError {
            written,
            sample,
            error,
        };
        self.step_flagged(
            input.t_s,
            &input.omega_b_rad_s,
            &input.w_b_m_s2,
            input.flags,
        )
        .map_err(fail)?;
        self.emit(sink, sample)
    }

    /// Registers the current state with the decimator and writes it into `sink` if picked;
    /// `sample` is the index that a failure reports.
    #[inline]
    fn emit(&self, sink: &mut OutputSink<'_>, sample: usize) -> Result<(), RunError> {
        if let Some(pending) = sink.decimator.take(self.state.flags) {
            let written = sink.written;
            let flags = self
                .write_output(&mut sink.rows[written])
                .map_err(|error| RunError {
                    written,
                    sample,
                    error,
                })?;
            sink.row_flags[written] = flags | pending;
            sink.written += 1;
        }
        Ok(())
    }

    /// Advances over the interval ending at `t_s` (s) by the angle increment `dtheta_b_rad`
    /// (rad) and the velocity increment `dv_b_m_s` (m/s), body axes, with `previous` the
    /// increments of the interval before (see [`IncrementComputer`]). Returns the interval (s).
    #[inline]
    fn step_increment(
        &mut self,
        t_s: f64,
        dtheta_b_rad: &Vec3,
        dv_b_m_s: &Vec3,
        previous: &Increment,
    ) -> Result<f64, NavigationError> {
        let h_s = self.interval_to(t_s)?;
        check_finite_vec("dtheta_b_rad", dtheta_b_rad)?;
        check_finite_vec("dv_b_m_s", dv_b_m_s)?;
        let coning = coning_coefficient(previous.h_s, h_s);
        let c_bi0 = self.attitude.c_ib().transpose();
        let dv_f_i_m_s = c_bi0
            * increment_velocity_b(
                &previous.dtheta_b_rad,
                dtheta_b_rad,
                &previous.dv_b_m_s,
                dv_b_m_s,
                coning,
            );
        // The interval's mean specific force stands for the start value in the extrapolation of
        // the mid-interval position (an O(h²) term of it).
        let inv_h_1_s = 1.0 / h_s;
        let f_mean_i_m_s2 = dv_f_i_m_s * inv_h_1_s;
        let t0_s = self.state.t_s - self.start_t_s;
        self.translation
            .step(&self.earth, &dv_f_i_m_s, &f_mean_i_m_s2, t0_s, h_s)?;
        self.attitude
            .step_increment(&previous.dtheta_b_rad, dtheta_b_rad, coning);
        self.state = NavState {
            t_s,
            c_ib: *self.attitude.c_ib(),
            v_i_m_s: self.translation.v_i_m_s,
            r_i_m: self.translation.r_i_m,
            omega_b_rad_s: dtheta_b_rad * inv_h_1_s,
            w_b_m_s2: dv_b_m_s * inv_h_1_s,
            flags: 0,
        };
        if self.vertical.is_some() {
            self.aid(h_s)?;
        }
        Ok(h_s)
    }

    /// The interval (s) from the current state to `t_s`, refused unless `t_s` is finite and
    /// later.
    #[inline]
    fn interval_to(&self, t_s: f64) -> Result<f64, NavigationError> {
        if !t_s.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "t_s",
                value: t_s,
            });
        }
        let h_s = t_s - self.state.t_s;
        if h_s.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return Err(NavigationError::TimeNotIncreasing {
                previous_t_s: self.state.t_s,
                t_s,
            });
        }
        Ok(h_s)
    }
}

/// The height (m) of the I-position `r_i_m` at `t_rel_s` seconds since the first sample: along
/// the ellipsoid normal on a biaxial ellipsoid, planetocentric (along the radius) otherwise, as
/// the output columns `geodetic_height_m` and `height_m`.
fn height_m(earth: &EarthModel, r_i_m: &Vec3, t_rel_s: f64) -> Result<f64, NavigationError> {
    let r_p_m = earth.r_p_m(r_i_m, t_rel_s);
    Ok(if earth.ellipsoid.is_biaxial() {
        earth.ellipsoid.geodetic(&r_p_m)?.height_m
    } else {
        earth.ellipsoid.planetocentric(&r_p_m)?.height_m
    })
}

/// The local-level (NED) axes at the point `r_i_m` of I at t = 0, as a map of NED components to
/// P components; fails unless the ellipsoid is biaxial (`argument` names what needed it).
fn m_ned_p_at(
    earth: &EarthModel,
    r_i_m: &Vec3,
    argument: &'static str,
) -> Result<Mat3, NavigationError> {
    if !earth.ellipsoid.is_biaxial() {
        return Err(NavigationError::LocalLevelUndefined {
            argument,
            a_m: earth.ellipsoid.a_m(),
            b_m: earth.ellipsoid.b_m(),
        });
    }
    let g = earth
        .ellipsoid
        .geodetic(&earth.site.launch_to_planetocentric(r_i_m))?;
    Ok(m_ned_to_p(g.latitude_rad, g.longitude_rad))
}

fn check_finite_angles(
    argument: [&'static str; 3],
    angles: [f64; 3],
) -> Result<(), NavigationError> {
    for (argument, value) in argument.into_iter().zip(angles) {
        if !value.is_finite() {
            return Err(NavigationError::NonFinite { argument, value });
        }
    }
    Ok(())
}

/// The initial `C_IB`: from the section-1 Euler angles in L, or from heading, pitch and roll
/// relative to NED at the initial position `r_i_m` (I = L at t = 0).
fn initial_c_ib(
    config: &NavigationConfig,
    earth: &EarthModel,
    r_i_m: &Vec3,
) -> Result<Mat3, NavigationError> {
    let Some(angles) = config.initial_attitude_local_rad else {
        let [yaw, pitch, roll] = config.initial_euler_rad;
        check_finite_angles(
            [
                "initial_euler_rad[0] (yaw)",
                "initial_euler_rad[1] (pitch)",
                "initial_euler_rad[2] (roll)",
            ],
            [yaw, pitch, roll],
        )?;
        return Ok(c_ib_from_euler(yaw, pitch, roll));
    };
    check_finite_angles(
        [
            "initial_attitude_local_rad[0] (heading)",
            "initial_attitude_local_rad[1] (pitch)",
            "initial_attitude_local_rad[2] (roll)",
        ],
        angles,
    )?;
    let m_ned_p = m_ned_p_at(earth, r_i_m, "initial_attitude_local_rad")?;
    let [heading, pitch, roll] = angles;
    // I components → P (M_LP at t = 0) → NED → FRD body → paper body.
    let c_frd_i =
        c_frd_ned_from_heading_pitch_roll(heading, pitch, roll) * m_ned_p.tr_mul(&earth.site.m_lp);
    Ok(BodyAxes::Frd.c_paper_body() * c_frd_i)
}

/// The initial velocity in I: given in I, given relative to the Earth (plus the Earth's rotation
/// at the initial position), or that of a vehicle at rest on the ground.
fn initial_velocity_i_m_s(
    config: &NavigationConfig,
    earth: &EarthModel,
    r_i_m: &Vec3,
) -> Result<Vec3, NavigationError> {
    let Some(relative) = config.initial_velocity_earth else {
        return Ok(config
            .initial_velocity_i_m_s
            .unwrap_or_else(|| earth.rotation.ground_velocity_i_m_s(&earth.site, r_i_m)));
    };
    let argument = relative.argument();
    if config.initial_velocity_i_m_s.is_some() {
        return Err(NavigationError::Conflicting {
            first: "initial_velocity_i_m_s",
            second: argument,
        });
    }
    let v_rel_p_m_s = match relative {
        EarthVelocity::Ecef(v) => {
            check_finite_vec(argument, &v)?;
            v
        }
        EarthVelocity::Ned(v) => {
            check_finite_vec(argument, &v)?;
            m_ned_p_at(earth, r_i_m, argument)? * v
        }
        EarthVelocity::Enu(v) => {
            check_finite_vec(argument, &v)?;
            m_ned_p_at(earth, r_i_m, argument)? * Vec3::new(v.y, v.x, -v.z)
        }
    };
    let r_p_m = earth.site.launch_to_planetocentric(r_i_m);
    Ok(earth
        .site
        .m_lp
        .tr_mul(&(v_rel_p_m_s + earth.rotation.omega_p_rad_s().cross(&r_p_m))))
}

/// Fails with [`NavigationError::NonFiniteOutput`], naming the first column, unless every
/// column of `row` is finite; the geodetic ones count only on a biaxial ellipsoid.
fn check_row_finite(t_s: f64, row: &OutputRow, biaxial: bool) -> Result<(), NavigationError> {
    let mut offset = 0;
    for (column, width, ..) in OUTPUT_FIELDS {
        let checked = biaxial || !biaxial_only(column);
        if let Some(&value) = row[offset..offset + width]
            .iter()
            .find(|x| checked && !x.is_finite())
        {
            return Err(NavigationError::NonFiniteOutput { t_s, column, value });
        }
        offset += width;
    }
    Ok(())
}

/// Where a run writes its decimated output rows.
struct OutputSink<'a> {
    decimator: &'a mut Decimator,
    rows: &'a mut [OutputRow],
    row_flags: &'a mut [u32],
    written: usize,
}

impl<'a> OutputSink<'a> {
    fn new(
        decimator: &'a mut Decimator,
        rows: &'a mut [OutputRow],
        row_flags: &'a mut [u32],
    ) -> Self {
        Self {
            decimator,
            rows,
            row_flags,
            written: 0,
        }
    }
}

/// The increments of one IMU interval: angle `dtheta_b_rad` (rad, ∫ω) and velocity `dv_b_m_s`
/// (m/s, ∫W), body axes, over an interval of `h_s` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Increment {
    /// Angle increment (rad, body axes).
    pub dtheta_b_rad: Vec3,
    /// Velocity increment (m/s, body axes).
    pub dv_b_m_s: Vec3,
    /// Length of the interval (s).
    pub h_s: f64,
}

/// The navigation computer fed with increments instead of rates (spec section 5, "Increment
/// input" of docs/model.md).
///
/// Tagging rule: each row (t_k, Δθ_k, Δv_k) holds the increments over the interval that ends
/// at t_k, (t_{k−1}, t_k]. The first row covers the interval that ends at t_0, of unknown start:
/// it serves only as the "previous" sample of the first step's coning and sculling terms, and
/// is taken to be as long as the first interval t_1 − t_0. The initial state belongs to t_0, so
/// the first row is held until the second arrives ([`Self::is_pending`]); its output row (the
/// initial state) is written then.
///
/// Each later row advances attitude by the rotation vector
/// [`crate::attitude::increment_rotation_vector_rad`] and velocity by
/// [`increment_velocity_b`] (two-sample coning and sculling, previous-sample form), position and
/// gravity as for rates. The output columns `omega_b_rad_s` and `w_b_m_s2` hold the interval's
/// means Δθ_k/h_k and Δv_k/h_k.
#[derive(Debug, Clone, PartialEq)]
pub struct IncrementComputer {
    computer: NavigationComputer,
    /// The first row (t_s, Δθ, Δv) until the second arrives.
    first: Option<(f64, Vec3, Vec3)>,
    /// The increments of the last interval.
    previous: Increment,
}

impl IncrementComputer {
    /// A computer configured by `config` (see [`NavigationComputer::new`]).
    pub fn new(config: &NavigationConfig) -> Result<Self, NavigationError> {
        Ok(Self {
            computer: NavigationComputer::new(config)?,
            first: None,
            previous: Increment {
                dtheta_b_rad: Vec3::zeros(),
                dv_b_m_s: Vec3::zeros(),
                h_s: 0.0,
            },
        })
    }

    /// The navigation computer inside.
    pub fn computer(&self) -> &NavigationComputer {
        &self.computer
    }

    /// The first row is held, waiting for the second (which fixes its interval).
    pub fn is_pending(&self) -> bool {
        self.first.is_some()
    }

    /// Rows that the next `samples` rows can give at most through `decimator`.
    pub fn outputs_in(&self, decimator: &Decimator, samples: usize) -> usize {
        decimator.outputs_in(samples + usize::from(self.is_pending()))
    }

    /// Takes the row at `t_s` (s) with the increments `dtheta_b_rad` (rad) and `dv_b_m_s`
    /// (m/s), body axes, over the interval ending at `t_s`. Returns `None` for the first row
    /// (held), and otherwise the state after the row. Refuses non-finite rows and times that do
    /// not increase.
    pub fn step_increments(
        &mut self,
        t_s: f64,
        dtheta_b_rad: &Vec3,
        dv_b_m_s: &Vec3,
    ) -> Result<Option<&NavState>, NavigationError> {
        if !self.computer.started && !self.is_pending() {
            self.hold_first(t_s, dtheta_b_rad, dv_b_m_s)?;
            return Ok(None);
        }
        if self.is_pending() {
            self.start(t_s)?;
        }
        self.advance(t_s, dtheta_b_rad, dv_b_m_s)?;
        Ok(Some(&self.computer.state))
    }

    fn hold_first(
        &mut self,
        t_s: f64,
        dtheta_b_rad: &Vec3,
        dv_b_m_s: &Vec3,
    ) -> Result<(), NavigationError> {
        if !t_s.is_finite() {
            return Err(NavigationError::NonFinite {
                argument: "t_s",
                value: t_s,
            });
        }
        check_finite_vec("dtheta_b_rad", dtheta_b_rad)?;
        check_finite_vec("dv_b_m_s", dv_b_m_s)?;
        self.first = Some((t_s, *dtheta_b_rad, *dv_b_m_s));
        Ok(())
    }

    /// Starts the computer at the held first row's time, its interval taken as long as the one
    /// from it to `t1_s`.
    fn start(&mut self, t1_s: f64) -> Result<(), NavigationError> {
        let Some((t0_s, dtheta_b_rad, dv_b_m_s)) = self.first else {
            return Ok(());
        };
        let h_s = t1_s - t0_s;
        if h_s.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return Err(NavigationError::TimeNotIncreasing {
                previous_t_s: t0_s,
                t_s: t1_s,
            });
        }
        self.computer
            .step_flagged(t0_s, &(dtheta_b_rad / h_s), &(dv_b_m_s / h_s), 0)?;
        self.first = None;
        self.previous = Increment {
            dtheta_b_rad,
            dv_b_m_s,
            h_s,
        };
        Ok(())
    }

    #[inline]
    fn advance(
        &mut self,
        t_s: f64,
        dtheta_b_rad: &Vec3,
        dv_b_m_s: &Vec3,
    ) -> Result<(), NavigationError> {
        let h_s = self
            .computer
            .step_increment(t_s, dtheta_b_rad, dv_b_m_s, &self.previous)?;
        self.previous = Increment {
            dtheta_b_rad: *dtheta_b_rad,
            dv_b_m_s: *dv_b_m_s,
            h_s,
        };
        Ok(())
    }

    /// Runs the rows `t_s` (s), `dtheta_b_rad` (rad) and `dv_b_m_s` (m/s; all of one length)
    /// through the computer as [`NavigationComputer::run_rates`] does, into `rows` and
    /// `row_flags` (each at least [`Self::outputs_in`] long). The first row of the run is written
    /// when the second arrives, maybe in a later call. With vertical aiding, `height_m` may give
    /// a reference height per row ([`NavigationComputer::run_rates_aided`]); the first row's is
    /// not used.
    #[allow(clippy::too_many_arguments)]
    pub fn run_increments(
        &mut self,
        decimator: &mut Decimator,
        t_s: &[f64],
        dtheta_b_rad: &[[f64; 3]],
        dv_b_m_s: &[[f64; 3]],
        height_m: Option<&[f64]>,
        rows: &mut [OutputRow],
        row_flags: &mut [u32],
    ) -> Result<usize, RunError> {
        let mut sink = OutputSink::new(decimator, rows, row_flags);
        for (sample, ((&t, dtheta), dv)) in t_s.iter().zip(dtheta_b_rad).zip(dv_b_m_s).enumerate() {
            if let Some(&height) = height_m.and_then(|heights| heights.get(sample)) {
                if self.computer.started || self.is_pending() {
                    let written = sink.written;
                    self.computer
                        .set_reference_height_m(height)
                        .map_err(|error| RunError {
                            written,
                            sample,
                            error,
                        })?;
                }
            }
            let (dtheta, dv) = (Vec3::from(*dtheta), Vec3::from(*dv));
            let written = sink.written;
            let fail = |error| RunError {
                written,
                sample,
                error,
            };
            if !self.computer.started && !self.is_pending() {
                self.hold_first(t, &dtheta, &dv).map_err(fail)?;
                continue;
            }
            if self.is_pending() {
                self.start(t).map_err(fail)?;
                self.computer.emit(&mut sink, sample)?;
            }
            let written = sink.written;
            self.advance(t, &dtheta, &dv).map_err(|error| RunError {
                written,
                sample,
                error,
            })?;
            self.computer.emit(&mut sink, sample)?;
        }
        Ok(sink.written)
    }

    /// [`NavigationComputer::write_final`] once the run has started; `None` while the first row
    /// is held (or none was fed).
    pub fn write_final(
        &self,
        decimator: &Decimator,
        row: &mut OutputRow,
    ) -> Result<Option<u32>, NavigationError> {
        if self.computer.started {
            self.computer.write_final(decimator, row)
        } else {
            Ok(None)
        }
    }
}

/// The full chain, angles in: the [`StreamingCompensator`] of blocks 1–2 feeding a
/// [`NavigationComputer`]. Its outputs lag the input by the compensator's latency
/// ([`StreamingCompensator::latency_samples`]); [`AnglesComputer::finish`] flushes the tail.
#[derive(Debug, Clone)]
pub struct AnglesComputer {
    compensator: StreamingCompensator,
    computer: NavigationComputer,
    /// Compensated samples taken so far: the input index of the next one.
    taken: usize,
}

impl AnglesComputer {
    /// The chain for `block` inverted at `level`, angles sampled every `sample_interval_s`
    /// seconds, navigation configured by `config`.
    pub fn new(
        config: &NavigationConfig,
        block: &SensorBlock,
        level: Level,
        sample_interval_s: f64,
    ) -> Result<Self, ChainError> {
        let field = GravityField::new(
            config.gravity_model,
            config.ellipsoid.a_axis_longitude_rad(),
        )
        .map_err(NavigationError::from)?;
        Self::with_field(config, field, block, level, sample_interval_s)
    }

    /// As [`AnglesComputer::new`] with the gravity field `field` in place of
    /// `config.gravity_model` ([`NavigationComputer::with_field`]).
    pub fn with_field(
        config: &NavigationConfig,
        field: GravityField,
        block: &SensorBlock,
        level: Level,
        sample_interval_s: f64,
    ) -> Result<Self, ChainError> {
        Ok(Self {
            compensator: StreamingCompensator::new(block, level, sample_interval_s)?,
            computer: NavigationComputer::with_field(config, field)?,
            taken: 0,
        })
    }

    /// The navigation computer at the end of the chain.
    pub fn computer(&self) -> &NavigationComputer {
        &self.computer
    }

    /// The compensator at the start of the chain.
    pub fn compensator(&self) -> &StreamingCompensator {
        &self.compensator
    }

    /// Takes the angles at `t_s` (s): `beta_rad` = (β_X, β_Y, β_Z), `phi_rad` = (φ_X, φ_Y, φ_Z)
    /// (rad). Returns the navigation state of the sample `latency_samples()` earlier, once there
    /// is one.
    #[inline]
    pub fn step_angles(
        &mut self,
        t_s: f64,
        beta_rad: &Vec3,
        phi_rad: &Vec3,
    ) -> Result<Option<&NavState>, NavigationError> {
        match self.compensator.push(t_s, beta_rad, phi_rad) {
            Some(sample) => self.navigate(&sample).map(Some),
            None => Ok(None),
        }
    }

    fn navigate(&mut self, sample: &CompensatedSample) -> Result<&NavState, NavigationError> {
        self.taken += 1;
        self.computer.step_flagged(
            sample.t_s,
            &sample.omega_b_rad_s,
            &sample.w_b_m_s2,
            sample.flags,
        )
    }

    /// Runs the angle samples `t_s` (s), `beta_rad`, `phi_rad` (rad; one length) through the
    /// chain into `rows` and `row_flags`, as [`NavigationComputer::run_rates`] does; at most
    /// `decimator.outputs_in(t_s.len())` rows are written. [`RunError::sample`] is the index,
    /// counted from the start of the run (not of this slice), of the sample that failed.
    pub fn run_angles(
        &mut self,
        decimator: &mut Decimator,
        t_s: &[f64],
        beta_rad: &[[f64; 3]],
        phi_rad: &[[f64; 3]],
        rows: &mut [OutputRow],
        row_flags: &mut [u32],
    ) -> Result<usize, RunError> {
        let mut sink = OutputSink::new(decimator, rows, row_flags);
        for ((&t, beta), phi) in t_s.iter().zip(beta_rad).zip(phi_rad) {
            if let Some(sample) = self
                .compensator
                .push(t, &Vec3::from(*beta), &Vec3::from(*phi))
            {
                self.taken += 1;
                self.computer.run_one(&mut sink, &sample, self.taken - 1)?;
            }
        }
        Ok(sink.written)
    }

    /// After the last angle sample: runs the samples still inside the compensator, writing at
    /// most `decimator.outputs_in(latency_samples())` rows.
    pub fn finish(
        &mut self,
        decimator: &mut Decimator,
        rows: &mut [OutputRow],
        row_flags: &mut [u32],
    ) -> Result<usize, RunError> {
        let mut sink = OutputSink::new(decimator, rows, row_flags);
        while let Some(sample) = self.compensator.finish() {
            self.taken += 1;
            self.computer.run_one(&mut sink, &sample, self.taken - 1)?;
        }
        Ok(sink.written)
    }
}

/// Why the angles-in chain could not be set up.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ChainError {
    /// The compensator refused its parameters.
    #[error(transparent)]
    Compensation(#[from] CompensationError),
    /// The navigation computer refused its configuration.
    #[error(transparent)]
    Navigation(#[from] NavigationError),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn column(name: &str) -> usize {
        output_column(name).expect("an output field")
    }

    #[test]
    fn output_rows_hold_each_field_at_its_offset() {
        assert_eq!(OUTPUT_WIDTH, 41);
        let config = NavigationConfig {
            ellipsoid: Ellipsoid::wgs84(),
            initial_euler_rad: [0.3, -0.2, 0.1],
            initial_velocity_i_m_s: Some(Vec3::new(10.0, 20.0, 30.0)),
            ..NavigationConfig::default()
        };
        let mut computer = NavigationComputer::new(&config).unwrap();
        let omega = Vec3::new(0.01, 0.02, 0.03);
        let w = Vec3::new(1.0, 9.0, -2.0);
        computer.step_rates(5.0, &omega, &w).unwrap();
        computer.step_rates(5.1, &omega, &w).unwrap();
        let mut row = [0.0; OUTPUT_WIDTH];
        computer.write_output(&mut row).unwrap();
        let state = computer.state();
        let out = computer.output().unwrap();
        let vec_at = |name| {
            Vec3::new(
                row[column(name)],
                row[column(name) + 1],
                row[column(name) + 2],
            )
        };
        assert_eq!(row[column("t_s")], 5.1);
        assert_eq!(vec_at("v_i_m_s"), state.v_i_m_s);
        assert_eq!(vec_at("r_i_m"), state.r_i_m);
        assert_eq!(vec_at("a_i_m_s2"), out.a_i_m_s2);
        assert_eq!(vec_at("omega_b_rad_s"), omega);
        assert_eq!(vec_at("w_b_m_s2"), w);
        assert_eq!(vec_at("v_rel_p_m_s"), out.v_rel_p_m_s);
        assert_eq!(row[column("q_ib")], out.q_ib.w);
        assert_eq!(row[column("q_ib") + 3], out.q_ib.k);
        assert_eq!(row[column("roll_rad")], out.euler.roll_rad);
        assert_eq!(row[column("height_m")], out.planetocentric.height_m);
        assert_eq!(computer.planetocentric().unwrap(), out.planetocentric);
        let geodetic = out.geodetic.unwrap();
        assert_eq!(row[column("geodetic_height_m")], geodetic.height_m);
        assert_eq!(row[column("geodetic_latitude_rad")], geodetic.latitude_rad);
    }

    /// A smooth motion's body rate and specific force, each component `a + b sin(c t + d)`.
    const SMOOTH: [[f64; 4]; 6] = [
        [0.3, 0.2, 1.3, 0.0],
        [-0.1, 0.4, 0.7, core::f64::consts::FRAC_PI_2],
        [0.0, 0.25, 0.9, 0.3],
        [1.0, 2.0, 0.5, 0.0],
        [9.8, 0.5, 1.1, core::f64::consts::FRAC_PI_2],
        [0.0, -0.5, 0.8, 0.0],
    ];

    /// (ω, W) at `t` of [`SMOOTH`].
    fn smooth_rates(t: f64) -> (Vec3, Vec3) {
        let value = |[a, b, c, d]: [f64; 4]| a + b * crate::math::sin(c * t + d);
        let v: [f64; 6] = SMOOTH.map(value);
        (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
    }

    /// The exact increments (∫ω, ∫W) of [`SMOOTH`] over (t − h, t].
    fn smooth_increments(t: f64, h: f64) -> (Vec3, Vec3) {
        let cos = crate::math::cos;
        let integral =
            |[a, b, c, d]: [f64; 4]| a * h - b / c * (cos(c * t + d) - cos(c * (t - h) + d));
        let v: [f64; 6] = SMOOTH.map(integral);
        (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
    }

    /// The final state after 20 s of [`SMOOTH`] at step `h`, by rates and by increments.
    fn rates_and_increments(h: f64) -> (NavState, NavState) {
        let config = NavigationConfig::default();
        let steps = (20.0 / h).round() as usize;
        let mut rates = NavigationComputer::new(&config).unwrap();
        let mut increments = IncrementComputer::new(&config).unwrap();
        for k in 0..=steps {
            let t = k as f64 * h;
            let (omega, w) = smooth_rates(t);
            rates.step_rates(t, &omega, &w).unwrap();
            let (dtheta, dv) = smooth_increments(t, h);
            let held = increments
                .step_increments(t, &dtheta, &dv)
                .unwrap()
                .is_none();
            assert_eq!(held, k == 0, "only the first row is held");
        }
        (*rates.state(), *increments.computer().state())
    }

    #[test]
    fn increments_equal_rates_to_second_order_on_smooth_motion() {
        // Both paths are second order (linear ω and W over an interval, or over two); their
        // difference must fall as h²: a quarter when the step is halved.
        let differences: Vec<[f64; 3]> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&h| {
                let (by_rates, by_increments) = rates_and_increments(h);
                let attitude = by_rates.c_ib.transpose() * by_increments.c_ib;
                let angle = 0.5
                    * Vec3::new(
                        attitude[(2, 1)] - attitude[(1, 2)],
                        attitude[(0, 2)] - attitude[(2, 0)],
                        attitude[(1, 0)] - attitude[(0, 1)],
                    )
                    .norm();
                [
                    angle,
                    (by_rates.v_i_m_s - by_increments.v_i_m_s).norm(),
                    (by_rates.r_i_m - by_increments.r_i_m).norm(),
                ]
            })
            .collect();
        for pair in differences.windows(2) {
            for (quantity, (coarse, fine)) in ["attitude", "velocity", "position"]
                .iter()
                .zip(pair[0].iter().zip(&pair[1]))
            {
                let order = libm::log2(coarse / fine);
                assert!(
                    (order - 2.0).abs() < 0.15,
                    "{quantity}: order {order}, differences {differences:?}"
                );
            }
        }
        // And small: at 100 Hz, 20 s of turning at up to 0.5 rad/s.
        let [angle, velocity, position] = differences[1];
        assert!(
            angle < 1e-4 && velocity < 1e-3 && position < 1e-2,
            "{differences:?}"
        );
    }

    /// A vehicle at rest at the launch point under central gravity, no Earth rotation, its
    /// accelerometers reading the exact specific force plus `bias_up_m_s2` along up (y_L),
    /// navigated from `initial_height_m` above its true place at `h` seconds per sample for
    /// `duration_s`. Returns (t, height) of every `every`-th sample, and 2GM/r³ (1/s²).
    fn vertical_run(
        aiding: Option<VerticalAiding>,
        initial_height_m: f64,
        bias_up_m_s2: f64,
        h: f64,
        duration_s: f64,
        every: usize,
    ) -> (Vec<(f64, f64)>, f64) {
        let config = NavigationConfig {
            gravity_model: GravityModel::Central,
            initial_r_l_m: Vec3::new(0.0, initial_height_m, 0.0),
            initial_velocity_i_m_s: Some(Vec3::zeros()),
            vertical_aiding: aiding,
            ..NavigationConfig::default()
        };
        let mut computer = NavigationComputer::new(&config).unwrap();
        let (g0, r0) = {
            let earth = computer.earth();
            (
                earth
                    .gravitation_i_m_s2(&Vec3::zeros(), 0.0)
                    .unwrap()
                    .norm(),
                earth.centre_distance_m(&Vec3::zeros()),
            )
        };
        let w = Vec3::new(0.0, g0 + bias_up_m_s2, 0.0);
        let steps = (duration_s / h).round() as usize;
        let mut heights = Vec::new();
        for k in 0..=steps {
            let t = k as f64 * h;
            computer.step_rates(t, &Vec3::zeros(), &w).unwrap();
            if k % every == 0 {
                heights.push((t, computer.planetocentric().unwrap().height_m));
            }
        }
        (heights, 2.0 * g0 / r0)
    }

    #[test]
    fn unaided_vertical_channel_diverges_with_the_closed_form_time_constant() {
        // δḧ = (2g/r) δh: a 1 m initial error grows as cosh(t/τ_s), τ_s = √(r/2g).
        let (heights, omega_s2) = vertical_run(None, 1.0, 0.0, 0.1, 3000.0, 1000);
        let tau_s = 1.0 / omega_s2.sqrt();
        assert!((565.0..575.0).contains(&tau_s), "τ_s = {tau_s} s");
        for &(t, height) in &heights {
            let expected = libm::cosh(t / tau_s);
            assert!(
                (height - expected).abs() < 1e-4 * expected,
                "t {t} s: height {height} m, cosh law {expected} m"
            );
        }
        // The time constant read back from the last height: acosh(δ/δ₀) = t/τ.
        let &(t, height) = heights.last().unwrap();
        let fitted_s = t / libm::acosh(height);
        assert!(
            (fitted_s - tau_s).abs() < 1e-4 * tau_s,
            "{fitted_s} vs {tau_s}"
        );
    }

    #[test]
    fn aided_vertical_channel_follows_the_loop_transfer_function() {
        let tau = 50.0;
        let p = 1.0 / tau;
        // A known height 10 m above the true one: the height error δ follows the step response
        // of H(s) = (k₁s² + k₂s + k₃)/(s + p)³, δ/D = 1 − e^{−pt}(1 − 2pt + (p² − ω_s²) t²/2).
        let aiding = VerticalAiding {
            time_constant_s: tau,
            known_height_m: Some(10.0),
        };
        let (heights, omega_s2) = vertical_run(Some(aiding), 0.0, 0.0, 0.01, 500.0, 500);
        for &(t, height) in &heights {
            let pt = p * t;
            let expected =
                10.0 * (1.0 - libm::exp(-pt) * (1.0 - 2.0 * pt + (p * p - omega_s2) * t * t / 2.0));
            assert!(
                (height - expected).abs() < 1e-3 * 10.0,
                "t {t} s: height {height} m, transfer function {expected} m"
            );
        }
        // An accelerometer error β along up: unaided it grows as β τ_s² (cosh(t/τ_s) − 1), 1.9 km
        // after 1500 s at β = 1 mm/s²; aided the error is β t² e^{−pt}/2 (the response of
        // 1/(s + p)³), bounded by its peak 2βτ²/e² at t = 2τ and gone after 20τ.
        let beta = 1e-3;
        let aiding = VerticalAiding {
            time_constant_s: tau,
            known_height_m: Some(0.0),
        };
        let (heights, _) = vertical_run(Some(aiding), 0.0, beta, 0.01, 1000.0, 500);
        let peak = 2.0 * beta * tau * tau / (core::f64::consts::E * core::f64::consts::E);
        for &(t, height) in &heights {
            let expected = beta * t * t * libm::exp(-p * t) / 2.0;
            assert!(
                (height - expected).abs() < 2e-3 * peak,
                "t {t} s: height {height} m, closed form {expected} m"
            );
            assert!(height.abs() < 1.01 * peak, "t {t} s: {height} m");
        }
        let (heights, omega_s2) = vertical_run(None, 0.0, beta, 0.1, 1500.0, 15000);
        let &(t, unaided) = heights.last().unwrap();
        let expected = beta / omega_s2 * (libm::cosh(t * omega_s2.sqrt()) - 1.0);
        assert!(
            (unaided - expected).abs() < 2e-3 * expected && expected > 1000.0,
            "unaided {unaided} m, closed form {expected} m"
        );
    }

    #[test]
    fn decimator_counts_and_keeps_flags() {
        let mut decimator = Decimator::new(3);
        assert_eq!(decimator.outputs_in(7), 3);
        assert_eq!(decimator.take(0), Some(0));
        assert_eq!(decimator.take(flags::SINGULAR), None);
        assert_eq!(decimator.outputs_in(1), 0);
        assert_eq!(decimator.take(0), None);
        assert_eq!(decimator.outputs_in(1), 1);
        assert_eq!(decimator.take(0), Some(flags::SINGULAR));
        assert_eq!(decimator.unwritten_flags(), None);
    }

    #[test]
    fn decimator_reports_a_final_sample_left_out() {
        let mut decimator = Decimator::new(4);
        assert_eq!(decimator.unwritten_flags(), None, "nothing taken yet");
        assert_eq!(decimator.take(0), Some(0));
        assert_eq!(
            decimator.unwritten_flags(),
            None,
            "the last sample is a row"
        );
        assert_eq!(decimator.take(flags::SATURATED), None);
        assert_eq!(decimator.unwritten_flags(), Some(flags::SATURATED));
        assert_eq!(decimator.take(flags::FRICTION_BAND), None);
        assert_eq!(
            decimator.unwritten_flags(),
            Some(flags::SATURATED | flags::FRICTION_BAND)
        );
    }

    /// Runs `samples` samples at 1 kHz of constant ω and W through a default computer; returns
    /// the rows written, their flags and the stop.
    fn run_constant(
        config: &NavigationConfig,
        omega_b_rad_s: [f64; 3],
        w_b_m_s2: [f64; 3],
        samples: usize,
    ) -> (Vec<OutputRow>, Vec<u32>, Result<usize, RunError>) {
        let t_s: Vec<f64> = (0..samples).map(|k| k as f64 * 1e-3).collect();
        let mut computer = NavigationComputer::new(config).unwrap();
        let mut rows = vec![[0.0; OUTPUT_WIDTH]; samples];
        let mut row_flags = vec![0; samples];
        let result = computer.run_rates(
            &mut Decimator::new(1),
            &t_s,
            &vec![omega_b_rad_s; samples],
            &vec![w_b_m_s2; samples],
            &mut rows,
            &mut row_flags,
        );
        (rows, row_flags, result)
    }

    /// The rows kept are finite but for the geodetic columns (NaN on the triaxial default).
    fn assert_kept_rows_finite(rows: &[OutputRow], row_flags: &[u32], written: usize) {
        let mut nan_allowed = [false; OUTPUT_WIDTH];
        for name in BIAXIAL_ONLY_FIELDS {
            nan_allowed[column(name)] = true;
        }
        for (k, (row, flags)) in rows.iter().zip(row_flags).take(written).enumerate() {
            let finite = row
                .iter()
                .enumerate()
                .all(|(i, x)| nan_allowed[i] || x.is_finite());
            assert!(
                finite || *flags != 0,
                "row {k} not finite, flags 0: {row:?}"
            );
        }
    }

    #[test]
    fn the_fuzzers_navigation_rates_finding_stops_with_finite_rows() {
        // fuzz/artifacts/navigation_rates/crash-b21831c0…: W_z = -3.08e306 m/s² at the second
        // sample took r to 7.7e299 m, whose |r|² overflowed: a_I came out NaN with flags 0.
        let t_s = [0.0, 1e-3];
        let omega = [
            [
                2.806762098644939e-202,
                2.8177688404660883e-202,
                2.8177690084182086e-202,
            ],
            [-4.746364294084124e-224; 3],
        ];
        let w = [
            [
                -1.2683645908298074e-30,
                -1.2683645927082934e-30,
                -4.862903353661005e-224,
            ],
            [
                -4.746364294084124e-224,
                -4.746364294084124e-224,
                -3.084277437263777e+306,
            ],
        ];
        let mut computer = NavigationComputer::new(&NavigationConfig::default()).unwrap();
        let mut rows = [[0.0; OUTPUT_WIDTH]; 2];
        let mut row_flags = [0; 2];
        let result = computer.run_rates(
            &mut Decimator::new(1),
            &t_s,
            &omega,
            &w,
            &mut rows,
            &mut row_flags,
        );
        let stop = result.expect_err("the run must stop");
        assert_eq!((stop.written, stop.sample), (1, 1), "{stop:?}");
        assert!(
            matches!(stop.error, NavigationError::Diverged { .. }),
            "{stop:?}"
        );
        assert_kept_rows_finite(&rows, &row_flags, stop.written);
    }

    #[test]
    fn leaving_the_earths_sphere_of_influence_stops_the_run() {
        // W = 1e30 m/s² along x: after t seconds r ≈ W t²/2, past MAX_RADIUS_M within 1 ms.
        let (rows, row_flags, result) =
            run_constant(&NavigationConfig::default(), [0.0; 3], [1e30, 0.0, 0.0], 5);
        let stop = result.expect_err("the run must stop");
        let NavigationError::Diverged { radius_m, .. } = stop.error else {
            panic!("{stop:?}")
        };
        assert!(radius_m > crate::navigation::MAX_RADIUS_M, "{radius_m}");
        assert_kept_rows_finite(&rows, &row_flags, stop.written);
        for row in rows.iter().take(stop.written) {
            let r = Vec3::new(
                row[column("r_i_m")],
                row[column("r_i_m") + 1],
                row[column("r_i_m") + 2],
            );
            assert!(r.norm() <= crate::navigation::MAX_RADIUS_M);
        }
    }

    #[test]
    fn a_specific_force_near_the_largest_f64_stops_with_a_named_error() {
        // Yawed by 45° about y_L, C_IBᵀ W of x and z components near f64::MAX overflows in a_I although W
        // itself is finite: the first row already.
        let config = NavigationConfig {
            initial_euler_rad: [core::f64::consts::FRAC_PI_4, 0.0, 0.0],
            ..NavigationConfig::default()
        };
        let (rows, row_flags, result) = run_constant(&config, [0.0; 3], [1.7e308, 0.0, 1.7e308], 3);
        let stop = result.expect_err("the run must stop");
        assert_eq!(stop.sample, 0, "{stop:?}");
        assert!(
            matches!(
                stop.error,
                NavigationError::NonFiniteOutput {
                    column: "a_i_m_s2",
                    ..
                }
            ),
            "{stop:?}"
        );
        assert_kept_rows_finite(&rows, &row_flags, stop.written);
    }
}
