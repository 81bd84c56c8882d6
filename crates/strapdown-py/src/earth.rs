//! Bindings of the Earth model (blocks 5–7): gravity, planetocentric and geodetic coordinates,
//! launch-frame and Earth-rotation transforms, each vectorised over rows.
//!
//! An ellipsoid crosses the boundary as the tuple (a_m, b_m, c_m, a_axis_longitude_rad).

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use strapdown_core::earth::{
    EarthError, EarthRotation, Ellipsoid, Geodetic, GravityField, GravityModel, LaunchSite,
    Planetocentric,
};
use strapdown_core::Vec3;

use crate::arrays::{column, column_to_numpy, rows3, rows3_to_numpy, same_length};
use crate::errors::{detached, invalid};

pub(crate) type EllipsoidTuple = (f64, f64, f64, f64);
type LaunchSiteArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);
type Columns3<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn earth_error(error: EarthError) -> PyErr {
    invalid(error.to_string())
}

fn row_error((row, error): (usize, EarthError)) -> PyErr {
    invalid(format!("row {row}: {error}"))
}

pub(crate) fn to_ellipsoid(
    (a_m, b_m, c_m, a_axis_longitude_rad): EllipsoidTuple,
) -> PyResult<Ellipsoid> {
    Ellipsoid::triaxial(a_m, b_m, c_m, a_axis_longitude_rad).map_err(earth_error)
}

pub(crate) fn to_site(
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
) -> PyResult<LaunchSite> {
    LaunchSite::new(
        launch_latitude_rad,
        launch_longitude_rad,
        &to_ellipsoid(ellipsoid)?,
    )
    .map_err(earth_error)
}

/// The gravity model called `name`; `argument` names the parameter in the error.
pub(crate) fn gravity_model_named(argument: &str, name: &str) -> PyResult<GravityModel> {
    GravityModel::from_name(name).ok_or_else(|| {
        invalid(format!(
            "{argument} must be one of 'maccullagh', 'paper-printed', 'j2', 'central'; got {name:?}"
        ))
    })
}

/// Applies a fallible per-row computation to every row, stopping at the first failure.
fn map_rows<I, O, F>(inputs: &[I], compute: F) -> Result<Vec<O>, (usize, EarthError)>
where
    I: Sync,
    O: Send,
    F: Fn(&I) -> Result<O, EarthError>,
{
    inputs
        .iter()
        .enumerate()
        .map(|(row, input)| compute(input).map_err(|e| (row, e)))
        .collect()
}

fn split_columns(py: Python<'_>, rows: Vec<[f64; 3]>) -> Columns3<'_> {
    let mut columns = [
        Vec::with_capacity(rows.len()),
        Vec::with_capacity(rows.len()),
        Vec::with_capacity(rows.len()),
    ];
    for row in rows {
        for (column, value) in columns.iter_mut().zip(row) {
            column.push(value);
        }
    }
    let [first, second, third] = columns;
    (
        column_to_numpy(py, first),
        column_to_numpy(py, second),
        column_to_numpy(py, third),
    )
}

fn zip3(names: [&str; 3], arrays: [&PyReadonlyArray1<'_, f64>; 3]) -> PyResult<Vec<[f64; 3]>> {
    let [a, b, c] = [
        column(arrays[0], names[0])?,
        column(arrays[1], names[1])?,
        column(arrays[2], names[2])?,
    ];
    same_length(&[
        (names[0], a.len()),
        (names[1], b.len()),
        (names[2], c.len()),
    ])?;
    Ok(a.iter()
        .zip(b)
        .zip(c)
        .map(|((&x, &y), &z)| [x, y, z])
        .collect())
}

/// Validates an ellipsoid tuple; raises InvalidInputError naming the bad axis.
#[pyfunction]
fn check_ellipsoid(ellipsoid: EllipsoidTuple) -> PyResult<()> {
    to_ellipsoid(ellipsoid).map(|_| ())
}

/// Gravitation (N, 3) in m/s², planetocentric axes, at positions `r_p_m` (N, 3) in metres.
#[pyfunction]
fn gravity<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    model: &str,
    a_axis_longitude_rad: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let model = gravity_model_named("model", model)?;
    if !a_axis_longitude_rad.is_finite() {
        return Err(invalid(format!(
            "a_axis_longitude_rad must be finite, got {a_axis_longitude_rad}"
        )));
    }
    let rows = rows3(&r_p_m, "r_p_m")?;
    let field = GravityField::new(model, a_axis_longitude_rad);
    let result = detached(py, || {
        map_rows(rows, |r| {
            field
                .gravitation_p(&Vec3::from(*r))
                .map(|g| [g.x, g.y, g.z])
        })
    })?;
    Ok(rows3_to_numpy(py, result.map_err(row_error)?))
}

/// (latitude_rad, longitude_rad, height_m), each (N,), of positions `r_p_m` (N, 3) in metres:
/// geocentric latitude, east longitude and planetocentric height.
#[pyfunction]
fn planetocentric<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Columns3<'py>> {
    let ellipsoid = to_ellipsoid(ellipsoid)?;
    let rows = rows3(&r_p_m, "r_p_m")?;
    let result = detached(py, || {
        map_rows(rows, |r| {
            ellipsoid
                .planetocentric(&Vec3::from(*r))
                .map(|c| [c.latitude_rad, c.longitude_rad, c.height_m])
        })
    })?;
    Ok(split_columns(py, result.map_err(row_error)?))
}

