//! Bindings of the Earth model (blocks 5–7): gravity, planetocentric and geodetic coordinates,
//! launch-frame and Earth-rotation transforms, each vectorised over rows.
//!
//! An ellipsoid and a launch site cross the boundary as objects read by attribute
//! ([`crate::boundary::Shape`], [`crate::boundary::SiteArg`]).

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use strapdown_core::earth::{EarthError, EarthRotation, Geodetic, LaunchSite, Planetocentric};
use strapdown_core::Vec3;

use crate::arrays::{column, column_to_numpy, rows3, rows3_to_numpy, same_length};
use crate::boundary::{gravity_field, gravity_model_named, read_harmonics, Shape, SiteArg};
use crate::errors::{detached, invalid, CoreError};

type LaunchSiteArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);
type Columns3<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn row_error((row, error): (usize, EarthError)) -> PyErr {
    CoreError::at(format!("row {row}"), error).into()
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

/// Validates an ellipsoid (read by attribute); raises InvalidInputError naming the bad axis.
#[pyfunction]
fn check_ellipsoid(ellipsoid: Shape) {
    let _ = ellipsoid;
}

/// Gravitation (N, 3) in m/s², planetocentric axes, at positions `r_p_m` (N, 3) in metres; for
/// `spherical-harmonics` the coefficients of `gravity_file` to `gravity_degree`.
#[pyfunction]
#[pyo3(signature = (r_p_m, model, a_axis_longitude_rad, gravity_file=None, gravity_degree=None))]
fn gravity<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    model: &str,
    a_axis_longitude_rad: f64,
    gravity_file: Option<String>,
    gravity_degree: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    gravity_model_named("model", model)?;
    if !a_axis_longitude_rad.is_finite() {
        return Err(invalid(format!(
            "a_axis_longitude_rad must be finite, got {a_axis_longitude_rad}"
        )));
    }
    let rows = rows3(&r_p_m, "r_p_m")?;
    let field = gravity_field(
        model,
        a_axis_longitude_rad,
        gravity_file.as_deref(),
        gravity_degree,
    )?;
    let result = detached(py, || {
        map_rows(rows, |r| {
            field
                .gravitation_p(&Vec3::from(*r))
                .map(|g| [g.x, g.y, g.z])
        })
    })?;
    Ok(rows3_to_numpy(py, result.map_err(row_error)?))
}

/// Three (N,) coordinate columns of the positions `r_p_m` (N, 3), one `convert` per row.
fn coordinates_of_rows<'py, F>(
    py: Python<'py>,
    r_p_m: &PyReadonlyArray2<'py, f64>,
    convert: F,
) -> PyResult<Columns3<'py>>
where
    F: Fn(&Vec3) -> Result<[f64; 3], EarthError> + Send + Sync,
{
    let rows = rows3(r_p_m, "r_p_m")?;
    let result = detached(py, || map_rows(rows, |r| convert(&Vec3::from(*r))))?;
    Ok(split_columns(py, result.map_err(row_error)?))
}

/// Positions (N, 3) of (latitude_rad, longitude_rad, height_m) columns, one `convert` per row.
fn positions_of_coordinates<'py, F>(
    py: Python<'py>,
    latitude_rad: &PyReadonlyArray1<'py, f64>,
    longitude_rad: &PyReadonlyArray1<'py, f64>,
    height_m: &PyReadonlyArray1<'py, f64>,
    convert: F,
) -> PyResult<Bound<'py, PyArray2<f64>>>
where
    F: Fn([f64; 3]) -> Result<Vec3, EarthError> + Send + Sync,
{
    let inputs = zip3(
        ["latitude_rad", "longitude_rad", "height_m"],
        [latitude_rad, longitude_rad, height_m],
    )?;
    let result = detached(py, || {
        map_rows(&inputs, |row| convert(*row).map(|r| [r.x, r.y, r.z]))
    })?;
    Ok(rows3_to_numpy(py, result.map_err(row_error)?))
}

/// (latitude_rad, longitude_rad, height_m), each (N,), of positions `r_p_m` (N, 3) in metres:
/// geocentric latitude, east longitude and planetocentric height.
#[pyfunction]
fn planetocentric<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    ellipsoid: Shape,
) -> PyResult<Columns3<'py>> {
    let ellipsoid = ellipsoid.0;
    coordinates_of_rows(py, &r_p_m, |r| {
        ellipsoid
            .planetocentric(r)
            .map(|c| [c.latitude_rad, c.longitude_rad, c.height_m])
    })
}

