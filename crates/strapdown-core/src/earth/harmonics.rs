//! Block 7, spherical harmonics (spec section 7.3): the gravitation of a field of degree and order
//! N read from an ICGEM `.gfc` file (the EGM96 / EGM2008 format), fully normalised,
//!
//! ```text
//! V = GM/r Σₙ Σₘ (R/r)ⁿ P̄ₙₘ(sin φ) (C̄ₙₘ cos mλ + S̄ₙₘ sin mλ)
//! ```
//!
//! (φ geocentric latitude, λ east longitude, no Condon–Shortley phase).
//!
//! **Recursion.** Holmes & Featherstone (2002, J. Geodesy 76:279) modified forward column: for
//! each order m the functions P̃ₙₘ = P̄ₙₘ / cosᵐφ are run up the column in n by
//! `P̃ₙₘ = aₙₘ t P̃ₙ₋₁,ₘ − bₙₘ P̃ₙ₋₂,ₘ` (t = sin φ) from the sectorial seed
//! `P̃ₘₘ = √3 Πₖ₌₂ᵐ √((2k + 1)/(2k))`, and the columns are summed over m by Horner's rule in
//! u = cos φ. The factor uᵐ, whose underflow breaks the plain recursion above degree ~1800 near the
//! poles, is never formed. The (R/r)ⁿ factor rides along as (R/r)ⁿ⁻ᵐ in the column and (R/r)ᵐ in
//! Horner's variable u R/r. The latitude derivative differentiates the same column recursion in t.
//! East and north components are sums of u^(m−1) terms: no division by cos φ, so the poles are
//! regular.
//!
//! Coefficients and recursion constants are laid out once, when the file is read; an evaluation
//! allocates nothing and costs O(N²).

use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;
use thiserror::Error;

use crate::math::{atan2, sin_cos, sqrt};
use crate::Vec3;

/// Why a `.gfc` file was refused. Line numbers count from 1.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GfcError {
    /// No `end_of_head` line: not an ICGEM file.
    #[error("no end_of_head line: an ICGEM .gfc file has a header that ends with end_of_head")]
    NoEndOfHead,
    /// A header key the model needs is missing.
    #[error("the header (lines 1 to {end_line}) has no {key}")]
    MissingHeaderKey {
        /// `earth_gravity_constant`, `radius` or `max_degree`.
        key: &'static str,
        /// The `end_of_head` line.
        end_line: usize,
    },
    /// A header value is not what the key allows.
    #[error("line {line}: {key} {value:?} is not valid: {allowed}")]
    BadHeaderValue {
        /// The line.
        line: usize,
        /// The key.
        key: &'static str,
        /// The value as written.
        value: String,
        /// What the key allows.
        allowed: &'static str,
    },
    /// The requested degree is above the file's `max_degree`.
    #[error(
        "gravity_degree = {requested} is above the file's max_degree {max_degree} (line {line})"
    )]
    DegreeAboveMax {
        /// The requested degree.
        requested: usize,
        /// The file's max_degree.
        max_degree: usize,
        /// The line of max_degree.
        line: usize,
    },
    /// A data line is not `gfc n m C S [sigma_C sigma_S]`.
    #[error("line {line}: {reason}; a data line is `gfc n m C S [sigma_C sigma_S]`")]
    BadLine {
        /// The line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A data line's key is not `gfc` (time-variable keys such as `gfct`, `dot`, `trnd`, `asin`,
    /// `acos` are not supported).
    #[error("line {line}: key {key:?} is not supported; only static `gfc` coefficients are (time-variable gfct/dot/trnd/asin/acos are not)")]
    UnsupportedKey {
        /// The line.
        line: usize,
        /// The key as written.
        key: String,
    },
    /// The same (n, m) appears twice.
    #[error("line {line}: degree {n} order {m} was already given on line {first_line}")]
    Duplicate {
        /// The line.
        line: usize,
        /// The degree.
        n: usize,
        /// The order.
        m: usize,
        /// Where it first appeared.
        first_line: usize,
    },
}

/// A gravitational field in fully normalised spherical harmonics, truncated at degree and order
/// `degree`.
#[derive(Debug, Clone, PartialEq)]
pub struct SphericalHarmonics {
    /// GM (m³/s²), the file's `earth_gravity_constant`.
    pub gm_m3_s2: f64,
    /// Reference radius R (m), the file's `radius`.
    pub radius_m: f64,
    /// The degree and order N summed.
    pub degree: usize,
    /// The file's `max_degree`.
    pub max_degree: usize,
    /// The file's `tide_system` (`"unknown"` if absent).
    pub tide_system: String,
    /// The file's `modelname` (`""` if absent).
    pub model_name: String,
    /// C̄ₙₘ at [`triangle`]`(n, m)`.
    c: Vec<f64>,
    /// S̄ₙₘ at [`triangle`]`(n, m)`.
    s: Vec<f64>,
    /// aₙₘ = √((2n − 1)(2n + 1)/((n − m)(n + m))) for n > m.
    a: Vec<f64>,
    /// bₙₘ = √((2n + 1)(n + m − 1)(n − m − 1)/((n − m)(n + m)(2n − 3))) for n > m.
    b: Vec<f64>,
    /// P̃ₘₘ, the sectorial seeds.
    seed: Vec<f64>,
}

