//! The forward model of the sensor block (spec section 3) fed in chunks: `ForwardModel` holds the
//! `full` physics' integrator state and the few motion samples that the interpolation between
//! samples still needs, so that a run of any length is computed in bounded memory.
//!
//! The angles are bit for bit those of the one-shot `deflection_angles`: the motion between
//! samples is the same interpolant (`strapdown_core::sensors::SampledMotion`), built over a
//! window of the run that always holds the four samples the one-shot interpolant would use. A
//! reading at sample k needs the samples up to k + 2, so a chunk gives the readings of all but its
//! last three samples (more exactly: up to three samples lag); `finish` gives the rest, with the
//! run's end known (the interpolant's end intervals differ).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use strapdown_core::compensation::Level;
use strapdown_core::sensors::forward::MAX_SUB_STEPS;
use strapdown_core::sensors::{
    self, AngleSlices, SampledMotion, SensorBlock, SensorError, SensorSimulator, Start,
};

use crate::arrays::{column, rows3, rows3_to_numpy, same_length};
use crate::boundary::Block;
use crate::errors::{detached, invalid, CoreError};
use crate::sensors::{turns_argument, AnglesResult};

/// Samples kept before the next reading: the interval that ends at it starts one sample before,
/// and its interpolant reaches one sample further back.
const HISTORY: usize = 3;
/// Samples a reading waits for: its own interval's interpolant reaches two samples ahead, and
/// one more keeps the window's last interval (whose interpolant is clamped) out of use.
const LOOKAHEAD: usize = 3;
/// The steady-state start looks this far (s) past the first sample (`SensorSimulator::new`).
const START_LOOKAHEAD_S: f64 = 2e-4;

/// The readings given by one call, as owned rows.
#[derive(Default)]
struct Readings {
    beta_rad: Vec<[f64; 3]>,
    phi_rad: Vec<[f64; 3]>,
    saturated: Vec<[bool; 6]>,
    flags: Vec<u32>,
}

impl Readings {
    fn with_len(n: usize) -> Self {
        Self {
            beta_rad: vec![[0.0; 3]; n],
            phi_rad: vec![[0.0; 3]; n],
            saturated: vec![[false; 6]; n],
            flags: vec![0; n],
        }
    }

    fn into_numpy(self, py: Python<'_>) -> AnglesResult<'_> {
        let n = self.flags.len();
        let saturated = Array2::from_shape_vec((n, 6), self.saturated.into_flattened())
            .expect("n rows of 6 fill an (n, 6) array")
            .into_pyarray(py);
        (
            rows3_to_numpy(py, self.beta_rad),
            rows3_to_numpy(py, self.phi_rad),
            saturated,
            self.flags.into_pyarray(py),
        )
    }
}

/// A forward run of the sensor block fed the motion in chunks.
#[pyclass(module = "strapdown._core")]
struct ForwardModel {
    block: SensorBlock,
    /// Each element's misalignment (see `sensors::Turns`).
    turns: sensors::Turns,
    physics: Level,
    max_step_s: f64,
    start: Start,
    t_s: Vec<f64>,
    omega_b_rad_s: Vec<[f64; 3]>,
    omega_dot_b_rad_s2: Vec<[f64; 3]>,
    w_b_m_s2: Vec<[f64; 3]>,
    /// Index in the run of the first buffered sample.
    offset: usize,
    /// Index in the run of the next reading to give.
    next: usize,
    simulator: Option<SensorSimulator>,
    /// Time (s) of the run's first sample (the sub-step bound is over the whole run).
    first_t_s: f64,
    finished: bool,
}

impl ForwardModel {
    fn fed(&self) -> usize {
        self.offset + self.t_s.len()
    }

