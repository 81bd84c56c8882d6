//! The parameters of a run, as one C struct ([`StrapdownParams`]) and one table
//! ([`PARAMETERS`]): name (the scenario's key where there is one), unit, kind, description and
//! accessors. The table is the single list that `strapdown_params_set`/`_get`, the FMUs'
//! variables and their `modelDescription.xml` are made from; the instrument fields follow the
//! core's `Gyro`/`Accelerometer` structs (spec section 3), the rest the core's
//! `NavigationConfig` (spec sections 1, 5–8) and compensation options (section 4).

use core::fmt::Write;

use strapdown_core::attitude::AttitudeMethod;
use strapdown_core::compensation::Level;
use strapdown_core::computer::{EarthVelocity, LaunchKind, NavigationConfig};
use strapdown_core::earth::{EarthRotation, Ellipsoid, GravityModel};
use strapdown_core::sensors::{Accelerometer, Gyro, SensorBlock, DEFAULT_MAX_STEP_S};
use strapdown_core::Vec3;

use crate::message::Message;

/// `StrapdownParams::input`: deflection angles β, φ in (blocks 1–7).
pub const STRAPDOWN_INPUT_ANGLES: u32 = 0;
/// `StrapdownParams::input`: body rate ω and specific force W in (blocks 3–7).
pub const STRAPDOWN_INPUT_RATES: u32 = 1;
/// `StrapdownParams::input`: angle increments Δθ and velocity increments Δv in, each over the
/// interval ending at its time stamp (blocks 3–7; docs/increments.md).
pub const STRAPDOWN_INPUT_INCREMENTS: u32 = 2;

/// The names of the enumerated parameters' codes, code = index.
pub const INPUT_NAMES: [&str; 3] = ["angles", "rates", "increments"];
/// Compensation levels (spec section 4), code = index.
pub const LEVEL_NAMES: [&str; 3] = ["naive", "paper", "full"];
/// Ellipsoid presets, code = index.
pub const ELLIPSOID_NAMES: [&str; 3] = ["krasovsky_triaxial", "krasovsky_1940", "wgs84"];
/// Gravity models (spec section 7), code = index: the core's `GravityModel::ALL` but for
/// `spherical-harmonics`, whose coefficients come from a file (read and allocated by the
/// Python package, not by this library).
pub const GRAVITY_MODEL_NAMES: [&str; 6] = [
    "maccullagh",
    "paper-printed",
    "j2",
    "central",
    "wgs84-normal",
    "zonal-j6",
];
/// How the launch latitude is measured, code = index (the Python sites' `latitude_kind`).
pub const LATITUDE_KIND_NAMES: [&str; 2] = ["planetocentric", "geodetic"];
/// Attitude integrators, code = index.
pub const ATTITUDE_METHOD_NAMES: [&str; 2] = ["rotation-vector", "poisson"];
/// How the instruments' forward model starts, code = index.
pub const FORWARD_START_NAMES: [&str; 2] = ["steady-state", "rest"];

/// One gyro (spec section 3), the fields of the core's `Gyro`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrapdownGyro {
    /// B, inertia about the output axis (kg·m²), > 0.
    pub inertia_kg_m2: f64,
    /// Q = J_spin − J_in (kg·m²).
    pub q_kg_m2: f64,
    /// H, rotor angular momentum (kg·m²/s), > 0.
    pub angular_momentum_kg_m2_s: f64,
    /// C, spring rate (N·m/rad), > 0.
    pub spring_rate_n_m_rad: f64,
    /// b, viscous damping (N·m·s/rad), ≥ 0.
    pub damping_n_m_s_rad: f64,
    /// Gimbal stops ±stop_rad (rad), in (0, π/2].
    pub stop_rad: f64,
    /// Pick-off zero offset (rad): the reading is the angle plus it; the compensation subtracts it.
    pub pickoff_bias_rad: f64,
}

