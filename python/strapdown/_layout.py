"""The layout of a result's ``trajectory.csv``: which ``xarray`` variable becomes which columns.

Shared by the writers (:mod:`strapdown.outputs`) and the replay reader (:mod:`strapdown.truth`),
so neither imports the other and the numerical modules load no file writers.
"""

from __future__ import annotations

from collections.abc import Collection

AXES = ("x", "y", "z")
"""The vector components, in order."""

CSV_GROUPS: tuple[tuple[str, str, str], ...] = (
    ("a_i_m_s2", "a_i", "m_s2"),
    ("v_i_m_s", "v_i", "m_s"),
    ("r_i_m", "r_i", "m"),
    ("yaw_rad", "", ""),
    ("pitch_rad", "", ""),
    ("roll_rad", "", ""),
    ("latitude_rad", "", ""),
    ("longitude_rad", "", ""),
    ("height_m", "", ""),
    ("omega_b_rad_s", "omega_b", "rad_s"),
    ("w_b_m_s2", "w_b", "m_s2"),
)
"""(variable, column prefix, column unit) in column order; a scalar variable has no prefix and
keeps its own name as its column. A vector's prefix is its quantity and frame, so that each
column names both: ``a_i_x_m_s2`` is the x component of a_I in m/s², ``omega_b_x_rad_s`` that
of ω_B in rad/s (``<quantity>_<frame>_<axis>_<unit>``)."""

EXTRA_CSV_GROUPS: tuple[tuple[str, str, str], ...] = (
    ("r_p_m", "r_p", "m"),
    ("v_rel_p_m_s", "v_rel_p", "m_s"),
    ("geodetic_latitude_rad", "", ""),
    ("geodetic_longitude_rad", "", ""),
    ("geodetic_height_m", "", ""),
    ("v_north_m_s", "", ""),
    ("v_east_m_s", "", ""),
    ("v_down_m_s", "", ""),
    ("local_heading_rad", "", ""),
    ("local_pitch_rad", "", ""),
    ("local_roll_rad", "", ""),
)
"""Columns written after :data:`CSV_GROUPS` (before ``flags``) when the result has the variable:
the Earth-fixed position and velocity (P = ECEF) always, the geodetic and local-level (NED)
ones on a biaxial ellipsoid only (``docs/conventions.md``)."""

_PREFIX_AND_UNIT = {
    variable: (prefix, unit) for variable, prefix, unit in CSV_GROUPS + EXTRA_CSV_GROUPS if prefix
}


def component_column(variable: str, axis: str) -> str:
    """The CSV column of component ``axis`` (``"x"``, ``"y"``, ``"z"``) of the vector
    ``variable`` (e.g. ``"a_i_m_s2"``, ``"x"`` → ``"a_i_x_m_s2"``)."""
    prefix, unit = _PREFIX_AND_UNIT[variable]
    return f"{prefix}_{axis}_{unit}"


FLAG_COLUMNS = ("flags", "instrument_flags")
"""The integer columns that end a ``trajectory.csv``: ``flags`` always, ``instrument_flags``
(:class:`strapdown.flags.InstrumentFlag`) when the result has the variable."""


def _csv_columns(
    groups: tuple[tuple[str, str, str], ...] = CSV_GROUPS, flags: tuple[str, ...] = ("flags",)
) -> tuple[str, ...]:
    columns = ["t_s"]
    for variable, prefix, _ in groups:
        if prefix:
            columns.extend(component_column(variable, axis) for axis in AXES)
        else:
            columns.append(variable)
    columns.extend(flags)
    return tuple(columns)


CSV_COLUMNS = _csv_columns()
"""The columns every ``trajectory.csv`` has, in order (:func:`csv_groups` adds those of
:data:`EXTRA_CSV_GROUPS` the result holds before ``flags``, :func:`flag_columns`
``instrument_flags`` after it)."""


def csv_groups(variables: Collection[str]) -> tuple[tuple[str, str, str], ...]:
    """The groups of a ``trajectory.csv`` of a result with ``variables``: :data:`CSV_GROUPS`, then
    those of :data:`EXTRA_CSV_GROUPS` among the variables."""
    return CSV_GROUPS + tuple(group for group in EXTRA_CSV_GROUPS if group[0] in variables)


def flag_columns(variables: Collection[str]) -> tuple[str, ...]:
    """The flag columns (:data:`FLAG_COLUMNS`) of a result with ``variables``, in order."""
    return tuple(name for name in FLAG_COLUMNS if name == "flags" or name in variables)


def csv_columns(variables: Collection[str]) -> tuple[str, ...]:
    """The columns of the ``trajectory.csv`` of a result with ``variables``, in order."""
    return _csv_columns(csv_groups(variables), flag_columns(variables))