    /// The readings of samples `next..end` of the run (all buffered).
    fn readings_to(&mut self, end: usize) -> Result<Readings, CoreError> {
        let count = end.saturating_sub(self.next);
        let mut out = Readings::with_len(count);
        if count == 0 {
            return Ok(out);
        }
        let motion = SampledMotion::new(
            &self.t_s,
            &self.omega_b_rad_s,
            &self.omega_dot_b_rad_s2,
            &self.w_b_m_s2,
        )?;
        let at = |time: f64| motion.at(time);
        let first_local = self.next - self.offset;
        let times = &self.t_s[first_local..first_local + count];
        match self.physics {
            Level::Full => {
                for (index, &t) in times.iter().enumerate() {
                    let reading = match self.simulator.as_mut() {
                        Some(simulator) => {
                            if (t - self.first_t_s) / self.max_step_s > MAX_SUB_STEPS {
                                return Err(SensorError::BadArgument {
                                    argument: "max_step_s",
                                    requirement:
                                        "large enough for at most 1e8 sub-steps over the run",
                                    value: self.max_step_s,
                                    unit: "s",
                                }
                                .into());
                            }
                            simulator.advance_to(&at, t)
                        }
                        None => {
                            let mut simulator = SensorSimulator::new_turned(
                                &self.block,
                                &at,
                                t,
                                self.max_step_s,
                                self.start,
                                &self.turns,
                            )?;
                            let reading = simulator.reading();
                            self.simulator = Some(simulator);
                            self.first_t_s = t;
                            reading
                        }
                    };
                    out.beta_rad[index] = reading.beta_rad.into();
                    out.phi_rad[index] = reading.phi_rad.into();
                    out.saturated[index] = reading.saturated;
                    out.flags[index] = reading.flags;
                }
            }
            Level::Paper | Level::Naive => sensors::deflection_angles_turned(
                &self.block,
                self.physics,
                &at,
                times,
                self.max_step_s,
                self.start,
                &self.turns,
                AngleSlices {
                    beta_rad: &mut out.beta_rad,
                    phi_rad: &mut out.phi_rad,
                    saturated: &mut out.saturated,
                    flags: &mut out.flags,
                },
            )?,
        }
        let non_finite = |row: &[f64; 3]| row.iter().any(|x| !x.is_finite());
        if let Some(index) =
            (0..count).find(|&i| non_finite(&out.beta_rad[i]) || non_finite(&out.phi_rad[i]))
        {
            return Err(SensorError::NonFiniteAngle {
                index: self.next + index,
                t_s: times[index],
            }
            .into());
        }
        self.next = end;
        // Drop what no later reading needs.
        let keep_from = self.next.saturating_sub(HISTORY).max(self.offset);
        let drop = keep_from - self.offset;
        self.t_s.drain(..drop);
        self.omega_b_rad_s.drain(..drop);
        self.omega_dot_b_rad_s2.drain(..drop);
        self.w_b_m_s2.drain(..drop);
        self.offset = keep_from;
        Ok(out)
    }

