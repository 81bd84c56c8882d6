//! FMI 2.0 co-simulation entry points of the two FMUs (issue 16), and their
//! `modelDescription.xml`, generated here from the parameter table ([`crate::params`]) and the
//! output row ([`crate::outputs`]) so that the library and its description cannot drift apart.
//!
//! - **navigation** (`strapdown_navigation`): inputs the six angles `beta_x_rad` … `phi_z_rad`
//!   (or, with `input = rates`, `imu_omega_b_x_rad_s` … `imu_w_b_z_m_s2`: the outputs
//!   `omega_*`, `w_*` are the compensated ones; with `input = increments`,
//!   `imu_dtheta_b_x_rad` … `imu_dv_b_z_m_s`, each over the interval ending at t); outputs the
//!   columns of `trajectory.csv` (`state_time_s` for `t_s`: the compensation delays the state
//!   by `latency_samples` communication steps), `flags` and `state_valid`. Each
//!   `fmi2DoStep(t, h)` takes the inputs as the sample at t; for angles in, h must be
//!   `sample_interval_s`.
//! - **instruments** (`strapdown_instruments`): inputs ω, ω̇, W (body axes), held constant over
//!   a communication step; outputs the six deflection angles and `flags` of the core's `full`
//!   forward model (spec section 3).
//!
//! Value references: parameter i of the table is i; inputs 1000 + k; real outputs 2000 + k;
//! `flags` 3000, `state_valid` 3001. The parameters come from `resources/parameters.txt` (lines
//! `name value`, written by `strapdown export-fmu`) at instantiation and may be changed before
//! `fmi2ExitInitializationMode`.

use core::ffi::{c_char, c_void, CStr};
use core::fmt::Write as _;
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

use strapdown_core::computer::OUTPUT_WIDTH;
use strapdown_core::sensors::{Motion, SensorSimulator, Start};
use strapdown_core::Vec3;

use crate::message::Message;
use crate::outputs::{output_name, output_unit, StrapdownState};
use crate::params::{
    check_value, Kind, Used, PARAMETERS, STRAPDOWN_INPUT_ANGLES, STRAPDOWN_INPUT_INCREMENTS,
};
use crate::{StrapdownComputer, StrapdownParams};

type Status = i32;
const FMI2_OK: Status = 0;
const FMI2_WARNING: Status = 1;
const FMI2_ERROR: Status = 3;
const FMI2_FATAL: Status = 4;

/// Value reference of the first input.
pub(crate) const INPUT_VR: u32 = 1000;
/// Value reference of the first real output.
pub(crate) const OUTPUT_VR: u32 = 2000;
/// Value reference of `flags`.
pub(crate) const FLAGS_VR: u32 = 3000;
/// Value reference of `state_valid`.
pub(crate) const VALID_VR: u32 = 3001;

/// `strapdown_fmu_*` model code: the navigation computer.
pub const STRAPDOWN_MODEL_NAVIGATION: u32 = 0;
/// `strapdown_fmu_*` model code: the instruments' forward model.
pub const STRAPDOWN_MODEL_INSTRUMENTS: u32 = 1;

/// The inputs of the three `input` modes, six each: angles, rates, increments.
const NAVIGATION_INPUTS: [&str; 18] = [
    "beta_x_rad",
    "beta_y_rad",
    "beta_z_rad",
    "phi_x_rad",
    "phi_y_rad",
    "phi_z_rad",
    "imu_omega_b_x_rad_s",
    "imu_omega_b_y_rad_s",
    "imu_omega_b_z_rad_s",
    "imu_w_b_x_m_s2",
    "imu_w_b_y_m_s2",
    "imu_w_b_z_m_s2",
    "imu_dtheta_b_x_rad",
    "imu_dtheta_b_y_rad",
    "imu_dtheta_b_z_rad",
    "imu_dv_b_x_m_s",
    "imu_dv_b_y_m_s",
    "imu_dv_b_z_m_s",
];
const INSTRUMENT_INPUTS: [&str; 9] = [
    "omega_b_x_rad_s",
    "omega_b_y_rad_s",
    "omega_b_z_rad_s",
    "omega_dot_b_x_rad_s2",
    "omega_dot_b_y_rad_s2",
    "omega_dot_b_z_rad_s2",
    "w_b_x_m_s2",
    "w_b_y_m_s2",
    "w_b_z_m_s2",
];
const INSTRUMENT_OUTPUTS: [&str; 6] = [
    "beta_x_rad",
    "beta_y_rad",
    "beta_z_rad",
    "phi_x_rad",
    "phi_y_rad",
    "phi_z_rad",
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Model {
    Navigation,
    Instruments,
}

impl Model {
    fn from_code(code: u32) -> Option<Self> {
        match code {
            STRAPDOWN_MODEL_NAVIGATION => Some(Self::Navigation),
            STRAPDOWN_MODEL_INSTRUMENTS => Some(Self::Instruments),
            _ => None,
        }
    }

    fn identifier(self) -> &'static str {
        match self {
            Self::Navigation => "strapdown_navigation",
            Self::Instruments => "strapdown_instruments",
        }
    }

    fn uses(self, used: Used) -> bool {
        matches!(
            (self, used),
            (_, Used::Both)
                | (Self::Navigation, Used::Navigation)
                | (Self::Instruments, Used::Instruments)
        )
    }

    fn inputs(self) -> &'static [&'static str] {
        match self {
            Self::Navigation => &NAVIGATION_INPUTS,
            Self::Instruments => &INSTRUMENT_INPUTS,
        }
    }

    fn real_outputs(self) -> usize {
        match self {
            Self::Navigation => OUTPUT_WIDTH,
            Self::Instruments => INSTRUMENT_OUTPUTS.len(),
        }
    }

    fn output_name(self, k: usize) -> String {
        match self {
            Self::Navigation => output_name(k),
            Self::Instruments => INSTRUMENT_OUTPUTS[k].to_string(),
        }
    }

    fn output_unit(self, k: usize) -> &'static str {
        match self {
            Self::Navigation => output_unit(k),
            Self::Instruments => "rad",
        }
    }
}

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

