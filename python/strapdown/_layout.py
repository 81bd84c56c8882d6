"""The layout of a result's ``trajectory.csv``: which ``xarray`` variable becomes which columns.

Shared by the writers (:mod:`strapdown.outputs`) and the replay reader (:mod:`strapdown.truth`),
so neither imports the other and the numerical modules load no file writers.
"""

from __future__ import annotations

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

_PREFIX_AND_UNIT = {variable: (prefix, unit) for variable, prefix, unit in CSV_GROUPS if prefix}


def component_column(variable: str, axis: str) -> str:
    """The CSV column of component ``axis`` (``"x"``, ``"y"``, ``"z"``) of the vector
    ``variable`` (e.g. ``"a_i_m_s2"``, ``"x"`` → ``"a_i_x_m_s2"``)."""
    prefix, unit = _PREFIX_AND_UNIT[variable]
    return f"{prefix}_{axis}_{unit}"


def _csv_columns() -> tuple[str, ...]:
    columns = ["t_s"]
    for variable, prefix, _ in CSV_GROUPS:
        if prefix:
            columns.extend(component_column(variable, axis) for axis in AXES)
        else:
            columns.append(variable)
    columns.append("flags")
    return tuple(columns)


CSV_COLUMNS = _csv_columns()
"""The columns of ``trajectory.csv``, in order."""
