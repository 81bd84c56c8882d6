//! The figure of the Earth: triaxial and biaxial ellipsoids, planetocentric coordinates and
//! height, and geodetic coordinates on biaxial ellipsoids (spec section 8, blocks 6 and 7).
//!
//! The triaxial radius in the direction u (unit vector, planetocentric axes) is
//! `r_s = a b c / sqrt(b²c² u_a² + a²c² u_b² + a²b² u_c²)` with u's components along the figure
//! axes; with u = (cos φ cos λ', cos φ sin λ', sin φ) this is the spec's formula. The
//! planetocentric height is `H = |r| − r_s(φ, λ)`, measured along the geocentric radius.

use super::{check_finite, check_finite_vec, check_latitude, EarthError, MIN_RADIUS_M};
use crate::math::{atan2, cbrt, fast_atan2, hypot, sin_cos, sqrt};
use crate::Vec3;

/// An ellipsoid with semi-axes a, b in the equator and c along the polar axis. The a-axis lies at
/// longitude `a_axis_longitude_rad` (λ_a); a biaxial ellipsoid has a = b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    a_m: f64,
    b_m: f64,
    c_m: f64,
    a_axis_longitude_rad: f64,
    cos_a_axis: f64,
    sin_a_axis: f64,
}

/// Planetocentric (geocentric) latitude φ, east longitude λ and planetocentric height H.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planetocentric {
    /// Geocentric latitude φ (rad), in [−π/2, π/2].
    pub latitude_rad: f64,
    /// East longitude λ (rad), in (−π, π].
    pub longitude_rad: f64,
    /// Height along the geocentric radius above the ellipsoid, `|r| − r_s(φ, λ)` (m).
    pub height_m: f64,
}

/// Geodetic latitude, east longitude and height along the ellipsoid normal (biaxial only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Geodetic latitude (rad), angle between the normal and the equator, in [−π/2, π/2].
    pub latitude_rad: f64,
    /// East longitude (rad), in (−π, π].
    pub longitude_rad: f64,
    /// Height along the ellipsoid normal (m).
    pub height_m: f64,
}

/// Unit vector in planetocentric axes of geocentric latitude φ and east longitude λ.
#[inline]
pub fn direction_p(latitude_rad: f64, longitude_rad: f64) -> Vec3 {
    let (s_lat, c_lat) = sin_cos(latitude_rad);
    let (s_lon, c_lon) = sin_cos(longitude_rad);
    Vec3::new(c_lat * c_lon, c_lat * s_lon, s_lat)
}

impl Ellipsoid {
    /// A general triaxial ellipsoid. Fails unless every semi-axis is a positive finite length and
    /// λ_a is finite.
    pub fn triaxial(
        a_m: f64,
        b_m: f64,
        c_m: f64,
        a_axis_longitude_rad: f64,
    ) -> Result<Self, EarthError> {
        for (axis, value_m) in [("a_m", a_m), ("b_m", b_m), ("c_m", c_m)] {
            if !(value_m.is_finite() && value_m > 0.0) {
                return Err(EarthError::BadAxis { axis, value_m });
            }
        }
        check_finite("a_axis_longitude_rad", a_axis_longitude_rad)?;
        let (sin_a_axis, cos_a_axis) = sin_cos(a_axis_longitude_rad);
        Ok(Self {
            a_m,
            b_m,
            c_m,
            a_axis_longitude_rad,
            cos_a_axis,
            sin_a_axis,
        })
    }

    /// A biaxial (oblate or prolate) ellipsoid of equatorial radius `a_m` and inverse flattening
    /// 1/f, so c = a (1 − f).
    pub fn biaxial(a_m: f64, inverse_flattening: f64) -> Result<Self, EarthError> {
        if !(inverse_flattening.is_finite() && inverse_flattening > 1.0) {
            return Err(EarthError::BadFlattening {
                value: inverse_flattening,
            });
        }
        Self::triaxial(a_m, a_m, a_m * (1.0 - 1.0 / inverse_flattening), 0.0)
    }

    /// A sphere of radius `radius_m`.
    pub fn sphere(radius_m: f64) -> Result<Self, EarthError> {
        Self::triaxial(radius_m, radius_m, radius_m, 0.0)
    }

    /// Krasovsky's triaxial ellipsoid, as used by the paper: a = 6378351.3 m, b = 6378137.7 m,
    /// c = 6356863 m, λ_a = 0 (the paper does not give λ_a; spec section 1).
    pub fn krasovsky_triaxial() -> Self {
        Self::triaxial(6_378_351.3, 6_378_137.7, 6_356_863.0, 0.0)
            .expect("the preset's axes are positive")
    }

    /// The Krasovsky 1940 ellipsoid: a = 6378245 m, 1/f = 298.3.
    pub fn krasovsky_1940() -> Self {
        Self::biaxial(6_378_245.0, 298.3).expect("the preset's axes are positive")
    }

    /// The WGS-84 ellipsoid: a = 6378137 m, 1/f = 298.257223563.
    pub fn wgs84() -> Self {
        Self::biaxial(6_378_137.0, 298.257_223_563).expect("the preset's axes are positive")
    }