/// The index of (n, m), m ≤ n, in the packed lower triangle.
#[inline(always)]
pub fn triangle(n: usize, m: usize) -> usize {
    n * (n + 1) / 2 + m
}

impl SphericalHarmonics {
    /// A field of GM `gm_m3_s2` (m³/s²) and reference radius `radius_m` (m) with fully
    /// normalised coefficients `c[triangle(n, m)]`, `s[triangle(n, m)]` up to `degree`.
    /// `None` unless both slices hold exactly the triangle of `degree` and GM, R are positive.
    pub fn from_coefficients(
        gm_m3_s2: f64,
        radius_m: f64,
        degree: usize,
        c: Vec<f64>,
        s: Vec<f64>,
    ) -> Option<Self> {
        let size = triangle(degree, degree) + 1;
        let valid = |x: f64| x.is_finite() && x > 0.0;
        if c.len() != size || s.len() != size || !valid(gm_m3_s2) || !valid(radius_m) {
            return None;
        }
        let mut a = vec![0.0; size];
        let mut b = vec![0.0; size];
        for n in 1..=degree {
            for m in 0..n {
                let (nf, mf) = (n as f64, m as f64);
                a[triangle(n, m)] =
                    sqrt((2.0 * nf - 1.0) * (2.0 * nf + 1.0) / ((nf - mf) * (nf + mf)));
                if n >= 2 {
                    b[triangle(n, m)] = sqrt(
                        (2.0 * nf + 1.0) * (nf + mf - 1.0) * (nf - mf - 1.0)
                            / ((nf - mf) * (nf + mf) * (2.0 * nf - 3.0)),
                    );
                }
            }
        }
        let mut seed = vec![1.0; degree + 1];
        for m in 1..=degree {
            let factor = if m == 1 {
                sqrt(3.0)
            } else {
                let mf = m as f64;
                sqrt((2.0 * mf + 1.0) / (2.0 * mf))
            };
            seed[m] = seed[m - 1] * factor;
        }
        Some(Self {
            gm_m3_s2,
            radius_m,
            degree,
            max_degree: degree,
            tide_system: "unknown".to_string(),
            model_name: String::new(),
            c,
            s,
            a,
            b,
            seed,
        })
    }

    /// C̄ₙₘ and S̄ₙₘ (zero above the degree).
    pub fn coefficient(&self, n: usize, m: usize) -> (f64, f64) {
        if m > n || n > self.degree {
            return (0.0, 0.0);
        }
        (self.c[triangle(n, m)], self.s[triangle(n, m)])
    }