    /// The end (exclusive) of the readings the buffered samples fix, the run's end not known.
    fn ready_end(&self) -> usize {
        let end = self.fed().saturating_sub(LOOKAHEAD);
        if self.physics == Level::Full && self.simulator.is_none() && end > self.next {
            // The first reading also looks START_LOOKAHEAD_S ahead: wait until the samples
            // past that instant are interior too.
            let first = self.t_s[self.next - self.offset];
            if self.t_s[end - self.offset] <= first + START_LOOKAHEAD_S {
                return self.next;
            }
        }
        end.max(self.next)
    }
}

#[pymethods]
impl ForwardModel {
    /// A forward run of `block` with `physics` (`"full"`, `"paper"`, `"naive"`), sub-steps of
    /// at most `max_step_s` (s), started at rest if `start_at_rest` (else on the slow manifold),
    /// each element feeling the motion turned by its entry of `turns` (6 entries, as for
    /// `deflection_angles`; None where aligned).
    #[new]
    fn new(
        block: Block,
        physics: &str,
        max_step_s: f64,
        start_at_rest: bool,
        turns: Vec<Option<[[f64; 3]; 3]>>,
    ) -> PyResult<Self> {
        let block = block.0;
        let turns = turns_argument(turns)?;
        let physics = Level::from_name(physics).ok_or_else(|| {
            invalid(format!(
                "physics must be one of 'naive', 'paper', 'full'; got {physics:?}"
            ))
        })?;
        if !(max_step_s.is_finite() && max_step_s > 0.0) {
            return Err(CoreError::from(SensorError::BadArgument {
                argument: "max_step_s",
                requirement: "> 0 and finite",
                value: max_step_s,
                unit: "s",
            })
            .into());
        }
        block.validate().map_err(CoreError::from)?;
        Ok(Self {
            block,
            turns,
            physics,
            max_step_s,
            start: if start_at_rest {
                Start::Rest
            } else {
                Start::SteadyState
            },
            t_s: Vec::new(),
            omega_b_rad_s: Vec::new(),
            omega_dot_b_rad_s2: Vec::new(),
            w_b_m_s2: Vec::new(),
            offset: 0,
            next: 0,
            simulator: None,
            first_t_s: 0.0,
            finished: false,
        })
    }

    /// Index in the run of the first reading the next call gives.
    #[getter]
    fn next_sample(&self) -> usize {
        self.next
    }

    /// Feeds the motion at `t_s` (N,), s, strictly increasing and after the samples fed before:
    /// `omega_b_rad_s`, `omega_dot_b_rad_s2`, `w_b_m_s2` (N, 3), body axes. Returns the readings
    /// (`beta_rad`, `phi_rad` (M, 3), `saturated` (M, 6), `flags` (M,)) of the samples from
    /// `next_sample` on that the samples so far fix; M may be less than N.
    fn feed<'py>(
        &mut self,
        py: Python<'py>,
        t_s: PyReadonlyArray1<'py, f64>,
        omega_b_rad_s: PyReadonlyArray2<'py, f64>,
        omega_dot_b_rad_s2: PyReadonlyArray2<'py, f64>,
        w_b_m_s2: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<AnglesResult<'py>> {
        if self.finished {
            return Err(invalid("this forward run is finished; start a new one"));
        }
        let times = column(&t_s, "t_s")?;
        let omega = rows3(&omega_b_rad_s, "omega_b_rad_s")?;
        let omega_dot = rows3(&omega_dot_b_rad_s2, "omega_dot_b_rad_s2")?;
        let w = rows3(&w_b_m_s2, "w_b_m_s2")?;
        same_length(&[
            ("t_s", times.len()),
            ("omega_b_rad_s", omega.len()),
            ("omega_dot_b_rad_s2", omega_dot.len()),
            ("w_b_m_s2", w.len()),
        ])?;
        let mut previous = self.t_s.last().copied();
        for (index, &t) in times.iter().enumerate() {
            if let Some(before) = previous {
                if t <= before {
                    return Err(CoreError::from(SensorError::NotIncreasing {
                        index: self.fed() + index,
                        t_s: t,
                        previous_s: before,
                    })
                    .into());
                }
            }
            previous = Some(t);
        }
        self.t_s.extend_from_slice(times);
        self.omega_b_rad_s.extend_from_slice(omega);
        self.omega_dot_b_rad_s2.extend_from_slice(omega_dot);
        self.w_b_m_s2.extend_from_slice(w);
        let end = self.ready_end();
        let readings = detached(py, || self.readings_to(end))??;
        Ok(readings.into_numpy(py))
    }

    /// Ends the run: the readings of the samples still waiting (the run's end is now known).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<AnglesResult<'py>> {
        if self.finished {
            return Err(invalid("this forward run is finished; start a new one"));
        }
        self.finished = true;
        let end = self.fed();
        let readings = detached(py, || self.readings_to(end))??;
        Ok(readings.into_numpy(py))
    }
}

/// Adds `ForwardModel` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ForwardModel>()
}