enum Running {
    Navigation(Box<StrapdownComputer>),
    Instruments(Box<SensorSimulator>),
}

/// One FMU instance.
pub struct Instance {
    model: Model,
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    params: StrapdownParams,
    inputs: [f64; NAVIGATION_INPUTS.len()],
    outputs: [f64; OUTPUT_WIDTH],
    flags: u32,
    valid: bool,
    running: Option<Running>,
    time_s: f64,
}

impl Instance {
    fn log(&self, status: Status, message: &str) {
        if let Some(logger) = self.logger {
            let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the importer's logger, called with a "%s" format and one C string.
            unsafe {
                logger(
                    self.environment,
                    self.name.as_ptr(),
                    status,
                    c"strapdown".as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            };
        }
    }

    fn error(&self, message: &str) -> Status {
        self.log(FMI2_ERROR, message);
        FMI2_ERROR
    }

    fn motion(&self) -> Motion {
        let v = |k: usize| Vec3::new(self.inputs[k], self.inputs[k + 1], self.inputs[k + 2]);
        Motion {
            omega_b_rad_s: v(0),
            omega_dot_b_rad_s2: v(3),
            w_b_m_s2: v(6),
        }
    }

    /// Sets up the model from the parameters at the end of initialization.
    fn start(&mut self) -> Result<(), String> {
        match self.model {
            Model::Navigation => {
                let mut computer = std::ptr::null_mut();
                // SAFETY: valid pointers to our own params and a local.
                let status = unsafe { crate::strapdown_create(&self.params, &mut computer) };
                if status != crate::STRAPDOWN_OK {
                    return Err(last_message());
                }
                // SAFETY: strapdown_create made it with Box::into_raw.
                self.running = Some(Running::Navigation(unsafe { Box::from_raw(computer) }));
                self.valid = false;
            }
            Model::Instruments => {
                let mut message = Message::new();
                for parameter in PARAMETERS.iter().filter(|p| self.model.uses(p.used)) {
                    if !check_value(parameter, (parameter.get)(&self.params), &mut message) {
                        return Err(message.as_str().to_string());
                    }
                }
                let motion = self.motion();
                let start = if self.params.forward_start == 1 {
                    Start::Rest
                } else {
                    Start::SteadyState
                };
                let mut simulator = SensorSimulator::new(
                    &self.params.block(),
                    &|_| motion,
                    self.time_s,
                    self.params.forward_max_step_s,
                    start,
                )
                .map_err(|e| e.to_string())?;
                let reading = simulator.reading();
                self.set_angles(&reading.beta_rad, &reading.phi_rad, reading.flags);
                self.running = Some(Running::Instruments(Box::new(simulator)));
            }
        }
        Ok(())
    }

    fn set_angles(&mut self, beta_rad: &Vec3, phi_rad: &Vec3, flags: u32) {
        self.outputs[..3].copy_from_slice(beta_rad.as_slice());
        self.outputs[3..6].copy_from_slice(phi_rad.as_slice());
        self.flags = flags;
        self.valid = true;
    }

    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), String> {
        let motion = self.motion();
        let inputs = self.inputs;
        let input = self.params.input;
        let interval_s = self.params.sample_interval_s;
        match &mut self.running {
            None => return Err("fmi2DoStep before fmi2ExitInitializationMode".to_string()),
            Some(Running::Instruments(simulator)) => {
                let reading = simulator.advance_to(&|_| motion, t_s + h_s);
                self.set_angles(&reading.beta_rad, &reading.phi_rad, reading.flags);
            }
            Some(Running::Navigation(computer)) => {
                let mut state = StrapdownState::from_row(&[f64::NAN; OUTPUT_WIDTH], 0);
                let vector = |k: usize| Vec3::new(inputs[k], inputs[k + 1], inputs[k + 2]);
                let ready = if input == STRAPDOWN_INPUT_ANGLES {
                    if (h_s - interval_s).abs() > 1e-6 * interval_s {
                        return Err(format!(
                            "communicationStepSize must be sample_interval_s = {interval_s} s \
                             for angles in, got {h_s} s"
                        ));
                    }
                    computer.step_angles(t_s, &vector(0), &vector(3), &mut state)
                } else if input == STRAPDOWN_INPUT_INCREMENTS {
                    computer.step_increments(t_s, &vector(12), &vector(15), &mut state)
                } else {
                    computer
                        .step_rates(t_s, &vector(6), &vector(9), &mut state)
                        .map(|()| true)
                }
                .map_err(|f| f.1.as_str().to_string())?;
                if ready {
                    // SAFETY: repr(C); its first OUTPUT_WIDTH fields are the row's doubles in
                    // order (tested in `outputs`).
                    let doubles: &[f64; OUTPUT_WIDTH] =
                        unsafe { &*(&state as *const StrapdownState).cast() };
                    self.outputs = *doubles;
                    self.flags = state.flags;
                    self.valid = true;
                }
            }
        }
        self.time_s = t_s + h_s;
        Ok(())
    }
}