    /// Semi-axis a, in the equator at longitude λ_a (m).
    pub fn a_m(&self) -> f64 {
        self.a_m
    }
    /// Semi-axis b, in the equator at longitude λ_a + 90° (m).
    pub fn b_m(&self) -> f64 {
        self.b_m
    }
    /// Polar semi-axis c (m).
    pub fn c_m(&self) -> f64 {
        self.c_m
    }
    /// Longitude λ_a of the a-axis (rad).
    pub fn a_axis_longitude_rad(&self) -> f64 {
        self.a_axis_longitude_rad
    }

    /// True when the two equatorial semi-axes are equal, so geodetic coordinates are defined.
    pub fn is_biaxial(&self) -> bool {
        self.a_m == self.b_m
    }

    /// Components of a planetocentric vector along the figure axes (a, b, c).
    #[inline]
    pub fn to_figure_axes(&self, v_p: &Vec3) -> Vec3 {
        Vec3::new(
            self.cos_a_axis * v_p.x + self.sin_a_axis * v_p.y,
            -self.sin_a_axis * v_p.x + self.cos_a_axis * v_p.y,
            v_p.z,
        )
    }

    /// Planetocentric components of a vector given along the figure axes (a, b, c).
    #[inline]
    pub fn from_figure_axes(&self, v_f: &Vec3) -> Vec3 {
        Vec3::new(
            self.cos_a_axis * v_f.x - self.sin_a_axis * v_f.y,
            self.sin_a_axis * v_f.x + self.cos_a_axis * v_f.y,
            v_f.z,
        )
    }

    /// Ellipsoid radius r_s (m) along the direction of `v_p`, any non-zero vector in
    /// planetocentric axes (its length does not matter).
    #[inline]
    pub fn surface_radius_along_m(&self, v_p: &Vec3) -> f64 {
        self.surface_radius_per_length(v_p) * v_p.norm()
    }

    /// r_s / |v| for the direction of `v_p` (1/m · m): abc / √(b²c² f_x² + a²c² f_y² + a²b² f_z²)
    /// with f = `v_p` in figure axes, the surface point along v being r_s v/|v|.
    #[inline]
    fn surface_radius_per_length(&self, v_p: &Vec3) -> f64 {
        let f = self.to_figure_axes(v_p);
        let (a, b, c) = (self.a_m, self.b_m, self.c_m);
        let q = (b * c * f.x) * (b * c * f.x)
            + (a * c * f.y) * (a * c * f.y)
            + (a * b * f.z) * (a * b * f.z);
        a * b * c / sqrt(q)
    }

    /// Ellipsoid radius r_s(φ, λ) (m) at geocentric latitude φ and east longitude λ.
    #[inline]
    pub fn surface_radius_m(&self, latitude_rad: f64, longitude_rad: f64) -> f64 {
        self.surface_radius_along_m(&direction_p(latitude_rad, longitude_rad))
    }

    /// Planetocentric latitude, longitude and height of the point `r_p_m` (m, planetocentric axes).
    pub fn planetocentric(&self, r_p_m: &Vec3) -> Result<Planetocentric, EarthError> {
        check_finite_vec("r_p_m", r_p_m)?;
        // Plain squares, as in the norm: hypot's care for overflow buys nothing below 1e150 m.
        let horizontal2_m2 = r_p_m.x * r_p_m.x + r_p_m.y * r_p_m.y;
        let r_m = sqrt(horizontal2_m2 + r_p_m.z * r_p_m.z);
        if r_m < MIN_RADIUS_M {
            return Err(EarthError::AtCentre {
                argument: "r_p_m",
                radius_m: r_m,
            });
        }
        Ok(Planetocentric {
            latitude_rad: fast_atan2(r_p_m.z, sqrt(horizontal2_m2)),
            longitude_rad: fast_atan2(r_p_m.y, r_p_m.x),
            height_m: r_m * (1.0 - self.surface_radius_per_length(r_p_m)),
        })
    }

    /// The point (m, planetocentric axes) of the given planetocentric coordinates.
    pub fn from_planetocentric(&self, coordinates: &Planetocentric) -> Result<Vec3, EarthError> {
        check_latitude("latitude_rad", coordinates.latitude_rad)?;
        check_finite("longitude_rad", coordinates.longitude_rad)?;
        check_finite("height_m", coordinates.height_m)?;
        let u = direction_p(coordinates.latitude_rad, coordinates.longitude_rad);
        let surface_radius_m = self.surface_radius_along_m(&u);
        let r_m = surface_radius_m + coordinates.height_m;
        if r_m < MIN_RADIUS_M {
            return Err(EarthError::BelowCentre {
                height_m: coordinates.height_m,
                surface_radius_m,
            });
        }
        Ok(u * r_m)
    }

    fn require_biaxial(&self) -> Result<(), EarthError> {
        if self.is_biaxial() {
            Ok(())
        } else {
            Err(EarthError::NotBiaxial {
                a_m: self.a_m,
                b_m: self.b_m,
            })
        }
    }

