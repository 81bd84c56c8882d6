//! Bindings of the sensor block (blocks 1 and 2): parameter validation, the forward model and the
//! batch compensation, each over whole arrays with the GIL released.
//!
//! A sensor block crosses the boundary as an object read by attribute ([`crate::boundary::Block`]);
//! the instruments' parameter tables and the core's defaults are exported, so that the Python
//! side restates none of them.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use strapdown_core::compensation::{self, Level, RecoveredSlices};
use strapdown_core::sensors::{
    self, Accelerometer, AngleSlices, Gyro, Parameter, SampledMotion, SensorBlock, Start,
    DEFAULT_MAX_STEP_S, PAPER_ACCELEROMETER_STOP_RAD, PAPER_DAMPING_RATIO, PAPER_GYRO_STOP_RAD,
};

use crate::arrays::{column, rows3, rows3_allowing_nan, rows3_to_numpy, same_length};
use crate::boundary::{instrument_dict, Block};
use crate::errors::{detached, invalid, CoreError};

type PaperBlock<'py> = (Vec<Bound<'py, PyDict>>, Vec<Bound<'py, PyDict>>);

type Rows<'py> = Bound<'py, PyArray2<f64>>;
/// β, φ (N, 3), the saturation mask (N, 6) and the flags (N,) of a forward run.
pub(crate) type AnglesResult<'py> = (
    Rows<'py>,
    Rows<'py>,
    Bound<'py, PyArray2<bool>>,
    Bound<'py, PyArray1<u32>>,
);

/// The per-element turns of a misaligned block as given from Python (6 entries, None where
/// aligned).
pub(crate) fn turns_argument(turns: Vec<Option<[[f64; 3]; 3]>>) -> PyResult<sensors::Turns> {
    turns.try_into().map_err(|turns: Vec<_>| {
        invalid(format!(
            "turns must have one entry per element (6), got {}",
            turns.len()
        ))
    })
}
/// Smallest part of a run given to one thread by `recover`.
const PART_SAMPLES: usize = 50_000;

type RecoverResult<'py> = (Rows<'py>, Rows<'py>, Rows<'py>, Bound<'py, PyArray1<u32>>);

fn to_level(name: &str, argument: &str) -> PyResult<Level> {
    Level::from_name(name).ok_or_else(|| {
        invalid(format!(
            "{argument} must be one of 'naive', 'paper', 'full'; got {name:?}"
        ))
    })
}

/// A parameter table as (name, unit, requirement, description) rows.
type TableRow = (&'static str, &'static str, &'static str, &'static str);

fn table(parameters: &[Parameter]) -> Vec<TableRow> {
    parameters
        .iter()
        .map(|p| (p.name, p.unit, p.rule.requirement(), p.description))
        .collect()
}