fn last_message() -> String {
    // SAFETY: a NUL-terminated thread-local buffer.
    unsafe { CStr::from_ptr(crate::strapdown_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// Reads `resources/parameters.txt` (`name value` per line) into `params`.
fn read_parameters(resource_location: &str, params: &mut StrapdownParams) -> Result<(), String> {
    let path = file_uri_path(resource_location).join("parameters.txt");
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(error) => return Err(format!("cannot read {}: {error}", path.display())),
    };
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut fields = line.split_whitespace();
        let (Some(name), Some(value), None) = (fields.next(), fields.next(), fields.next()) else {
            return Err(format!(
                "{} line {}: expected `name value`, got {line:?}",
                path.display(),
                number + 1
            ));
        };
        let Some(parameter) = PARAMETERS.iter().find(|p| p.name == name) else {
            return Err(format!(
                "{} line {}: unknown parameter {name:?}",
                path.display(),
                number + 1
            ));
        };
        let value: f64 = value.parse().map_err(|_| {
            format!(
                "{} line {}: {name} must be a number, got {value:?}",
                path.display(),
                number + 1
            )
        })?;
        let mut message = Message::new();
        if !check_value(parameter, value, &mut message) {
            return Err(format!(
                "{} line {}: {}",
                path.display(),
                number + 1,
                message.as_str()
            ));
        }
        (parameter.set)(params, value);
    }
    Ok(())
}

/// The local path of a `file:` URI (`file:///a%20b/` → `/a b/`).
fn file_uri_path(uri: &str) -> std::path::PathBuf {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    let bytes = rest.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(hi), Some(lo)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                decoded.push((hi * 16 + lo) as u8);
                i += 3;
                continue;
            }
        }
        decoded.push(bytes[i]);
        i += 1;
    }
    std::path::PathBuf::from(String::from_utf8_lossy(&decoded).into_owned())
}

/// Runs `body` on the instance with panics caught.
///
/// # Safety
/// `component` must be null or an instance from `fmi2Instantiate`.
unsafe fn with_instance(
    component: *mut c_void,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the caller's contract.
    let Some(instance) = (unsafe { component.cast::<Instance>().as_mut() }) else {
        return FMI2_ERROR;
    };
    // Copied out before `body` borrows the instance; the name's pointer stays valid while the
    // instance lives, so the hot path clones nothing.
    let logger = (
        instance.logger,
        instance.environment,
        instance.name.as_ptr(),
    );
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(status) => status,
        Err(_) => {
            if let (Some(logger), environment, name) = logger {
                // SAFETY: the importer's logger with a "%s" format.
                unsafe {
                    logger(
                        environment,
                        name,
                        FMI2_FATAL,
                        c"strapdown".as_ptr(),
                        c"%s".as_ptr(),
                        c"internal error in strapdown (a caught panic; please report it)".as_ptr(),
                    )
                };
            }
            FMI2_FATAL
        }
    }
}