/// One pendulous accelerometer (spec section 3), the fields of the core's `Accelerometer`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrapdownAccelerometer {
    /// I, pendulum inertia about the hinge (kg·m²), > 0.
    pub inertia_kg_m2: f64,
    /// D = I_⊥ − I_arm (kg·m²).
    pub d_kg_m2: f64,
    /// k_D, viscous damping (N·m·s/rad), ≥ 0.
    pub damping_n_m_s_rad: f64,
    /// k_Y, spring rate (N·m/rad), > 0.
    pub spring_rate_n_m_rad: f64,
    /// m, pendulum mass (kg), > 0.
    pub mass_kg: f64,
    /// L, pendulum arm (m), > 0.
    pub arm_m: f64,
    /// Q_co, dry friction in the hinge (N·m), ≥ 0.
    pub friction_n_m: f64,
    /// Pendulum stops ±stop_rad (rad), in (0, π/2].
    pub stop_rad: f64,
    /// Pick-off zero offset (rad): the reading is the angle plus it; the compensation subtracts it.
    pub pickoff_bias_rad: f64,
}

/// Everything a computer (or the instruments' forward model) is configured by. Fill it with
/// `strapdown_params_default` (the paper scenario), then change fields directly or by name with
/// `strapdown_params_set`. Codes are the `STRAPDOWN_*` constants / the index in the name lists.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrapdownParams {
    /// `STRAPDOWN_INPUT_ANGLES` (β, φ), `STRAPDOWN_INPUT_RATES` (ω, W) or
    /// `STRAPDOWN_INPUT_INCREMENTS` (Δθ, Δv).
    pub input: u32,
    /// Compensation level for angles in: 0 naive, 1 paper, 2 full.
    pub level: u32,
    /// Sampling interval of the angles (s), > 0; samples must come on this grid.
    pub sample_interval_s: f64,
    /// Latitude of the launch point (rad): planetocentric, or geodetic when
    /// `launch_latitude_kind` is 1.
    pub launch_latitude_rad: f64,
    /// East longitude of the launch point (rad).
    pub launch_longitude_rad: f64,
    /// 0 planetocentric (the paper's site: O on the surface, y_L along the geocentric radius);
    /// 1 geodetic (biaxial ellipsoids: O at `launch_height_m` along the normal, y_L along it,
    /// x_L at `launch_azimuth_rad` clockwise from north).
    pub launch_latitude_kind: u32,
    /// Geodetic sites: height of O along the ellipsoid normal (m).
    pub launch_height_m: f64,
    /// Geodetic sites: azimuth of x_L, clockwise from north (rad).
    pub launch_azimuth_rad: f64,
    /// 0 krasovsky_triaxial, 1 krasovsky_1940, 2 wgs84.
    pub ellipsoid: u32,
    /// 0 maccullagh, 1 paper-printed, 2 j2, 3 central, 4 wgs84-normal, 5 zonal-j6.
    pub gravity_model: u32,
    /// 1: the Earth rotates relative to I; 0: it does not (the paper).
    pub earth_rotation: u32,
    /// Initial yaw, pitch, roll (rad).
    pub initial_euler_rad: [f64; 3],
    /// 1: `initial_attitude_local_rad` takes the place of `initial_euler_rad` (biaxial
    /// ellipsoids).
    pub initial_attitude_local_given: u32,
    /// Initial heading, pitch, roll of the forward-right-down axes relative to local level
    /// (NED) at the initial position (rad; aerospace z-y-x angles).
    pub initial_attitude_local_rad: [f64; 3],
    /// Initial position in L (m).
    pub initial_position_l_m: [f64; 3],
    /// 1: `initial_velocity_i_m_s` is used; 0: at rest on the ground.
    pub initial_velocity_given: u32,
    /// Initial velocity in I (m/s).
    pub initial_velocity_i_m_s: [f64; 3],
    /// 1: `initial_velocity_ned_m_s` is used (at most one of it and `initial_velocity_given`).
    pub initial_velocity_ned_given: u32,
    /// Initial velocity relative to the Earth, north, east, down (m/s; biaxial ellipsoids).
    pub initial_velocity_ned_m_s: [f64; 3],
    /// 0 rotation-vector, 1 poisson.
    pub attitude_method: u32,
    /// Divergence limit (m from the Earth's centre); 0 for the core's default.
    pub min_radius_m: f64,
    /// Gyros G1, G2, G3.
    pub gyros: [StrapdownGyro; 3],
    /// Accelerometers A1, A2, A3.
    pub accelerometers: [StrapdownAccelerometer; 3],
    /// Instruments model only: largest integration sub-step of the forward model (s).
    pub forward_max_step_s: f64,
    /// Instruments model only: 0 start on the steady state of the first motion, 1 at rest.
    pub forward_start: u32,
}

