//! Checks of the gravity models for real data (spec sections 7.2 and 7.3) against values
//! independent of their code: WGS-84's published normal gravity at the equator and the pole,
//! the J2 model of the paper's quadratic form, and the zonal
//! series (Bonnet's recursion) against the spherical harmonics (Holmes–Featherstone columns),
//! two different algorithms for the same field. The 1e-12 comparisons against Somigliana's
//! closed form and the independent Legendre sums are in `tests/test_gravity_models.py`; the
//! gradient of each potential is checked in `tests/earth.rs`.

use std::sync::Arc;

use strapdown_core::earth::gravity::{WGS84_A_M, WGS84_GM_M3_S2, WGS84_J2};
use strapdown_core::earth::harmonics::triangle;
use strapdown_core::earth::zonal::{WGS84_EARTH_RATE_RAD_S, WGS84_FLATTENING};
use strapdown_core::earth::{
    GfcError, GravityField, GravityModel, SphericalHarmonics, ZonalSeries,
};
use strapdown_core::Vec3;

const EGM96: &str = include_str!("../../../tests/reference/egm96_to12.gfc");

fn relative(a: &Vec3, b: &Vec3) -> f64 {
    (a - b).norm() / b.norm()
}

/// Normal gravity (gravitation + centrifugal) at geodetic latitude `lat` on the ellipsoid.
fn normal_gravity_on_ellipsoid(field: &GravityField, lat: f64) -> f64 {
    let a = WGS84_A_M;
    let e2 = WGS84_FLATTENING * (2.0 - WGS84_FLATTENING);
    let n = a / (1.0 - e2 * lat.sin().powi(2)).sqrt();
    let r = Vec3::new(n * lat.cos(), 0.0, n * (1.0 - e2) * lat.sin());
    let w2 = WGS84_EARTH_RATE_RAD_S * WGS84_EARTH_RATE_RAD_S;
    let g = field.gravitation_p(&r).unwrap() + Vec3::new(w2 * r.x, w2 * r.y, 0.0);
    g.norm()
}

#[test]
fn wgs84_normal_gravity_matches_the_published_equator_and_pole_values() {
    // NIMA TR8350.2 (3rd ed., 2000), table 3.4: γ_e = 9.7803253359, γ_p = 9.8321849378 m/s²,
    // given to 11 digits.
    let field = GravityField::new(GravityModel::Wgs84Normal, 0.0).unwrap();
    let equator = normal_gravity_on_ellipsoid(&field, 0.0);
    let pole = normal_gravity_on_ellipsoid(&field, core::f64::consts::FRAC_PI_2);
    assert!(
        (equator / 9.780_325_335_9 - 1.0).abs() < 2e-11,
        "γ_e = {equator}"
    );
    assert!((pole / 9.832_184_937_8 - 1.0).abs() < 2e-11, "γ_p = {pole}");
    // And its J2 is the published C̄₂₀ = −0.484166774985e-3 of the normal field (table 3.5).
    let j2 = ZonalSeries::wgs84_normal().j[2];
    assert!(
        (-j2 / 5f64.sqrt() / -0.484_166_774_985e-3 - 1.0).abs() < 1e-11,
        "J2 = {j2}"
    );
}

/// The zonal coefficients of `series` as a `.gfc`-free harmonic field: C̄ₙ₀ = −Jₙ/√(2n + 1).
fn harmonics_of(series: &ZonalSeries) -> SphericalHarmonics {
    let degree = series.degree;
    let size = triangle(degree, degree) + 1;
    let mut c = vec![0.0; size];
    c[0] = 1.0;
    for n in 2..=degree {
        c[triangle(n, 0)] = -series.j[n] / (2.0 * n as f64 + 1.0).sqrt();
    }
    SphericalHarmonics::from_coefficients(
        series.gm_m3_s2,
        series.radius_m,
        degree,
        c,
        vec![0.0; size],
    )
    .unwrap()
}

#[test]
fn zonal_series_and_spherical_harmonics_agree() {
    for series in [ZonalSeries::wgs84_normal(), ZonalSeries::egm96_j6()] {
        let harmonics = harmonics_of(&series);
        for r in [
            Vec3::new(4.1e6, 2.9e6, 3.6e6),
            Vec3::new(6.378e6, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 6.357e6),
            Vec3::new(1.0, 0.0, -6.357e6),
            Vec3::new(-1.2e7, 3.0e6, -8.0e6),
        ] {
            let zonal = series.gravitation_p_unchecked(&r);
            let columns = harmonics.gravitation_p_unchecked(&r);
            let error = relative(&columns, &zonal);
            assert!(error < 1e-14, "degree {}: {error} at {r:?}", series.degree);
        }
    }
}

