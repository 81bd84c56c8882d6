"""The gravity models for real data (spec sections 7.2, 7.3) against independent truth.

- ``wgs84-normal``: gravitation + centrifugal against Somigliana's closed form on the ellipsoid
  and against the exact normal field in ellipsoidal coordinates above it, both evaluated here
  with mpmath at 30 digits from the four WGS-84 defining constants;
- ``zonal-j6`` and the ``.gfc`` spherical harmonics against a direct sum of fully normalised
  associated Legendre functions written here from numpy's Legendre-series derivatives (no
  recursion, nothing shared with the Rust code);
- degree 2 of a ``.gfc`` equals the ``j2`` model; bad files are refused naming the line, and the
  command exits 2.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import mpmath  # type: ignore[import-untyped]
import numpy as np
import pytest
from numpy.polynomial import legendre

from strapdown import earth
from strapdown.errors import InvalidInputError

REFERENCE = Path(__file__).parent / "reference"
EGM96 = REFERENCE / "egm96_to12.gfc"

mpmath.mp.dps = 30
A = mpmath.mpf(6378137)
F = 1 / mpmath.mpf("298.257223563")
GM = mpmath.mpf("3.986004418e14")
OMEGA = mpmath.mpf("7.292115e-5")
B = A * (1 - F)
E = mpmath.sqrt(A**2 - B**2)  # linear eccentricity


def _q(u: mpmath.mpf) -> mpmath.mpf:
    """q(u) = ½[(1 + 3u²/E²) atan(E/u) − 3u/E] (Heiskanen & Moritz 1967, eq. 2-57)."""
    return ((1 + 3 * u**2 / E**2) * mpmath.atan(E / u) - 3 * u / E) / 2


Q0 = _q(B)


def _normal_gravity_vector(x: float, y: float, z: float) -> np.ndarray:
    """∇ of the normal potential U = V + centrifugal (H&M eq. 2-126) in ellipsoidal coordinates
    (u, β), differentiated by hand, at the Cartesian point (x, y, z)."""
    x, y, z = (mpmath.mpf(v) for v in (x, y, z))
    rho2 = x**2 + y**2
    r2 = rho2 + z**2
    u2 = (r2 - E**2) / 2 * (1 + mpmath.sqrt(1 + 4 * E**2 * z**2 / (r2 - E**2) ** 2))
    u = mpmath.sqrt(u2)
    beta = mpmath.atan2(z * mpmath.sqrt(u2 + E**2), u * mpmath.sqrt(rho2))
    lam = mpmath.atan2(y, x)
    sb, cb, sl, cl = mpmath.sin(beta), mpmath.cos(beta), mpmath.sin(lam), mpmath.cos(lam)
    dq_du = (6 * u / E**2 * mpmath.atan(E / u) - (1 + 3 * u2 / E**2) * E / (u2 + E**2) - 3 / E) / 2
    w2 = OMEGA**2
    du = -GM / (u2 + E**2) + w2 * A**2 / 2 * dq_du / Q0 * (sb**2 - mpmath.mpf(1) / 3)
    du += w2 * u * cb**2
    dbeta = w2 * A**2 * _q(u) / Q0 * sb * cb - w2 * (u2 + E**2) * sb * cb
    s = mpmath.sqrt(u2 + E**2)
    dr_du = [u / s * cb * cl, u / s * cb * sl, sb]
    dr_dbeta = [-s * sb * cl, -s * sb * sl, u * cb]
    h_u2 = (u2 + E**2 * sb**2) / (u2 + E**2)
    h_b2 = u2 + E**2 * sb**2
    return np.array(
        [float(du / h_u2 * a + dbeta / h_b2 * b) for a, b in zip(dr_du, dr_dbeta, strict=True)]
    )


def _somigliana(lat: float) -> float:
    """Somigliana's closed form on the ellipsoid, γ = (aγ_e cos²φ + bγ_p sin²φ)/√(a²cos²φ +
    b²sin²φ), with γ_e, γ_p of H&M eqs. 2-141 (m = ω²a²b/GM, e′ = E/b)."""
    e_p = E / B
    m = OMEGA**2 * A**2 * B / GM
    q0_p = 3 * (1 + 1 / e_p**2) * (1 - mpmath.atan(e_p) / e_p) - 1
    gamma_e = GM / (A * B) * (1 - m - m / 6 * e_p * q0_p / Q0)
    gamma_p = GM / A**2 * (1 + m / 3 * e_p * q0_p / Q0)
    c, s = mpmath.cos(mpmath.mpf(lat)), mpmath.sin(mpmath.mpf(lat))
    return float((A * gamma_e * c**2 + B * gamma_p * s**2) / mpmath.sqrt(A**2 * c**2 + B**2 * s**2))


def _geodetic_to_ecef(lat: float, lon: float, h: float) -> np.ndarray:
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    return np.array(
        [
            (n + h) * math.cos(lat) * math.cos(lon),
            (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1 - e2) + h) * math.sin(lat),
        ]
    )


def _centrifugal(r: np.ndarray) -> np.ndarray:
    w2 = float(OMEGA) ** 2
    return np.array([w2 * r[0], w2 * r[1], 0.0])


LATITUDES_DEG = [0.0, 12.5, 33.0, 45.0, 50.0, 67.0, 80.0, 89.9, 90.0, -41.0, -90.0]


@pytest.mark.parametrize("lat_deg", LATITUDES_DEG)
def test_normal_gravity_is_somigliana_on_the_ellipsoid(lat_deg: float) -> None:
    lat = math.radians(lat_deg)
    r = _geodetic_to_ecef(lat, 0.7, 0.0)
    g = earth.gravity(r, "wgs84-normal") + _centrifugal(r)
    expected = _somigliana(lat)
    assert abs(np.linalg.norm(g) / expected - 1.0) < 1e-12


@pytest.mark.parametrize(
    ("lat_deg", "lon_deg", "height_m"),
    [
        (0.0, 0.0, 0.0),
        (50.0, 36.25, 1000.0),
        (-33.0, 151.0, 12_000.0),
        (80.0, -120.0, 3.0e5),
        (89.99, 10.0, 20.0),
        (23.0, 200.0, 3.6e7),
        (-67.0, 5.0, -400.0),
    ],
)
def test_normal_gravity_is_the_exact_normal_field_off_the_ellipsoid(
    lat_deg: float, lon_deg: float, height_m: float
) -> None:
    r = _geodetic_to_ecef(math.radians(lat_deg), math.radians(lon_deg), height_m)
    g = earth.gravity(r, "wgs84-normal") + _centrifugal(r)
    expected = _normal_gravity_vector(*r)
    assert np.linalg.norm(g - expected) / np.linalg.norm(expected) < 1e-12


def _direct_sum(
    r: np.ndarray,
    gm: float,
    radius: float,
    c: dict[tuple[int, int], float],
    s: dict[tuple[int, int], float],
) -> np.ndarray:
    """Gravitation of V = GM/r Σ (R/r)ⁿ P̄ₙₘ(sin φ)(C cos mλ + S sin mλ) by a direct sum:
    P̄ₙₘ = Nₙₘ cosᵐφ Pₙ⁽ᵐ⁾(t) with Pₙ⁽ᵐ⁾ from numpy's Legendre-series derivative, and
    dP̄ₙₘ/dφ = Nₙₘ [−m t cos^(m−1)φ Pₙ⁽ᵐ⁾ + cos^(m+1)φ Pₙ⁽ᵐ⁺¹⁾]; spherical components rotated to
    Cartesian."""
    x, y, z = r
    rr = float(np.linalg.norm(r))
    t, u = z / rr, math.hypot(x, y) / rr
    lam = math.atan2(y, x)
    g_r = g_phi = g_lam = 0.0
    for (n, m), c_nm in c.items():
        s_nm = s.get((n, m), 0.0)
        norm = math.sqrt(
            (1 if m == 0 else 2) * (2 * n + 1) * math.factorial(n - m) / math.factorial(n + m)
        )
        basis = legendre.Legendre.basis(n)
        dm = basis.deriv(m)(t) if m else basis(t)
        dm1 = basis.deriv(m + 1)(t)
        p = norm * u**m * dm
        dp = norm * ((-m * t * u ** (m - 1) * dm if m else 0.0) + u ** (m + 1) * dm1)
        trig = c_nm * math.cos(m * lam) + s_nm * math.sin(m * lam)
        dtrig = m * (-c_nm * math.sin(m * lam) + s_nm * math.cos(m * lam))
        q = (radius / rr) ** n
        g_r += -(n + 1) * q * p * trig
        g_phi += q * dp * trig
        g_lam += q * (norm * u ** (m - 1) * dm if m else 0.0) * dtrig
    scale = gm / rr**2
    up = np.array([u * math.cos(lam), u * math.sin(lam), t])
    north = np.array([-t * math.cos(lam), -t * math.sin(lam), u])
    east = np.array([-math.sin(lam), math.cos(lam), 0.0])
    result: np.ndarray = scale * (g_r * up + g_phi * north + g_lam * east)
    return result


def _read_gfc(
    path: Path,
) -> tuple[float, float, dict[tuple[int, int], float], dict[tuple[int, int], float]]:
    gm = radius = 0.0
    c: dict[tuple[int, int], float] = {}
    s: dict[tuple[int, int], float] = {}
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields[:1] == ["earth_gravity_constant"]:
            gm = float(fields[1])
        elif fields[:1] == ["radius"]:
            radius = float(fields[1])
        elif fields[:1] == ["gfc"]:
            n, m = int(fields[1]), int(fields[2])
            c[(n, m)], s[(n, m)] = float(fields[3]), float(fields[4])
    return gm, radius, c, s


POINTS = [
    _geodetic_to_ecef(math.radians(lat), math.radians(lon), h)
    for lat, lon, h in [
        (50.0, 36.25, 150.0),
        (-12.0, 281.0, 0.0),
        (88.0, 60.0, 9000.0),
        (0.0, -170.0, 4.0e5),
        (-89.5, 100.0, 0.0),
        (35.0, 139.0, 2.0e7),
    ]
]


@pytest.mark.parametrize("index", range(len(POINTS)))
def test_zonal_j6_is_the_direct_legendre_sum(index: int) -> None:
    c_n0 = {
        2: -0.484165371736e-3,
        3: 0.957254173792e-6,
        4: 0.539873863789e-6,
        5: 0.685323475630e-7,
        6: -0.149957994714e-6,
    }  # EGM96 (the reference .gfc)
    c = {(0, 0): 1.0} | {(n, 0): value for n, value in c_n0.items()}
    r = POINTS[index]
    expected = _direct_sum(r, 3.986004418e14, 6378137.0, c, {})
    g = earth.gravity(r, "zonal-j6")
    assert np.linalg.norm(g - expected) / np.linalg.norm(expected) < 1e-13


@pytest.mark.parametrize("index", range(len(POINTS)))
@pytest.mark.parametrize("degree", [4, 12])
def test_gfc_harmonics_are_the_direct_legendre_sum(index: int, degree: int) -> None:
    gm, radius, c, s = _read_gfc(EGM96)
    c = {key: value for key, value in c.items() if key[0] <= degree}
    r = POINTS[index]
    expected = _direct_sum(r, gm, radius, c, s)
    g = earth.gravity(r, "spherical-harmonics", gravity_file=EGM96, gravity_degree=degree)
    assert np.linalg.norm(g - expected) / np.linalg.norm(expected) < 1e-13
    # The non-zonal terms matter: the field differs from its zonal part by far more than that.
    zonal = _direct_sum(r, gm, radius, {k: v for k, v in c.items() if k[1] == 0}, {})
    assert np.linalg.norm(g - zonal) / np.linalg.norm(expected) > 1e-7


def test_degree_two_of_a_gfc_is_the_j2_model(tmp_path: Path) -> None:
    path = tmp_path / "j2.gfc"
    c20 = -1.08262668e-3 / math.sqrt(5.0)
    path.write_text(
        "begin_of_head\nearth_gravity_constant 3.986004418e14\nradius 6378137.0\nmax_degree 3\n"
        f"norm fully_normalized\nend_of_head\ngfc 0 0 1.0 0.0\ngfc 2 0 {c20!r} 0.0\n"
        "gfc 3 1 1.0e-6 2.0e-6\n"
    )
    for r in POINTS:
        g2 = earth.gravity(r, "spherical-harmonics", gravity_file=path, gravity_degree=2)
        j2 = earth.gravity(r, "j2")
        assert np.linalg.norm(g2 - j2) / np.linalg.norm(j2) < 1e-15
        g3 = earth.gravity(r, "spherical-harmonics", gravity_file=path)
        assert np.linalg.norm(g3 - j2) / np.linalg.norm(j2) > 1e-8


def test_each_model_has_its_constants() -> None:
    assert earth.gravity_constants("wgs84-normal") == (3.986004418e14, 6378137.0, 7.292115e-5)
    assert earth.gravity_constants("zonal-j6")[:2] == (3.986004418e14, 6378137.0)
    egm = earth.gravity_constants("spherical-harmonics", EGM96)
    assert egm[:2] == (0.3986004415e15, 6378136.3)
    paper = earth.gravity_constants("maccullagh")
    assert paper.gm_m3_s2 == pytest.approx(6.6742e-11 * 5.9742e24, rel=1e-15)
    assert math.isnan(paper.radius_m)
    header = earth.read_gravity_file(EGM96, 6)
    assert header == ("EGM96", 0.3986004415e15, 6378136.3, 12, 6, "tide_free")


BAD_FILES = {
    "unsupported key": ("gfc    5    5", "gfct   5    5", "key 'gfct' is not supported"),
    "bad number": ("0.957254173792e-06", "0.95x", "C = '0.95x' is not a finite number"),
    "missing radius": ("radius ", "radios ", "has no radius"),
    "m above n": ("gfc    4    3", "gfc    4    5", "order 5 is outside"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_gfc_files_name_the_line(case: str, tmp_path: Path) -> None:
    old, new, expected = BAD_FILES[case]
    text = EGM96.read_text()
    assert old in text
    bad = text.replace(old, new, 1)
    path = tmp_path / "bad.gfc"
    path.write_text(bad)
    line = next(i for i, text_line in enumerate(bad.splitlines(), 1) if new in text_line)
    with pytest.raises(InvalidInputError) as caught:
        earth.read_gravity_file(path)
    message = str(caught.value).replace('"', "'")
    assert expected in message
    if case != "missing radius":
        assert f"line {line}:" in message


def test_gravity_file_arguments_are_checked() -> None:
    with pytest.raises(InvalidInputError, match="needs gravity_file"):
        earth.gravity([7e6, 0.0, 0.0], "spherical-harmonics")
    with pytest.raises(InvalidInputError, match="only for gravity_model 'spherical-harmonics'"):
        earth.gravity([7e6, 0.0, 0.0], "j2", gravity_file=EGM96)
    with pytest.raises(InvalidInputError, match="above the file's max_degree 12"):
        earth.gravity([7e6, 0.0, 0.0], "spherical-harmonics", gravity_file=EGM96, gravity_degree=13)
    with pytest.raises(InvalidInputError, match="cannot be read"):
        earth.gravity([7e6, 0.0, 0.0], "spherical-harmonics", gravity_file="/nonexistent.gfc")


def test_a_scenario_with_a_bad_gfc_exits_2_naming_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.gfc"
    bad.write_text(EGM96.read_text().replace("gfc    7    3", "gfc    7  x3", 1))
    line = next(
        i for i, text_line in enumerate(bad.read_text().splitlines(), 1) if "x3" in text_line
    )
    scenario = tmp_path / "s.toml"
    text = (Path(__file__).parents[1] / "python/strapdown/scenarios/static.toml").read_text()
    old = 'gravity_model = "maccullagh"'
    assert old in text
    scenario.write_text(
        text.replace(old, f'gravity_model = "spherical-harmonics"\ngravity_file = "{bad}"', 1)
    )
    result = subprocess.run(
        [sys.executable, "-m", "strapdown", "run", str(scenario), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2, result.stderr
    assert f"line {line}:" in result.stderr + result.stdout
    assert not (tmp_path / "out").exists()
