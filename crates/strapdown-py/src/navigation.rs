//! Bindings of the navigation computer (blocks 3–7, and blocks 1–2 for angles in): a streaming
//! `Navigator` fed in chunks, and a batch of independent runs in parallel.
//!
//! Output rows are written into float64 arrays of shape (M, OUTPUT_WIDTH) and uint32 flags of
//! shape (M,) that the caller allocates (`Navigator.output_capacity` says how many rows a chunk
//! can give), so memory follows the decimated output. A run that stops (divergence, a sample that
//! cannot be compensated, a time stamp out of order) returns how many rows it wrote together with
//! the error's kind and message, so that the caller keeps the rows before it.

use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2};
use pyo3::exceptions::PyBaseException;
use pyo3::prelude::*;
use rayon::prelude::*;
use strapdown_core::attitude::{
    c_frd_ned_from_heading_pitch_roll, heading_pitch_roll_from_c_frd_ned, BodyAxes,
};
use strapdown_core::compensation::Level;
use strapdown_core::computer::{
    AnglesComputer, Decimator, IncrementComputer, NavigationComputer, NavigationConfig, OutputRow,
    RunError, BIAXIAL_ONLY_FIELDS, OUTPUT_FIELDS, OUTPUT_WIDTH,
};
use strapdown_core::earth::frames::m_ned_to_p;
use strapdown_core::flags;
use strapdown_core::navigation::NavigationError;
use strapdown_core::sensors::SensorBlock;
use strapdown_core::Mat3;

use crate::arrays::{column, rows3, same_length};
use crate::boundary::{Block, Config};
use crate::errors::{detached, invalid, run_stopped, CoreError};

/// (rows written, the exception the run stopped with, if it stopped).
type RunOutcome = (usize, Option<Py<PyBaseException>>);

/// The outcome of a run that stopped, if it did, at input sample `offset + error.sample` of the
/// run. `times` are the time stamps of the run's samples from `chunk_start` on (the chunk just
/// fed), which give the stopping sample's time when it is among them.
fn outcome(
    py: Python<'_>,
    result: Result<usize, RunError>,
    offset: usize,
    chunk_start: usize,
    times: &[f64],
) -> RunOutcome {
    match result {
        Ok(written) => (written, None),
        Err(error) => {
            let sample = offset + error.sample;
            let time_s = sample
                .checked_sub(chunk_start)
                .and_then(|index| times.get(index))
                .copied();
            (
                error.written,
                Some(run_stopped(py, &error.error, sample, time_s)),
            )
        }
    }
}

fn output_slices<'a>(
    rows: &'a mut PyReadwriteArray2<'_, f64>,
    flags: &'a mut PyReadwriteArray1<'_, u32>,
    needed: usize,
) -> PyResult<(&'a mut [OutputRow], &'a mut [u32])> {
    let rows = rows
        .as_slice_mut()
        .map_err(|_| invalid("rows must be a C-contiguous float64 array"))?;
    let flags = flags
        .as_slice_mut()
        .map_err(|_| invalid("flags must be a C-contiguous uint32 array"))?;
    let (rows, rest) = rows.as_chunks_mut::<OUTPUT_WIDTH>();
    if !rest.is_empty() || rows.len() < needed || flags.len() < needed {
        return Err(invalid(format!(
            "rows must have shape (M, {OUTPUT_WIDTH}) and flags (M,) with M ≥ {needed}"
        )));
    }
    Ok((rows, flags))
}

/// Boxed, both: the compensator's windows make the angles chain ten times the size of the
/// rates-in computer, and the box is allocated once per run.
enum Chain {
    Rates(Box<NavigationComputer>),
    Angles(Box<AnglesComputer>),
    Increments(Box<IncrementComputer>),
}

/// A streaming run: samples in by chunks, decimated rows out into caller-owned arrays.
#[pyclass(module = "strapdown._core")]
struct Navigator {
    chain: Chain,
    decimator: Decimator,
    /// Input samples fed so far (for the sample index of error messages).
    fed: usize,
}

/// Samples gathered from a log's columns per call of the chain: two blocks of 256 rows of 3 are
/// 12 KiB on the stack, within the L1 cache with the columns' lines being read.
const GATHER_BLOCK: usize = 256;

impl Navigator {
    /// The names of the two vector inputs of this chain, for messages.
    fn input_names(&self) -> (&'static str, &'static str) {
        match self.chain {
            Chain::Rates(_) => ("omega_b_rad_s", "w_b_m_s2"),
            Chain::Angles(_) => ("beta_rad", "phi_rad"),
            Chain::Increments(_) => ("dtheta_b_rad", "dv_b_m_s"),
        }
    }