/// # Safety
/// `pointer` must be null or NUL-terminated.
unsafe fn optional_str<'a>(pointer: *const c_char) -> &'a str {
    if pointer.is_null() {
        ""
    } else {
        // SAFETY: the caller's contract.
        unsafe { CStr::from_ptr(pointer) }.to_str().unwrap_or("")
    }
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: co-simulation only; the model follows from the GUID.
///
/// # Safety
/// FMI 2.0 contract: NUL-terminated strings, `functions` valid for the instance's life.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: i32,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: i32,
    _logging_on: i32,
) -> *mut c_void {
    catch_unwind(|| {
        // SAFETY: FMI contract.
        let (name, guid, resources) = unsafe {
            (
                optional_str(instance_name),
                optional_str(fmu_guid),
                optional_str(fmu_resource_location),
            )
        };
        let (logger, environment) = unsafe { functions.as_ref() }
            .map_or((None, std::ptr::null_mut()), |f| {
                (f.logger, f.component_environment)
            });
        let model = if guid.starts_with("strapdown-navigation-") {
            Some(Model::Navigation)
        } else if guid.starts_with("strapdown-instruments-") {
            Some(Model::Instruments)
        } else {
            None
        };
        let mut instance = Instance {
            model: model.unwrap_or(Model::Navigation),
            name: CString::new(name).unwrap_or_default(),
            logger,
            environment,
            params: StrapdownParams::default(),
            inputs: [0.0; NAVIGATION_INPUTS.len()],
            outputs: [0.0; OUTPUT_WIDTH],
            flags: 0,
            valid: false,
            running: None,
            time_s: 0.0,
        };
        if model.is_none() {
            instance.error(&format!("unknown GUID {guid:?}: not a strapdown FMU"));
            return std::ptr::null_mut();
        }
        if fmu_type != 1 {
            instance.error("only co-simulation (fmi2CoSimulation) is supported");
            return std::ptr::null_mut();
        }
        if let Err(message) = read_parameters(resources, &mut instance.params) {
            instance.error(&message);
            return std::ptr::null_mut();
        }
        Box::into_raw(Box::new(instance)).cast()
    })
    .unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `component` must be null or an instance from `fmi2Instantiate`, freed once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(component: *mut c_void) {
    if !component.is_null() {
        // SAFETY: made by Box::into_raw in fmi2Instantiate.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(component.cast::<Instance>()) }));
    }
}

/// `fmi2SetDebugLogging` (every message is logged; the categories are ignored).
#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    _component: *mut c_void,
    _logging_on: i32,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    FMI2_OK
}

/// `fmi2SetupExperiment`: takes the start time.
///
/// # Safety
/// `component` must be an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    component: *mut c_void,
    _tolerance_defined: i32,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: i32,
    _stop_time: f64,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |instance| {
            instance.time_s = start_time;
            FMI2_OK
        })
    }
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(_component: *mut c_void) -> Status {
    FMI2_OK
}

/// `fmi2ExitInitializationMode`: checks the parameters and starts the model.
///
/// # Safety
/// `component` must be an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(component: *mut c_void) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |instance| match instance.start() {
            Ok(()) => FMI2_OK,
            Err(message) => instance.error(&message),
        })
    }
}

/// `fmi2Terminate`.
#[no_mangle]
pub extern "C" fn fmi2Terminate(_component: *mut c_void) -> Status {
    FMI2_OK
}

/// `fmi2Reset`: back to the state after instantiation (parameters kept).
///
/// # Safety
/// `component` must be an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(component: *mut c_void) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |instance| {
            instance.running = None;
            instance.valid = false;
            instance.outputs = [0.0; OUTPUT_WIDTH];
            instance.flags = 0;
            FMI2_OK
        })
    }
}

/// The slice behind an FMI array argument (empty for n = 0).
///
/// # Safety
/// `pointer` must point to `n` valid elements when `n > 0`.
unsafe fn slice<'a, T>(pointer: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if pointer.is_null() {
        None
    } else {
        // SAFETY: the caller's contract.
        Some(unsafe { core::slice::from_raw_parts(pointer, n) })
    }
}

/// # Safety
/// `pointer` must point to `n` writable elements when `n > 0`.
unsafe fn slice_mut<'a, T>(pointer: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if pointer.is_null() {
        None
    } else {
        // SAFETY: the caller's contract.
        Some(unsafe { core::slice::from_raw_parts_mut(pointer, n) })
    }
}

