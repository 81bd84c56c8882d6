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

use crate::attitude::{c_ib_from_euler, euler_from_c_ib, AttitudeIntegrator, AttitudeMethod};
use crate::compensation::{CompensatedSample, CompensationError, Level, StreamingCompensator};
use crate::earth::{EarthRotation, Ellipsoid, GravityField, GravityModel};
use crate::flags;
use crate::navigation::{
    check_finite_vec, specific_force_increment_b, EarthModel, NavigationError, Translation,
};
use crate::sensors::SensorBlock;
use crate::{Mat3, Vec3};

/// Everything a run is configured by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigationConfig {
    /// Geocentric latitude of the launch point (rad).
    pub launch_latitude_rad: f64,
    /// East longitude of the launch point (rad).
    pub launch_longitude_rad: f64,
    /// Figure of the Earth.
    pub ellipsoid: Ellipsoid,
    /// Gravity model.
    pub gravity_model: GravityModel,
    /// Rotation of the Earth relative to I ([`EarthRotation::OFF`] as in the paper).
    pub earth_rotation: EarthRotation,
    /// Initial (yaw ψ, pitch ϑ, roll γ) of section 1 (rad).
    pub initial_euler_rad: [f64; 3],
    /// Initial position in L (= I at t = 0), m.
    pub initial_position_l_m: Vec3,
    /// Initial velocity in I (m/s); `None` for a vehicle at rest on the ground.
    pub initial_velocity_i_m_s: Option<Vec3>,
    /// Attitude integrator.
    pub attitude_method: AttitudeMethod,
    /// Divergence limit (m from the Earth's centre); `None` for the default of
    /// [`EarthModel::new`].
    pub min_radius_m: Option<f64>,
}

impl Default for NavigationConfig {
    /// The paper's case (spec section 9): Kharkiv (50.0° N, 36.25° E), Krasovsky's triaxial
    /// ellipsoid, MacCullagh gravity, no Earth rotation, at rest in L with zero Euler angles.
    fn default() -> Self {
        Self {
            launch_latitude_rad: 50.0_f64.to_radians(),
            launch_longitude_rad: 36.25_f64.to_radians(),
            ellipsoid: Ellipsoid::krasovsky_triaxial(),
            gravity_model: GravityModel::MacCullagh,
            earth_rotation: EarthRotation::OFF,
            initial_euler_rad: [0.0; 3],
            initial_position_l_m: Vec3::zeros(),
            initial_velocity_i_m_s: None,
            attitude_method: AttitudeMethod::RotationVector,
            min_radius_m: None,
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
}

/// The columns of one output row: (name, width, units, frame, meaning), units in the UDUNITS
/// spelling of the result files. Vectors are (x, y, z), the quaternion (w, x, y, z); geodetic
/// columns are NaN on a triaxial ellipsoid.
pub const OUTPUT_FIELDS: [(&str, usize, &str, &str, &str); 16] = [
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
];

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
        let earth = EarthModel::with_field(
            config.launch_latitude_rad,
            config.launch_longitude_rad,
            config.ellipsoid,
            field,
            config.earth_rotation,
            config.min_radius_m,
        )?;
        let [yaw, pitch, roll] = config.initial_euler_rad;
        for (argument, value) in [
            ("initial_euler_rad[0] (yaw)", yaw),
            ("initial_euler_rad[1] (pitch)", pitch),
            ("initial_euler_rad[2] (roll)", roll),
        ] {
            if !value.is_finite() {
                return Err(NavigationError::NonFinite { argument, value });
            }
        }
        let c_ib = c_ib_from_euler(yaw, pitch, roll);
        let r_i_m = config.initial_position_l_m;
        check_finite_vec("initial_position_l_m", &r_i_m)?;
        let v_i_m_s = config
            .initial_velocity_i_m_s
            .unwrap_or_else(|| earth.rotation.ground_velocity_i_m_s(&earth.site, &r_i_m));
        let translation = Translation::new(&earth, &r_i_m, &v_i_m_s, 0.0)?;
        Ok(Self {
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
            self.translation
                .step(&self.earth, &dv_f_i_m_s, &f0_i_m_s2, t0_s, h_s)?;
            self.attitude
                .step(&self.state.omega_b_rad_s, omega_b_rad_s, h_s);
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
        Ok(NavOutput {
            a_i_m_s2,
            q_ib: self.attitude.q_ib(),
            euler,
            planetocentric,
            geodetic,
            v_rel_p_m_s,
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
        let (geodetic_latitude_rad, geodetic_height_m) = out
            .geodetic
            .map_or((f64::NAN, f64::NAN), |g| (g.latitude_rad, g.height_m));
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
        if let Some(pending) = sink.decimator.take(self.state.flags) {
            let flags = self.write_output(&mut sink.rows[written]).map_err(fail)?;
            sink.row_flags[written] = flags | pending;
            sink.written += 1;
        }
        Ok(())
    }
}

/// Fails with [`NavigationError::NonFiniteOutput`], naming the first column, unless every
/// column of `row` is finite; the geodetic ones count only on a biaxial ellipsoid.
fn check_row_finite(t_s: f64, row: &OutputRow, biaxial: bool) -> Result<(), NavigationError> {
    let mut offset = 0;
    for (column, width, ..) in OUTPUT_FIELDS {
        let checked = biaxial || !column.starts_with("geodetic_");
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
        let mut offset = 0;
        for (field, width, ..) in OUTPUT_FIELDS {
            if field == name {
                return offset;
            }
            offset += width;
        }
        panic!("no column {name}")
    }

    #[test]
    fn output_rows_hold_each_field_at_its_offset() {
        assert_eq!(OUTPUT_WIDTH, 31);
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
        let geodetic = column("geodetic_latitude_rad");
        for (k, (row, flags)) in rows.iter().zip(row_flags).take(written).enumerate() {
            let finite = row
                .iter()
                .enumerate()
                .all(|(i, x)| i == geodetic || i == geodetic + 1 || x.is_finite());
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