impl Default for StrapdownParams {
    /// The paper scenario: Table 1 instruments (`SensorBlock::paper`), paper level at 1 kHz,
    /// Kharkiv on Krasovsky's triaxial ellipsoid, MacCullagh gravity, no Earth rotation.
    fn default() -> Self {
        let config = NavigationConfig::default();
        let block = SensorBlock::paper();
        Self {
            input: STRAPDOWN_INPUT_ANGLES,
            level: 1,
            sample_interval_s: 1e-3,
            launch_latitude_rad: config.launch_latitude_rad,
            launch_longitude_rad: config.launch_longitude_rad,
            launch_latitude_kind: 0,
            launch_height_m: 0.0,
            launch_azimuth_rad: 0.0,
            ellipsoid: 0,
            gravity_model: 0,
            earth_rotation: 0,
            initial_euler_rad: config.initial_euler_rad,
            initial_attitude_local_given: 0,
            initial_attitude_local_rad: [0.0; 3],
            initial_position_l_m: config.initial_position_l_m.into(),
            initial_velocity_given: 0,
            initial_velocity_i_m_s: [0.0; 3],
            initial_velocity_ned_given: 0,
            initial_velocity_ned_m_s: [0.0; 3],
            attitude_method: 0,
            min_radius_m: 0.0,
            gyros: block.gyros.map(|g| StrapdownGyro {
                inertia_kg_m2: g.inertia_kg_m2,
                q_kg_m2: g.q_kg_m2,
                angular_momentum_kg_m2_s: g.angular_momentum_kg_m2_s,
                spring_rate_n_m_rad: g.spring_rate_n_m_rad,
                damping_n_m_s_rad: g.damping_n_m_s_rad,
                stop_rad: g.stop_rad,
                pickoff_bias_rad: g.pickoff_bias_rad,
            }),
            accelerometers: block.accelerometers.map(|a| StrapdownAccelerometer {
                inertia_kg_m2: a.inertia_kg_m2,
                d_kg_m2: a.d_kg_m2,
                damping_n_m_s_rad: a.damping_n_m_s_rad,
                spring_rate_n_m_rad: a.spring_rate_n_m_rad,
                mass_kg: a.mass_kg,
                arm_m: a.arm_m,
                friction_n_m: a.friction_n_m,
                stop_rad: a.stop_rad,
                pickoff_bias_rad: a.pickoff_bias_rad,
            }),
            forward_max_step_s: DEFAULT_MAX_STEP_S,
            forward_start: 0,
        }
    }
}

/// What kind of value a parameter holds (all cross the table as `f64`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Any finite real.
    Real,
    /// 0 or 1.
    Boolean,
    /// An index into these names.
    Enumeration(&'static [&'static str]),
}

/// Which models a parameter belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Used {
    /// The navigation computer.
    Navigation,
    /// The instruments' forward model.
    Instruments,
    /// Both (the sensor block).
    Both,
}

/// One row of [`PARAMETERS`].
#[derive(Debug, Clone, Copy)]
pub struct Parameter {
    /// Name: the scenario key path where there is one (`instruments.G1.inertia_kg_m2`).
    pub name: &'static str,
    /// SI unit as FMI writes it (`""` for none).
    pub unit: &'static str,
    /// Value kind.
    pub kind: Kind,
    /// Which models use it.
    pub used: Used,
    /// One line for the documentation and `modelDescription.xml`.
    pub description: &'static str,
    /// Reads the value.
    pub get: fn(&StrapdownParams) -> f64,
    /// Writes an already checked value.
    pub set: fn(&mut StrapdownParams, f64),
}

/// A field type a table row can point at.
trait Slot: Copy {
    fn to_f64(self) -> f64;
    fn from_f64(value: f64) -> Self;
}

impl Slot for f64 {
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(value: f64) -> Self {
        value
    }
}

impl Slot for u32 {
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn from_f64(value: f64) -> Self {
        // Checked by `check_value` to be a whole number in range before it gets here.
        value as u32
    }
}