/// The paper's sensor block (Table 1 and the assumptions of spec section 9) with damping ratio
/// `damping_ratio`: (gyros, accelerometers), each instrument a dict of its parameters by name.
#[pyfunction]
fn paper_sensor_block(py: Python<'_>, damping_ratio: f64) -> PyResult<PaperBlock<'_>> {
    if !(damping_ratio.is_finite() && damping_ratio >= 0.0) {
        return Err(invalid(format!(
            "damping_ratio must be finite and >= 0, got {damping_ratio}"
        )));
    }
    let block = SensorBlock::paper_with_damping_ratio(damping_ratio);
    let gyros = block
        .gyros
        .iter()
        .map(|g| instrument_dict(py, &Gyro::PARAMETERS, &g.values()))
        .collect::<PyResult<_>>()?;
    let accelerometers = block
        .accelerometers
        .iter()
        .map(|a| instrument_dict(py, &Accelerometer::PARAMETERS, &a.values()))
        .collect::<PyResult<_>>()?;
    Ok((gyros, accelerometers))
}

/// Validates a sensor block (read by attribute); raises InvalidInputError naming the instrument
/// and field.
#[pyfunction]
fn check_sensor_block(block: Block) {
    let _ = block;
}

/// The deflection angles at `t_s` (N,) of the motion sampled there: `omega_b_rad_s`,
/// `omega_dot_b_rad_s2`, `w_b_m_s2` (N, 3). Returns `beta_rad`, `phi_rad` (N, 3, by body axis),
/// `saturated` (N, 6) and `flags` (N,). `turns`: per element (gyros by body axis, then
/// accelerometers) the 3×3 matrix that turns body components into its misaligned axes, or None.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn deflection_angles<'py>(
    py: Python<'py>,
    t_s: PyReadonlyArray1<'py, f64>,
    omega_b_rad_s: PyReadonlyArray2<'py, f64>,
    omega_dot_b_rad_s2: PyReadonlyArray2<'py, f64>,
    w_b_m_s2: PyReadonlyArray2<'py, f64>,
    block: Block,
    physics: &str,
    max_step_s: f64,
    start_at_rest: bool,
    turns: Vec<Option<[[f64; 3]; 3]>>,
) -> PyResult<AnglesResult<'py>> {
    let block = block.0;
    let turns = turns_argument(turns)?;
    let physics = to_level(physics, "physics")?;
    let t = column(&t_s, "t_s")?;
    let omega = rows3(&omega_b_rad_s, "omega_b_rad_s")?;
    let omega_dot = rows3(&omega_dot_b_rad_s2, "omega_dot_b_rad_s2")?;
    let w = rows3(&w_b_m_s2, "w_b_m_s2")?;
    let n = same_length(&[
        ("t_s", t.len()),
        ("omega_b_rad_s", omega.len()),
        ("omega_dot_b_rad_s2", omega_dot.len()),
        ("w_b_m_s2", w.len()),
    ])?;
    let start = if start_at_rest {
        Start::Rest
    } else {
        Start::SteadyState
    };
    let mut beta = vec![[0.0; 3]; n];
    let mut phi = vec![[0.0; 3]; n];
    let mut saturated = vec![[false; 6]; n];
    let mut flags = vec![0_u32; n];
    detached(py, || {
        let motion = SampledMotion::new(t, omega, omega_dot, w)?;
        sensors::deflection_angles_turned(
            &block,
            physics,
            &|time| motion.at(time),
            t,
            max_step_s,
            start,
            &turns,
            AngleSlices {
                beta_rad: &mut beta,
                phi_rad: &mut phi,
                saturated: &mut saturated,
                flags: &mut flags,
            },
        )
    })?
    .map_err(CoreError::from)?;
    let saturated = Array2::from_shape_vec((n, 6), saturated.into_flattened())
        .expect("n rows of 6 fill an (n, 6) array")
        .into_pyarray(py);
    Ok((
        rows3_to_numpy(py, beta),
        rows3_to_numpy(py, phi),
        saturated,
        flags.into_pyarray(py),
    ))
}

