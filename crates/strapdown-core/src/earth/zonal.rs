//! Block 7, zonal fields: the gravitation of an axisymmetric Earth as a series in Legendre
//! polynomials (spec section 7.2), `V = GM/r [1 − Σₙ Jₙ (a/r)ⁿ Pₙ(z/r)]`.
//!
//! Two series are built in:
//! - [`ZonalSeries::wgs84_normal`], the gravitation of the WGS-84 normal (level) ellipsoid: its
//!   zonal coefficients are known in closed form,
//!   `J₂ₙ = (−1)ⁿ⁺¹ 3 e²ⁿ (1 − n + 5 n J₂/e²) / ((2n + 1)(2n + 3))`, with J₂ itself from the four
//!   defining constants (a, f, GM, ω). Truncated at J₂₀ the series is exact to about 1e-22 of
//!   g at the surface; with the centrifugal term ω² (x, y, 0) added, it is Somigliana's normal
//!   gravity on the ellipsoid and the exact normal field above it.
//! - [`ZonalSeries::egm96_j6`], WGS-84 GM and a with the zonal coefficients J₂…J₆ of EGM96
//!   (Jₙ = −√(2n + 1) C̄ₙ₀).
//!
//! The gradient uses `∇(r⁻⁽ⁿ⁺¹⁾ Pₙ(t)) = r⁻⁽ⁿ⁺²⁾ [−P′ₙ₊₁(t) r̂ + P′ₙ(t) ẑ]` (t = z/r), with
//! `P′ₙ₊₁ = t P′ₙ + (n + 1) Pₙ` and Bonnet's recursion for Pₙ: one square root and one division
//! per evaluation, no trigonometry, stable for |t| ≤ 1.

use crate::math::{atan, sqrt};
use crate::Vec3;

/// WGS-84 defining constant: equatorial radius a (m).
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 defining constant: flattening f.
pub const WGS84_FLATTENING: f64 = 1.0 / 298.257_223_563;
/// WGS-84 defining constant: GM (m³/s²), the atmosphere included.
pub const WGS84_GM_M3_S2: f64 = 3.986_004_418e14;
/// WGS-84 defining constant: the Earth's rotation rate ω (rad/s).
pub const WGS84_EARTH_RATE_RAD_S: f64 = 7.292_115e-5;

/// EGM96 fully normalised zonal coefficients C̄₂₀ … C̄₆₀ (tide-free; Lemoine et al. 1998,
/// NASA/TP-1998-206861), as in the model's ICGEM file.
pub const EGM96_C_N0: [f64; 5] = [
    -0.484_165_371_736e-3,
    0.957_254_173_792e-6,
    0.539_873_863_789e-6,
    0.685_323_475_630e-7,
    -0.149_957_994_714e-6,
];

/// The highest degree a [`ZonalSeries`] holds.
pub const ZONAL_MAX_DEGREE: usize = 20;

/// An axisymmetric field `V = GM/r [1 − Σₙ Jₙ (a/r)ⁿ Pₙ(z/r)]`, degrees 2 to `degree`
/// (at most [`ZONAL_MAX_DEGREE`]), in planetocentric axes (z polar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZonalSeries {
    /// GM (m³/s²).
    pub gm_m3_s2: f64,
    /// The reference radius a of the coefficients (m).
    pub radius_m: f64,
    /// Jₙ at index n (indices 0 and 1 unused, zero).
    pub j: [f64; ZONAL_MAX_DEGREE + 1],
    /// The highest degree summed.
    pub degree: usize,
}

/// Bonnet's recursion `Pₙ₊₁ = αₙ t Pₙ − βₙ Pₙ₋₁`: (αₙ, βₙ) = ((2n + 1)/(n + 1), n/(n + 1)),
/// folded at compile time so the hot loop has no division.
const BONNET: [(f64, f64); ZONAL_MAX_DEGREE + 1] = {
    let mut table = [(0.0, 0.0); ZONAL_MAX_DEGREE + 1];
    let mut n = 0;
    while n <= ZONAL_MAX_DEGREE {
        let nf = n as f64;
        table[n] = ((2.0 * nf + 1.0) / (nf + 1.0), nf / (nf + 1.0));
        n += 1;
    }
    table
};