/// The general rows of [`PARAMETERS`]: `(name, unit, kind, used, description, p.field)`.
macro_rules! general_rows {
    ($(($name:expr, $unit:expr, $kind:expr, $used:expr, $description:expr, $p:ident . $($field:tt)+)),* $(,)?) => {
        &[$(Parameter {
            name: $name,
            unit: $unit,
            kind: $kind,
            used: $used,
            description: $description,
            get: |$p: &StrapdownParams| Slot::to_f64($p.$($field)+),
            set: |$p: &mut StrapdownParams, value: f64| $p.$($field)+ = Slot::from_f64(value),
        },)*]
    };
}

/// The rows of one instrument's fields: `instruments.<label>.<field>`.
macro_rules! instrument_rows {
    ($array:ident, $i:tt, $label:literal, $(($field:ident, $unit:expr, $description:expr)),* $(,)?) => {
        [$(Parameter {
            name: concat!("instruments.", $label, ".", stringify!($field)),
            unit: $unit,
            kind: Kind::Real,
            used: Used::Both,
            description: concat!($label, ": ", $description),
            get: |p: &StrapdownParams| p.$array[$i].$field,
            set: |p: &mut StrapdownParams, value: f64| p.$array[$i].$field = value,
        }),*]
    };
}

/// The seven fields of the core's `Gyro`, in its order.
macro_rules! gyro_rows {
    ($i:tt, $label:literal) => {
        instrument_rows!(
            gyros,
            $i,
            $label,
            (
                inertia_kg_m2,
                "kg.m2",
                "B, inertia about the output axis (> 0)"
            ),
            (q_kg_m2, "kg.m2", "Q = J_spin - J_in"),
            (
                angular_momentum_kg_m2_s,
                "kg.m2/s",
                "H, rotor angular momentum (> 0)"
            ),
            (spring_rate_n_m_rad, "N.m/rad", "C, spring rate (> 0)"),
            (damping_n_m_s_rad, "N.m.s/rad", "b, viscous damping (>= 0)"),
            (stop_rad, "rad", "gimbal stops (0 < stop <= pi/2)"),
            (
                pickoff_bias_rad,
                "rad",
                "pick-off zero offset (reading = angle + it)"
            ),
        )
    };
}

/// The nine fields of the core's `Accelerometer`, in its order.
macro_rules! accelerometer_rows {
    ($i:tt, $label:literal) => {
        instrument_rows!(
            accelerometers,
            $i,
            $label,
            (
                inertia_kg_m2,
                "kg.m2",
                "I, pendulum inertia about the hinge (> 0)"
            ),
            (d_kg_m2, "kg.m2", "D = I_perp - I_arm"),
            (
                damping_n_m_s_rad,
                "N.m.s/rad",
                "k_D, viscous damping (>= 0)"
            ),
            (spring_rate_n_m_rad, "N.m/rad", "k_Y, spring rate (> 0)"),
            (mass_kg, "kg", "m, pendulum mass (> 0)"),
            (arm_m, "m", "L, pendulum arm (> 0)"),
            (
                friction_n_m,
                "N.m",
                "Q_co, dry friction in the hinge (>= 0)"
            ),
            (stop_rad, "rad", "pendulum stops (0 < stop <= pi/2)"),
            (
                pickoff_bias_rad,
                "rad",
                "pick-off zero offset (reading = angle + it)"
            ),
        )
    };
}

const ENUM_INPUT: Kind = Kind::Enumeration(&INPUT_NAMES);
const ENUM_LEVEL: Kind = Kind::Enumeration(&LEVEL_NAMES);
const ENUM_ELLIPSOID: Kind = Kind::Enumeration(&ELLIPSOID_NAMES);
const ENUM_GRAVITY: Kind = Kind::Enumeration(&GRAVITY_MODEL_NAMES);
const ENUM_LATITUDE_KIND: Kind = Kind::Enumeration(&LATITUDE_KIND_NAMES);
const ENUM_ATTITUDE: Kind = Kind::Enumeration(&ATTITUDE_METHOD_NAMES);
const ENUM_START: Kind = Kind::Enumeration(&FORWARD_START_NAMES);

use Used::{Instruments, Navigation};