/// What a value reference of `instance`'s model is.
enum Variable {
    Parameter(&'static crate::params::Parameter),
    Input(usize),
    Output(usize),
    Flags,
    Valid,
}

fn variable(model: Model, vr: u32) -> Option<Variable> {
    let vr_usize = vr as usize;
    if let Some(parameter) = PARAMETERS.get(vr_usize) {
        return model
            .uses(parameter.used)
            .then_some(Variable::Parameter(parameter));
    }
    if (INPUT_VR..INPUT_VR + model.inputs().len() as u32).contains(&vr) {
        return Some(Variable::Input((vr - INPUT_VR) as usize));
    }
    if (OUTPUT_VR..OUTPUT_VR + model.real_outputs() as u32).contains(&vr) {
        return Some(Variable::Output((vr - OUTPUT_VR) as usize));
    }
    match (vr, model) {
        (FLAGS_VR, _) => Some(Variable::Flags),
        (VALID_VR, Model::Navigation) => Some(Variable::Valid),
        _ => None,
    }
}

/// Reads (as f64) the variable of `vr`, of FMI type `real`/integer/boolean as asked.
fn get_value(instance: &Instance, vr: u32, want: Kind) -> Result<f64, String> {
    let bad = || format!("value reference {vr} is not a {want:?} variable of this FMU");
    match variable(instance.model, vr).ok_or_else(bad)? {
        Variable::Parameter(p) if same_kind(p.kind, want) => Ok((p.get)(&instance.params)),
        Variable::Input(k) if want == Kind::Real => Ok(instance.inputs[k]),
        Variable::Output(k) if want == Kind::Real => Ok(instance.outputs[k]),
        Variable::Flags if matches!(want, Kind::Enumeration(_)) => Ok(f64::from(instance.flags)),
        Variable::Valid if want == Kind::Boolean => Ok(f64::from(u8::from(instance.valid))),
        _ => Err(bad()),
    }
}

fn set_value(instance: &mut Instance, vr: u32, want: Kind, value: f64) -> Result<(), String> {
    let bad = || format!("value reference {vr} is not a settable {want:?} variable of this FMU");
    match variable(instance.model, vr).ok_or_else(bad)? {
        Variable::Parameter(p) if same_kind(p.kind, want) => {
            if instance.running.is_some() {
                return Err(format!(
                    "parameter {} can be changed only before fmi2ExitInitializationMode",
                    p.name
                ));
            }
            let mut message = Message::new();
            if !check_value(p, value, &mut message) {
                return Err(message.as_str().to_string());
            }
            (p.set)(&mut instance.params, value);
            Ok(())
        }
        Variable::Input(k) if want == Kind::Real => {
            instance.inputs[k] = value;
            Ok(())
        }
        _ => Err(bad()),
    }
}

/// Integer access covers enumerations (any names list).
fn same_kind(kind: Kind, want: Kind) -> bool {
    match (kind, want) {
        (Kind::Enumeration(_), Kind::Enumeration(_)) => true,
        _ => kind == want,
    }
}

const INTEGER: Kind = Kind::Enumeration(&[]);

macro_rules! getter {
    ($name:ident, $ty:ty, $kind:expr, $convert:expr) => {
        /// FMI 2.0 getter.
        ///
        /// # Safety
        /// FMI 2.0 contract: `vr` and `value` point to `n` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            component: *mut c_void,
            vr: *const u32,
            n: usize,
            value: *mut $ty,
        ) -> Status {
            // SAFETY: the caller's contract.
            unsafe {
                with_instance(component, |instance| {
                    let (Some(vr), Some(value)) = (slice(vr, n), slice_mut(value, n)) else {
                        return instance.error("null array argument");
                    };
                    for (r, v) in vr.iter().zip(value.iter_mut()) {
                        match get_value(instance, *r, $kind) {
                            Ok(x) => *v = $convert(x),
                            Err(message) => return instance.error(&message),
                        }
                    }
                    FMI2_OK
                })
            }
        }
    };
}

macro_rules! setter {
    ($name:ident, $ty:ty, $kind:expr, $convert:expr) => {
        /// FMI 2.0 setter.
        ///
        /// # Safety
        /// FMI 2.0 contract: `vr` and `value` point to `n` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            component: *mut c_void,
            vr: *const u32,
            n: usize,
            value: *const $ty,
        ) -> Status {
            // SAFETY: the caller's contract.
            unsafe {
                with_instance(component, |instance| {
                    let (Some(vr), Some(value)) = (slice(vr, n), slice(value, n)) else {
                        return instance.error("null array argument");
                    };
                    for (r, v) in vr.iter().zip(value) {
                        if let Err(message) = set_value(instance, *r, $kind, $convert(*v)) {
                            return instance.error(&message);
                        }
                    }
                    FMI2_OK
                })
            }
        }
    };
}

