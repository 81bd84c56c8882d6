"""The Earth model: ellipsoids, gravity, planetocentric and geodetic coordinates, and the launch,
inertial and planetocentric frames (blocks 5, 6 and 7 of the paper; spec sections 1, 7 and 8).

Frames (spec section 1, ``docs/conventions.md``): **P** planetocentric, Earth-fixed (ECEF: X_P to
longitude 0 in the equator, Z_P to the north pole); **L** launch frame at the launch point O
(x north, y up, z east); **I** L frozen in inertial space at t = 0. The launch point is a
:class:`LaunchSite` (the paper's: planetocentric latitude, O on the ellipsoid, "up" along the
geocentric radius) or a :class:`GeodeticSite` (geodetic latitude, longitude and height on a
biaxial ellipsoid, "up" along the ellipsoid normal, x at a launch azimuth). Latitudes are
geocentric unless a function or site says geodetic. Every function takes whole arrays: positions
of shape (N, 3) (a single (3,) vector gives a single result) and angles and heights of shape (N,).
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, NamedTuple, TypeAlias, get_args

import numpy as np

from strapdown import _core
from strapdown._validation import FloatArray, column, finite_scalar, rows3
from strapdown.errors import InvalidInputError, PaperMisprintWarning

__all__ = [
    "EARTH_RATE_RAD_S",
    "ELLIPSOIDS",
    "KHARKIV",
    "KRASOVSKY_1940",
    "KRASOVSKY_TRIAXIAL",
    "WGS84",
    "Coordinates",
    "Ellipsoid",
    "GeodeticSite",
    "GravityConstants",
    "GravityFile",
    "GravityModelName",
    "LatitudeKind",
    "LaunchFrame",
    "LaunchSite",
    "Site",
    "earth_relative_velocity",
    "ellipsoid_named",
    "from_geodetic",
    "from_planetocentric",
    "geodetic",
    "gravity",
    "gravity_constants",
    "ground_velocity",
    "inertial_to_planetocentric",
    "launch_frame",
    "launch_to_planetocentric",
    "planetocentric",
    "planetocentric_to_inertial",
    "planetocentric_to_launch",
    "read_gravity_file",
    "site_and_shape",
    "site_from_attributes",
    "surface_radius",
]

EARTH_RATE_RAD_S: float = _core.EARTH_RATE_RAD_S
"""The Earth's rotation rate ω_e (rad/s) about Z_P (the core's constant)."""

GravityModelName = Literal[
    "maccullagh",
    "paper-printed",
    "j2",
    "central",
    "wgs84-normal",
    "zonal-j6",
    "spherical-harmonics",
]
"""Gravity models of spec section 7: the paper's (``maccullagh``, ``paper-printed``, ``j2``,
``central``) and those for real data (``wgs84-normal``: the WGS-84 normal field, whose gravity
with the Earth's rotation is Somigliana's normal gravity; ``zonal-j6``: WGS-84 GM and a with
EGM96's J2..J6; ``spherical-harmonics``: an ICGEM ``.gfc`` file to degree and order N)."""

GravityFilePath = str | os.PathLike[str]
"""A path to an ICGEM ``.gfc`` coefficient file."""


class GravityConstants(NamedTuple):
    """The constants that come with a gravity model: ``gm_m3_s2`` (GM, m³/s²), ``radius_m``
    (the reference radius of its coefficients, m; NaN for the paper's models) and
    ``earth_rate_rad_s`` (the rotation rate that goes with it, rad/s)."""

    gm_m3_s2: float
    radius_m: float
    earth_rate_rad_s: float


class GravityFile(NamedTuple):
    """The header of an ICGEM ``.gfc`` file as read: ``model_name``, ``gm_m3_s2`` (m³/s²),
    ``radius_m`` (m), ``max_degree`` (the file's), ``degree`` (read), ``tide_system``."""

    model_name: str
    gm_m3_s2: float
    radius_m: float
    max_degree: int
    degree: int
    tide_system: str


def check_gravity_choice(
    model: str, gravity_file: GravityFilePath | None, gravity_degree: int | None
) -> tuple[str | None, int | None]:
    """Checks a gravity model with its optional ``.gfc`` file and degree; returns the file as a
    string and the degree as an int (``None`` where not given).

    ``spherical-harmonics`` needs ``gravity_file``; the file and degree are refused for the other
    models. Raises :class:`~strapdown.errors.InvalidInputError` naming the argument.
    """
    if model not in get_args(GravityModelName):
        raise InvalidInputError(
            f"gravity_model must be one of {list(get_args(GravityModelName))}, got {model!r}"
        )
    if model != "spherical-harmonics":
        for name, value in (("gravity_file", gravity_file), ("gravity_degree", gravity_degree)):
            if value is not None:
                raise InvalidInputError(
                    f"{name} ({value!r}) is only for gravity_model 'spherical-harmonics', "
                    f"not {model!r}"
                )
        return None, None
    if gravity_file is None:
        raise InvalidInputError(
            "gravity_model 'spherical-harmonics' needs gravity_file (an ICGEM .gfc file)"
        )
    if not isinstance(gravity_file, str | os.PathLike):
        raise InvalidInputError(f"gravity_file must be a path, got {gravity_file!r}")
    if gravity_degree is not None and (
        isinstance(gravity_degree, bool)
        or not isinstance(gravity_degree, int | np.integer)
        or not 0 <= gravity_degree <= 100_000
    ):
        raise InvalidInputError(
            f"gravity_degree must be a whole number from 0 to 100000, got {gravity_degree!r}"
        )
    return os.fspath(gravity_file), None if gravity_degree is None else int(gravity_degree)


def gravity_file_attributes(gravity_file: str | None, gravity_degree: int | None) -> dict[str, Any]:
    """``gravity_file`` and ``gravity_degree`` as Dataset attributes, those given only (netCDF
    attributes cannot be None)."""
    attrs: dict[str, Any] = {}
    if gravity_file is not None:
        attrs["gravity_file"] = gravity_file
    if gravity_degree is not None:
        attrs["gravity_degree"] = gravity_degree
    return attrs


def gravity_constants(
    model: GravityModelName,
    gravity_file: GravityFilePath | None = None,
    gravity_degree: int | None = None,
) -> GravityConstants:
    """GM, the reference radius and the rotation rate of gravity ``model`` (for
    ``spherical-harmonics``, those of ``gravity_file``)."""
    path, degree = check_gravity_choice(model, gravity_file, gravity_degree)
    return GravityConstants(*_core.gravity_constants(model, path, degree))


def read_gravity_file(path: GravityFilePath, degree: int | None = None) -> GravityFile:
    """Reads the ICGEM ``.gfc`` file at ``path`` to ``degree`` (default: its ``max_degree``) and
    returns its header; a fault raises :class:`~strapdown.errors.InvalidInputError` naming the
    file and the line."""
    file, degree = check_gravity_choice("spherical-harmonics", path, degree)
    assert file is not None
    return GravityFile(*_core.read_gravity_file(file, degree))


@dataclass(frozen=True)
class Ellipsoid:
    """A triaxial ellipsoid: semi-axes ``a_m`` and ``b_m`` (m) in the equator, the a-axis at east
    longitude ``a_axis_longitude_deg`` (λ_a, degrees), and the polar semi-axis ``c_m`` (m).

    A biaxial ellipsoid has ``a_m == b_m``. Non-positive or non-finite axes raise
    :class:`~strapdown.errors.InvalidInputError` naming the axis.
    """

    a_m: float
    b_m: float
    c_m: float
    a_axis_longitude_deg: float = 0.0
    name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("a_m", "b_m", "c_m", "a_axis_longitude_deg"):
            object.__setattr__(self, key, finite_scalar(getattr(self, key), key))
        _core.check_ellipsoid(self)

    @classmethod
    def biaxial(cls, a_m: float, inverse_flattening: float, name: str = "custom") -> Ellipsoid:
        """A biaxial ellipsoid of equatorial radius ``a_m`` (m) and inverse flattening 1/f > 1."""
        inverse_flattening = finite_scalar(inverse_flattening, "inverse_flattening")
        if inverse_flattening <= 1.0:
            raise InvalidInputError(
                f"inverse_flattening must be greater than 1, got {inverse_flattening}"
            )
        a_m = finite_scalar(a_m, "a_m")
        return cls(a_m, a_m, a_m * (1.0 - 1.0 / inverse_flattening), 0.0, name)

    @property
    def is_biaxial(self) -> bool:
        """True when a = b, so geodetic latitude and height are defined."""
        return self.a_m == self.b_m

    @property
    def a_axis_longitude_rad(self) -> float:
        """λ_a in radians."""
        return math.radians(self.a_axis_longitude_deg)


KRASOVSKY_TRIAXIAL = Ellipsoid(6378351.3, 6378137.7, 6356863.0, 0.0, "krasovsky_triaxial")
"""Krasovsky's triaxial ellipsoid, the paper's figure of the Earth (λ_a = 0 is an assumption)."""
KRASOVSKY_1940 = Ellipsoid.biaxial(6378245.0, 298.3, "krasovsky_1940")
"""The Krasovsky 1940 ellipsoid (biaxial)."""
WGS84 = Ellipsoid.biaxial(6378137.0, 298.257223563, "wgs84")
"""The WGS-84 ellipsoid (biaxial)."""

ELLIPSOIDS: dict[str, Ellipsoid] = {e.name: e for e in (KRASOVSKY_TRIAXIAL, KRASOVSKY_1940, WGS84)}
"""The preset ellipsoids by name."""


def ellipsoid_named(name: str) -> Ellipsoid:
    """The preset ellipsoid called ``name`` (see :data:`ELLIPSOIDS`)."""
    try:
        return ELLIPSOIDS[name]
    except KeyError:
        raise InvalidInputError(
            f"ellipsoid must be one of {sorted(ELLIPSOIDS)}, got {name!r}"
        ) from None


LatitudeKind = Literal["planetocentric"]
"""How a launch site's latitude is measured: planetocentric (geocentric) today."""


class _InDegrees:
    """``latitude_deg`` and ``longitude_deg`` of a site's radians."""

    latitude_rad: float
    longitude_rad: float

    @property
    def latitude_deg(self) -> float:
        """The latitude (of the site's kind) in degrees."""
        return math.degrees(self.latitude_rad)

    @property
    def longitude_deg(self) -> float:
        """The east longitude in degrees."""
        return math.degrees(self.longitude_rad)


@dataclass(frozen=True)
class LaunchSite(_InDegrees):
    """The launch point O: ``latitude_rad`` and east ``longitude_rad`` (rad) on the ellipsoid's
    surface, the latitude of kind ``latitude_kind`` (``"planetocentric"``, the only kind today).

    A frozen value handed to every function that needs the launch point. Build one from degrees
    with :meth:`from_degrees`; :data:`KHARKIV` is the paper's (spec section 9). A non-finite value
    or a latitude outside [−π/2, π/2] raises :class:`~strapdown.errors.InvalidInputError`.
    """

    latitude_rad: float
    longitude_rad: float
    latitude_kind: LatitudeKind = "planetocentric"

    def __post_init__(self) -> None:
        latitude_rad = finite_scalar(self.latitude_rad, "launch_site.latitude_rad")
        if abs(latitude_rad) > math.pi / 2:
            raise InvalidInputError(
                f"launch_site.latitude_rad must be within [-pi/2, pi/2] rad, got {latitude_rad}"
            )
        object.__setattr__(self, "latitude_rad", latitude_rad)
        object.__setattr__(
            self, "longitude_rad", finite_scalar(self.longitude_rad, "launch_site.longitude_rad")
        )
        if self.latitude_kind not in get_args(LatitudeKind):
            raise InvalidInputError(
                f"launch_site.latitude_kind must be one of {list(get_args(LatitudeKind))}, "
                f"got {self.latitude_kind!r}"
            )

    @classmethod
    def from_degrees(
        cls,
        latitude_deg: float,
        longitude_deg: float,
        latitude_kind: LatitudeKind = "planetocentric",
    ) -> LaunchSite:
        """The site at ``latitude_deg`` and east ``longitude_deg`` (degrees)."""
        return cls(
            math.radians(finite_scalar(latitude_deg, "launch_site.latitude_deg")),
            math.radians(finite_scalar(longitude_deg, "launch_site.longitude_deg")),
            latitude_kind,
        )

    def attributes(self) -> dict[str, float | str]:
        """The site as Dataset attributes: ``launch_latitude_rad``, ``launch_longitude_rad``,
        ``launch_latitude_kind``."""
        return {
            "launch_latitude_rad": self.latitude_rad,
            "launch_longitude_rad": self.longitude_rad,
            "launch_latitude_kind": self.latitude_kind,
        }

    @classmethod
    def from_attributes(cls, attrs: Mapping[str, Any]) -> LaunchSite:
        """The site of Dataset attributes written by :meth:`attributes`."""
        return cls(
            float(attrs["launch_latitude_rad"]),
            float(attrs["launch_longitude_rad"]),
            attrs.get("launch_latitude_kind", "planetocentric"),
        )


KHARKIV = LaunchSite(_core.DEFAULT_LAUNCH_LATITUDE_RAD, _core.DEFAULT_LAUNCH_LONGITUDE_RAD)
"""The paper's launch point, Kharkiv (50.0° N, 36.25° E, planetocentric; the core's default)."""


@dataclass(frozen=True)
class GeodeticSite(_InDegrees):
    """A launch point given as a navigation engineer gives it: geodetic ``latitude_rad``, east
    ``longitude_rad`` (rad) and ``height_m`` (m, along the ellipsoid normal) on the biaxial
    ``ellipsoid`` (an :class:`Ellipsoid` or a preset name; default WGS-84), and the launch azimuth
    ``azimuth_rad`` (rad) of the launch frame.

    Its launch frame L has y ("up") along the ellipsoid normal at the point, the geodetic
    vertical, and x horizontal at ``azimuth_rad`` clockwise from north (seen from above), z = x × y
    (east for azimuth 0): at azimuth 0, L is north-up-east. The triaxial Krasovsky ellipsoid has
    no geodetic latitude here: use :class:`LaunchSite` for it. Build one from degrees with
    :meth:`from_degrees`. A non-finite value, a latitude outside [−π/2, π/2] or a triaxial
    ellipsoid raises :class:`~strapdown.errors.InvalidInputError` naming the field.
    """

    latitude_rad: float
    longitude_rad: float
    height_m: float = 0.0
    ellipsoid: Ellipsoid | str = "wgs84"
    azimuth_rad: float = 0.0

    latitude_kind: ClassVar[Literal["geodetic"]] = "geodetic"
    """How the latitude is measured (read by the core to tell the two site kinds apart)."""

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        latitude_rad = finite_scalar(self.latitude_rad, "launch_site.latitude_rad")
        if abs(latitude_rad) > math.pi / 2:
            raise InvalidInputError(
                f"launch_site.latitude_rad must be within [-pi/2, pi/2] rad, got {latitude_rad}"
            )
        set_(self, "latitude_rad", latitude_rad)
        for key in ("longitude_rad", "height_m", "azimuth_rad"):
            set_(self, key, finite_scalar(getattr(self, key), f"launch_site.{key}"))
        shape = _ellipsoid(self.ellipsoid)
        if not shape.is_biaxial:
            raise InvalidInputError(
                f"launch_site.ellipsoid must be biaxial (a = b) for a geodetic site, got "
                f"{shape.name!r} (a = {shape.a_m} m, b = {shape.b_m} m); use "
                "strapdown.earth.LaunchSite (planetocentric) on a triaxial ellipsoid"
            )
        set_(self, "ellipsoid", shape)

    @classmethod
    def from_degrees(
        cls,
        latitude_deg: float,
        longitude_deg: float,
        height_m: float = 0.0,
        ellipsoid: Ellipsoid | str = "wgs84",
        azimuth_deg: float = 0.0,
    ) -> GeodeticSite:
        """The site at geodetic ``latitude_deg``, east ``longitude_deg`` (degrees) and
        ``height_m`` (m), launch azimuth ``azimuth_deg`` (degrees, clockwise from north)."""
        return cls(
            math.radians(finite_scalar(latitude_deg, "launch_site.latitude_deg")),
            math.radians(finite_scalar(longitude_deg, "launch_site.longitude_deg")),
            height_m,
            ellipsoid,
            math.radians(finite_scalar(azimuth_deg, "launch_site.azimuth_deg")),
        )

    @property
    def shape(self) -> Ellipsoid:
        """The ellipsoid (a preset name resolved)."""
        assert isinstance(self.ellipsoid, Ellipsoid)
        return self.ellipsoid

    def attributes(self) -> dict[str, float | str]:
        """The site as Dataset attributes: ``launch_latitude_rad``, ``launch_longitude_rad``,
        ``launch_latitude_kind`` (``"geodetic"``), ``launch_height_m``, ``launch_azimuth_rad``,
        ``launch_ellipsoid``."""
        return {
            "launch_latitude_rad": self.latitude_rad,
            "launch_longitude_rad": self.longitude_rad,
            "launch_latitude_kind": self.latitude_kind,
            "launch_height_m": self.height_m,
            "launch_azimuth_rad": self.azimuth_rad,
            "launch_ellipsoid": self.shape.name,
        }


Site: TypeAlias = LaunchSite | GeodeticSite
"""A launch point of either kind."""


def site_from_attributes(attrs: Mapping[str, Any]) -> Site:
    """The site of Dataset attributes written by :meth:`LaunchSite.attributes` or
    :meth:`GeodeticSite.attributes` (a custom ellipsoid of a geodetic site is not restored by
    name: its ``launch_ellipsoid`` must be a preset)."""
    if attrs.get("launch_latitude_kind") == "geodetic":
        return GeodeticSite(
            float(attrs["launch_latitude_rad"]),
            float(attrs["launch_longitude_rad"]),
            float(attrs["launch_height_m"]),
            str(attrs["launch_ellipsoid"]),
            float(attrs["launch_azimuth_rad"]),
        )
    return LaunchSite.from_attributes(attrs)


def _launch_site(value: Site) -> Site:
    if not isinstance(value, LaunchSite | GeodeticSite):
        raise InvalidInputError(
            "site must be a strapdown.earth.LaunchSite or GeodeticSite, got " + repr(value)
        )
    return value


def site_and_shape(site: Site, ellipsoid: Ellipsoid | str | None) -> tuple[Site, Ellipsoid]:
    """The site checked and the ellipsoid it is on: ``ellipsoid`` if given (it must be a geodetic
    site's own), else the geodetic site's, else the paper's triaxial Krasovsky."""
    site = _launch_site(site)
    if isinstance(site, GeodeticSite):
        if ellipsoid is not None and _ellipsoid(ellipsoid) != site.shape:
            raise InvalidInputError(
                f"ellipsoid {_ellipsoid(ellipsoid).name!r} differs from the geodetic launch "
                f"site's {site.shape.name!r}; give one (GeodeticSite.ellipsoid) or the same"
            )
        return site, site.shape
    return site, _ellipsoid(KRASOVSKY_TRIAXIAL if ellipsoid is None else ellipsoid)


class Coordinates(NamedTuple):
    """Latitude (rad), east longitude (rad) and height (m); arrays of shape (N,) or scalars."""

    latitude_rad: Any
    longitude_rad: Any
    height_m: Any


class LaunchFrame(NamedTuple):
    """The launch point O in P, ``r_o_p_m`` (3,) in metres, and ``m_lp`` (3, 3), whose columns
    are north, up and east at O in P, so that r_P = r_O + m_lp x_L."""

    r_o_p_m: FloatArray
    m_lp: FloatArray


def _ellipsoid(value: Ellipsoid | str) -> Ellipsoid:
    if isinstance(value, Ellipsoid):
        return value
    if isinstance(value, str):
        return ellipsoid_named(value)
    raise InvalidInputError(
        f"ellipsoid must be an Ellipsoid or one of {sorted(ELLIPSOIDS)}, got {value!r}"
    )


def _single(result: FloatArray, single: bool) -> FloatArray:
    return result[0] if single else result


def _coordinates(columns: tuple[FloatArray, FloatArray, FloatArray], single: bool) -> Coordinates:
    if single:
        return Coordinates(*(float(c[0]) for c in columns))
    return Coordinates(*columns)


def gravity(
    r_p_m: Any,
    model: GravityModelName = "maccullagh",
    ellipsoid: Ellipsoid | str = KRASOVSKY_TRIAXIAL,
    gravity_file: GravityFilePath | None = None,
    gravity_degree: int | None = None,
) -> FloatArray:
    """Gravitation (attraction only) in planetocentric axes, m/s².

    Parameters
    ----------
    r_p_m
        Positions, shape (N, 3) or (3,), metres, planetocentric axes.
    model
        ``"maccullagh"`` (default; the paper's M, A, B, C), ``"paper-printed"`` (the paper's
        eq. 19 with B and C swapped, a misprint; warns), ``"j2"`` (WGS-84), ``"central"``,
        ``"wgs84-normal"`` (the WGS-84 normal field's gravitation), ``"zonal-j6"`` (WGS-84 GM
        and a, EGM96's J2..J6) or ``"spherical-harmonics"`` (``gravity_file``).
    ellipsoid
        Supplies the longitude λ_a of the figure's a-axis (the paper's models only).
    gravity_file, gravity_degree
        For ``"spherical-harmonics"``: the ICGEM ``.gfc`` file and the degree and order to read
        (default: the file's ``max_degree``).

    Returns
    -------
    numpy.ndarray
        Shape (N, 3) or (3,), m/s², planetocentric axes.
    """
    if model not in get_args(GravityModelName):
        raise InvalidInputError(
            f"model must be one of {list(get_args(GravityModelName))}, got {model!r}"
        )
    path, degree = check_gravity_choice(model, gravity_file, gravity_degree)
    if model == "paper-printed":
        warnings.warn(
            "gravity model 'paper-printed' reproduces the paper's eq. (19), whose coefficients "
            "swap the moments B and C (half the J2 effect, a longitude term ~130x too large); "
            "use 'maccullagh' for the correct field",
            PaperMisprintWarning,
            stacklevel=2,
        )
    rows, single = rows3(r_p_m, "r_p_m")
    shape = _ellipsoid(ellipsoid)
    return _single(_core.gravity(rows, model, shape.a_axis_longitude_rad, path, degree), single)


def surface_radius(
    latitude_rad: Any, longitude_rad: Any, ellipsoid: Ellipsoid | str = KRASOVSKY_TRIAXIAL
) -> Any:
    """Ellipsoid radius r_s(φ, λ) in metres at geocentric latitude φ and east longitude λ (rad);
    shape (N,) or a float."""
    latitudes, single = column(latitude_rad, "latitude_rad")
    longitudes, _ = column(longitude_rad, "longitude_rad")
    radii = _core.surface_radius(latitudes, longitudes, _ellipsoid(ellipsoid))
    return float(radii[0]) if single else radii


def planetocentric(r_p_m: Any, ellipsoid: Ellipsoid | str = KRASOVSKY_TRIAXIAL) -> Coordinates:
    """Geocentric latitude (rad), east longitude (rad) and planetocentric height (m) of positions
    ``r_p_m`` (N, 3) or (3,) in metres, planetocentric axes.

    The planetocentric height is ``H = |r| − r_s(φ, λ)``, along the geocentric radius (spec
    section 8). Positions within 1 mm of the centre are refused.
    """
    rows, single = rows3(r_p_m, "r_p_m")
    return _coordinates(_core.planetocentric(rows, _ellipsoid(ellipsoid)), single)


def from_planetocentric(
    latitude_rad: Any,
    longitude_rad: Any,
    height_m: Any,
    ellipsoid: Ellipsoid | str = KRASOVSKY_TRIAXIAL,
) -> FloatArray:
    """Positions (N, 3) or (3,) in metres, planetocentric axes, of geocentric latitude and east
    longitude (rad) and planetocentric height (m), each (N,) or scalar; inverse of
    :func:`planetocentric`."""
    latitudes, single = column(latitude_rad, "latitude_rad")
    longitudes, _ = column(longitude_rad, "longitude_rad")
    heights, _ = column(height_m, "height_m")
    rows = _core.from_planetocentric(latitudes, longitudes, heights, _ellipsoid(ellipsoid))
    return _single(rows, single)


def geodetic(r_p_m: Any, ellipsoid: Ellipsoid | str = WGS84) -> Coordinates:
    """Geodetic latitude (rad), east longitude (rad) and height along the normal (m) of positions
    ``r_p_m`` (N, 3) or (3,) in metres, planetocentric axes. Biaxial ellipsoids only; the default
    is WGS-84."""
    rows, single = rows3(r_p_m, "r_p_m")
    return _coordinates(_core.geodetic(rows, _ellipsoid(ellipsoid)), single)


def from_geodetic(
    latitude_rad: Any, longitude_rad: Any, height_m: Any, ellipsoid: Ellipsoid | str = WGS84
) -> FloatArray:
    """Positions (N, 3) or (3,) in metres, planetocentric axes, of geodetic coordinates; inverse
    of :func:`geodetic`. Biaxial ellipsoids only."""
    latitudes, single = column(latitude_rad, "latitude_rad")
    longitudes, _ = column(longitude_rad, "longitude_rad")
    heights, _ = column(height_m, "height_m")
    rows = _core.from_geodetic(latitudes, longitudes, heights, _ellipsoid(ellipsoid))
    return _single(rows, single)


def launch_frame(site: Site, ellipsoid: Ellipsoid | str | None = None) -> LaunchFrame:
    """The launch point and launch-frame axes for a launch at ``site`` (on the ellipsoid's
    surface for a :class:`LaunchSite`; ``ellipsoid`` defaults to the site's, or the paper's
    triaxial Krasovsky for a :class:`LaunchSite`)."""
    r_o, m_lp = _core.launch_site(*site_and_shape(site, ellipsoid))
    return LaunchFrame(r_o[0], m_lp)


def launch_to_planetocentric(
    r_l_m: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
) -> FloatArray:
    """Planetocentric positions (N, 3) or (3,), metres, of launch-frame coordinates ``r_l_m``
    (north, up, east at the launch point; metres): r_P = r_O + M_LP x_L (the paper's eq. 16)."""
    rows, single = rows3(r_l_m, "r_l_m")
    result = _core.launch_to_planetocentric(
        rows,
        *site_and_shape(site, ellipsoid),
    )
    return _single(result, single)


def planetocentric_to_launch(
    r_p_m: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
) -> FloatArray:
    """Launch-frame coordinates (N, 3) or (3,), metres, of planetocentric positions ``r_p_m``;
    inverse of :func:`launch_to_planetocentric`."""
    rows, single = rows3(r_p_m, "r_p_m")
    result = _core.planetocentric_to_launch(
        rows,
        *site_and_shape(site, ellipsoid),
    )
    return _single(result, single)


def _times(t_s: Any, n: int) -> FloatArray:
    times, single = column(t_s, "t_s")
    return np.full(n, times[0]) if single else times


def inertial_to_planetocentric(
    r_i_m: Any,
    t_s: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
    earth_rate_rad_s: float = EARTH_RATE_RAD_S,
) -> FloatArray:
    """Planetocentric positions (N, 3) or (3,), metres, at times ``t_s`` (N,) or scalar, seconds,
    of points with launch-centred inertial coordinates ``r_i_m`` (metres):
    r_P(t) = R3(ω_e t) (r_O + M_LP x_I). ``earth_rate_rad_s=0`` switches rotation off."""
    rows, single = rows3(r_i_m, "r_i_m")
    result = _core.inertial_to_planetocentric(
        rows,
        _times(t_s, rows.shape[0]),
        *site_and_shape(site, ellipsoid),
        finite_scalar(earth_rate_rad_s, "earth_rate_rad_s"),
    )
    return _single(result, single)


def planetocentric_to_inertial(
    r_p_m: Any,
    t_s: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
    earth_rate_rad_s: float = EARTH_RATE_RAD_S,
) -> FloatArray:
    """Launch-centred inertial coordinates (N, 3) or (3,), metres, of planetocentric positions
    ``r_p_m`` at times ``t_s``; inverse of :func:`inertial_to_planetocentric`."""
    rows, single = rows3(r_p_m, "r_p_m")
    result = _core.planetocentric_to_inertial(
        rows,
        _times(t_s, rows.shape[0]),
        *site_and_shape(site, ellipsoid),
        finite_scalar(earth_rate_rad_s, "earth_rate_rad_s"),
    )
    return _single(result, single)


def earth_relative_velocity(
    r_i_m: Any,
    v_i_m_s: Any,
    t_s: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
    earth_rate_rad_s: float = EARTH_RATE_RAD_S,
) -> FloatArray:
    """Earth-relative velocity in P (N, 3) or (3,), m/s, of points with inertial position
    ``r_i_m`` (m) and inertial velocity ``v_i_m_s`` (m/s) at times ``t_s`` (s):
    v_rel = R3(ω_e t) M_LP v_I − ω_e × r_P."""
    positions, single = rows3(r_i_m, "r_i_m")
    velocities, _ = rows3(v_i_m_s, "v_i_m_s")
    result = _core.earth_relative_velocity(
        positions,
        velocities,
        _times(t_s, positions.shape[0]),
        *site_and_shape(site, ellipsoid),
        finite_scalar(earth_rate_rad_s, "earth_rate_rad_s"),
    )
    return _single(result, single)


def ground_velocity(
    r_l_m: Any,
    site: Site,
    ellipsoid: Ellipsoid | str | None = None,
    earth_rate_rad_s: float = EARTH_RATE_RAD_S,
) -> FloatArray:
    """Inertial velocity (3,), m/s, I axes, of a point at rest on the rotating Earth at
    launch-frame position ``r_l_m`` (3,) at t = 0: M_LPᵀ (ω_e × r_P)."""
    rows, single = rows3(r_l_m, "r_l_m")
    if not single:
        raise InvalidInputError(f"r_l_m must be one 3-vector, got shape {rows.shape}")
    result = _core.ground_velocity(
        tuple(rows[0]),
        *site_and_shape(site, ellipsoid),
        finite_scalar(earth_rate_rad_s, "earth_rate_rad_s"),
    )
    velocity: FloatArray = result[0]
    return velocity