/// Positions (N, 3) in metres, planetocentric axes, of planetocentric coordinates given as
/// (N,) arrays of geocentric latitude, east longitude (rad) and planetocentric height (m).
#[pyfunction]
fn from_planetocentric<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    height_m: PyReadonlyArray1<'py, f64>,
    ellipsoid: Shape,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ellipsoid = ellipsoid.0;
    positions_of_coordinates(
        py,
        &latitude_rad,
        &longitude_rad,
        &height_m,
        |[latitude_rad, longitude_rad, height_m]| {
            ellipsoid.from_planetocentric(&Planetocentric {
                latitude_rad,
                longitude_rad,
                height_m,
            })
        },
    )
}

/// (latitude_rad, longitude_rad, height_m), each (N,), geodetic, of positions `r_p_m` (N, 3) in
/// metres. Biaxial ellipsoids only.
#[pyfunction]
fn geodetic<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    ellipsoid: Shape,
) -> PyResult<Columns3<'py>> {
    let ellipsoid = ellipsoid.0;
    coordinates_of_rows(py, &r_p_m, |r| {
        ellipsoid
            .geodetic(r)
            .map(|c| [c.latitude_rad, c.longitude_rad, c.height_m])
    })
}

/// Positions (N, 3) in metres, planetocentric axes, of geodetic latitude, east longitude (rad)
/// and height along the normal (m), each (N,). Biaxial ellipsoids only.
#[pyfunction]
fn from_geodetic<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    height_m: PyReadonlyArray1<'py, f64>,
    ellipsoid: Shape,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ellipsoid = ellipsoid.0;
    positions_of_coordinates(
        py,
        &latitude_rad,
        &longitude_rad,
        &height_m,
        |[latitude_rad, longitude_rad, height_m]| {
            ellipsoid.from_geodetic(&Geodetic {
                latitude_rad,
                longitude_rad,
                height_m,
            })
        },
    )
}

/// Surface radius r_s (N,) in metres at geocentric latitudes and east longitudes (N,) in rad.
#[pyfunction]
fn surface_radius<'py>(
    py: Python<'py>,
    latitude_rad: PyReadonlyArray1<'py, f64>,
    longitude_rad: PyReadonlyArray1<'py, f64>,
    ellipsoid: Shape,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let ellipsoid = ellipsoid.0;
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
    site: SiteArg,
    ellipsoid: Shape,
) -> PyResult<LaunchSiteArrays<'py>> {
    let site = site.0.on(&ellipsoid.0)?;
    let r_o = site.r_o_p_m;
    let m = site.m_lp;
    let rows = (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect();
    Ok((
        rows3_to_numpy(py, vec![[r_o.x, r_o.y, r_o.z]]),
        rows3_to_numpy(py, rows),
    ))
}

/// Applies a launch-frame transform to every row of `rows` (named `name` in errors).
fn transform_with_site<'py>(
    py: Python<'py>,
    name: &str,
    rows: PyReadonlyArray2<'py, f64>,
    site: LaunchSite,
    transform: fn(&LaunchSite, &Vec3) -> Vec3,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = rows3(&rows, name)?;
    let out = detached(py, || {
        rows.iter()
            .map(|row| transform(&site, &Vec3::from(*row)).into())
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Planetocentric positions (N, 3) in metres of launch-frame coordinates `r_l_m` (N, 3) in
/// metres (north, up, east at the launch point).
#[pyfunction]
fn launch_to_planetocentric<'py>(
    py: Python<'py>,
    r_l_m: PyReadonlyArray2<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = site.0.on(&ellipsoid.0)?;
    transform_with_site(
        py,
        "r_l_m",
        r_l_m,
        site,
        LaunchSite::launch_to_planetocentric,
    )
}

/// Launch-frame coordinates (N, 3) in metres of planetocentric positions `r_p_m` (N, 3) in metres.
#[pyfunction]
fn planetocentric_to_launch<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = site.0.on(&ellipsoid.0)?;
    transform_with_site(
        py,
        "r_p_m",
        r_p_m,
        site,
        LaunchSite::planetocentric_to_launch,
    )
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

/// Applies a time-dependent frame transform of the Earth's rotation to every row of `rows`
/// (named `name` in errors) at the matching time of `t_s`.
#[allow(clippy::too_many_arguments)]
fn transform_with_rotation<'py>(
    py: Python<'py>,
    name: &str,
    rows: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
    earth_rate_rad_s: f64,
    transform: fn(&EarthRotation, &LaunchSite, &Vec3, f64) -> Vec3,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = site.0.on(&ellipsoid.0)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    let rows = rows3(&rows, name)?;
    let times = column(&t_s, "t_s")?;
    same_length(&[(name, rows.len()), ("t_s", times.len())])?;
    let out = detached(py, || {
        rows.iter()
            .zip(times)
            .map(|(row, &t)| transform(&rotation, &site, &Vec3::from(*row), t).into())
            .collect()
    })?;
    Ok(rows3_to_numpy(py, out))
}