    /// Reads an ICGEM `.gfc` text, keeping degrees and orders up to `degree` (all of the file's
    /// `max_degree` if `None`).
    ///
    /// The header (everything before `end_of_head`) must give `earth_gravity_constant`,
    /// `radius` and `max_degree`; `norm` must be `fully_normalized` if given; `tide_system` and
    /// `modelname` are kept. Free text in the header is ignored. Each data line is
    /// `gfc n m C S` with optional sigmas; Fortran `D` exponents are read. Coefficients absent from
    /// the file are zero, except C̄₀₀, which is 1 when absent.
    pub fn from_gfc(text: &str, degree: Option<usize>) -> Result<Self, GfcError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let header = Header::read(text)?;
        let degree = match degree {
            Some(requested) if requested > header.max_degree.0 => {
                return Err(GfcError::DegreeAboveMax {
                    requested,
                    max_degree: header.max_degree.0,
                    line: header.max_degree.1,
                })
            }
            Some(requested) => requested,
            None => header.max_degree.0,
        };
        let size = triangle(degree, degree) + 1;
        let mut c = vec![0.0; size];
        let mut s = vec![0.0; size];
        let mut seen = vec![0usize; size];
        for (index, line) in text.lines().enumerate().skip(header.end_line) {
            let line_number = index + 1;
            let mut fields = line.split_whitespace();
            let Some(key) = fields.next() else {
                continue;
            };
            if key != "gfc" {
                return Err(GfcError::UnsupportedKey {
                    line: line_number,
                    key: key.to_string(),
                });
            }
            let rest: Vec<&str> = fields.collect();
            if rest.len() != 4 && rest.len() != 6 {
                return Err(GfcError::BadLine {
                    line: line_number,
                    reason: alloc::format!("{} fields after gfc, expected 4 or 6", rest.len()),
                });
            }
            let n = index_field(rest[0], "n", line_number)?;
            let m = index_field(rest[1], "m", line_number)?;
            if m > n || n > header.max_degree.0 {
                return Err(GfcError::BadLine {
                    line: line_number,
                    reason: alloc::format!(
                        "degree {n} order {m} is outside 0 <= m <= n <= max_degree = {}",
                        header.max_degree.0
                    ),
                });
            }
            let c_nm = number_field(rest[2], "C", line_number)?;
            let s_nm = number_field(rest[3], "S", line_number)?;
            for (k, name) in [(4, "sigma_C"), (5, "sigma_S")] {
                if let Some(text) = rest.get(k) {
                    number_field(text, name, line_number)?;
                }
            }
            if n > degree {
                continue;
            }
            let at = triangle(n, m);
            if seen[at] != 0 {
                return Err(GfcError::Duplicate {
                    line: line_number,
                    n,
                    m,
                    first_line: seen[at],
                });
            }
            seen[at] = line_number;
            c[at] = c_nm;
            s[at] = s_nm;
        }
        if seen[0] == 0 {
            c[0] = 1.0;
        }
        let mut field = Self::from_coefficients(header.gm.0, header.radius.0, degree, c, s)
            .ok_or_else(|| GfcError::BadHeaderValue {
                line: header.gm.1,
                key: "earth_gravity_constant",
                value: alloc::format!("{}", header.gm.0),
                allowed: "a positive number (m^3/s^2)",
            })?;
        field.max_degree = header.max_degree.0;
        field.tide_system = header.tide_system;
        field.model_name = header.model_name;
        Ok(field)
    }

    /// The potential V (m²/s²) at `r_p_m` (m, planetocentric axes, away from the centre).
    pub fn potential_m2_s2(&self, r_p_m: &Vec3) -> f64 {
        self.sums(r_p_m).potential
    }

    /// Gravitation (m/s², planetocentric axes) at `r_p_m` (m), unchecked: the caller keeps the
    /// position finite and away from the centre.
    pub fn gravitation_p_unchecked(&self, r_p_m: &Vec3) -> Vec3 {
        self.sums(r_p_m).gravitation
    }

    fn sums(&self, r_p_m: &Vec3) -> Sums {
        let (x, y, z) = (r_p_m.x, r_p_m.y, r_p_m.z);
        let rho2 = x * x + y * y;
        let r2 = rho2 + z * z;
        let r = sqrt(r2);
        let rho = sqrt(rho2);
        let t = z / r;
        let u = rho / r;
        let (cos_l, sin_l) = if rho > 0.0 {
            (x / rho, y / rho)
        } else {
            (1.0, 0.0)
        };
        let lambda = atan2(y, x);
        let q = self.radius_m / r;
        let horner_x = u * q;
        let (tq, q2) = (t * q, q * q);
        // Horner accumulators over m: Σ xᵐ Pₘ, Σ xᵐ Rₘ, Σ xᵐ Dₘ, Σ m x^(m−1) Pₘ, Σ m x^(m−1) Eₘ.
        let (mut h_pot, mut h_rad, mut h_der, mut h_mp, mut h_me) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for m in (0..=self.degree).rev() {
            // The column: Q̃ₙₘ = (R/r)ⁿ⁻ᵐ P̃ₙₘ and its t-derivative, summed against C̄ and S̄.
            let (mut p1, mut p2) = (self.seed[m], 0.0);
            let (mut d1, mut d2) = (0.0, 0.0);
            let at = triangle(m, m);
            let (c, s) = (self.c[at], self.s[at]);
            let weight = (m + 1) as f64;
            let (mut pc, mut ps) = (p1 * c, p1 * s);
            let (mut rc, mut rs) = (weight * pc, weight * ps);
            let (mut dc, mut ds) = (0.0, 0.0);
            for n in (m + 1)..=self.degree {
                let at = triangle(n, m);
                let (a, b) = (self.a[at], self.b[at]);
                let p0 = a * tq * p1 - b * q2 * p2;
                let d0 = a * q * (p1 + t * d1) - b * q2 * d2;
                let (c, s) = (self.c[at], self.s[at]);
                let weight = (n + 1) as f64;
                pc += p0 * c;
                ps += p0 * s;
                rc += weight * p0 * c;
                rs += weight * p0 * s;
                dc += d0 * c;
                ds += d0 * s;
                p2 = p1;
                p1 = p0;
                d2 = d1;
                d1 = d0;
            }
            let (sin_m, cos_m) = sin_cos(m as f64 * lambda);
            let pot_m = pc * cos_m + ps * sin_m;
            let rad_m = rc * cos_m + rs * sin_m;
            let der_m = dc * cos_m + ds * sin_m;
            let east_m = ps * cos_m - pc * sin_m;
            if m >= 1 {
                let mf = m as f64;
                h_mp = h_mp * horner_x + mf * pot_m;
                h_me = h_me * horner_x + mf * east_m;
            }
            h_pot = h_pot * horner_x + pot_m;
            h_rad = h_rad * horner_x + rad_m;
            h_der = h_der * horner_x + der_m;
        }
        let scale = self.gm_m3_s2 / r2;
        let g_up = -scale * h_rad;
        let g_north = scale * (u * h_der - tq * h_mp);
        let g_east = scale * q * h_me;
        let gravitation = Vec3::new(
            g_up * u * cos_l - g_north * t * cos_l - g_east * sin_l,
            g_up * u * sin_l - g_north * t * sin_l + g_east * cos_l,
            g_up * t + g_north * u,
        );
        Sums {
            potential: self.gm_m3_s2 / r * h_pot,
            gravitation,
        }
    }
}