/// Positions (N, 3) in metres, planetocentric axes, of planetocentric coordinates given as
/// (N,) arrays of geocentric latitude, east longitude (rad) and planetocentric height (m).
#[pyfunction]
fn from_planetocentric<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    height_m: PyReadonlyArray1<'py, f64>,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ellipsoid = to_ellipsoid(ellipsoid)?;
    let inputs = zip3(
        ["latitude_rad", "longitude_rad", "height_m"],
        [&latitude_rad, &longitude_rad, &height_m],
    )?;
    let result = detached(py, || {
        map_rows(&inputs, |&[latitude_rad, longitude_rad, height_m]| {
            ellipsoid
                .from_planetocentric(&Planetocentric {
                    latitude_rad,
                    longitude_rad,
                    height_m,
                })
                .map(|r| [r.x, r.y, r.z])
        })
    })?;
    Ok(rows3_to_numpy(py, result.map_err(row_error)?))
}

/// (latitude_rad, longitude_rad, height_m), each (N,), geodetic, of positions `r_p_m` (N, 3) in
/// metres. Biaxial ellipsoids only.
#[pyfunction]
fn geodetic<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Columns3<'py>> {
    let ellipsoid = to_ellipsoid(ellipsoid)?;
    let rows = rows3(&r_p_m, "r_p_m")?;
    let result = detached(py, || {
        map_rows(rows, |r| {
            ellipsoid
                .geodetic(&Vec3::from(*r))
                .map(|c| [c.latitude_rad, c.longitude_rad, c.height_m])
        })
    })?;
    Ok(split_columns(py, result.map_err(row_error)?))
}

/// Positions (N, 3) in metres, planetocentric axes, of geodetic latitude, east longitude (rad)
/// and height along the normal (m), each (N,). Biaxial ellipsoids only.
#[pyfunction]
fn from_geodetic<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    height_m: PyReadonlyArray1<'py, f64>,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ellipsoid = to_ellipsoid(ellipsoid)?;
    let inputs = zip3(
        ["latitude_rad", "longitude_rad", "height_m"],
        [&latitude_rad, &longitude_rad, &height_m],
    )?;
    let result = detached(py, || {
        map_rows(&inputs, |&[latitude_rad, longitude_rad, height_m]| {
            ellipsoid
                .from_geodetic(&Geodetic {
                    latitude_rad,
                    longitude_rad,
                    height_m,
                })
                .map(|r| [r.x, r.y, r.z])
        })
    })?;
    Ok(rows3_to_numpy(py, result.map_err(row_error)?))
}

/// Surface radius r_s (N,) in metres at geocentric latitudes and east longitudes (N,) in rad.
#[pyfunction]
fn surface_radius<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let ellipsoid = to_ellipsoid(ellipsoid)?;
    let latitudes = column(&latitude_rad, "latitude_rad")?;
    let longitudes = column(&longitude_rad, "longitude_rad")?;
    same_length(&[
        ("latitude_rad", latitudes.len()),
        ("longitude_rad", longitudes.len()),
    ])?;
    let radii = detached(py, || {
        latitudes
            .iter()
            .zip(longitudes)
            .map(|(&lat, &lon)| ellipsoid.surface_radius_m(lat, lon))
            .collect::<Vec<f64>>()
    })?;
    Ok(column_to_numpy(py, radii))
}

/// The launch site: (r_o_p_m (3,), m_lp (3, 3)) for a launch point at geocentric latitude and
/// east longitude (rad) on the ellipsoid's surface.
#[pyfunction]
fn launch_site<'py>(
    py: Python<'py>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
) -> PyResult<LaunchSiteArrays<'py>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let r_o = site.r_o_p_m;
    let m = site.m_lp;
    let rows = (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect();
    Ok((
        rows3_to_numpy(py, vec![[r_o.x, r_o.y, r_o.z]]),
        rows3_to_numpy(py, rows),
    ))
}

