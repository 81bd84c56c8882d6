"""The layout of a result's ``trajectory.csv``: which ``xarray`` variable becomes which columns.

Shared by the writers (:mod:`strapdown.outputs`) and the replay reader (:mod:`strapdown.truth`),
so neither imports the other and the numerical modules load no file writers.
"""

from __future__ import annotations

AXES = ("x", "y", "z")
"""The vector components, in order."""

CSV_GROUPS: tuple[tuple[str, str, str], ...] = (
    ("a_i_m_s2", "a", "m_s2"),
    ("v_i_m_s", "v", "m_s"),
    ("r_i_m", "r", "m"),
    ("yaw_rad", "", ""),
    ("pitch_rad", "", ""),
    ("roll_rad", "", ""),
    ("latitude_rad", "", ""),
    ("longitude_rad", "", ""),
    ("height_m", "", ""),
    ("omega_b_rad_s", "omega", "rad_s"),
    ("w_b_m_s2", "w", "m_s2"),
)
"""(variable, column prefix, column unit) in column order; a scalar variable has no prefix and
keeps its own name as its column."""


def _csv_columns() -> tuple[str, ...]:
    columns = ["t_s"]
    for variable, prefix, unit in CSV_GROUPS:
        if prefix:
            columns.extend(f"{prefix}_{axis}_{unit}" for axis in AXES)
        else:
            columns.append(variable)
    columns.append("flags")
    return tuple(columns)


CSV_COLUMNS = _csv_columns()
"""The columns of ``trajectory.csv``, in order."""