getter!(fmi2GetReal, f64, Kind::Real, |x: f64| x);
getter!(fmi2GetInteger, i32, INTEGER, |x: f64| x as i32);
getter!(fmi2GetBoolean, i32, Kind::Boolean, |x: f64| i32::from(
    x != 0.0
));
setter!(fmi2SetReal, f64, Kind::Real, |x: f64| x);
setter!(fmi2SetInteger, i32, INTEGER, f64::from);
setter!(fmi2SetBoolean, i32, Kind::Boolean, |x: i32| f64::from(
    u8::from(x != 0)
));

/// `fmi2GetString`: the FMUs have no string variables.
///
/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    component: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *mut *const c_char,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |i| {
            if n == 0 {
                FMI2_OK
            } else {
                i.error("no string variables")
            }
        })
    }
}

/// `fmi2SetString`: the FMUs have no string variables.
///
/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    component: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *const *const c_char,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |i| {
            if n == 0 {
                FMI2_OK
            } else {
                i.error("no string variables")
            }
        })
    }
}

/// `fmi2DoStep`: one sample at `current_communication_point` (see the module note).
///
/// # Safety
/// `component` must be an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    component: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: i32,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        with_instance(component, |instance| {
            if communication_step_size.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
                return instance.error(&format!(
                    "communicationStepSize must be > 0, got {communication_step_size} s"
                ));
            }
            match instance.do_step(current_communication_point, communication_step_size) {
                Ok(()) => FMI2_OK,
                Err(message) => instance.error(&message),
            }
        })
    }
}

macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*)),* $(,)?) => {
        $(
            /// Not supported by these FMUs (declared so in `modelDescription.xml`).
            #[no_mangle]
            pub extern "C" fn $name($($arg: $ty),*) -> Status {
                $(let _ = $arg;)*
                FMI2_ERROR
            }
        )*
    };
}

unsupported! {
    fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void),
    fmi2SetFMUstate(c: *mut c_void, state: *mut c_void),
    fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void),
    fmi2SerializedFMUstateSize(c: *mut c_void, state: *mut c_void, size: *mut usize),
    fmi2SerializeFMUstate(c: *mut c_void, state: *mut c_void, bytes: *mut c_char, size: usize),
    fmi2DeSerializeFMUstate(c: *mut c_void, bytes: *const c_char, size: usize, state: *mut *mut c_void),
    fmi2GetDirectionalDerivative(c: *mut c_void, u: *const u32, nu: usize, z: *const u32, nz: usize, du: *const f64, dz: *mut f64),
    fmi2SetRealInputDerivatives(c: *mut c_void, vr: *const u32, n: usize, order: *const i32, value: *const f64),
    fmi2GetRealOutputDerivatives(c: *mut c_void, vr: *const u32, n: usize, order: *const i32, value: *mut f64),
    fmi2CancelStep(c: *mut c_void),
    fmi2GetStatus(c: *mut c_void, kind: i32, value: *mut i32),
    fmi2GetRealStatus(c: *mut c_void, kind: i32, value: *mut f64),
    fmi2GetIntegerStatus(c: *mut c_void, kind: i32, value: *mut i32),
    fmi2GetBooleanStatus(c: *mut c_void, kind: i32, value: *mut i32),
    fmi2GetStringStatus(c: *mut c_void, kind: i32, value: *mut *const c_char),
}

// The warning status is part of the FMI vocabulary; nothing here returns it yet.
const _: Status = FMI2_WARNING;

/// Escapes `text` for an XML attribute.
fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('"', "&quot;")
        .replace('>', "&gt;")
}

fn enumeration_type(names: &[&str]) -> Option<&'static str> {
    use crate::params::*;
    [
        (&INPUT_NAMES[..], "Input"),
        (&LEVEL_NAMES[..], "Level"),
        (&ELLIPSOID_NAMES[..], "Ellipsoid"),
        (&GRAVITY_MODEL_NAMES[..], "GravityModel"),
        (&LATITUDE_KIND_NAMES[..], "LatitudeKind"),
        (&ATTITUDE_METHOD_NAMES[..], "AttitudeMethod"),
        (&FORWARD_START_NAMES[..], "ForwardStart"),
    ]
    .into_iter()
    .find(|(list, _)| *list == names)
    .map(|(_, name)| name)
}

