//! Block 7: the gravitation of the Earth (spec section 7).
//!
//! The paper's models are the gradient of a potential of the form
//!
//! ```text
//! U(r) = K_g / r + [ −(K_1/3)(3 z² − r²) + K_2 (x'² − y'²) ] / r⁵
//! ```
//!
//! where x', y' are the coordinates along the figure's a- and b-axes (longitude λ_a and
//! λ_a + 90°) and z is polar. In spherical terms this is exactly the spec's MacCullagh field:
//! `g_up = −K_g/r² + K_1 (3 sin²φ − 1)/r⁴ − 3 K_2 cos²φ cos 2λ'/r⁴`, and the north and east
//! components that go with it. The Cartesian gradient needs one square root and no trigonometry,
//! which is what makes it cheap on the hot path.
//!
//! | model | K_g | K_1 | K_2 |
//! |---|---|---|---|
//! | `MacCullagh` | f M | 3 f (2C − A − B)/4 | 3 f (B − A)/4 |
//! | `PaperPrinted` | f M | 3 f (A + C − 2B)/4 | 3 f (C − A)/4 (B and C swapped: a misprint) |
//! | `J2` | GM (WGS-84) | 3 GM J2 a²/2 | 0 |
//! | `Central` | f M | 0 | 0 |
//!
//! The models for real data are series ([`super::zonal`], [`super::harmonics`]):
//!
//! | model | GM, reference radius | terms |
//! |---|---|---|
//! | `Wgs84Normal` | WGS-84 | J₂ … J₂₀ of the WGS-84 normal ellipsoid (closed form) |
//! | `ZonalJ6` | WGS-84 | J₂ … J₆ of EGM96 |
//! | `SphericalHarmonics` | the `.gfc` file's | C̄ₙₘ, S̄ₙₘ to degree and order N (needs `alloc`) |
//!
//! The result is the gravitation (attraction only, no centrifugal term) in planetocentric axes.

#[cfg(feature = "alloc")]
use alloc::sync::Arc;

#[cfg(feature = "alloc")]
use super::harmonics::SphericalHarmonics;
use super::zonal::{ZonalSeries, WGS84_EARTH_RATE_RAD_S};
use super::{check_finite_vec, EarthError, MIN_RADIUS_M};
use crate::math::{sin_cos, sqrt};
use crate::Vec3;

/// Gravitational constant used by the paper, f (m³/(kg·s²)).
pub const PAPER_GRAVITATIONAL_CONSTANT: f64 = 6.6742e-11;
/// The Earth's mass used by the paper, M (kg).
pub const PAPER_EARTH_MASS_KG: f64 = 5.9742e24;
/// The paper's principal moments of inertia A, B, C (kg·m²) about the a-, b- and polar axes.
pub const PAPER_MOMENTS_KG_M2: [f64; 3] = [8.0101e37, 8.0103e37, 8.0365e37];
/// WGS-84 gravitational parameter GM (m³/s²).
pub const WGS84_GM_M3_S2: f64 = 3.986_004_418e14;
/// WGS-84 second zonal harmonic J2 (dimensionless).
pub const WGS84_J2: f64 = 1.082_626_68e-3;
/// WGS-84 equatorial radius (m), the reference radius of J2.
pub const WGS84_A_M: f64 = 6_378_137.0;

/// Which gravity model to evaluate (spec section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GravityModel {
    /// MacCullagh's formula with the paper's M, A, B, C (the default).
    MacCullagh,
    /// The paper's printed coefficients (its eq. 19), with B and C swapped; only to reproduce the
    /// print.
    PaperPrinted,
    /// WGS-84 GM and J2, zonal only.
    J2,
    /// The point-mass field −K_g/r² with the paper's f M.
    Central,
    /// The gravitation of the WGS-84 normal ellipsoid (J₂ … J₂₀ in closed form); with the
    /// Earth's rotation its gravity is Somigliana's normal gravity.
    Wgs84Normal,
    /// WGS-84 GM and a with the zonal coefficients J₂ … J₆ of EGM96.
    ZonalJ6,
    /// Spherical harmonics read from an ICGEM `.gfc` file; built by
    /// [`GravityField::from_harmonics`], not by [`GravityField::new`].
    SphericalHarmonics,
}