impl ZonalSeries {
    /// The series of GM (m³/s²), reference radius `radius_m` (m) and `j[n]` = Jₙ for n ≤ degree
    /// (`j[0]`, `j[1]` ignored). `degree` is clamped to [`ZONAL_MAX_DEGREE`].
    pub fn new(
        gm_m3_s2: f64,
        radius_m: f64,
        j: [f64; ZONAL_MAX_DEGREE + 1],
        degree: usize,
    ) -> Self {
        let mut j = j;
        j[0] = 0.0;
        j[1] = 0.0;
        Self {
            gm_m3_s2,
            radius_m,
            j,
            degree: degree.min(ZONAL_MAX_DEGREE),
        }
    }

    /// The gravitation of the WGS-84 normal ellipsoid: GM, a, and J₂ … J₂₀ of the level
    /// ellipsoid of flattening f rotating at ω.
    pub fn wgs84_normal() -> Self {
        let j = normal_ellipsoid_j(
            WGS84_A_M,
            WGS84_FLATTENING,
            WGS84_GM_M3_S2,
            WGS84_EARTH_RATE_RAD_S,
        );
        Self::new(WGS84_GM_M3_S2, WGS84_A_M, j, ZONAL_MAX_DEGREE)
    }

    /// WGS-84 GM and a with EGM96's J₂ … J₆.
    pub fn egm96_j6() -> Self {
        let mut j = [0.0; ZONAL_MAX_DEGREE + 1];
        for (k, c) in EGM96_C_N0.iter().enumerate() {
            let n = (k + 2) as f64;
            j[k + 2] = -sqrt(2.0 * n + 1.0) * c;
        }
        Self::new(WGS84_GM_M3_S2, WGS84_A_M, j, 6)
    }

    /// The potential V (m²/s²) at `r_p_m` (m, planetocentric axes, away from the centre).
    pub fn potential_m2_s2(&self, r_p_m: &Vec3) -> f64 {
        let r = r_p_m.norm();
        let t = r_p_m.z / r;
        let q = self.radius_m / r;
        let (mut p_prev, mut p) = (1.0, t);
        let mut q_n = q;
        let mut sum = 1.0;
        let terms = BONNET.iter().zip(&self.j).take(self.degree + 1);
        for (&(alpha, beta), &j_n) in terms.skip(1) {
            // j[1] is zero, so degree 1 adds nothing.
            sum -= j_n * q_n * p;
            let p_next = alpha * t * p - beta * p_prev;
            p_prev = p;
            p = p_next;
            q_n *= q;
        }
        self.gm_m3_s2 / r * sum
    }

    /// Gravitation (m/s², planetocentric axes) at `r_p_m` (m), unchecked: the caller keeps the
    /// position finite and away from the centre.
    #[inline]
    pub fn gravitation_p_unchecked(&self, r_p_m: &Vec3) -> Vec3 {
        let r2 = r_p_m.norm_squared();
        let inv_r2 = 1.0 / r2;
        let inv_r = sqrt(r2) * inv_r2;
        let t = r_p_m.z * inv_r;
        let q = self.radius_m * inv_r;
        // Degree 0: −r̂ (P′₁ = 1, P′₀ = 0). Then Σ kₙ qⁿ P′ₙ₊₁ along −r̂ and Σ kₙ qⁿ P′ₙ along ẑ,
        // kₙ = −Jₙ.
        let (mut p_prev, mut p) = (1.0, t);
        let mut dp = 1.0;
        let mut radial = 1.0;
        let mut axial = 0.0;
        let mut q_n = 1.0;
        // Two slices zipped, and n + 1 counted in floating point (exact for these integers):
        // with the chain this replaces (zip, take, enumerate, skip) the field of WGS-84's 20
        // degrees took 1 285 instructions a call, now 560 (callgrind). The operations are the
        // same, in the same order, so the numbers are too.
        let top = self.degree.min(ZONAL_MAX_DEGREE);
        let mut n_plus_1 = 2.0;
        for (&(alpha, beta), &j_n) in BONNET[1..=top].iter().zip(&self.j[1..=top]) {
            let dp_next = t * dp + n_plus_1 * p;
            n_plus_1 += 1.0;
            q_n *= q;
            let k_q = -j_n * q_n;
            radial += k_q * dp_next;
            axial += k_q * dp;
            let p_next = alpha * t * p - beta * p_prev;
            p_prev = p;
            p = p_next;
            dp = dp_next;
        }
        let scale = self.gm_m3_s2 * inv_r2;
        let along_r = -scale * radial * inv_r;
        Vec3::new(
            along_r * r_p_m.x,
            along_r * r_p_m.y,
            along_r * r_p_m.z + scale * axial,
        )
    }
}