/// `modelDescription.xml` of `model` with the start values of `params` and `guid`.
fn model_description(model: Model, params: &StrapdownParams, guid: &str) -> String {
    let mut units: Vec<&str> = Vec::new();
    let mut types: Vec<(&str, &[&str])> = Vec::new();
    let mut variables = String::new();
    let add_unit = |unit: &'static str, units: &mut Vec<&str>| {
        if !unit.is_empty() && !units.contains(&unit) {
            units.push(unit);
        }
    };
    let mut index = 0;
    for (vr, parameter) in PARAMETERS.iter().enumerate() {
        if !model.uses(parameter.used) {
            continue;
        }
        index += 1;
        let value = (parameter.get)(params);
        let element = match parameter.kind {
            Kind::Real => {
                add_unit(parameter.unit, &mut units);
                let unit = if parameter.unit.is_empty() {
                    String::new()
                } else {
                    format!(" unit=\"{}\"", xml(parameter.unit))
                };
                format!("<Real start=\"{value:?}\"{unit}/>")
            }
            Kind::Boolean => format!("<Boolean start=\"{}\"/>", value != 0.0),
            Kind::Enumeration(names) => {
                let declared = enumeration_type(names).unwrap_or("Unknown");
                if !types.iter().any(|(name, _)| *name == declared) {
                    types.push((declared, names));
                }
                format!(
                    "<Enumeration declaredType=\"{declared}\" start=\"{}\"/>",
                    value as i64
                )
            }
        };
        let _ = writeln!(
            variables,
            "    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" causality=\"parameter\" \
             variability=\"fixed\" description=\"{}\">{element}</ScalarVariable>",
            xml(parameter.name),
            xml(parameter.description)
        );
    }
    for (k, name) in model.inputs().iter().enumerate() {
        index += 1;
        let unit = crate::outputs::unit_of_name(name);
        add_unit(unit, &mut units);
        let _ = writeln!(
            variables,
            "    <ScalarVariable name=\"{name}\" valueReference=\"{}\" causality=\"input\" \
             variability=\"continuous\"><Real start=\"0.0\" unit=\"{unit}\"/></ScalarVariable>",
            INPUT_VR as usize + k
        );
    }
    let mut outputs = Vec::new();
    for k in 0..model.real_outputs() {
        index += 1;
        outputs.push(index);
        let unit = model.output_unit(k);
        add_unit(unit, &mut units);
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" unit=\"{unit}\"")
        };
        let _ = writeln!(
            variables,
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"output\" \
             variability=\"continuous\"><Real{unit}/></ScalarVariable>",
            model.output_name(k),
            OUTPUT_VR as usize + k
        );
    }
    index += 1;
    outputs.push(index);
    let _ = writeln!(
        variables,
        "    <ScalarVariable name=\"flags\" valueReference=\"{FLAGS_VR}\" causality=\"output\" \
         variability=\"discrete\" description=\"per-sample flag bits (docs/architecture.md)\">\
         <Integer/></ScalarVariable>"
    );
    if model == Model::Navigation {
        index += 1;
        outputs.push(index);
        let _ = writeln!(
            variables,
            "    <ScalarVariable name=\"state_valid\" valueReference=\"{VALID_VR}\" \
             causality=\"output\" variability=\"discrete\" description=\"the outputs hold a \
             state (false until the compensation's latency has passed)\"><Boolean/>\
             </ScalarVariable>"
        );
    }
    let mut text = String::new();
    let identifier = model.identifier();
    let description = match model {
        Model::Navigation => "Strapdown navigation computer of Gordin & Kopysov (2010): deflection angles (or IMU rates) in, trajectory out",
        Model::Instruments => "Spring-restrained rate gyros and pendulous accelerometers of Gordin & Kopysov (2010): body rate, its derivative and apparent acceleration in, deflection angles out",
    };
    let _ = writeln!(text, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        text,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{identifier}\" guid=\"{}\" \
         description=\"{}\" generationTool=\"strapdown {}\" \
         variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        xml(guid),
        xml(description),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        text,
        "  <CoSimulation modelIdentifier=\"{identifier}\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" \
         providesDirectionalDerivative=\"false\"/>"
    );
    let _ = writeln!(text, "  <UnitDefinitions>");
    for unit in &units {
        let _ = writeln!(text, "    <Unit name=\"{}\"/>", xml(unit));
    }
    let _ = writeln!(text, "  </UnitDefinitions>");
    if !types.is_empty() {
        let _ = writeln!(text, "  <TypeDefinitions>");
        for (name, items) in &types {
            let _ = writeln!(text, "    <SimpleType name=\"{name}\"><Enumeration>");
            for (code, item) in items.iter().enumerate() {
                let _ = writeln!(
                    text,
                    "      <Item name=\"{}\" value=\"{}\"/>",
                    xml(item),
                    code
                );
            }
            let _ = writeln!(text, "    </Enumeration></SimpleType>");
        }
        let _ = writeln!(text, "  </TypeDefinitions>");
    }
    let _ = writeln!(
        text,
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"60.0\" stepSize=\"{:?}\"/>",
        params.sample_interval_s
    );
    let _ = write!(text, "  <ModelVariables>\n{variables}  </ModelVariables>\n");
    let _ = writeln!(text, "  <ModelStructure>\n    <Outputs>");
    for index in &outputs {
        let _ = writeln!(text, "      <Unknown index=\"{index}\" dependencies=\"\"/>");
    }
    let _ = writeln!(text, "    </Outputs>\n    <InitialUnknowns>");
    for index in &outputs {
        let _ = writeln!(text, "      <Unknown index=\"{index}\" dependencies=\"\"/>");
    }
    let _ = writeln!(
        text,
        "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>"
    );
    text
}