const GENERAL: &[Parameter] = general_rows![
    (
        "input",
        "",
        ENUM_INPUT,
        Navigation,
        "inputs: angles (beta_*_rad, phi_*_rad), rates (imu_omega_*_rad_s, imu_w_*_m_s2) or increments (imu_dtheta_*_rad, imu_dv_*_m_s)",
        p.input
    ),
    (
        "level",
        "",
        ENUM_LEVEL,
        Navigation,
        "compensation level for angles in (spec section 4)",
        p.level
    ),
    (
        "sample_interval_s",
        "s",
        Kind::Real,
        Navigation,
        "sampling interval of the angles; the FMU's communication step",
        p.sample_interval_s
    ),
    (
        "launch_latitude_rad",
        "rad",
        Kind::Real,
        Navigation,
        "latitude of the launch point (planetocentric, or geodetic: launch_latitude_kind)",
        p.launch_latitude_rad
    ),
    (
        "launch_longitude_rad",
        "rad",
        Kind::Real,
        Navigation,
        "east longitude of the launch point",
        p.launch_longitude_rad
    ),
    (
        "launch_latitude_kind",
        "",
        ENUM_LATITUDE_KIND,
        Navigation,
        "planetocentric site (the paper's) or geodetic site (biaxial ellipsoids)",
        p.launch_latitude_kind
    ),
    (
        "launch_height_m",
        "m",
        Kind::Real,
        Navigation,
        "geodetic sites: height of the launch point along the ellipsoid normal",
        p.launch_height_m
    ),
    (
        "launch_azimuth_rad",
        "rad",
        Kind::Real,
        Navigation,
        "geodetic sites: azimuth of the launch frame's x axis, clockwise from north",
        p.launch_azimuth_rad
    ),
    (
        "ellipsoid",
        "",
        ENUM_ELLIPSOID,
        Navigation,
        "figure of the Earth",
        p.ellipsoid
    ),
    (
        "gravity_model",
        "",
        ENUM_GRAVITY,
        Navigation,
        "gravity model (spec section 7)",
        p.gravity_model
    ),
    (
        "earth_rotation",
        "",
        Kind::Boolean,
        Navigation,
        "the Earth rotates relative to the inertial frame",
        p.earth_rotation
    ),
    (
        "initial_yaw_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial yaw",
        p.initial_euler_rad[0]
    ),
    (
        "initial_pitch_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial pitch",
        p.initial_euler_rad[1]
    ),
    (
        "initial_roll_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial roll",
        p.initial_euler_rad[2]
    ),
    (
        "initial_attitude_local_given",
        "",
        Kind::Boolean,
        Navigation,
        "use initial_attitude_local_*_rad (relative to NED) in place of the initial yaw, pitch, roll",
        p.initial_attitude_local_given
    ),
    (
        "initial_attitude_local_heading_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial heading of the forward axis, clockwise from north",
        p.initial_attitude_local_rad[0]
    ),
    (
        "initial_attitude_local_pitch_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial pitch relative to local level",
        p.initial_attitude_local_rad[1]
    ),
    (
        "initial_attitude_local_roll_rad",
        "rad",
        Kind::Real,
        Navigation,
        "initial roll relative to local level",
        p.initial_attitude_local_rad[2]
    ),
    (
        "initial_position_l_x_m",
        "m",
        Kind::Real,
        Navigation,
        "initial position in L, x (north)",
        p.initial_position_l_m[0]
    ),
    (
        "initial_position_l_y_m",
        "m",
        Kind::Real,
        Navigation,
        "initial position in L, y (up)",
        p.initial_position_l_m[1]
    ),
    (
        "initial_position_l_z_m",
        "m",
        Kind::Real,
        Navigation,
        "initial position in L, z (east)",
        p.initial_position_l_m[2]
    ),
    (
        "initial_velocity_given",
        "",
        Kind::Boolean,
        Navigation,
        "use initial_velocity_i_*_m_s (otherwise at rest on the ground)",
        p.initial_velocity_given
    ),
    (
        "initial_velocity_i_x_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity in I, x",
        p.initial_velocity_i_m_s[0]
    ),
    (
        "initial_velocity_i_y_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity in I, y",
        p.initial_velocity_i_m_s[1]
    ),
    (
        "initial_velocity_i_z_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity in I, z",
        p.initial_velocity_i_m_s[2]
    ),
    (
        "initial_velocity_ned_given",
        "",
        Kind::Boolean,
        Navigation,
        "use initial_velocity_ned_*_m_s (relative to the Earth)",
        p.initial_velocity_ned_given
    ),
    (
        "initial_velocity_ned_n_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity relative to the Earth, north",
        p.initial_velocity_ned_m_s[0]
    ),
    (
        "initial_velocity_ned_e_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity relative to the Earth, east",
        p.initial_velocity_ned_m_s[1]
    ),
    (
        "initial_velocity_ned_d_m_s",
        "m/s",
        Kind::Real,
        Navigation,
        "initial velocity relative to the Earth, down",
        p.initial_velocity_ned_m_s[2]
    ),
    (
        "attitude_method",
        "",
        ENUM_ATTITUDE,
        Navigation,
        "attitude integrator",
        p.attitude_method
    ),
    (
        "min_radius_m",
        "m",
        Kind::Real,
        Navigation,
        "divergence limit from the Earth's centre; 0 for the default",
        p.min_radius_m
    ),
    (
        "forward_max_step_s",
        "s",
        Kind::Real,
        Instruments,
        "largest integration sub-step of the forward model",
        p.forward_max_step_s
    ),
    (
        "forward_start",
        "",
        ENUM_START,
        Instruments,
        "start on the steady state of the first motion, or at rest",
        p.forward_start
    ),
];