/// Planetocentric positions (N, 3) in metres at times `t_s` (N,) of points with launch-centred
/// inertial coordinates `r_i_m` (N, 3) in metres, the Earth turning at `earth_rate_rad_s`.
#[pyfunction]
fn inertial_to_planetocentric<'py>(
    py: Python<'py>,
    r_i_m: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    transform_with_rotation(
        py,
        "r_i_m",
        r_i_m,
        t_s,
        site,
        ellipsoid,
        earth_rate_rad_s,
        EarthRotation::inertial_to_planetocentric,
    )
}

/// Launch-centred inertial coordinates (N, 3) in metres of planetocentric positions `r_p_m`
/// (N, 3) in metres at times `t_s` (N,).
#[pyfunction]
fn planetocentric_to_inertial<'py>(
    py: Python<'py>,
    r_p_m: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    transform_with_rotation(
        py,
        "r_p_m",
        r_p_m,
        t_s,
        site,
        ellipsoid,
        earth_rate_rad_s,
        EarthRotation::planetocentric_to_inertial,
    )
}

/// Earth-relative velocities (N, 3) in m/s, planetocentric axes, at times `t_s` (N,) of points
/// with inertial positions `r_i_m` (N, 3, m) and inertial velocities `v_i_m_s` (N, 3, m/s).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn earth_relative_velocity<'py>(
    py: Python<'py>,
    r_i_m: PyReadonlyArray2<'py, f64>,
    v_i_m_s: PyReadonlyArray2<'py, f64>,
    t_s: PyReadonlyArray1<'py, f64>,
    site: SiteArg,
    ellipsoid: Shape,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = site.0.on(&ellipsoid.0)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    let positions = rows3(&r_i_m, "r_i_m")?;
    let velocities = rows3(&v_i_m_s, "v_i_m_s")?;
    let times = column(&t_s, "t_s")?;
    same_length(&[
        ("r_i_m", positions.len()),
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
/// `r_l_m` (3,) at t = 0.
#[pyfunction]
fn ground_velocity<'py>(
    py: Python<'py>,
    r_l_m: [f64; 3],
    site: SiteArg,
    ellipsoid: Shape,
    earth_rate_rad_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let site = site.0.on(&ellipsoid.0)?;
    let rotation = earth_rotation(earth_rate_rad_s)?;
    if let Some(bad) = r_l_m.iter().find(|x| !x.is_finite()) {
        return Err(invalid(format!("r_l_m must be finite, got {bad}")));
    }
    let v = rotation.ground_velocity_i_m_s(&site, &Vec3::from(r_l_m));
    Ok(rows3_to_numpy(py, vec![v.into()]))
}

/// (GM m³/s², reference radius m (NaN if none), rotation rate rad/s) of gravity model `model`
/// (with `gravity_file`, `gravity_degree` for `spherical-harmonics`).
#[pyfunction]
#[pyo3(signature = (model, gravity_file=None, gravity_degree=None))]
fn gravity_constants(
    model: &str,
    gravity_file: Option<String>,
    gravity_degree: Option<usize>,
) -> PyResult<(f64, f64, f64)> {
    let field = gravity_field(model, 0.0, gravity_file.as_deref(), gravity_degree)?;
    let constants = field.constants();
    Ok((
        constants.gm_m3_s2,
        constants.radius_m,
        constants.earth_rate_rad_s,
    ))
}

/// The header of an ICGEM `.gfc` file read to `degree`: (modelname, GM m³/s², radius m,
/// max_degree, degree read, tide_system). Raises InvalidInputError naming the line of a fault.
#[pyfunction]
#[pyo3(signature = (path, degree=None))]
fn read_gravity_file(
    path: &str,
    degree: Option<usize>,
) -> PyResult<(String, f64, f64, usize, usize, String)> {
    let harmonics = read_harmonics(path, degree)?;
    Ok((
        harmonics.model_name.clone(),
        harmonics.gm_m3_s2,
        harmonics.radius_m,
        harmonics.max_degree,
        harmonics.degree,
        harmonics.tide_system.clone(),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_ellipsoid, m)?)?;
    m.add_function(wrap_pyfunction!(gravity, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_constants, m)?)?;
    m.add_function(wrap_pyfunction!(read_gravity_file, m)?)?;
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
    m.add("EARTH_RATE_RAD_S", strapdown_core::earth::EARTH_RATE_RAD_S)?;
    Ok(())
}