/// Planetocentric positions (N, 3) in metres of launch-frame coordinates `x_l_m` (N, 3) in
/// metres (north, up, east at the launch point).
#[pyfunction]
fn launch_to_planetocentric<'py>(
    py: Python<'py>,
    x_l_m: PyReadonlyArray2<'py, f64>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rows = rows3(&x_l_m, "x_l_m")?;
    let out = detached(py, || {
        rows.iter()
            .map(|x| site.launch_to_planetocentric(&Vec3::from(*x)).into())
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Launch-frame coordinates (N, 3) in metres of planetocentric positions `r_p_m` (N, 3) in metres.
#[pyfunction]
fn planetocentric_to_launch<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rows = rows3(&r_p_m, "r_p_m")?;
    let out = detached(py, || {
        rows.iter()
            .map(|r| site.planetocentric_to_launch(&Vec3::from(*r)).into())
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

pub(crate) fn earth_rotation(earth_rate_rad_s: f64) -> PyResult<EarthRotation> {
    if earth_rate_rad_s.is_finite() {
        Ok(EarthRotation {
            rate_rad_s: earth_rate_rad_s,
        })
    } else {
        Err(invalid(format!(
            "earth_rate_rad_s must be finite, got {earth_rate_rad_s}"
        )))
    }
}

/// Planetocentric positions (N, 3) in metres at times `t_s` (N,) of points with launch-centred
/// inertial coordinates `x_i_m` (N, 3) in metres, the Earth turning at `earth_rate_rad_s`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn inertial_to_planetocentric<'py>(
    py: Python<'py>,
    x_i_m: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    let rows = rows3(&x_i_m, "x_i_m")?;
    let times = column(&t_s, "t_s")?;
    same_length(&[("x_i_m", rows.len()), ("t_s", times.len())])?;
    let out = detached(py, || {
        rows.iter()
            .zip(times)
            .map(|(x, &t)| {
                rotation
                    .inertial_to_planetocentric(&site, &Vec3::from(*x), t)
                    .into()
            })
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Launch-centred inertial coordinates (N, 3) in metres of planetocentric positions `r_p_m`
/// (N, 3) in metres at times `t_s` (N,).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn planetocentric_to_inertial<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    let rows = rows3(&r_p_m, "r_p_m")?;
    let times = column(&t_s, "t_s")?;
    same_length(&[("r_p_m", rows.len()), ("t_s", times.len())])?;
    let out = detached(py, || {
        rows.iter()
            .zip(times)
            .map(|(r, &t)| {
                rotation
                    .planetocentric_to_inertial(&site, &Vec3::from(*r), t)
                    .into()
            })
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Earth-relative velocities (N, 3) in m/s, planetocentric axes, at times `t_s` (N,) of points
/// with inertial positions `x_i_m` (N, 3, m) and inertial velocities `v_i_m_s` (N, 3, m/s).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn earth_relative_velocity<'py>(
    py: Python<'py>,
    x_i_m: PyReadonlyArray2<'py, f64>,
    v_i_m_s: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    let positions = rows3(&x_i_m, "x_i_m")?;
    let velocities = rows3(&v_i_m_s, "v_i_m_s")?;
    let times = column(&t_s, "t_s")?;
    same_length(&[
        ("x_i_m", positions.len()),
        ("v_i_m_s", velocities.len()),
        ("t_s", times.len()),
    ])?;
    let out = detached(py, || {
        positions
            .iter()
            .zip(velocities)
            .zip(times)
            .map(|((x, v), &t)| {
                rotation
                    .earth_relative_velocity_p_m_s(&site, &Vec3::from(*x), &Vec3::from(*v), t)
                    .into()
            })
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Inertial velocity (3,) in m/s of a point at rest on the ground at launch-frame position
/// `x_l_m` (3,) at t = 0.
#[pyfunction]
fn ground_velocity<'py>(
    py: Python<'py>,
    x_l_m: [f64; 3],
    launch_latitude_rad: f64,
    launch_longitude_rad: f64,
    ellipsoid: EllipsoidTuple,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = to_site(launch_latitude_rad, launch_longitude_rad, ellipsoid)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    if let Some(bad) = x_l_m.iter().find(|x| !x.is_finite()) {
        return Err(invalid(format!("x_l_m must be finite, got {bad}")));
    }
    let v = rotation.ground_velocity_i_m_s(&site, &Vec3::from(x_l_m));
    Ok(rows3_to_numpy(py, vec![v.into()]))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_ellipsoid, m)?)?;
    m.add_function(wrap_pyfunction!(gravity, m)?)?;
    m.add_function(wrap_pyfunction!(planetocentric, m)?)?;
    m.add_function(wrap_pyfunction!(from_planetocentric, m)?)?;
    m.add_function(wrap_pyfunction!(geodetic, m)?)?;
    m.add_function(wrap_pyfunction!(from_geodetic, m)?)?;
    m.add_function(wrap_pyfunction!(surface_radius, m)?)?;
    m.add_function(wrap_pyfunction!(launch_site, m)?)?;
    m.add_function(wrap_pyfunction!(launch_to_planetocentric, m)?)?;
    m.add_function(wrap_pyfunction!(planetocentric_to_launch, m)?)?;
    m.add_function(wrap_pyfunction!(inertial_to_planetocentric, m)?)?;
    m.add_function(wrap_pyfunction!(planetocentric_to_inertial, m)?)?;
    m.add_function(wrap_pyfunction!(earth_relative_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(ground_velocity, m)?)?;
    Ok(())
}
