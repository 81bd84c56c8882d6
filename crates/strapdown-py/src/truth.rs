//! Bindings of the truth trajectories: one call samples a trajectory at every time of an array,
//! with the GIL released, and returns whole numpy arrays.
//!
//! The kind's parameters cross as a dict of floats whose keys carry their units; every key of the
//! kind is required (the Python layer fills in the defaults) and an unknown key is refused by name.

use std::collections::HashMap;

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use strapdown_core::attitude::c_ib_from_euler;

use strapdown_core::truth::{
    quaternion_near, sample_batch, Coning, Environment, Launch, Manoeuvre, ManoeuvreParameters,
    StaticPose, Trajectory, TruthBatch, TruthError, Waypoints,
};
use strapdown_core::Vec3;

use crate::arrays::{column, rows3};
use crate::boundary::{gravity_field, Shape, SiteArg};
use crate::earth::earth_rotation;
use crate::errors::{detached, invalid, CoreError};

type Rows<'py> = Bound<'py, PyArray2<f64>>;
type TruthArrays<'py> = (
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Rows<'py>,
    Bound<'py, PyArray1<u32>>,
);

fn truth_error(error: TruthError) -> PyErr {
    CoreError::from(error).into()
}

/// The kind's parameters by name, each read once; what is left over at the end is unknown.
struct Parameters {
    kind: String,
    values: HashMap<String, f64>,
}

impl Parameters {
    fn take(&mut self, key: &str) -> PyResult<f64> {
        self.values.remove(key).ok_or_else(|| {
            invalid(format!(
                "trajectory kind {:?} needs the parameter {key}",
                self.kind
            ))
        })
    }

    fn finish(self) -> PyResult<()> {
        let mut unknown: Vec<&String> = self.values.keys().collect();
        unknown.sort();
        match unknown.first() {
            None => Ok(()),
            Some(key) => Err(invalid(format!(
                "unknown parameter {key} for trajectory kind {:?}",
                self.kind
            ))),
        }
    }
}

fn environment(
    site: SiteArg,
    ellipsoid: Shape,
    gravity: (&str, Option<&str>, Option<usize>),
    earth_rate_rad_s: f64,
) -> PyResult<Environment> {
    let site = site.0.on(&ellipsoid.0)?;
    let (model, file, degree) = gravity;
    Ok(Environment {
        site,
        rotation: earth_rotation(earth_rate_rad_s)?,
        gravity: gravity_field(model, ellipsoid.0.a_axis_longitude_rad(), file, degree)?,
    })
}

fn built_in(kind: &str, mut parameters: Parameters) -> PyResult<Trajectory<'static>> {
    let trajectory = match kind {
        "static" => {
            let r_l_m = Vec3::new(
                parameters.take("r_l_x_m")?,
                parameters.take("r_l_y_m")?,
                parameters.take("r_l_z_m")?,
            );
            let euler_rad = [
                parameters.take("yaw_rad")?,
                parameters.take("pitch_rad")?,
                parameters.take("roll_rad")?,
            ];
            Trajectory::Static(StaticPose::new(r_l_m, euler_rad).map_err(truth_error)?)
        }
        "coning" => Trajectory::Coning(
            Coning::new(
                parameters.take("half_angle_rad")?,
                parameters.take("frequency_hz")?,
            )
            .map_err(truth_error)?,
        ),
        "launch" => Trajectory::Launch(
            Launch::new(parameters.take("azimuth_rad")?).map_err(truth_error)?,
        ),
        "manoeuvre" => {
            let values = ManoeuvreParameters {
                speed_m_s: parameters.take("speed_m_s")?,
                heading_rad: parameters.take("heading_rad")?,
                altitude_m: parameters.take("altitude_m")?,
                turn_amplitude_m: parameters.take("turn_amplitude_m")?,
                turn_period_s: parameters.take("turn_period_s")?,
                climb_amplitude_m: parameters.take("climb_amplitude_m")?,
                climb_period_s: parameters.take("climb_period_s")?,
                roll_start_s: parameters.take("roll_start_s")?,
                roll_duration_s: parameters.take("roll_duration_s")?,
            };
            Trajectory::Manoeuvre(Manoeuvre::new(&values).map_err(truth_error)?)
        }
        other => {
            return Err(invalid(format!(
                "kind must be one of 'static', 'coning', 'launch', 'manoeuvre', 'waypoints'; got {other:?}"
            )))
        }
    };
    parameters.finish()?;
    Ok(trajectory)
}