/// The constants a model comes with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityConstants {
    /// GM (m³/s²): K_g of the paper's models, the file's value for spherical harmonics.
    pub gm_m3_s2: f64,
    /// The reference radius of the coefficients (m); NaN for the paper's models, which have none.
    pub radius_m: f64,
    /// The Earth's rotation rate that goes with the model (rad/s): WGS-84's ω for all of them
    /// (the paper's value is the same, [`super::EARTH_RATE_RAD_S`]).
    pub earth_rate_rad_s: f64,
}

impl GravityModel {
    /// The model's name as used in scenario files and the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::MacCullagh => "maccullagh",
            Self::PaperPrinted => "paper-printed",
            Self::J2 => "j2",
            Self::Central => "central",
            Self::Wgs84Normal => "wgs84-normal",
            Self::ZonalJ6 => "zonal-j6",
            Self::SphericalHarmonics => "spherical-harmonics",
        }
    }

    /// Every model, in the order of the FFI's numbering.
    pub const ALL: [Self; 7] = [
        Self::MacCullagh,
        Self::PaperPrinted,
        Self::J2,
        Self::Central,
        Self::Wgs84Normal,
        Self::ZonalJ6,
        Self::SphericalHarmonics,
    ];

    /// The model of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|model| model.name() == name)
    }
}

/// A gravity field ready to evaluate: the coefficients of the potential and the orientation of
/// the figure axes, or the series of a model for real data.
///
/// `Clone`, not `Copy`: a spherical-harmonic field shares its coefficients (an `Arc`), so a clone
/// costs a reference count, never a copy of the coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityField {
    /// K_g (m³/s²): GM of every model.
    pub k_g_m3_s2: f64,
    /// K_1 (m⁵/s²); zero for the series models.
    pub k_1_m5_s2: f64,
    /// K_2 (m⁵/s²); zero for the series models.
    pub k_2_m5_s2: f64,
    cos_a_axis: f64,
    sin_a_axis: f64,
    model: GravityModel,
    series: Series,
}

/// How the field is evaluated beyond the quadratic form.
#[derive(Debug, Clone, PartialEq)]
enum Series {
    /// The paper's quadratic potential (K_g, K_1, K_2).
    Quadratic,
    /// A zonal series.
    Zonal(ZonalSeries),
    /// Spherical harmonics.
    #[cfg(feature = "alloc")]
    Harmonic(Arc<SphericalHarmonics>),
}

impl GravityField {
    /// The field of `model`, with its a-axis at longitude `a_axis_longitude_rad` (λ_a; take it
    /// from the ellipsoid so the figure and the field agree; the series models are referred to
    /// the planetocentric axes and ignore it). Fails with [`EarthError::NeedsCoefficients`] for
    /// [`GravityModel::SphericalHarmonics`], whose coefficients come from a file
    /// ([`GravityField::from_harmonics`]).
    pub fn new(model: GravityModel, a_axis_longitude_rad: f64) -> Result<Self, EarthError> {
        let [a, b, c] = PAPER_MOMENTS_KG_M2;
        let f = PAPER_GRAVITATIONAL_CONSTANT;
        let m = PAPER_EARTH_MASS_KG;
        Ok(match model {
            GravityModel::MacCullagh => Self::from_moments(f, m, [a, b, c], a_axis_longitude_rad),
            // The print's eq. (19), taken as printed: K_1 = 3f(A + C − 2B)/4, K_2 = 3f(C − A)/4.
            GravityModel::PaperPrinted => Self::from_coefficients(
                f * m,
                3.0 * f * (a + c - 2.0 * b) / 4.0,
                3.0 * f * (c - a) / 4.0,
                a_axis_longitude_rad,
            ),
            GravityModel::J2 => Self::from_coefficients(
                WGS84_GM_M3_S2,
                1.5 * WGS84_GM_M3_S2 * WGS84_J2 * WGS84_A_M * WGS84_A_M,
                0.0,
                a_axis_longitude_rad,
            ),
            GravityModel::Central => Self::from_coefficients(f * m, 0.0, 0.0, a_axis_longitude_rad),
            GravityModel::Wgs84Normal => Self::from_zonal(model, ZonalSeries::wgs84_normal()),
            GravityModel::ZonalJ6 => Self::from_zonal(model, ZonalSeries::egm96_j6()),
            GravityModel::SphericalHarmonics => {
                return Err(EarthError::NeedsCoefficients {
                    model: model.name(),
                })
            }
        }
        .with_model(model))
    }

