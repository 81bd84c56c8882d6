//! The parameter sets that cross the boundary, read from Python objects by attribute name (no
//! positional tuples): the sensor block and its instruments, the ellipsoid, the launch site and
//! the navigation configuration.
//!
//! An instrument is read through the core's parameter table ([`Gyro::PARAMETERS`],
//! [`Accelerometer::PARAMETERS`]): the binding never spells a field, so adding one to the core's
//! `instrument!` table is all the Rust side needs.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use strapdown_core::attitude::AttitudeMethod;
use strapdown_core::computer::NavigationConfig;

use strapdown_core::earth::{
    EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite, SphericalHarmonics,
};
use strapdown_core::sensors::{Accelerometer, Gyro, Parameter, SensorBlock};
use strapdown_core::Vec3;

use crate::errors::{invalid, CoreError};

/// The `N` parameters of one instrument, read by name from the attributes of `obj`.
fn instrument_values<const N: usize>(
    obj: &Bound<'_, PyAny>,
    parameters: &[Parameter; N],
    context: &str,
) -> PyResult<[f64; N]> {
    let mut values = [0.0; N];
    for (value, parameter) in values.iter_mut().zip(parameters) {
        *value = obj
            .getattr(parameter.name)
            .and_then(|v| v.extract::<f64>())
            .map_err(|e| {
                invalid(format!(
                    "{context}.{} must be a number ({}): {e}",
                    parameter.name, parameter.unit
                ))
            })?;
    }
    Ok(values)
}

/// The three instruments in the sequence attribute `name` of `obj`.
fn three<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<[Bound<'py, PyAny>; 3]> {
    let items: Vec<Bound<'py, PyAny>> = obj
        .getattr(name)
        .and_then(|v| v.extract())
        .map_err(|e| invalid(format!("{name} must be a sequence of 3 instruments: {e}")))?;
    <[Bound<'py, PyAny>; 3]>::try_from(items).map_err(|items| {
        invalid(format!(
            "{name} must hold 3 instruments, got {}",
            items.len()
        ))
    })
}

/// A validated sensor block, read from an object with `gyros` and `accelerometers` (each three
/// objects with the instrument's parameters as attributes), e.g. `strapdown.sensors.SensorBlock`.
pub struct Block(pub SensorBlock);

impl<'a, 'py> FromPyObject<'a, 'py> for Block {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let obj = obj.to_owned();
        let mut gyros = [Gyro::from_values([0.0; 6]); 3];
        for (index, (gyro, item)) in gyros.iter_mut().zip(three(&obj, "gyros")?).enumerate() {
            let context = format!("gyros[{index}]");
            *gyro = Gyro::from_values(instrument_values(&item, &Gyro::PARAMETERS, &context)?);
        }
        let mut accelerometers = [Accelerometer::from_values([0.0; 8]); 3];
        for (index, (a, item)) in accelerometers
            .iter_mut()
            .zip(three(&obj, "accelerometers")?)
            .enumerate()
        {
            let context = format!("accelerometers[{index}]");
            *a = Accelerometer::from_values(instrument_values(
                &item,
                &Accelerometer::PARAMETERS,
                &context,
            )?);
        }
        let block = SensorBlock {
            gyros,
            accelerometers,
        };
        block.validate().map_err(CoreError::from)?;
        Ok(Self(block))
    }
}

/// One instrument as a dict `{parameter name: value}`, keyed by the core's table.
pub fn instrument_dict<'py>(
    py: Python<'py>,
    parameters: &[Parameter],
    values: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (parameter, value) in parameters.iter().zip(values) {
        dict.set_item(parameter.name, value)?;
    }
    Ok(dict)
}

/// A triaxial ellipsoid read from the attributes `a_m`, `b_m`, `c_m`, `a_axis_longitude_rad`
/// (`strapdown.earth.Ellipsoid`).
#[derive(FromPyObject)]
struct EllipsoidAttributes {
    #[pyo3(attribute)]
    a_m: f64,
    #[pyo3(attribute)]
    b_m: f64,
    #[pyo3(attribute)]
    c_m: f64,
    #[pyo3(attribute)]
    a_axis_longitude_rad: f64,
}

/// A validated ellipsoid.
pub struct Shape(pub Ellipsoid);

impl<'a, 'py> FromPyObject<'a, 'py> for Shape {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let e: EllipsoidAttributes = obj.extract()?;
        let shape = Ellipsoid::triaxial(e.a_m, e.b_m, e.c_m, e.a_axis_longitude_rad)
            .map_err(CoreError::from)?;
        Ok(Self(shape))
    }
}

/// A launch point read from the attributes `latitude_rad`, `longitude_rad` and `latitude_kind`
/// (`strapdown.earth.LaunchSite`). Only planetocentric latitudes exist today; another kind is
/// refused by name so that a later geodetic site cannot be read as planetocentric.
#[derive(FromPyObject, Clone, Copy)]
pub struct Site {
    #[pyo3(attribute)]
    pub latitude_rad: f64,
    #[pyo3(attribute)]
    pub longitude_rad: f64,
}

impl Site {
    fn read(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let kind: String = obj.getattr("latitude_kind")?.extract()?;
        if kind != "planetocentric" {
            return Err(invalid(format!(
                "launch_site.latitude_kind must be 'planetocentric', got {kind:?}"
            )));
        }
        obj.extract()
    }

    /// The core's launch site on `shape`.
    pub fn on(self, shape: &Ellipsoid) -> PyResult<LaunchSite> {
        Ok(
            LaunchSite::new(self.latitude_rad, self.longitude_rad, shape)
                .map_err(CoreError::from)?,
        )
    }
}

