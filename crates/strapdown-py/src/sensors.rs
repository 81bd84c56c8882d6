//! Bindings of the sensor block (blocks 1 and 2): parameter validation, the forward model and the
//! batch compensation, each over whole arrays with the GIL released.
//!
//! A sensor block crosses the boundary as `(gyros, accelerometers)`: three gyro tuples
//! `(inertia_kg_m2, q_kg_m2, angular_momentum_kg_m2_s, spring_rate_n_m_rad, damping_n_m_s_rad,
//! stop_rad)` (G1, G2, G3) and three accelerometer tuples `(inertia_kg_m2, d_kg_m2,
//! damping_n_m_s_rad, spring_rate_n_m_rad, mass_kg, arm_m, friction_n_m, stop_rad)` (A1, A2, A3).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;
use strapdown_core::compensation::{self, Level, RecoveredSlices};
use strapdown_core::sensors::{
    self, Accelerometer, AngleSlices, Gyro, SampledMotion, SensorBlock, SensorError, Start,
};

use crate::arrays::{column, rows3, rows3_allowing_nan, rows3_to_numpy, same_length};
use crate::errors::{detached, invalid, NumericalError};

type GyroTuple = (f64, f64, f64, f64, f64, f64);
type AccelerometerTuple = (f64, f64, f64, f64, f64, f64, f64, f64);
pub(crate) type BlockTuple = ([GyroTuple; 3], [AccelerometerTuple; 3]);
type Rows<'py> = Bound<'py, PyArray2<f64>>;
type AnglesResult<'py> = (
    Rows<'py>,
    Rows<'py>,
    Bound<'py, PyArray2<bool>>,
    Bound<'py, PyArray1<u32>>,
);
/// Smallest part of a run given to one thread by `recover`.
const PART_SAMPLES: usize = 50_000;

type RecoverResult<'py> = (Rows<'py>, Rows<'py>, Rows<'py>, Bound<'py, PyArray1<u32>>);

pub(crate) fn to_block((gyros, accelerometers): BlockTuple) -> PyResult<SensorBlock> {
    let block = SensorBlock {
        gyros: gyros.map(|(b, q, h, c, damping, stop)| Gyro {
            inertia_kg_m2: b,
            q_kg_m2: q,
            angular_momentum_kg_m2_s: h,
            spring_rate_n_m_rad: c,
            damping_n_m_s_rad: damping,
            stop_rad: stop,
        }),
        accelerometers: accelerometers.map(|(i, d, k_d, k_y, m, l, q_co, stop)| Accelerometer {
            inertia_kg_m2: i,
            d_kg_m2: d,
            damping_n_m_s_rad: k_d,
            spring_rate_n_m_rad: k_y,
            mass_kg: m,
            arm_m: l,
            friction_n_m: q_co,
            stop_rad: stop,
        }),
    };
    block.validate().map_err(|e| invalid(e.to_string()))?;
    Ok(block)
}

fn to_level(name: &str, argument: &str) -> PyResult<Level> {
    Level::from_name(name).ok_or_else(|| {
        invalid(format!(
            "{argument} must be one of 'naive', 'paper', 'full'; got {name:?}"
        ))
    })
}

fn to_tuple(block: &SensorBlock) -> BlockTuple {
    (
        block.gyros.map(|g| {
            (
                g.inertia_kg_m2,
                g.q_kg_m2,
                g.angular_momentum_kg_m2_s,
                g.spring_rate_n_m_rad,
                g.damping_n_m_s_rad,
                g.stop_rad,
            )
        }),
        block.accelerometers.map(|a| {
            (
                a.inertia_kg_m2,
                a.d_kg_m2,
                a.damping_n_m_s_rad,
                a.spring_rate_n_m_rad,
                a.mass_kg,
                a.arm_m,
                a.friction_n_m,
                a.stop_rad,
            )
        }),
    )
}

/// The paper's sensor block (Table 1 and the assumptions of spec section 9) with damping ratio
/// `damping_ratio`, as a block tuple.
#[pyfunction]
fn paper_sensor_block(damping_ratio: f64) -> PyResult<BlockTuple> {
    if !(damping_ratio.is_finite() && damping_ratio >= 0.0) {
        return Err(invalid(format!(
            "damping_ratio must be finite and >= 0, got {damping_ratio}"
        )));
    }
    Ok(to_tuple(&SensorBlock::paper_with_damping_ratio(
        damping_ratio,
    )))
}

/// Validates a sensor-block tuple; raises InvalidInputError naming the instrument and field.
#[pyfunction]
fn check_sensor_block(block: BlockTuple) -> PyResult<()> {
    to_block(block).map(|_| ())
}

/// The deflection angles at `t_s` (N,) of the motion sampled there: `omega_b_rad_s`,
/// `omega_dot_b_rad_s2`, `w_b_m_s2` (N, 3). Returns `beta_rad`, `phi_rad` (N, 3, by body axis),
/// `saturated` (N, 6) and `flags` (N,).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn deflection_angles<'py>(
    py: Python<'py>,
    t_s: PyReadonlyArray1<'py, f64>,
    omega_b_rad_s: PyReadonlyArray2<'py, f64>,
    omega_dot_b_rad_s2: PyReadonlyArray2<'py, f64>,
    w_b_m_s2: PyReadonlyArray2<'py, f64>,
    block: BlockTuple,
    physics: &str,
    max_step_s: f64,
    start_at_rest: bool,
) -> PyResult<AnglesResult<'py>> {
    let block = to_block(block)?;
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
        sensors::deflection_angles(
            &block,
            physics,
            &|time| motion.at(time),
            t,
            max_step_s,
            start,
            AngleSlices {
                beta_rad: &mut beta,
                phi_rad: &mut phi,
                saturated: &mut saturated,
                flags: &mut flags,
            },
        )
    })?
    .map_err(|e| match e {
        SensorError::NonFiniteAngle { .. } => NumericalError::new_err(e.to_string()),
        _ => invalid(e.to_string()),
    })?;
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
    block: BlockTuple,
    level: &str,
) -> PyResult<RecoverResult<'py>> {
    let block = to_block(block)?;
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
    .map_err(|e| invalid(e.to_string()))?;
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
        return Err(invalid(error.to_string()));
    }
    Ok(compensation::latency_samples(level, sample_interval_s))
}

/// Adds the sensor-block functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_sensor_block, m)?)?;
    m.add_function(wrap_pyfunction!(paper_sensor_block, m)?)?;
    m.add_function(wrap_pyfunction!(deflection_angles, m)?)?;
    m.add_function(wrap_pyfunction!(recover, m)?)?;
    m.add_function(wrap_pyfunction!(latency_samples, m)?)?;
    Ok(())
}
