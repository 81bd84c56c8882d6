//! Binding of a batch of Monte Carlo runs (issue 14): each run's true instruments through the
//! forward model (or the study's shared ideal angles), its pick-off errors, and the navigation
//! computer at every compensation level, compared with the truth at the stored times — all runs
//! of the batch in a rayon pool of the caller's size, with the GIL released.
//!
//! The study and each run cross the boundary as objects read by attribute
//! (`strapdown.montecarlo.BatchTruth` and `RunInputs`), never as positional tuples. A run's
//! result does not depend on the pool's size or on the other runs of its batch: a batch of one
//! on a Dask worker gives the bits that a batch of many gives in-process.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use strapdown_core::compensation::{self, Level};
use strapdown_core::computer::{AnglesComputer, Decimator, NavigationConfig, OUTPUT_WIDTH};
use strapdown_core::earth::GravityField;
use strapdown_core::evaluation::{self, PickoffErrors, StateErrors, TrueState};
use strapdown_core::sensors::{self, AngleSlices, SampledMotion, SensorBlock, Start, Turns};

use crate::arrays::{column, rows3, same_length};
use crate::boundary::{Block, Config};
use crate::errors::{detached, invalid, CoreError};
use crate::sensors::turns_argument;

/// The series a run returns, by the names of `strapdown.montecarlo.ERROR_SERIES`.
const SERIES: [&str; 3] = [
    "attitude_error_rad",
    "velocity_error_m_s",
    "position_error_m",
];
const FINALS: [&str; 3] = [
    "final_attitude_error_rad",
    "final_velocity_error_m_s",
    "final_position_error_m",
];

/// The attributes of `strapdown.montecarlo.BatchTruth`.
#[derive(FromPyObject)]
struct TruthAttributes<'py> {
    #[pyo3(attribute)]
    t_s: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    omega_b_rad_s: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    omega_dot_b_rad_s2: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    w_b_m_s2: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    ideal_beta_rad: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    ideal_phi_rad: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    output_t_s: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    q_ib: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    v_i_m_s: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    r_i_m: PyReadonlyArray2<'py, f64>,
    #[pyo3(attribute)]
    config: Config,
    #[pyo3(attribute)]
    levels: Vec<String>,
    #[pyo3(attribute)]
    decimation: usize,
    #[pyo3(attribute)]
    max_step_s: f64,
}

/// The attributes of `strapdown.instruments.PickoffErrors`.
#[derive(FromPyObject)]
struct PickoffAttributes {
    #[pyo3(attribute)]
    noise_std_rad: f64,
    #[pyo3(attribute)]
    bias_rad: f64,
    #[pyo3(attribute)]
    scale_factor_error: f64,
    #[pyo3(attribute)]
    quantization_rad: f64,
}

/// The attributes of `strapdown.montecarlo.RunInputs`.
#[derive(FromPyObject)]
struct RunAttributes<'py> {
    #[pyo3(attribute)]
    true_block: Option<Block>,
    #[pyo3(attribute)]
    turns: Vec<Option<[[f64; 3]; 3]>>,
    #[pyo3(attribute)]
    pickoff: Vec<PickoffAttributes>,
    #[pyo3(attribute)]
    standard_normal: Option<PyReadonlyArray2<'py, f64>>,
    #[pyo3(attribute)]
    computer_block: Block,
}

/// What every run of a batch shares, checked once.
struct Study<'a> {
    t_s: &'a [f64],
    /// ω_b, ω̇_b, W_b: a run's `SampledMotion` (its interval cache is the run's own).
    motion: [&'a [[f64; 3]]; 3],
    ideal_beta_rad: &'a [[f64; 3]],
    ideal_phi_rad: &'a [[f64; 3]],
    truth: Vec<TrueState>,
    config: NavigationConfig,
    field: GravityField,
    levels: Vec<Level>,
    decimation: usize,
    max_step_s: f64,
    sample_interval_s: f64,
}

/// One run, checked.
struct Run<'a> {
    /// The forward model of these instruments and turns, or the study's ideal angles.
    forward: Option<(SensorBlock, Turns)>,
    pickoff: [PickoffErrors; 6],
    standard_normal: &'a [[f64; 6]],
    computer_block: SensorBlock,
}

/// A run's error series, (level, time, axis) flattened.
struct Series([Vec<f64>; 3]);

fn level_named(name: &str) -> PyResult<Level> {
    Level::from_name(name).ok_or_else(|| {
        invalid(format!(
            "levels must hold 'naive', 'paper' or 'full'; got {name:?}"
        ))
    })
}