/// `q₀(e′) = ½[(1 + 3/e′²) atan e′ − 3/e′]` by its series `2 Σₖ (−1)ᵏ⁺¹ k e′²ᵏ⁺¹ /
/// ((2k + 1)(2k + 3))`, which has none of the closed form's cancellation for small e′.
fn q0_of_second_eccentricity(e_prime: f64) -> f64 {
    let x2 = e_prime * e_prime;
    // The closed form for e′ beyond the series' comfortable range (no Earth-like ellipsoid).
    if e_prime > 0.5 {
        return 0.5 * ((1.0 + 3.0 / x2) * atan(e_prime) - 3.0 / e_prime);
    }
    let mut power = e_prime * x2;
    let mut sum = 0.0;
    let mut sign = 1.0;
    for k in 1..40 {
        let k = k as f64;
        let term = sign * k * power / ((2.0 * k + 1.0) * (2.0 * k + 3.0));
        sum += term;
        if term.abs() < 1e-30 * sum.abs() {
            break;
        }
        power *= x2;
        sign = -sign;
    }
    2.0 * sum
}

/// J₂ … J₂₀ (index n) of the level ellipsoid of semi-major axis `a_m` (m), flattening `f`,
/// GM `gm_m3_s2` (m³/s²) rotating at `omega_rad_s` (rad/s):
/// `J₂ = (e²/3)(1 − (2/15) m e′/q₀)`, `m = ω² a² b / GM`, and
/// `J₂ₙ = (−1)ⁿ⁺¹ 3 e²ⁿ (1 − n + 5 n J₂/e²) / ((2n + 1)(2n + 3))` (Heiskanen & Moritz 1967,
/// eqs. 2-92 and 2-165).
pub fn normal_ellipsoid_j(
    a_m: f64,
    f: f64,
    gm_m3_s2: f64,
    omega_rad_s: f64,
) -> [f64; ZONAL_MAX_DEGREE + 1] {
    let b_m = a_m * (1.0 - f);
    let e2 = f * (2.0 - f);
    let e_prime = sqrt(a_m * a_m - b_m * b_m) / b_m;
    let m = omega_rad_s * omega_rad_s * a_m * a_m * b_m / gm_m3_s2;
    let q0 = q0_of_second_eccentricity(e_prime);
    let j2 = e2 / 3.0 * (1.0 - 2.0 / 15.0 * m * e_prime / q0);
    let mut j = [0.0; ZONAL_MAX_DEGREE + 1];
    let mut e2n = 1.0;
    for n in 1..=ZONAL_MAX_DEGREE / 2 {
        e2n *= e2;
        let nf = n as f64;
        let sign = if n % 2 == 1 { 1.0 } else { -1.0 };
        j[2 * n] = sign * 3.0 * e2n * (1.0 - nf + 5.0 * nf * j2 / e2)
            / ((2.0 * nf + 1.0) * (2.0 * nf + 3.0));
    }
    j
}