    fn with_model(mut self, model: GravityModel) -> Self {
        self.model = model;
        self
    }

    fn from_zonal(model: GravityModel, series: ZonalSeries) -> Self {
        Self {
            k_g_m3_s2: series.gm_m3_s2,
            k_1_m5_s2: 0.0,
            k_2_m5_s2: 0.0,
            cos_a_axis: 1.0,
            sin_a_axis: 0.0,
            model,
            series: Series::Zonal(series),
        }
    }

    /// The field of spherical harmonics `harmonics` (shared, not copied).
    #[cfg(feature = "alloc")]
    pub fn from_harmonics(harmonics: Arc<SphericalHarmonics>) -> Self {
        Self {
            k_g_m3_s2: harmonics.gm_m3_s2,
            k_1_m5_s2: 0.0,
            k_2_m5_s2: 0.0,
            cos_a_axis: 1.0,
            sin_a_axis: 0.0,
            model: GravityModel::SphericalHarmonics,
            series: Series::Harmonic(harmonics),
        }
    }

    /// The model this field evaluates ([`GravityModel::MacCullagh`] for a field built from
    /// moments or coefficients).
    pub fn model(&self) -> GravityModel {
        self.model
    }

    /// GM, reference radius and the rotation rate that go with the field.
    pub fn constants(&self) -> GravityConstants {
        let radius_m = match &self.series {
            Series::Quadratic if self.model == GravityModel::J2 => WGS84_A_M,
            Series::Quadratic => f64::NAN,
            Series::Zonal(series) => series.radius_m,
            #[cfg(feature = "alloc")]
            Series::Harmonic(harmonics) => harmonics.radius_m,
        };
        GravityConstants {
            gm_m3_s2: self.k_g_m3_s2,
            radius_m,
            earth_rate_rad_s: WGS84_EARTH_RATE_RAD_S,
        }
    }

    /// MacCullagh's field of a body of mass `mass_kg` and principal moments
    /// `[A, B, C]` (kg·m²) about its a-, b- and polar axes, with gravitational constant
    /// `gravitational_constant` (m³/(kg·s²)): K_g = f M, K_1 = 3f(2C − A − B)/4,
    /// K_2 = 3f(B − A)/4.
    pub fn from_moments(
        gravitational_constant: f64,
        mass_kg: f64,
        moments_kg_m2: [f64; 3],
        a_axis_longitude_rad: f64,
    ) -> Self {
        let f = gravitational_constant;
        let [a, b, c] = moments_kg_m2;
        Self::from_coefficients(
            f * mass_kg,
            3.0 * f * (2.0 * c - a - b) / 4.0,
            3.0 * f * (b - a) / 4.0,
            a_axis_longitude_rad,
        )
    }

    /// A field with explicit coefficients K_g (m³/s²), K_1 and K_2 (m⁵/s²).
    pub fn from_coefficients(
        k_g_m3_s2: f64,
        k_1_m5_s2: f64,
        k_2_m5_s2: f64,
        a_axis_longitude_rad: f64,
    ) -> Self {
        let (sin_a_axis, cos_a_axis) = sin_cos(a_axis_longitude_rad);
        Self {
            k_g_m3_s2,
            k_1_m5_s2,
            k_2_m5_s2,
            cos_a_axis,
            sin_a_axis,
            model: GravityModel::MacCullagh,
            series: Series::Quadratic,
        }
    }

    /// The gravitational potential U (m²/s²) at `r_p_m` (m, planetocentric axes); g = ∇U.
    pub fn potential_m2_s2(&self, r_p_m: &Vec3) -> f64 {
        match &self.series {
            Series::Quadratic => {}
            Series::Zonal(series) => return series.potential_m2_s2(r_p_m),
            #[cfg(feature = "alloc")]
            Series::Harmonic(harmonics) => return harmonics.potential_m2_s2(r_p_m),
        }
        let (x_f, y_f) = self.figure_xy(r_p_m);
        let z = r_p_m.z;
        let r2 = r_p_m.norm_squared();
        let r = sqrt(r2);
        let quadratic =
            -self.k_1_m5_s2 / 3.0 * (3.0 * z * z - r2) + self.k_2_m5_s2 * (x_f * x_f - y_f * y_f);
        self.k_g_m3_s2 / r + quadratic / (r2 * r2 * r)
    }