struct Sums {
    potential: f64,
    gravitation: Vec3,
}

/// The header values with their line numbers.
struct Header {
    gm: (f64, usize),
    radius: (f64, usize),
    max_degree: (usize, usize),
    tide_system: String,
    model_name: String,
    /// The `end_of_head` line (1-based), after which the data begins.
    end_line: usize,
}

impl Header {
    fn read(text: &str) -> Result<Self, GfcError> {
        let (mut gm, mut radius, mut max_degree) = (None, None, None);
        let mut tide_system = "unknown".to_string();
        let mut model_name = String::new();
        for (index, line) in text.lines().enumerate() {
            let line_number = index + 1;
            let mut fields = line.split_whitespace();
            let Some(key) = fields.next() else {
                continue;
            };
            let value = fields.next().unwrap_or("");
            match key {
                "end_of_head" => {
                    let missing = |key| GfcError::MissingHeaderKey {
                        key,
                        end_line: line_number,
                    };
                    return Ok(Self {
                        gm: gm.ok_or_else(|| missing("earth_gravity_constant"))?,
                        radius: radius.ok_or_else(|| missing("radius"))?,
                        max_degree: max_degree.ok_or_else(|| missing("max_degree"))?,
                        tide_system,
                        model_name,
                        end_line: line_number,
                    });
                }
                "earth_gravity_constant" => {
                    gm = Some((
                        positive(
                            value,
                            key_name(key),
                            line_number,
                            "a positive number (m^3/s^2)",
                        )?,
                        line_number,
                    ));
                }
                "radius" => {
                    radius = Some((
                        positive(value, key_name(key), line_number, "a positive number (m)")?,
                        line_number,
                    ));
                }
                "max_degree" => {
                    let degree = value
                        .parse::<usize>()
                        .map_err(|_| GfcError::BadHeaderValue {
                            line: line_number,
                            key: "max_degree",
                            value: value.to_string(),
                            allowed: "a whole number >= 0",
                        })?;
                    max_degree = Some((degree, line_number));
                }
                "norm" if value != "fully_normalized" => {
                    return Err(GfcError::BadHeaderValue {
                        line: line_number,
                        key: "norm",
                        value: value.to_string(),
                        allowed: "only fully_normalized coefficients are supported",
                    });
                }
                "tide_system" => tide_system = value.to_string(),
                "modelname" => model_name = value.to_string(),
                _ => {}
            }
        }
        Err(GfcError::NoEndOfHead)
    }
}

fn key_name(key: &str) -> &'static str {
    match key {
        "earth_gravity_constant" => "earth_gravity_constant",
        _ => "radius",
    }
}

/// A number as ICGEM writes it, `D` exponents included.
fn parse_number(text: &str) -> Option<f64> {
    let value = if text.contains(['D', 'd']) {
        text.replace(['D', 'd'], "e").parse::<f64>().ok()?
    } else {
        text.parse::<f64>().ok()?
    };
    value.is_finite().then_some(value)
}

fn positive(
    text: &str,
    key: &'static str,
    line: usize,
    allowed: &'static str,
) -> Result<f64, GfcError> {
    match parse_number(text) {
        Some(value) if value > 0.0 => Ok(value),
        _ => Err(GfcError::BadHeaderValue {
            line,
            key,
            value: text.to_string(),
            allowed,
        }),
    }
}

fn index_field(text: &str, name: &str, line: usize) -> Result<usize, GfcError> {
    text.parse::<usize>().map_err(|_| GfcError::BadLine {
        line,
        reason: alloc::format!("{name} = {text:?} is not a whole number >= 0"),
    })
}

fn number_field(text: &str, name: &str, line: usize) -> Result<f64, GfcError> {
    parse_number(text).ok_or_else(|| GfcError::BadLine {
        line,
        reason: alloc::format!("{name} = {text:?} is not a finite number"),
    })
}