fn true_states(truth: &TruthAttributes<'_>) -> PyResult<Vec<TrueState>> {
    let t = column(&truth.output_t_s, "output_t_s")?;
    let q = truth
        .q_ib
        .as_slice()
        .map_err(|_| invalid("q_ib must be a C-contiguous float64 array"))?;
    let (q, rest) = q.as_chunks::<4>();
    let v = rows3(&truth.v_i_m_s, "v_i_m_s")?;
    let r = rows3(&truth.r_i_m, "r_i_m")?;
    if !rest.is_empty() {
        return Err(invalid("q_ib must have shape (M, 4)"));
    }
    same_length(&[
        ("output_t_s", t.len()),
        ("q_ib", q.len()),
        ("v_i_m_s", v.len()),
        ("r_i_m", r.len()),
    ])?;
    Ok((0..t.len())
        .map(|k| TrueState {
            t_s: t[k],
            q_ib: q[k],
            v_i_m_s: v[k],
            r_i_m: r[k],
        })
        .collect())
}

fn run_of<'a>(index: usize, run: &'a RunAttributes<'_>, n: usize) -> PyResult<Run<'a>> {
    let at = |message: String| invalid(format!("runs[{index}].{message}"));
    let pickoff: [PickoffErrors; 6] = run
        .pickoff
        .iter()
        .map(|p| PickoffErrors {
            noise_std_rad: p.noise_std_rad,
            bias_rad: p.bias_rad,
            scale_factor_error: p.scale_factor_error,
            quantization_rad: p.quantization_rad,
        })
        .collect::<Vec<_>>()
        .try_into()
        .map_err(|errors: Vec<_>| {
            at(format!(
                "pickoff must have one entry per element (6), got {}",
                errors.len()
            ))
        })?;
    for (element, error) in pickoff.iter().enumerate() {
        error
            .validate(element)
            .map_err(|error| CoreError::at(format!("runs[{index}]"), error))?;
    }
    let standard_normal: &[[f64; 6]] = match &run.standard_normal {
        None => &[],
        Some(array) => {
            let flat = array
                .as_slice()
                .map_err(|_| at("standard_normal must be a C-contiguous float64 array".into()))?;
            let (rows, rest) = flat.as_chunks::<6>();
            if !rest.is_empty() || rows.len() != n {
                return Err(at(format!(
                    "standard_normal must have shape ({n}, 6), got {} values",
                    flat.len()
                )));
            }
            rows
        }
    };
    if pickoff.iter().any(PickoffErrors::is_noisy) && standard_normal.is_empty() {
        return Err(at(
            "standard_normal is needed: an instrument has noise_std_rad > 0".into(),
        ));
    }
    let forward = match &run.true_block {
        Some(block) => Some((block.0, turns_argument(run.turns.clone())?)),
        None if run.turns.iter().any(Option::is_some) => {
            return Err(at(
                "turns need a true_block: the shared ideal angles are aligned".into(),
            ))
        }
        None => None,
    };
    Ok(Run {
        forward,
        pickoff,
        standard_normal,
        computer_block: run.computer_block.0,
    })
}

fn evaluate(study: &Study<'_>, run: &Run<'_>) -> Result<Series, CoreError> {
    let n = study.t_s.len();
    let (mut beta, mut phi) = match &run.forward {
        None => (study.ideal_beta_rad.to_vec(), study.ideal_phi_rad.to_vec()),
        Some((block, turns)) => {
            let mut beta = vec![[0.0; 3]; n];
            let mut phi = vec![[0.0; 3]; n];
            let mut saturated = vec![[false; 6]; n];
            let mut flags = vec![0_u32; n];
            let [omega, omega_dot, w] = study.motion;
            let motion = SampledMotion::new(study.t_s, omega, omega_dot, w)?;
            sensors::deflection_angles_turned(
                block,
                Level::Full,
                &|time| motion.at(time),
                study.t_s,
                study.max_step_s,
                Start::SteadyState,
                turns,
                AngleSlices {
                    beta_rad: &mut beta,
                    phi_rad: &mut phi,
                    saturated: &mut saturated,
                    flags: &mut flags,
                },
            )?;
            (beta, phi)
        }
    };
    evaluation::apply_pickoff_errors(&run.pickoff, &mut beta, &mut phi, run.standard_normal)?;
    let times = study.truth.len();
    let mut series = Series(core::array::from_fn(|_| {
        Vec::with_capacity(study.levels.len() * times * 3)
    }));
    let capacity = Decimator::new(study.decimation).outputs_in(n) + 1;
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; capacity];
    let mut flags = vec![0_u32; capacity];
    for &level in &study.levels {
        let mut chain = AnglesComputer::with_field(
            &study.config,
            study.field.clone(),
            &run.computer_block,
            level,
            study.sample_interval_s,
        )?;
        let mut decimator = Decimator::new(study.decimation);
        let stopped = |error: strapdown_core::computer::RunError| {
            CoreError::at(
                format!("level {}, sample {}", level.name(), error.sample),
                error.error,
            )
        };
        let mut written = chain
            .run_angles(
                &mut decimator,
                study.t_s,
                &beta,
                &phi,
                &mut rows,
                &mut flags,
            )
            .map_err(stopped)?;
        written += chain
            .finish(&mut decimator, &mut rows[written..], &mut flags[written..])
            .map_err(stopped)?;
        if chain
            .computer()
            .write_final(&decimator, &mut rows[written])?
            .is_some()
        {
            written += 1;
        }
        if written != times {
            return Err(CoreError::at(
                format!("level {}", level.name()),
                evaluation::EvaluationError::LengthMismatch {
                    argument: "output rows",
                    len: written,
                    expected: times,
                },
            ));
        }
        for (index, (row, truth)) in rows.iter().zip(&study.truth).enumerate() {
            let StateErrors {
                attitude_error_rad,
                velocity_error_m_s,
                position_error_m,
            } = evaluation::state_errors(index, row, truth)?;
            series.0[0].extend(attitude_error_rad);
            series.0[1].extend(velocity_error_m_s);
            series.0[2].extend(position_error_m);
        }
    }
    Ok(series)
}