/// `resources/parameters.txt` of `model` with the values of `params`.
fn parameters_text(model: Model, params: &StrapdownParams) -> String {
    let mut text =
        String::from("# strapdown FMU parameters: name value (read at fmi2Instantiate)\n");
    for parameter in PARAMETERS.iter().filter(|p| model.uses(p.used)) {
        let _ = writeln!(text, "{} {:?}", parameter.name, (parameter.get)(params));
    }
    text
}

/// Writes the file `what` (0 `modelDescription.xml`, 1 `resources/parameters.txt`) of the FMU
/// of `model` (`STRAPDOWN_MODEL_*`) with the start values `params` and the GUID `guid` (it must
/// begin with `strapdown-navigation-` or `strapdown-instruments-`) into `buffer` (`capacity`
/// bytes, NUL-terminated); `*needed` is the size needed, NUL included. Used by
/// `strapdown export-fmu`.
///
/// # Safety
/// `params` a valid `StrapdownParams`, `guid` NUL-terminated, `buffer` `capacity` writable
/// bytes (or null with capacity 0), `needed` writable.
#[no_mangle]
pub unsafe extern "C" fn strapdown_fmu_file(
    model: u32,
    what: u32,
    params: *const StrapdownParams,
    guid: *const c_char,
    buffer: *mut c_char,
    capacity: usize,
    needed: *mut usize,
) -> crate::StrapdownStatus {
    crate::guarded(|| {
        let Some(model) = Model::from_code(model) else {
            return Err(crate::Failure::new(
                crate::STRAPDOWN_ERROR_INVALID_ARGUMENT,
                format_args!("model must be 0 (navigation) or 1 (instruments), got {model}"),
            ));
        };
        // SAFETY: the caller's contract.
        let params = unsafe { crate::deref(params, "params") }?;
        let guid = unsafe { crate::c_str(guid, "guid") }?;
        let needed = unsafe { crate::deref_mut(needed, "needed") }?;
        let text = match what {
            0 => model_description(model, params, guid),
            1 => parameters_text(model, params),
            _ => {
                return Err(crate::Failure::new(
                    crate::STRAPDOWN_ERROR_INVALID_ARGUMENT,
                    format_args!(
                        "what must be 0 (modelDescription.xml) or 1 (parameters.txt), got {what}"
                    ),
                ))
            }
        };
        *needed = text.len() + 1;
        if capacity > text.len() && !buffer.is_null() {
            // SAFETY: `capacity` writable bytes.
            let out = unsafe { core::slice::from_raw_parts_mut(buffer.cast::<u8>(), capacity) };
            out[..text.len()].copy_from_slice(text.as_bytes());
            out[text.len()] = 0;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(
            file_uri_path("file:///tmp/a%20b/res"),
            std::path::PathBuf::from("/tmp/a b/res")
        );
        assert_eq!(
            file_uri_path("file://localhost/x"),
            std::path::PathBuf::from("/x")
        );
        assert_eq!(file_uri_path("file:/x%2"), std::path::PathBuf::from("/x%2"));
    }

    #[test]
    fn the_description_lists_every_parameter_input_and_output_once() {
        let xml = model_description(
            Model::Navigation,
            &StrapdownParams::default(),
            "strapdown-navigation-x",
        );
        for name in [
            "beta_x_rad",
            "phi_z_rad",
            "state_time_s",
            "r_i_z_m",
            "instruments.A3.mass_kg",
            "level",
        ] {
            assert_eq!(
                xml.matches(&format!("name=\"{name}\"")).count(),
                1,
                "{name}"
            );
        }
        assert!(!xml.contains("forward_max_step_s"));
        let xml = model_description(
            Model::Instruments,
            &StrapdownParams::default(),
            "strapdown-instruments-x",
        );
        assert!(xml.contains("name=\"omega_dot_b_z_rad_s2\""));
        assert!(!xml.contains("name=\"level\""));
    }
}