/// ω (rad/s), ω̇ (rad/s²), W (m/s²) (N, 3, body axes) and flags (N,) recovered at `level` from
/// the angles `beta_rad`, `phi_rad` (N, 3, by body axis; NaN samples are flagged) at `t_s` (N,).
#[pyfunction]
fn recover<'py>(
    py: Python<'py>,
    t_s: PyReadonlyArray1<'py, f64>,
    beta_rad: PyReadonlyArray2<'py, f64>,
    phi_rad: PyReadonlyArray2<'py, f64>,
    block: Block,
    level: &str,
) -> PyResult<RecoverResult<'py>> {
    let block = block.0;
    let level = to_level(level, "level")?;
    let t = column(&t_s, "t_s")?;
    let beta = rows3_allowing_nan(&beta_rad, "beta_rad")?;
    let phi = rows3_allowing_nan(&phi_rad, "phi_rad")?;
    let n = same_length(&[
        ("t_s", t.len()),
        ("beta_rad", beta.len()),
        ("phi_rad", phi.len()),
    ])?;
    let mut omega = vec![[0.0; 3]; n];
    let mut omega_dot = vec![[0.0; 3]; n];
    let mut w = vec![[0.0; 3]; n];
    let mut flags = vec![0_u32; n];
    detached(py, || {
        let interval_s = compensation::sample_interval(t)?;
        // Parts with an overlap of one latency on each side give the whole run's numbers.
        let overlap = compensation::latency_samples(level, interval_s);
        let part = n.div_ceil(rayon::current_num_threads()).max(PART_SAMPLES);
        omega
            .par_chunks_mut(part)
            .zip(omega_dot.par_chunks_mut(part))
            .zip(w.par_chunks_mut(part))
            .zip(flags.par_chunks_mut(part))
            .enumerate()
            .try_for_each(|(index, (((omega, omega_dot), w), flags))| {
                let keep = index * part..(index * part + omega.len());
                let window = keep.start.saturating_sub(overlap)..(keep.end + overlap).min(n);
                compensation::recover_part(
                    &block,
                    level,
                    interval_s,
                    (t, beta, phi),
                    window,
                    keep,
                    RecoveredSlices {
                        omega_b_rad_s: omega,
                        omega_dot_b_rad_s2: omega_dot,
                        w_b_m_s2: w,
                        flags,
                    },
                )
            })
    })?
    .map_err(CoreError::from)?;
    Ok((
        rows3_to_numpy(py, omega),
        rows3_to_numpy(py, omega_dot),
        rows3_to_numpy(py, w),
        flags.into_pyarray(py),
    ))
}

/// Latency (samples) of the streaming compensator at `level` for samples `sample_interval_s`
/// (s) apart: the first and last that many samples of a batch carry `EDGE_WINDOW`.
#[pyfunction]
fn latency_samples(level: &str, sample_interval_s: f64) -> PyResult<usize> {
    let level = to_level(level, "level")?;
    if !(sample_interval_s.is_finite() && sample_interval_s > 0.0) {
        let error = compensation::CompensationError::BadSampleInterval {
            value_s: sample_interval_s,
        };
        return Err(CoreError::from(error).into());
    }
    Ok(compensation::latency_samples(level, sample_interval_s))
}

/// The sampling interval (s) of evenly spaced, strictly increasing times `t_s` (N,): the one
/// even-spacing check (relative tolerance `INTERVAL_TOLERANCE`); 1 s for fewer than 2 samples.
#[pyfunction]
fn sample_interval(t_s: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
    let t = column(&t_s, "t_s")?;
    Ok(compensation::sample_interval(t).map_err(CoreError::from)?)
}

/// Adds the sensor-block functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_sensor_block, m)?)?;
    m.add_function(wrap_pyfunction!(paper_sensor_block, m)?)?;
    m.add_function(wrap_pyfunction!(deflection_angles, m)?)?;
    m.add_function(wrap_pyfunction!(recover, m)?)?;
    m.add_function(wrap_pyfunction!(latency_samples, m)?)?;
    m.add_function(wrap_pyfunction!(sample_interval, m)?)?;
    m.add("INTERVAL_TOLERANCE", compensation::INTERVAL_TOLERANCE)?;
    m.add("GYRO_PARAMETERS", table(&Gyro::PARAMETERS))?;
    m.add(
        "ACCELEROMETER_PARAMETERS",
        table(&Accelerometer::PARAMETERS),
    )?;
    m.add("PAPER_DAMPING_RATIO", PAPER_DAMPING_RATIO)?;
    m.add("PAPER_GYRO_STOP_RAD", PAPER_GYRO_STOP_RAD)?;
    m.add("PAPER_ACCELEROMETER_STOP_RAD", PAPER_ACCELEROMETER_STOP_RAD)?;
    m.add("DEFAULT_MAX_STEP_S", DEFAULT_MAX_STEP_S)?;
    let [g1, g2, g3] = sensors::OUTPUT_AXIS;
    m.add("OUTPUT_AXIS", (g1, g2, g3))?;
    m.add("LEVELS", Level::ALL.map(Level::name).to_vec())?;
    Ok(())
}