/// Runs `runs` (a list of `strapdown.montecarlo.RunInputs`) of the study `truth` (a
/// `strapdown.montecarlo.BatchTruth`) in a pool of `threads` threads. Returns per run a dict of
/// the error series (level, time, axis) by name and their final rows (level, axis).
#[pyfunction]
fn evaluate_runs<'py>(
    py: Python<'py>,
    truth: TruthAttributes<'py>,
    runs: Vec<RunAttributes<'py>>,
    threads: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if threads == 0 {
        return Err(invalid("threads must be an integer ≥ 1, got 0"));
    }
    if truth.decimation == 0 {
        return Err(invalid("decimation must be an integer ≥ 1, got 0"));
    }
    if !(truth.max_step_s.is_finite() && truth.max_step_s > 0.0) {
        return Err(invalid(format!(
            "max_step_s must be finite and > 0, got {}",
            truth.max_step_s
        )));
    }
    let t_s = column(&truth.t_s, "t_s")?;
    let omega = rows3(&truth.omega_b_rad_s, "omega_b_rad_s")?;
    let omega_dot = rows3(&truth.omega_dot_b_rad_s2, "omega_dot_b_rad_s2")?;
    let w = rows3(&truth.w_b_m_s2, "w_b_m_s2")?;
    let ideal_beta_rad = rows3(&truth.ideal_beta_rad, "ideal_beta_rad")?;
    let ideal_phi_rad = rows3(&truth.ideal_phi_rad, "ideal_phi_rad")?;
    let n = same_length(&[
        ("t_s", t_s.len()),
        ("omega_b_rad_s", omega.len()),
        ("omega_dot_b_rad_s2", omega_dot.len()),
        ("w_b_m_s2", w.len()),
        ("ideal_beta_rad", ideal_beta_rad.len()),
        ("ideal_phi_rad", ideal_phi_rad.len()),
    ])?;
    let levels = truth
        .levels
        .iter()
        .map(|name| level_named(name))
        .collect::<PyResult<Vec<_>>>()?;
    let states = true_states(&truth)?;
    let Config(config, field) = truth.config;
    SampledMotion::new(t_s, omega, omega_dot, w).map_err(CoreError::from)?;
    let study = Study {
        t_s,
        motion: [omega, omega_dot, w],
        ideal_beta_rad,
        ideal_phi_rad,
        truth: states,
        config,
        field,
        levels,
        decimation: truth.decimation,
        max_step_s: truth.max_step_s,
        sample_interval_s: compensation::sample_interval(t_s).map_err(CoreError::from)?,
    };
    let jobs = runs
        .iter()
        .enumerate()
        .map(|(index, run)| run_of(index, run, n))
        .collect::<PyResult<Vec<_>>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|error| invalid(format!("cannot start {threads} threads: {error}")))?;
    let results: Vec<Result<Series, CoreError>> = detached(py, || {
        pool.install(|| jobs.par_iter().map(|run| evaluate(&study, run)).collect())
    })?;
    let (levels, times) = (study.levels.len(), study.truth.len());
    results
        .into_iter()
        .enumerate()
        .map(|(index, result)| {
            let Series(series) =
                result.map_err(|error| CoreError::at(format!("runs[{index}]"), error))?;
            let dict = PyDict::new(py);
            for ((name, final_name), values) in SERIES.iter().zip(FINALS).zip(series) {
                let array = Array3::from_shape_vec((levels, times, 3), values)
                    .expect("each level gives a row of 3 per stored time");
                let last: Array2<f64> = array
                    .slice(numpy::ndarray::s![.., times - 1, ..])
                    .to_owned();
                dict.set_item(final_name, last.into_pyarray(py))?;
                dict.set_item(name, array.into_pyarray(py))?;
            }
            Ok(dict)
        })
        .collect()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(evaluate_runs, m)?)?;
    Ok(())
}