const INSTRUMENTS: [&[Parameter]; 6] = [
    &gyro_rows!(0, "G1"),
    &gyro_rows!(1, "G2"),
    &gyro_rows!(2, "G3"),
    &accelerometer_rows!(0, "A1"),
    &accelerometer_rows!(1, "A2"),
    &accelerometer_rows!(2, "A3"),
];

/// The number of rows of [`PARAMETERS`].
pub const PARAMETER_COUNT: usize = GENERAL.len() + 3 * 7 + 3 * 9;

const fn join() -> [Parameter; PARAMETER_COUNT] {
    let mut rows = [GENERAL[0]; PARAMETER_COUNT];
    let mut at = 0;
    while at < GENERAL.len() {
        rows[at] = GENERAL[at];
        at += 1;
    }
    let mut part = 0;
    while part < INSTRUMENTS.len() {
        let mut i = 0;
        while i < INSTRUMENTS[part].len() {
            rows[at] = INSTRUMENTS[part][i];
            at += 1;
            i += 1;
        }
        part += 1;
    }
    rows
}

/// The parameter table (see the module note): the general rows, then G1–G3 and A1–A3.
pub static PARAMETERS: [Parameter; PARAMETER_COUNT] = join();

/// The row called `name`.
pub fn parameter_named(name: &str) -> Option<&'static Parameter> {
    PARAMETERS.iter().find(|p| p.name == name)
}

/// Checks `value` for `parameter`'s kind; the message names the parameter, the value and what
/// is allowed.
pub fn check_value(parameter: &Parameter, value: f64, message: &mut Message) -> bool {
    let ok = match parameter.kind {
        Kind::Real => value.is_finite(),
        Kind::Boolean => value == 0.0 || value == 1.0,
        Kind::Enumeration(names) => {
            value >= 0.0 && value.fract() == 0.0 && value < names.len() as f64
        }
    };
    if !ok {
        let _ = write!(
            message,
            "parameter {} got {value}; allowed: ",
            parameter.name
        );
        let _ = match parameter.kind {
            Kind::Real => write!(message, "a finite number"),
            Kind::Boolean => write!(message, "0 or 1"),
            Kind::Enumeration(names) => {
                let _ = write!(message, "an integer code 0..{}", names.len() - 1);
                for (code, name) in names.iter().enumerate() {
                    let _ = write!(message, ", {code} = {name}");
                }
                Ok(())
            }
        };
    }
    ok
}

/// Everything the core needs, checked.
#[derive(Debug, Clone, Copy)]
pub struct Checked {
    /// Angles in (with the compensation); else rates or increments in.
    pub angles_in: bool,
    /// Increments in.
    pub increments_in: bool,
    /// The compensation level.
    pub level: Level,
    /// The navigation configuration.
    pub config: NavigationConfig,
    /// The sensor block.
    pub block: SensorBlock,
}