fn to_numpy<const W: usize>(py: Python<'_>, rows: Vec<[f64; W]>) -> Rows<'_> {
    let n = rows.len();
    Array2::from_shape_vec((n, W), rows.into_flattened())
        .expect("n rows of W fill an (n, W) array")
        .into_pyarray(py)
}

/// Samples a trajectory at the times `t_s` (N,) in seconds. `kind` is a built-in kind with its
/// `parameters`, or `"waypoints"` with the knots `waypoint_t_s` (K,), `waypoint_r_i_m` (K, 3) and
/// `waypoint_euler_rad` (K, 3). Returns (q_ib (N, 4), euler_rad (N, 3), omega_b_rad_s,
/// omega_dot_b_rad_s2, r_i_m, v_i_m_s, a_i_m_s2, w_b_m_s2 (each (N, 3)), flags (N,)).
#[pyfunction]
#[pyo3(signature = (kind, t_s, parameters, site, ellipsoid, gravity_model, earth_rate_rad_s, waypoint_t_s=None, waypoint_r_i_m=None, waypoint_euler_rad=None, gravity_file=None, gravity_degree=None))]
#[allow(clippy::too_many_arguments)]
fn truth_sample<'py>(
    py: Python<'py>,
    kind: &str,
    t_s: PyReadonlyArray1<'py, f64>,
    parameters: HashMap<String, f64>,
    site: SiteArg,
    ellipsoid: Shape,
    gravity_model: &str,
    earth_rate_rad_s: f64,
    waypoint_t_s: Option<PyReadonlyArray1<'py, f64>>,
    waypoint_r_i_m: Option<PyReadonlyArray2<'py, f64>>,
    waypoint_euler_rad: Option<PyReadonlyArray2<'py, f64>>,
    gravity_file: Option<String>,
    gravity_degree: Option<usize>,
) -> PyResult<TruthArrays<'py>> {
    let gravity = (gravity_model, gravity_file.as_deref(), gravity_degree);
    let environment = environment(site, ellipsoid, gravity, earth_rate_rad_s)?;
    let times = column(&t_s, "t_s")?;
    let parameters = Parameters {
        kind: kind.to_string(),
        values: parameters,
    };
    let knots = match (&waypoint_t_s, &waypoint_r_i_m, &waypoint_euler_rad) {
        (Some(t), Some(r), Some(e)) => Some((
            column(t, "waypoint_t_s")?,
            rows3(r, "waypoint_r_i_m")?,
            rows3(e, "waypoint_euler_rad")?,
        )),
        (None, None, None) => None,
        _ => {
            return Err(invalid(
                "waypoint_t_s, waypoint_r_i_m and waypoint_euler_rad go together",
            ))
        }
    };
    let trajectory = match (kind, knots) {
        ("waypoints", Some((t, r, e))) => {
            parameters.finish()?;
            Trajectory::Waypoints(Waypoints::new(t, r, e).map_err(truth_error)?)
        }
        ("waypoints", None) => {
            return Err(invalid("trajectory kind \"waypoints\" needs the knots"));
        }
        (_, Some(_)) => {
            return Err(invalid(format!(
                "knots are only for kind \"waypoints\", not {kind:?}"
            )))
        }
        (_, None) => built_in(kind, parameters)?,
    };
    let n = times.len();
    let mut q_ib = vec![[0.0; 4]; n];
    let mut rows: [Vec<[f64; 3]>; 7] = std::array::from_fn(|_| vec![[0.0; 3]; n]);
    let mut flags = vec![0u32; n];
    let result = detached(py, || {
        sample_batch(
            &trajectory,
            &environment,
            times,
            TruthBatch::from_rows(
                &mut q_ib,
                rows.each_mut().map(|row| row.as_mut_slice()),
                &mut flags,
            ),
        )
    })?;
    result.map_err(|(index, error)| CoreError::at(format!("t_s[{index}]"), error))?;
    let [euler, omega, omega_dot, r, v, a, w] = rows;
    Ok((
        to_numpy(py, q_ib),
        to_numpy(py, euler),
        to_numpy(py, omega),
        to_numpy(py, omega_dot),
        to_numpy(py, r),
        to_numpy(py, v),
        to_numpy(py, a),
        to_numpy(py, w),
        Array1::from_vec(flags).into_pyarray(py),
    ))
}

/// Quaternions q_ib (N, 4), (w, x, y, z) with rotation matrix C_IB and continuous sign, of the
/// Euler angles `euler_rad` (N, 3): yaw, pitch, roll in rad (spec section 1).
#[pyfunction]
fn quaternion_from_euler<'py>(
    py: Python<'py>,
    euler_rad: PyReadonlyArray2<'py, f64>,
) -> PyResult<Rows<'py>> {
    let rows = rows3(&euler_rad, "euler_rad")?;
    let quaternions = detached(py, || {
        let mut previous = [1.0, 0.0, 0.0, 0.0];
        rows.iter()
            .map(|&[yaw, pitch, roll]| {
                previous = quaternion_near(&c_ib_from_euler(yaw, pitch, roll), &previous);
                previous
            })
            .collect::<Vec<_>>()
    })?;
    Ok(to_numpy(py, quaternions))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(truth_sample, m)?)?;
    m.add_function(wrap_pyfunction!(quaternion_from_euler, m)?)?;
    Ok(())
}
