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
use strapdown_core::computer::{EarthVelocity, LaunchKind, NavigationConfig};
use strapdown_core::earth::{
    EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite, SphericalHarmonics,
};
use strapdown_core::navigation::VerticalAiding;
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
        let mut gyros = [Gyro::from_values([0.0; Gyro::PARAMETERS.len()]); 3];
        for (index, (gyro, item)) in gyros.iter_mut().zip(three(&obj, "gyros")?).enumerate() {
            let context = format!("gyros[{index}]");
            *gyro = Gyro::from_values(instrument_values(&item, &Gyro::PARAMETERS, &context)?);
        }
        let mut accelerometers =
            [Accelerometer::from_values([0.0; Accelerometer::PARAMETERS.len()]); 3];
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

/// The latitude and longitude of a launch point (`strapdown.earth.LaunchSite` or
/// `GeodeticSite`).
#[derive(FromPyObject, Clone, Copy)]
struct SiteAngles {
    #[pyo3(attribute)]
    latitude_rad: f64,
    #[pyo3(attribute)]
    longitude_rad: f64,
}

/// The height and launch azimuth of a `strapdown.earth.GeodeticSite`.
#[derive(FromPyObject, Clone, Copy)]
struct GeodeticExtras {
    #[pyo3(attribute)]
    height_m: f64,
    #[pyo3(attribute)]
    azimuth_rad: f64,
}

/// A launch point read by attribute: `latitude_kind` says which (`"planetocentric"`:
/// `strapdown.earth.LaunchSite`, on the surface along the geocentric radius; `"geodetic"`:
/// `strapdown.earth.GeodeticSite`, with `height_m` and `azimuth_rad`); another kind is refused
/// by name so that no site is read as the wrong kind.
#[derive(Clone, Copy)]
pub struct Site {
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    pub kind: LaunchKind,
}

impl Site {
    fn read(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let kind: String = obj.getattr("latitude_kind")?.extract()?;
        let angles: SiteAngles = obj.extract()?;
        let kind = match kind.as_str() {
            "planetocentric" => LaunchKind::Planetocentric,
            "geodetic" => {
                let extras: GeodeticExtras = obj.extract()?;
                LaunchKind::Geodetic {
                    height_m: extras.height_m,
                    azimuth_rad: extras.azimuth_rad,
                }
            }
            _ => {
                return Err(invalid(format!(
                    "launch_site.latitude_kind must be 'planetocentric' or 'geodetic', got {kind:?}"
                )))
            }
        };
        Ok(Self {
            latitude_rad: angles.latitude_rad,
            longitude_rad: angles.longitude_rad,
            kind,
        })
    }

    /// The core's launch site on `shape`.
    pub fn on(self, shape: &Ellipsoid) -> PyResult<LaunchSite> {
        let site = match self.kind {
            LaunchKind::Planetocentric => {
                LaunchSite::new(self.latitude_rad, self.longitude_rad, shape)
            }
            LaunchKind::Geodetic {
                height_m,
                azimuth_rad,
            } => LaunchSite::geodetic(
                self.latitude_rad,
                self.longitude_rad,
                height_m,
                azimuth_rad,
                shape,
            ),
        };
        Ok(site.map_err(CoreError::from)?)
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
    initial_r_l_m: [f64; 3],
    #[pyo3(attribute)]
    initial_velocity_i_m_s: Option<[f64; 3]>,
    #[pyo3(attribute)]
    initial_attitude_local_rad: Option<[f64; 3]>,
    #[pyo3(attribute)]
    initial_velocity_ned_m_s: Option<[f64; 3]>,
    #[pyo3(attribute)]
    initial_velocity_enu_m_s: Option<[f64; 3]>,
    #[pyo3(attribute)]
    initial_velocity_ecef_m_s: Option<[f64; 3]>,
    #[pyo3(attribute)]
    attitude_method: String,
    #[pyo3(attribute)]
    min_radius_m: Option<f64>,
    #[pyo3(attribute)]
    vertical_aiding: Option<AidingAttributes>,
}

/// The attributes of `strapdown.navigation.VerticalAiding` that the core needs (its `source`
/// only decides, in Python, whether heights come per sample).
#[derive(FromPyObject)]
struct AidingAttributes {
    #[pyo3(attribute)]
    time_constant_s: f64,
    #[pyo3(attribute)]
    height_m: Option<f64>,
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
        let relative: Vec<EarthVelocity> = [
            c.initial_velocity_ned_m_s
                .map(|v| EarthVelocity::Ned(Vec3::from(v))),
            c.initial_velocity_enu_m_s
                .map(|v| EarthVelocity::Enu(Vec3::from(v))),
            c.initial_velocity_ecef_m_s
                .map(|v| EarthVelocity::Ecef(Vec3::from(v))),
        ]
        .into_iter()
        .flatten()
        .collect();
        if let [first, second, ..] = relative.as_slice() {
            return Err(invalid(format!(
                "give at most one of {} and {}",
                first.argument(),
                second.argument()
            )));
        }
        let field = gravity_field(
            &c.gravity_model,
            c.ellipsoid.0.a_axis_longitude_rad(),
            c.gravity_file.as_deref(),
            c.gravity_degree,
        )?;
        let config = NavigationConfig {
            launch_latitude_rad: site.latitude_rad,
            launch_longitude_rad: site.longitude_rad,
            launch_kind: site.kind,
            ellipsoid: c.ellipsoid.0,
            gravity_model: gravity_model_named("gravity_model", &c.gravity_model)?,
            earth_rotation: if c.earth_rotation {
                EarthRotation::ON
            } else {
                EarthRotation::OFF
            },
            initial_euler_rad: c.initial_euler_rad,
            initial_r_l_m: Vec3::from(c.initial_r_l_m),
            initial_velocity_i_m_s: c.initial_velocity_i_m_s.map(Vec3::from),
            initial_attitude_local_rad: c.initial_attitude_local_rad,
            initial_velocity_earth: relative.first().copied(),
            attitude_method,
            min_radius_m: c.min_radius_m,
            vertical_aiding: c.vertical_aiding.map(|a| VerticalAiding {
                time_constant_s: a.time_constant_s,
                known_height_m: a.height_m,
            }),
        };
        Ok(Self(config, field))
    }
}