impl StrapdownParams {
    /// Checks every field against the table and converts to the core's types; on failure writes
    /// the reason into `message`.
    pub fn check(&self, message: &mut Message) -> Option<Checked> {
        for parameter in &PARAMETERS {
            if !check_value(parameter, (parameter.get)(self), message) {
                return None;
            }
        }
        if self.sample_interval_s.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            let _ = write!(
                message,
                "parameter sample_interval_s got {} s; allowed: > 0",
                self.sample_interval_s
            );
            return None;
        }
        if self.min_radius_m < 0.0 {
            let _ = write!(
                message,
                "parameter min_radius_m got {} m; allowed: 0 (the default) or > 0",
                self.min_radius_m
            );
            return None;
        }
        if self.initial_velocity_given == 1 && self.initial_velocity_ned_given == 1 {
            let _ = write!(
                message,
                "parameters initial_velocity_given and initial_velocity_ned_given are both 1; \
                 allowed: at most one initial velocity (in I, or relative to the Earth in NED)"
            );
            return None;
        }
        let block = self.block();
        if let Err(error) = block.validate() {
            let _ = write!(message, "instruments: {error}");
            return None;
        }
        let level = [Level::Naive, Level::Paper, Level::Full][self.level as usize];
        let ellipsoid = [
            Ellipsoid::krasovsky_triaxial,
            Ellipsoid::krasovsky_1940,
            Ellipsoid::wgs84,
        ][self.ellipsoid as usize]();
        let gravity_model =
            GravityModel::from_name(GRAVITY_MODEL_NAMES[self.gravity_model as usize])?;
        let attitude_method =
            AttitudeMethod::from_name(ATTITUDE_METHOD_NAMES[self.attitude_method as usize])?;
        let config = NavigationConfig {
            launch_latitude_rad: self.launch_latitude_rad,
            launch_longitude_rad: self.launch_longitude_rad,
            launch_kind: if self.launch_latitude_kind == 1 {
                LaunchKind::Geodetic {
                    height_m: self.launch_height_m,
                    azimuth_rad: self.launch_azimuth_rad,
                }
            } else {
                LaunchKind::Planetocentric
            },
            ellipsoid,
            gravity_model,
            earth_rotation: if self.earth_rotation == 1 {
                EarthRotation::ON
            } else {
                EarthRotation::OFF
            },
            initial_euler_rad: self.initial_euler_rad,
            initial_attitude_local_rad: (self.initial_attitude_local_given == 1)
                .then_some(self.initial_attitude_local_rad),
            initial_position_l_m: Vec3::from(self.initial_position_l_m),
            initial_velocity_i_m_s: (self.initial_velocity_given == 1)
                .then(|| Vec3::from(self.initial_velocity_i_m_s)),
            initial_velocity_earth: (self.initial_velocity_ned_given == 1)
                .then(|| EarthVelocity::Ned(Vec3::from(self.initial_velocity_ned_m_s))),
            attitude_method,
            min_radius_m: (self.min_radius_m > 0.0).then_some(self.min_radius_m),
            ..NavigationConfig::default()
        };
        Some(Checked {
            angles_in: self.input == STRAPDOWN_INPUT_ANGLES,
            increments_in: self.input == STRAPDOWN_INPUT_INCREMENTS,
            level,
            config,
            block,
        })
    }

    /// The sensor block of these parameters (unchecked).
    pub fn block(&self) -> SensorBlock {
        SensorBlock {
            gyros: self.gyros.map(|g| Gyro {
                inertia_kg_m2: g.inertia_kg_m2,
                q_kg_m2: g.q_kg_m2,
                angular_momentum_kg_m2_s: g.angular_momentum_kg_m2_s,
                spring_rate_n_m_rad: g.spring_rate_n_m_rad,
                damping_n_m_s_rad: g.damping_n_m_s_rad,
                stop_rad: g.stop_rad,
                pickoff_bias_rad: g.pickoff_bias_rad,
            }),
            accelerometers: self.accelerometers.map(|a| Accelerometer {
                inertia_kg_m2: a.inertia_kg_m2,
                d_kg_m2: a.d_kg_m2,
                damping_n_m_s_rad: a.damping_n_m_s_rad,
                spring_rate_n_m_rad: a.spring_rate_n_m_rad,
                mass_kg: a.mass_kg,
                arm_m: a.arm_m,
                friction_n_m: a.friction_n_m,
                stop_rad: a.stop_rad,
                pickoff_bias_rad: a.pickoff_bias_rad,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_reads_back_what_it_writes_and_names_are_unique() {
        let mut params = StrapdownParams::default();
        for (i, parameter) in PARAMETERS.iter().enumerate() {
            let value = match parameter.kind {
                Kind::Real => 1.5 + i as f64,
                Kind::Boolean => 1.0,
                Kind::Enumeration(names) => (names.len() - 1) as f64,
            };
            (parameter.set)(&mut params, value);
            assert_eq!((parameter.get)(&params), value, "{}", parameter.name);
            assert_eq!(
                PARAMETERS
                    .iter()
                    .filter(|p| p.name == parameter.name)
                    .count(),
                1
            );
        }
        // Each gyro row writes its own field of its own gyro: the 21 gyro values are distinct.
        let gyro_values: Vec<f64> = params
            .gyros
            .iter()
            .flat_map(|g| {
                [
                    g.inertia_kg_m2,
                    g.q_kg_m2,
                    g.angular_momentum_kg_m2_s,
                    g.spring_rate_n_m_rad,
                    g.damping_n_m_s_rad,
                    g.stop_rad,
                    g.pickoff_bias_rad,
                ]
            })
            .collect();
        let mut sorted = gyro_values.clone();
        sorted.dedup();
        assert_eq!(sorted.len(), 21);
        assert_eq!(PARAMETERS.len(), 33 + 21 + 27);
    }

    #[test]
    fn default_is_the_paper_block_and_checks() {
        let params = StrapdownParams::default();
        let mut message = Message::new();
        let checked = params.check(&mut message).expect("paper parameters check");
        assert_eq!(checked.block, SensorBlock::paper());
        assert_eq!(checked.config, NavigationConfig::default());
        assert_eq!(checked.level, Level::Paper);
    }

    #[test]
    fn gravity_codes_are_the_core_numbering_without_the_file_model() {
        let core: Vec<&str> = GravityModel::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(core[..GRAVITY_MODEL_NAMES.len()], GRAVITY_MODEL_NAMES);
        assert_eq!(core[GRAVITY_MODEL_NAMES.len()..], ["spherical-harmonics"]);
    }

    #[test]
    fn a_geodetic_site_with_local_attitude_and_ned_velocity_reaches_the_config() {
        let mut params = StrapdownParams {
            ellipsoid: 2,
            launch_latitude_kind: 1,
            launch_height_m: 120.0,
            launch_azimuth_rad: 0.3,
            initial_attitude_local_given: 1,
            initial_attitude_local_rad: [0.1, 0.2, 0.3],
            initial_velocity_ned_given: 1,
            initial_velocity_ned_m_s: [1.0, 2.0, 3.0],
            ..StrapdownParams::default()
        };
        let mut message = Message::new();
        let config = params.check(&mut message).expect("checks").config;
        assert_eq!(
            config.launch_kind,
            LaunchKind::Geodetic {
                height_m: 120.0,
                azimuth_rad: 0.3
            }
        );
        assert_eq!(config.initial_attitude_local_rad, Some([0.1, 0.2, 0.3]));
        assert_eq!(
            config.initial_velocity_earth,
            Some(EarthVelocity::Ned(Vec3::new(1.0, 2.0, 3.0)))
        );
        params.initial_velocity_given = 1;
        assert!(params.check(&mut message).is_none());
        assert!(
            message.as_str().contains("initial_velocity_ned_given"),
            "{}",
            message.as_str()
        );
    }

    #[test]
    fn a_bad_value_is_named_with_what_is_allowed() {
        let mut message = Message::new();
        let level = parameter_named("level").unwrap();
        assert!(!check_value(level, 3.0, &mut message));
        assert_eq!(
            message.as_str(),
            "parameter level got 3; allowed: an integer code 0..2, 0 = naive, 1 = paper, 2 = full"
        );
        let mut params = StrapdownParams::default();
        params.gyros[1].spring_rate_n_m_rad = -1.0;
        let mut message = Message::new();
        assert!(params.check(&mut message).is_none());
        assert!(message.as_str().contains("G2"), "{}", message.as_str());
    }
}