    /// Geodetic latitude, longitude and height of `r_p_m` (m, planetocentric axes). Only for
    /// biaxial ellipsoids.
    ///
    /// Heikkinen's closed form (1982) gives a start within micrometres at terrestrial heights; one
    /// Newton step on the latitude makes it exact to round-off at any height, including deep
    /// inside the ellipsoid, where the closed form alone loses accuracy.
    pub fn geodetic(&self, r_p_m: &Vec3) -> Result<Geodetic, EarthError> {
        self.require_biaxial()?;
        check_finite_vec("r_p_m", r_p_m)?;
        let r_m = r_p_m.norm();
        if r_m < MIN_RADIUS_M {
            return Err(EarthError::AtCentre {
                argument: "r_p_m",
                radius_m: r_m,
            });
        }
        let (a, c) = (self.a_m, self.c_m);
        let e2 = 1.0 - (c * c) / (a * a);
        let longitude_rad = atan2(r_p_m.y, r_p_m.x);
        let p = hypot(r_p_m.x, r_p_m.y);
        let z = r_p_m.z;
        let start = heikkinen_latitude(a, c, p, z);
        let closed_form = start.is_some();
        let mut latitude_rad = start.unwrap_or_else(|| atan2(z, p * (1.0 - e2)));
        // Newton's step squares the start's error: one is enough after the closed form; the
        // fallback start (near the centre) gets more.
        let steps = if closed_form { 1 } else { 6 };
        for _ in 0..steps {
            latitude_rad = refine_latitude(a, e2, p, z, latitude_rad);
        }
        let (s, co) = sin_cos(latitude_rad);
        let n = a / sqrt(1.0 - e2 * s * s);
        // Height along the normal, in the form that stays accurate at every latitude.
        let height_m = p * co + z * s - a * a / n;
        Ok(Geodetic {
            latitude_rad,
            longitude_rad,
            height_m,
        })
    }

    /// The point (m, planetocentric axes) of the given geodetic coordinates. Only for biaxial
    /// ellipsoids.
    pub fn from_geodetic(&self, coordinates: &Geodetic) -> Result<Vec3, EarthError> {
        self.require_biaxial()?;
        check_latitude("latitude_rad", coordinates.latitude_rad)?;
        check_finite("longitude_rad", coordinates.longitude_rad)?;
        check_finite("height_m", coordinates.height_m)?;
        let (a, c) = (self.a_m, self.c_m);
        let e2 = 1.0 - (c * c) / (a * a);
        let (s_lat, c_lat) = sin_cos(coordinates.latitude_rad);
        let (s_lon, c_lon) = sin_cos(coordinates.longitude_rad);
        let n = a / sqrt(1.0 - e2 * s_lat * s_lat);
        let h = coordinates.height_m;
        Ok(Vec3::new(
            (n + h) * c_lat * c_lon,
            (n + h) * c_lat * s_lon,
            (n * (1.0 - e2) + h) * s_lat,
        ))
    }
}

/// Heikkinen's closed-form geodetic latitude, or `None` where its square roots would fail
/// (close to the centre).
fn heikkinen_latitude(a: f64, c: f64, p: f64, z: f64) -> Option<f64> {
    let e2 = 1.0 - (c * c) / (a * a);
    let ep2 = (a * a) / (c * c) - 1.0;
    let f = 54.0 * c * c * z * z;
    let g = p * p + (1.0 - e2) * z * z - e2 * (a * a - c * c);
    if g <= 0.0 {
        return None;
    }
    let cc = e2 * e2 * f * p * p / (g * g * g);
    let s = cbrt(1.0 + cc + sqrt(cc * cc + 2.0 * cc));
    let k = s + 1.0 + 1.0 / s;
    let pp = f / (3.0 * k * k * g * g);
    let q = sqrt(1.0 + 2.0 * e2 * e2 * pp);
    let radicand = 0.5 * a * a * (1.0 + 1.0 / q)
        - pp * (1.0 - e2) * z * z / (q * (1.0 + q))
        - 0.5 * pp * p * p;
    if radicand < 0.0 {
        return None;
    }
    let r0 = -pp * e2 * p / (1.0 + q) + sqrt(radicand);
    let t = p - e2 * r0;
    let v = sqrt(t * t + (1.0 - e2) * z * z);
    let z0 = c * c * z / (a * v);
    let latitude = atan2(z + ep2 * z0, p);
    latitude.is_finite().then_some(latitude)
}

/// One Newton step on the geodetic latitude: the normal through the point must meet the
/// ellipsoid where its latitude says.
fn refine_latitude(a: f64, e2: f64, p: f64, z: f64, latitude_rad: f64) -> f64 {
    let (s, c) = sin_cos(latitude_rad);
    let w = sqrt(1.0 - e2 * s * s);
    let n = a / w;
    // f(φ) = p sin φ − z cos φ − e² N sin φ cos φ = 0 at the geodetic latitude.
    let f = p * s - z * c - e2 * n * s * c;
    let dn = a * e2 * s * c / (w * w * w);
    let df = p * c + z * s - e2 * (n * (c * c - s * s) + dn * s * c);
    latitude_rad - f / df
}