    fn refuse_heights_with_angles(&self, heights: bool) -> PyResult<()> {
        if heights && matches!(self.chain, Chain::Angles(_)) {
            return Err(invalid(
                "height_m (vertical aiding) is taken with rates or increments in, not angles",
            ));
        }
        Ok(())
    }

    /// Counts a chunk of `n` samples in: returns (the offset that turns an error's sample into
    /// the run's, the index of the chunk's first sample). Rates- and increments-in errors count
    /// samples within the chunk, angles-in errors from the run's start.
    fn start_chunk(&mut self, n: usize) -> (usize, usize) {
        let chunk_start = self.fed;
        let offset = match self.chain {
            Chain::Rates(_) | Chain::Increments(_) => chunk_start,
            Chain::Angles(_) => 0,
        };
        self.fed += n;
        (offset, chunk_start)
    }
}

/// Runs one chain over samples given as rows.
#[allow(clippy::too_many_arguments)]
fn run_chain(
    chain: &mut Chain,
    decimator: &mut Decimator,
    times: &[f64],
    a: &[[f64; 3]],
    b: &[[f64; 3]],
    heights: Option<&[f64]>,
    out_rows: &mut [OutputRow],
    out_flags: &mut [u32],
) -> Result<usize, RunError> {
    match (chain, heights) {
        (Chain::Rates(computer), None) => {
            computer.run_rates(decimator, times, a, b, out_rows, out_flags)
        }
        (Chain::Rates(computer), Some(heights)) => {
            computer.run_rates_aided(decimator, times, a, b, heights, out_rows, out_flags)
        }
        (Chain::Angles(chain), _) => chain.run_angles(decimator, times, a, b, out_rows, out_flags),
        (Chain::Increments(computer), heights) => {
            computer.run_increments(decimator, times, a, b, heights, out_rows, out_flags)
        }
    }
}

/// Fills `a` and `b` with the rows `start..start + a.len()` of the six `sources` columns, each
/// value (x × scale) × factor with its column's `factors`. A product that overflows is refused
/// (the sample's index within the block, and the error naming input `names.0` or `names.1`):
/// the rates-in step would refuse it too, the angles-in compensation would not.
fn gather(
    sources: &[&[f64]; 6],
    factors: &[(f64, f64); 6],
    names: (&'static str, &'static str),
    start: usize,
    a: &mut [[f64; 3]],
    b: &mut [[f64; 3]],
) -> Result<(), (usize, NavigationError)> {
    for (k, (source, &(scale, factor))) in sources.iter().zip(factors).enumerate() {
        let rows = if k < 3 { &mut *a } else { &mut *b };
        let values = &source[start..start + rows.len()];
        for (row, &x) in rows.iter_mut().zip(values) {
            row[k % 3] = (x * scale) * factor;
        }
    }
    for (i, (x, y)) in a.iter().zip(b.iter()).enumerate() {
        if let Some(&value) = x.iter().chain(y).find(|v| !v.is_finite()) {
            let argument = if x.iter().any(|v| !v.is_finite()) {
                names.0
            } else {
                names.1
            };
            return Err((i, NavigationError::NonFinite { argument, value }));
        }
    }
    Ok(())
}

#[pymethods]
impl Navigator {
    /// A run configured by `config` that writes every `decimation`-th sample. With `angles` =
    /// (block, level, sample_interval_s) it takes deflection angles and chains the compensation;
    /// a block of `None` is the paper's (`SensorBlock::paper()`). With `increments` it takes
    /// angle and velocity increments (`IncrementComputer`).
    #[new]
    #[pyo3(signature = (config, decimation, angles=None, increments=false))]
    fn new(
        config: Config,
        decimation: usize,
        angles: Option<(Option<Block>, String, f64)>,
        increments: bool,
    ) -> PyResult<Self> {
        if decimation == 0 {
            return Err(invalid("decimation must be an integer ≥ 1, got 0"));
        }
        let Config(config, field) = config;
        let chain = match angles {
            None if increments => Chain::Increments(Box::new(
                IncrementComputer::new(&config).map_err(CoreError::from)?,
            )),
            None => Chain::Rates(Box::new(
                NavigationComputer::with_field(&config, field).map_err(CoreError::from)?,
            )),
            Some(_) if increments => {
                return Err(invalid("angles and increments are two inputs; give one"));
            }
            Some((block, level, sample_interval_s)) => {
                let level = Level::from_name(&level).ok_or_else(|| {
                    invalid(format!(
                        "level must be 'naive', 'paper' or 'full'; got {level:?}"
                    ))
                })?;
                let block = block.map_or_else(SensorBlock::paper, |b| b.0);
                let chain =
                    AnglesComputer::with_field(&config, field, &block, level, sample_interval_s)
                        .map_err(CoreError::from)?;
                Chain::Angles(Box::new(chain))
            }
        };
        Ok(Self {
            chain,
            decimator: Decimator::new(decimation),
            fed: 0,
        })
    }