/// A launch site argument.
pub struct SiteArg(pub Site);

impl<'a, 'py> FromPyObject<'a, 'py> for SiteArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Site::read(&obj.to_owned()).map(Self)
    }
}

/// The gravity model called `name`; `argument` names the parameter in the error.
pub fn gravity_model_named(argument: &str, name: &str) -> PyResult<GravityModel> {
    GravityModel::from_name(name).ok_or_else(|| {
        let names: Vec<String> = GravityModel::ALL
            .iter()
            .map(|model| format!("'{}'", model.name()))
            .collect();
        invalid(format!(
            "{argument} must be one of {}; got {name:?}",
            names.join(", ")
        ))
    })
}

/// The spherical harmonics of the ICGEM `.gfc` file at `path`, to degree and order `degree`
/// (the file's max_degree if `None`). A file that cannot be read or parsed raises
/// InvalidInputError naming the path and the line.
pub fn read_harmonics(path: &str, degree: Option<usize>) -> PyResult<Arc<SphericalHarmonics>> {
    let bytes = std::fs::read(path)
        .map_err(|error| invalid(format!("gravity_file {path:?} cannot be read: {error}")))?;
    let text = std::str::from_utf8(&bytes).map_err(|error| {
        invalid(format!(
            "gravity_file {path:?} is not UTF-8 text (invalid byte at offset {})",
            error.valid_up_to()
        ))
    })?;
    SphericalHarmonics::from_gfc(text, degree)
        .map(Arc::new)
        .map_err(|error| invalid(format!("gravity_file {path:?}: {error}")))
}

/// The field of gravity model `name` (its a-axis at `a_axis_longitude_rad`), with the
/// coefficients of `gravity_file` to `gravity_degree` for `spherical-harmonics`; the file and
/// degree are refused for the other models, and required for that one.
pub fn gravity_field(
    name: &str,
    a_axis_longitude_rad: f64,
    gravity_file: Option<&str>,
    gravity_degree: Option<usize>,
) -> PyResult<GravityField> {
    let model = gravity_model_named("gravity_model", name)?;
    if model == GravityModel::SphericalHarmonics {
        let path = gravity_file.ok_or_else(|| {
            invalid("gravity_model 'spherical-harmonics' needs gravity_file (an ICGEM .gfc file)")
        })?;
        return Ok(GravityField::from_harmonics(read_harmonics(
            path,
            gravity_degree,
        )?));
    }
    if let Some(path) = gravity_file {
        return Err(invalid(format!(
            "gravity_file ({path:?}) is only for gravity_model 'spherical-harmonics', not {name:?}"
        )));
    }
    if let Some(degree) = gravity_degree {
        return Err(invalid(format!(
            "gravity_degree ({degree}) is only for gravity_model 'spherical-harmonics', not {name:?}"
        )));
    }
    GravityField::new(model, a_axis_longitude_rad).map_err(|error| CoreError::from(error).into())
}

/// The attributes of `strapdown.navigation.NavigationConfig` that the core needs.
#[derive(FromPyObject)]
struct ConfigAttributes<'py> {
    #[pyo3(attribute)]
    launch_site: Bound<'py, PyAny>,
    #[pyo3(attribute)]
    ellipsoid: Shape,
    #[pyo3(attribute)]
    gravity_model: String,
    #[pyo3(attribute)]
    gravity_file: Option<String>,
    #[pyo3(attribute)]
    gravity_degree: Option<usize>,
    #[pyo3(attribute)]
    earth_rotation: bool,
    #[pyo3(attribute)]
    initial_euler_rad: [f64; 3],
    #[pyo3(attribute)]
    initial_position_l_m: [f64; 3],
    #[pyo3(attribute)]
    initial_velocity_i_m_s: Option<[f64; 3]>,
    #[pyo3(attribute)]
    attitude_method: String,
    #[pyo3(attribute)]
    min_radius_m: Option<f64>,
}

/// A navigation configuration read by attribute from `strapdown.navigation.NavigationConfig`,
/// and its gravity field (the coefficients of `gravity_file` read here, once per run).
pub struct Config(pub NavigationConfig, pub GravityField);

impl<'a, 'py> FromPyObject<'a, 'py> for Config {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let c: ConfigAttributes<'py> = obj.extract()?;
        let site = Site::read(&c.launch_site)?;
        let attitude_method = AttitudeMethod::from_name(&c.attitude_method).ok_or_else(|| {
            invalid(format!(
                "attitude_method must be 'rotation-vector' or 'poisson'; got {:?}",
                c.attitude_method
            ))
        })?;
        let field = gravity_field(
            &c.gravity_model,
            c.ellipsoid.0.a_axis_longitude_rad(),
            c.gravity_file.as_deref(),
            c.gravity_degree,
        )?;
        let config = NavigationConfig {
            launch_latitude_rad: site.latitude_rad,
            launch_longitude_rad: site.longitude_rad,
            ellipsoid: c.ellipsoid.0,
            gravity_model: gravity_model_named("gravity_model", &c.gravity_model)?,
            earth_rotation: if c.earth_rotation {
                EarthRotation::ON
            } else {
                EarthRotation::OFF
            },
            initial_euler_rad: c.initial_euler_rad,
            initial_position_l_m: Vec3::from(c.initial_position_l_m),
            initial_velocity_i_m_s: c.initial_velocity_i_m_s.map(Vec3::from),
            attitude_method,
            min_radius_m: c.min_radius_m,
        };
        Ok(Self(config, field))
    }
}
