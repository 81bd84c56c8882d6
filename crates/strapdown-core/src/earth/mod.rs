//! Blocks 5, 6 and 7: the figure of the Earth, its gravity field and the frames of the navigation
//! problem (spec sections 1, 7 and 8).

pub mod ellipsoid;
pub mod frames;
pub mod gravity;
#[cfg(feature = "alloc")]
pub mod harmonics;
pub mod zonal;

pub use ellipsoid::{Ellipsoid, Geodetic, Planetocentric};
pub use frames::{EarthRotation, LatitudeKind, LaunchSite, EARTH_RATE_RAD_S};
pub use gravity::{GravityConstants, GravityField, GravityModel};
#[cfg(feature = "alloc")]
pub use harmonics::{GfcError, SphericalHarmonics};
pub use zonal::ZonalSeries;

use thiserror::Error;

/// Why an Earth-model computation was refused. Each variant names the argument at fault.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum EarthError {
    /// An input was NaN or infinite.
    #[error("{argument} must be finite, got {value}")]
    NonFinite {
        /// The name of the argument.
        argument: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An ellipsoid semi-axis was not a positive finite length.
    #[error(
        "ellipsoid semi-axis {axis} must be a positive finite length in metres, got {value_m} m"
    )]
    BadAxis {
        /// `a_m`, `b_m` or `c_m`.
        axis: &'static str,
        /// The offending length in metres.
        value_m: f64,
    },
    /// The inverse flattening of a biaxial ellipsoid was not above 1.
    #[error("inverse_flattening must be finite and greater than 1, got {value}")]
    BadFlattening {
        /// The offending inverse flattening.
        value: f64,
    },
    /// The position was at (or within 1 mm of) the Earth's centre, where latitude, longitude and
    /// gravitation are undefined.
    #[error("{argument} is at the Earth's centre (|r| = {radius_m} m); latitude, longitude and gravity are undefined there")]
    AtCentre {
        /// The name of the argument.
        argument: &'static str,
        /// The distance from the centre in metres.
        radius_m: f64,
    },
    /// Geodetic coordinates were asked of a triaxial ellipsoid.
    #[error("geodetic latitude and height are defined here only for biaxial ellipsoids (a = b); this one has a = {a_m} m, b = {b_m} m")]
    NotBiaxial {
        /// Equatorial semi-axis a in metres.
        a_m: f64,
        /// Equatorial semi-axis b in metres.
        b_m: f64,
    },
    /// A latitude outside [−π/2, π/2].
    #[error("{argument} must be within [-pi/2, pi/2] rad, got {value_rad} rad")]
    BadLatitude {
        /// The name of the argument.
        argument: &'static str,
        /// The offending latitude in radians.
        value_rad: f64,
    },
    /// A gravity model whose coefficients come from a file was asked for without them.
    #[error("gravity model {model:?} needs its coefficients (a .gfc file: gravity_file); build the field with GravityField::from_harmonics")]
    NeedsCoefficients {
        /// The model's name.
        model: &'static str,
    },
    /// A planetocentric height at or below the centre (r_s + H ≤ 0).
    #[error("height_m = {height_m} m puts the point at or below the Earth's centre (surface radius {surface_radius_m} m)")]
    BelowCentre {
        /// The offending height in metres.
        height_m: f64,
        /// The surface radius in that direction in metres.
        surface_radius_m: f64,
    },
}

/// Positions closer than this to the centre are refused (m); far inside any real trajectory.
pub const MIN_RADIUS_M: f64 = 1e-3;

pub(crate) fn check_finite(argument: &'static str, value: f64) -> Result<f64, EarthError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EarthError::NonFinite { argument, value })
    }
}

pub(crate) fn check_finite_vec(argument: &'static str, v: &crate::Vec3) -> Result<(), EarthError> {
    for &x in v.iter() {
        check_finite(argument, x)?;
    }
    Ok(())
}

pub(crate) fn check_latitude(argument: &'static str, lat_rad: f64) -> Result<f64, EarthError> {
    check_finite(argument, lat_rad)?;
    if lat_rad.abs() > core::f64::consts::FRAC_PI_2 + 1e-12 {
        return Err(EarthError::BadLatitude {
            argument,
            value_rad: lat_rad,
        });
    }
    Ok(lat_rad)
}