    /// Rows that the next `samples` samples can give at most.
    fn output_capacity(&self, samples: usize) -> usize {
        match &self.chain {
            Chain::Increments(computer) => computer.outputs_in(&self.decimator, samples),
            _ => self.decimator.outputs_in(samples),
        }
    }

    /// Samples still inside the compensator, given out by `finish` (0 for rates in).
    #[getter]
    fn latency_samples(&self) -> usize {
        match &self.chain {
            Chain::Rates(_) | Chain::Increments(_) => 0,
            Chain::Angles(chain) => chain.compensator().latency_samples(),
        }
    }

    /// Increments in: the first row is held, waiting for the second (False otherwise).
    #[getter]
    fn pending(&self) -> bool {
        matches!(&self.chain, Chain::Increments(computer) if computer.is_pending())
    }

    /// Feeds samples `t_s` (N,), and (N, 3) arrays `first`, `second`: ω (rad/s) and W (m/s²) for
    /// rates in, β and φ (rad) for angles in, Δθ (rad) and Δv (m/s) for increments in. With
    /// vertical aiding, `height_m` (N,) gives a reference height per sample (rates and
    /// increments in). Writes rows into `rows`/`flags`.
    #[pyo3(signature = (t_s, first, second, rows, flags, height_m=None))]
    #[allow(clippy::too_many_arguments)]
    fn feed(
        &mut self,
        py: Python<'_>,
        t_s: PyReadonlyArray1<'_, f64>,
        first: PyReadonlyArray2<'_, f64>,
        second: PyReadonlyArray2<'_, f64>,
        mut rows: PyReadwriteArray2<'_, f64>,
        mut flags: PyReadwriteArray1<'_, u32>,
        height_m: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<RunOutcome> {
        let (first_name, second_name) = self.input_names();
        let times = column(&t_s, "t_s")?;
        let a = rows3(&first, first_name)?;
        let b = rows3(&second, second_name)?;
        let heights = match &height_m {
            Some(heights) => Some(column(heights, "height_m")?),
            None => None,
        };
        let n = same_length(&[
            ("t_s", times.len()),
            (first_name, a.len()),
            (second_name, b.len()),
            ("height_m", heights.map_or(times.len(), <[f64]>::len)),
        ])?;
        self.refuse_heights_with_angles(heights.is_some())?;
        let capacity = self.output_capacity(n);
        let (out_rows, out_flags) = output_slices(&mut rows, &mut flags, capacity)?;
        let (offset, chunk_start) = self.start_chunk(n);
        let (chain, decimator) = (&mut self.chain, &mut self.decimator);
        let result = detached(py, move || {
            run_chain(chain, decimator, times, a, b, heights, out_rows, out_flags)
        })?;
        Ok(outcome(py, result, offset, chunk_start, times))
    }

    /// `feed` with the two vector inputs given as columns, as a log holds them: `first` and
    /// `second` are three (N,) arrays each, in the order of the paper's body axes, and
    /// `factors` gives for each of the six columns (scale, signed unit factor); the sample is
    /// (value × scale) × factor, the two products a log's unit conversion makes in Python
    /// (one of them exact when its factor is 1, a sign flip exact either way). The columns are
    /// gathered block by block on the stack with the GIL released, so that a chunk of a log
    /// costs no (N, 3) copies.
    #[pyo3(signature = (t_s, first, second, factors, rows, flags, height_m=None))]
    #[allow(clippy::too_many_arguments)]
    fn feed_columns(
        &mut self,
        py: Python<'_>,
        t_s: PyReadonlyArray1<'_, f64>,
        first: [PyReadonlyArray1<'_, f64>; 3],
        second: [PyReadonlyArray1<'_, f64>; 3],
        factors: [(f64, f64); 6],
        mut rows: PyReadwriteArray2<'_, f64>,
        mut flags: PyReadwriteArray1<'_, u32>,
        height_m: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<RunOutcome> {
        let names = self.input_names();
        let (first_name, second_name) = names;
        let times = column(&t_s, "t_s")?;
        let mut sources: [&[f64]; 6] = [&[]; 6];
        let mut named: Vec<(String, usize)> = vec![("t_s".to_string(), times.len())];
        for (k, array) in first.iter().chain(&second).enumerate() {
            let name = if k < 3 { first_name } else { second_name };
            let name = format!("{name} column {}", k % 3);
            sources[k] = column(array, &name)?;
            named.push((name, sources[k].len()));
        }
        for (k, &(scale, factor)) in factors.iter().enumerate() {
            if !(scale.is_finite() && factor.is_finite()) {
                return Err(invalid(format!(
                    "factors[{k}] = ({scale}, {factor}): scale and factor must be finite"
                )));
            }
        }
        let heights = match &height_m {
            Some(heights) => Some(column(heights, "height_m")?),
            None => None,
        };
        if let Some(heights) = heights {
            named.push(("height_m".to_string(), heights.len()));
        }
        let lengths: Vec<(&str, usize)> = named.iter().map(|(s, n)| (s.as_str(), *n)).collect();
        let n = same_length(&lengths)?;
        self.refuse_heights_with_angles(heights.is_some())?;
        let capacity = self.output_capacity(n);
        let (out_rows, out_flags) = output_slices(&mut rows, &mut flags, capacity)?;
        let (offset, chunk_start) = self.start_chunk(n);
        let angles = matches!(self.chain, Chain::Angles(_));
        let (chain, decimator) = (&mut self.chain, &mut self.decimator);
        let result = detached(py, move || {
            let mut a = [[0.0; 3]; GATHER_BLOCK];
            let mut b = [[0.0; 3]; GATHER_BLOCK];
            let mut written = 0;
            for start in (0..n).step_by(GATHER_BLOCK) {
                let stop = n.min(start + GATHER_BLOCK);
                let len = stop - start;
                gather(
                    &sources,
                    &factors,
                    names,
                    start,
                    &mut a[..len],
                    &mut b[..len],
                )
                .map_err(|(sample, error)| RunError {
                    written,
                    sample: start + sample,
                    error,
                })?;
                let block_heights = heights.map(|h| &h[start..stop]);
                let (block_rows, block_flags) =
                    (&mut out_rows[written..], &mut out_flags[written..]);
                match run_chain(
                    chain,
                    decimator,
                    &times[start..stop],
                    &a[..len],
                    &b[..len],
                    block_heights,
                    block_rows,
                    block_flags,
                ) {
                    Ok(rows) => written += rows,
                    Err(error) => {
                        // Angles-in errors count samples from the run's start already.
                        let sample = if angles {
                            error.sample
                        } else {
                            start + error.sample
                        };
                        return Err(RunError {
                            written: written + error.written,
                            sample,
                            error: error.error,
                        });
                    }
                }
            }
            Ok(written)
        })?;
        Ok(outcome(py, result, offset, chunk_start, times))
    }

    /// The run's current state as one row into `rows`/`flags` if the decimation left the last
    /// sample fed out (so that the final state is always a row); returns the rows written, 0
    /// or 1. Changes nothing: more samples may follow.
    fn final_row(
        &self,
        mut rows: PyReadwriteArray2<'_, f64>,
        mut flags: PyReadwriteArray1<'_, u32>,
    ) -> PyResult<usize> {
        let (out_rows, out_flags) = output_slices(&mut rows, &mut flags, 1)?;
        let last = match &self.chain {
            Chain::Rates(computer) => computer.write_final(&self.decimator, &mut out_rows[0]),
            Chain::Angles(chain) => chain
                .computer()
                .write_final(&self.decimator, &mut out_rows[0]),
            Chain::Increments(computer) => computer.write_final(&self.decimator, &mut out_rows[0]),
        };
        match last.map_err(CoreError::from)? {
            Some(row_flags) => {
                out_flags[0] = row_flags;
                Ok(1)
            }
            None => Ok(0),
        }
    }

    /// After the last chunk: the samples still inside the compensator (angles in), written into
    /// `rows`/`flags` (at least `output_capacity(latency_samples)` rows).
    fn finish(
        &mut self,
        py: Python<'_>,
        mut rows: PyReadwriteArray2<'_, f64>,
        mut flags: PyReadwriteArray1<'_, u32>,
    ) -> PyResult<RunOutcome> {
        let latency = self.latency_samples();
        let (out_rows, out_flags) =
            output_slices(&mut rows, &mut flags, self.decimator.outputs_in(latency))?;
        let (chain, decimator) = (&mut self.chain, &mut self.decimator);
        let result = detached(py, move || match chain {
            Chain::Rates(_) | Chain::Increments(_) => Ok(0),
            Chain::Angles(chain) => chain.finish(decimator, out_rows, out_flags),
        })?;
        Ok(outcome(py, result, 0, self.fed, &[]))
    }
}

/// One output column: (name, width, units, frame, meaning).
type OutputField = (
    &'static str,
    usize,
    &'static str,
    &'static str,
    &'static str,
);

/// The output columns in row order: (name, width, units, frame, meaning).
#[pyfunction]
fn output_fields() -> Vec<OutputField> {
    OUTPUT_FIELDS.to_vec()
}

/// The 3×3 matrix (rows of the result) that maps components in the body axes `name` (`paper`,
/// `frd`, `flu`) to the paper's body axes.
#[pyfunction]
fn body_axes_matrix(name: &str) -> PyResult<[[f64; 3]; 3]> {
    let axes = BodyAxes::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = BodyAxes::ALL.iter().map(|a| a.name()).collect();
        invalid(format!("body_axes must be one of {names:?}, got {name:?}"))
    })?;
    Ok(rows_of(&axes.c_paper_body()))
}

fn rows_of(m: &Mat3) -> [[f64; 3]; 3] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// `C_FRD,NED` (rows) of heading, pitch, roll (rad; aerospace z-y-x).
#[pyfunction]
fn c_frd_ned(heading_rad: f64, pitch_rad: f64, roll_rad: f64) -> [[f64; 3]; 3] {
    rows_of(&c_frd_ned_from_heading_pitch_roll(
        heading_rad,
        pitch_rad,
        roll_rad,
    ))
}

/// (heading in [0, 2π), pitch, roll) (rad) of a `C_FRD,NED` given by rows.
#[pyfunction]
fn heading_pitch_roll(c_frd_ned: [[f64; 3]; 3]) -> (f64, f64, f64) {
    heading_pitch_roll_from_c_frd_ned(&Mat3::from_fn(|i, j| c_frd_ned[i][j]))
}

/// The matrix (rows) mapping NED components to ECEF (P) ones at geodetic latitude and longitude
/// (rad).
#[pyfunction]
fn c_ecef_ned(latitude_rad: f64, longitude_rad: f64) -> [[f64; 3]; 3] {
    rows_of(&m_ned_to_p(latitude_rad, longitude_rad))
}

/// Independent rates-in runs, in parallel threads: `runs` is a list of (t_s (N,), ω (N, 3),
/// W (N, 3)), `outputs` a list of (rows (M, OUTPUT_WIDTH), flags (M,)) with M the run's
/// capacity at `decimation`. Returns each run's outcome.
#[pyfunction]
fn navigate_batch(
    py: Python<'_>,
    config: Config,
    decimation: usize,
    runs: Vec<(
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray2<'_, f64>,
        PyReadonlyArray2<'_, f64>,
    )>,
    outputs: Vec<(PyReadwriteArray2<'_, f64>, PyReadwriteArray1<'_, u32>)>,
) -> PyResult<Vec<RunOutcome>> {
    if decimation == 0 {
        return Err(invalid("decimation must be an integer ≥ 1, got 0"));
    }
    if runs.len() != outputs.len() {
        return Err(invalid(format!(
            "{} runs but {} outputs; give one output per run",
            runs.len(),
            outputs.len()
        )));
    }
    let (config, field): (NavigationConfig, _) = (config.0, config.1);
    let computer = NavigationComputer::with_field(&config, field).map_err(CoreError::from)?;
    let mut outputs = outputs;
    let mut jobs = Vec::with_capacity(runs.len());
    for ((index, (t_s, omega, w)), (rows, flags)) in runs.iter().enumerate().zip(outputs.iter_mut())
    {
        let times = column(t_s, &format!("runs[{index}].t_s"))?;
        let omega = rows3(omega, &format!("runs[{index}].omega_b_rad_s"))?;
        let w = rows3(w, &format!("runs[{index}].w_b_m_s2"))?;
        let n = same_length(&[
            ("t_s", times.len()),
            ("omega_b_rad_s", omega.len()),
            ("w_b_m_s2", w.len()),
        ])?;
        // One row more than the decimation picks: the final state (`write_final`).
        let (out_rows, out_flags) =
            output_slices(rows, flags, Decimator::new(decimation).outputs_in(n) + 1)?;
        jobs.push((times, omega, w, out_rows, out_flags));
    }
    let times: Vec<&[f64]> = jobs.iter().map(|job| job.0).collect();
    let results: Vec<Result<usize, RunError>> = detached(py, move || {
        jobs.into_par_iter()
            .map(|(times, omega, w, out_rows, out_flags)| {
                let mut computer = computer.clone();
                let mut decimator = Decimator::new(decimation);
                computer
                    .run_rates(&mut decimator, times, omega, w, out_rows, out_flags)
                    .and_then(|written| {
                        let last = computer
                            .write_final(&decimator, &mut out_rows[written])
                            .map_err(|error| RunError {
                                written,
                                sample: times.len().saturating_sub(1),
                                error,
                            })?;
                        if let Some(row_flags) = last {
                            out_flags[written] = row_flags;
                            return Ok(written + 1);
                        }
                        Ok(written)
                    })
            })
            .collect()
    })?;
    Ok(results
        .into_iter()
        .zip(times)
        .map(|(result, times)| outcome(py, result, 0, 0, times))
        .collect())
}

/// The per-sample flag bits of `strapdown_core::flags`, by name.
const FLAGS: [(&str, u32); 9] = [
    ("SATURATED", flags::SATURATED),
    ("SINGULAR", flags::SINGULAR),
    ("NOT_CONVERGED", flags::NOT_CONVERGED),
    ("INVALID_INPUT", flags::INVALID_INPUT),
    ("FRICTION_BAND", flags::FRICTION_BAND),
    ("EDGE_WINDOW", flags::EDGE_WINDOW),
    ("UNSTABLE_PENDULUM", flags::UNSTABLE_PENDULUM),
    ("GIMBAL_LOCK", flags::GIMBAL_LOCK),
    ("DIVERGED", flags::DIVERGED),
];

/// The per-instrument bits of `strapdown_core::flags` (the word's `INSTRUMENT_BITS`), by name.
const INSTRUMENT_FLAGS: [(&str, u32); 9] = [
    ("GYRO_X_SATURATED", flags::GYRO_X_SATURATED),
    ("GYRO_Y_SATURATED", flags::GYRO_Y_SATURATED),
    ("GYRO_Z_SATURATED", flags::GYRO_Z_SATURATED),
    ("ACCEL_X_SATURATED", flags::ACCEL_X_SATURATED),
    ("ACCEL_Y_SATURATED", flags::ACCEL_Y_SATURATED),
    ("ACCEL_Z_SATURATED", flags::ACCEL_Z_SATURATED),
    ("ACCEL_X_STUCK", flags::ACCEL_X_STUCK),
    ("ACCEL_Y_STUCK", flags::ACCEL_Y_STUCK),
    ("ACCEL_Z_STUCK", flags::ACCEL_Z_STUCK),
];

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Navigator>()?;
    m.add_function(wrap_pyfunction!(output_fields, m)?)?;
    m.add_function(wrap_pyfunction!(body_axes_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(c_frd_ned, m)?)?;
    m.add_function(wrap_pyfunction!(heading_pitch_roll, m)?)?;
    m.add_function(wrap_pyfunction!(c_ecef_ned, m)?)?;
    m.add(
        "BODY_AXES",
        BodyAxes::ALL.iter().map(|a| a.name()).collect::<Vec<_>>(),
    )?;
    m.add("BIAXIAL_ONLY_FIELDS", BIAXIAL_ONLY_FIELDS.to_vec())?;
    m.add_function(wrap_pyfunction!(navigate_batch, m)?)?;
    m.add("OUTPUT_WIDTH", OUTPUT_WIDTH)?;
    m.add("FLAGS", FLAGS.to_vec())?;
    m.add("INSTRUMENT_FLAGS", INSTRUMENT_FLAGS.to_vec())?;
    m.add("INSTRUMENT_BITS", flags::INSTRUMENT_BITS)?;
    let defaults = NavigationConfig::default();
    m.add("DEFAULT_LAUNCH_LATITUDE_RAD", defaults.launch_latitude_rad)?;
    m.add("DEFAULT_GRAVITY_MODEL", defaults.gravity_model.name())?;
    m.add("DEFAULT_ATTITUDE_METHOD", defaults.attitude_method.name())?;
    m.add(
        "DEFAULT_LAUNCH_LONGITUDE_RAD",
        defaults.launch_longitude_rad,
    )?;
    Ok(())
}