    /// Gravitation (m/s², planetocentric axes) at `r_p_m` (m, planetocentric axes), without
    /// checks: the caller guarantees a finite position away from the centre. This is the hot-path
    /// form; [`GravityField::gravitation_p`] checks its input.
    #[inline]
    pub fn gravitation_p_unchecked(&self, r_p_m: &Vec3) -> Vec3 {
        match &self.series {
            Series::Quadratic => self.quadratic_gravitation_p(r_p_m),
            Series::Zonal(series) => series.gravitation_p_unchecked(r_p_m),
            #[cfg(feature = "alloc")]
            Series::Harmonic(harmonics) => harmonics.gravitation_p_unchecked(r_p_m),
        }
    }

    /// Whether the field is the paper's quadratic potential (no series), so that
    /// [`Self::quadratic_gravitation_p`] gives what [`Self::gravitation_p_unchecked`] gives.
    #[inline]
    pub(crate) fn is_quadratic(&self) -> bool {
        matches!(self.series, Series::Quadratic)
    }

    /// The paper's quadratic field, the hot path of the default models; for a field that
    /// [`Self::is_quadratic`] it is [`Self::gravitation_p_unchecked`] without the dispatch on the
    /// series.
    #[inline(always)]
    pub(crate) fn quadratic_gravitation_p(&self, r_p_m: &Vec3) -> Vec3 {
        let (x_f, y_f) = self.figure_xy(r_p_m);
        let z = r_p_m.z;
        let r2 = r_p_m.norm_squared();
        // The division and the square root both start from r², so they overlap instead of
        // queueing: 1/r = r · (1/r²).
        let inv_r2 = 1.0 / r2;
        let inv_r = sqrt(r2) * inv_r2;
        let inv_r3 = inv_r * inv_r2;
        let inv_r5 = inv_r3 * inv_r2;
        // A product with the folded constant instead of a division on the hot path.
        let k1_3 = self.k_1_m5_s2 * (1.0 / 3.0);
        let k2 = self.k_2_m5_s2;
        let quadratic = -k1_3 * (3.0 * z * z - r2) + k2 * (x_f * x_f - y_f * y_f);
        // ∇ of the quadratic form, in figure axes then rotated back to planetocentric axes.
        let grad_x_f = 2.0 * k1_3 * x_f + 2.0 * k2 * x_f;
        let grad_y_f = 2.0 * k1_3 * y_f - 2.0 * k2 * y_f;
        let grad_z = -4.0 * k1_3 * z;
        let grad_x = self.cos_a_axis * grad_x_f - self.sin_a_axis * grad_y_f;
        let grad_y = self.sin_a_axis * grad_x_f + self.cos_a_axis * grad_y_f;
        let radial = -self.k_g_m3_s2 * inv_r3 - 5.0 * quadratic * inv_r5 * inv_r2;
        Vec3::new(
            radial * r_p_m.x + grad_x * inv_r5,
            radial * r_p_m.y + grad_y * inv_r5,
            radial * r_p_m.z + grad_z * inv_r5,
        )
    }

    /// Gravitation (m/s², planetocentric axes) at `r_p_m` (m, planetocentric axes). Refuses
    /// non-finite positions and positions at the centre.
    pub fn gravitation_p(&self, r_p_m: &Vec3) -> Result<Vec3, EarthError> {
        check_finite_vec("r_p_m", r_p_m)?;
        let radius_m = r_p_m.norm();
        if radius_m < MIN_RADIUS_M {
            return Err(EarthError::AtCentre {
                argument: "r_p_m",
                radius_m,
            });
        }
        Ok(self.gravitation_p_unchecked(r_p_m))
    }

    #[inline(always)]
    fn figure_xy(&self, r_p_m: &Vec3) -> (f64, f64) {
        (
            self.cos_a_axis * r_p_m.x + self.sin_a_axis * r_p_m.y,
            -self.sin_a_axis * r_p_m.x + self.cos_a_axis * r_p_m.y,
        )
    }
}