/// A `.gfc` text with WGS-84 GM and a, the J2 model's C̄₂₀ and non-zero terms of degree 3.
fn j2_gfc() -> String {
    format!(
        "begin_of_head\nearth_gravity_constant {WGS84_GM_M3_S2:e}\nradius {WGS84_A_M}\n\
         max_degree 3\nnorm fully_normalized\nend_of_head\n\
         gfc 0 0 1.0 0.0\ngfc 2 0 {:e} 0.0\ngfc 3 0 1.0D-6 0.0\ngfc 3 3 2.0e-7 -1.0e-7\n",
        -WGS84_J2 / 5f64.sqrt()
    )
}

#[test]
fn degree_two_of_a_gfc_is_the_j2_model() {
    let harmonics = Arc::new(SphericalHarmonics::from_gfc(&j2_gfc(), Some(2)).unwrap());
    assert_eq!(harmonics.degree, 2);
    let field = GravityField::from_harmonics(harmonics);
    let j2 = GravityField::new(GravityModel::J2, 0.0).unwrap();
    for r in [
        Vec3::new(4.1e6, 2.9e6, 3.6e6),
        Vec3::new(0.0, 0.0, 6.357e6),
        Vec3::new(-6.378e6, 1.0, -1.0),
    ] {
        let error = relative(
            &field.gravitation_p(&r).unwrap(),
            &j2.gravitation_p(&r).unwrap(),
        );
        assert!(error < 1e-15, "{error} at {r:?}");
    }
    // Degree 3 is read when asked for, and it changes the field.
    let full = SphericalHarmonics::from_gfc(&j2_gfc(), None).unwrap();
    assert_eq!(full.coefficient(3, 0), (1e-6, 0.0));
    assert_eq!(full.coefficient(3, 3), (2e-7, -1e-7));
}

#[test]
fn the_egm96_header_is_read() {
    let harmonics = SphericalHarmonics::from_gfc(EGM96, Some(8)).unwrap();
    assert_eq!(harmonics.gm_m3_s2, 0.3986004415e15);
    assert_eq!(harmonics.radius_m, 6378136.3);
    assert_eq!((harmonics.max_degree, harmonics.degree), (12, 8));
    assert_eq!(harmonics.tide_system, "tide_free");
    assert_eq!(harmonics.model_name, "EGM96");
    assert_eq!(harmonics.coefficient(2, 0).0, -0.484165371736e-03);
    assert_eq!(harmonics.coefficient(9, 0), (0.0, 0.0)); // above the degree read
}

fn error_of(text: &str, degree: Option<usize>) -> GfcError {
    SphericalHarmonics::from_gfc(text, degree).unwrap_err()
}

#[test]
fn bad_gfc_files_are_refused_naming_the_line() {
    let good = j2_gfc();
    let line_of = |needle: &str| good.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let cases: [(String, Option<usize>, &str); 10] = [
        (
            good.replace("end_of_head", "end_of_hat"),
            None,
            "no end_of_head",
        ),
        (good.replace("radius", "radios"), None, "has no radius"),
        (
            good.replace("norm fully_normalized", "norm unnormalized"),
            None,
            "line 5: norm",
        ),
        (
            good.clone(),
            Some(4),
            "above the file's max_degree 3 (line 4)",
        ),
        (
            good.replace("gfc 3 0 1.0D-6", "gfc 3 0 1.0Q-6"),
            None,
            "C = \"1.0Q-6\"",
        ),
        (
            good.replace("gfc 3 3", "gfc 3 4"),
            None,
            "order 4 is outside",
        ),
        (
            good.replace("gfc 3 3", "gfc 4 3"),
            None,
            "degree 4 order 3 is outside",
        ),
        (
            good.replace("gfc 3 3", "gfct 3 3"),
            None,
            "key \"gfct\" is not supported",
        ),
        (
            good.replace("gfc 3 3 2.0e-7 -1.0e-7", "gfc 3 3 2.0e-7"),
            None,
            "3 fields after gfc",
        ),
        (
            format!("{good}gfc 2 0 0.0 0.0\n"),
            None,
            "already given on line",
        ),
    ];
    for (text, degree, expected) in cases {
        let message = error_of(&text, degree).to_string();
        assert!(message.contains(expected), "{message:?} lacks {expected:?}");
    }
    let message = error_of(&good.replace("gfc 3 3", "gfct 3 3"), None).to_string();
    assert!(
        message.starts_with(&format!("line {}:", line_of("gfc 3 3"))),
        "{message}"
    );
    let duplicate = error_of(&format!("{good}gfc 2 0 0.0 0.0\n"), None);
    assert_eq!(
        duplicate,
        GfcError::Duplicate {
            line: good.lines().count() + 1,
            n: 2,
            m: 0,
            first_line: line_of("gfc 2 0"),
        }
    );
    // A NaN coefficient, a BOM and free text in the header.
    let nan = error_of(&good.replace("gfc 3 0 1.0D-6", "gfc 3 0 NaN"), None).to_string();
    assert!(nan.contains("not a finite number"), "{nan}");
    let with_bom = format!("\u{feff}free text first\n{good}");
    assert_eq!(
        SphericalHarmonics::from_gfc(&with_bom, None)
            .unwrap()
            .degree,
        3
    );
}
