"""Simulated bench recordings (issue 15): the plan's table motions flown through the full forward
model of a "true" sensor block (spec section 3, :func:`strapdown.sensors.deflection_angles`),
with the scenario format's instrument errors (misalignment, pick-off noise, bias, scale factor,
quantization; :mod:`strapdown.instruments`), and the reader and writer of recordings.

A recording is one CSV file per segment with the columns of :data:`RECORDING_COLUMNS`: the
segment index, the time ``t_s`` (s, from the segment's start), the six angles as read (rad, by
body axis: β_X β_Y β_Z φ_X φ_Y φ_Z, the column order of the angle logs), the table angle
(rad, the motion as measured) and the per-sample ``flags`` (:mod:`strapdown.flags` bits
``SATURATED`` = 1 and ``FRICTION_BAND`` = 16; rows so flagged are left out of the fit). The
simulated bench writes CSV; :func:`read_recordings` reads any format of ``strapdown process``'s
readers (:func:`strapdown.logs.open_log`), columns by name.
"""

from __future__ import annotations

import dataclasses
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from strapdown import instruments, logs, sensors, simulation
from strapdown._validation import FloatArray
from strapdown.calibration.bench import BenchMotion, segment_motion
from strapdown.calibration.parameters import (
    BIAS,
    INSTRUMENT_SLICES,
    MISALIGNMENT,
    nominal_vector,
    parameter_table,
)
from strapdown.calibration.plan import Plan, PlanError
from strapdown.errors import InvalidInputError
from strapdown.scenario import Instruments
from strapdown.sensors import SensorBlock

__all__ = [
    "EXCLUDED_FLAGS",
    "RECORDING_COLUMNS",
    "IdealRun",
    "Recording",
    "block_of",
    "forward_angles",
    "ideal_run",
    "plan_motions",
    "read_recordings",
    "read_with_errors",
    "recording_text",
    "simulate_plan",
    "true_parameters",
]

RECORDING_COLUMNS: tuple[str, ...] = (
    "segment",
    "t_s",
    "beta_x_rad",
    "beta_y_rad",
    "beta_z_rad",
    "phi_x_rad",
    "phi_y_rad",
    "phi_z_rad",
    "table_angle_rad",
    "flags",
)
"""The columns of a recording CSV."""

SATURATED = 1 << 0
FRICTION_BAND = 1 << 4
EXCLUDED_FLAGS = SATURATED | FRICTION_BAND
"""Flag bits whose samples the fit leaves out (:mod:`strapdown.flags`)."""


class Recording(NamedTuple):
    """One segment as recorded: ``t_s`` (N,), ``beta_rad`` and ``phi_rad`` (N, 3), the
    ``table_angle_rad`` (N,) and ``flags`` (N,) uint32."""

    t_s: FloatArray
    beta_rad: FloatArray
    phi_rad: FloatArray
    table_angle_rad: FloatArray
    flags: npt.NDArray[np.uint32]


def block_of(instruments_section: Instruments) -> SensorBlock:
    """The sensor block of a scenario-format ``[instruments]`` section: the paper's block at its
    damping ratio with the section's per-instrument overrides."""
    paper = SensorBlock.paper(damping_ratio=instruments_section.damping_ratio)
    overrides = (
        instruments_section.g1,
        instruments_section.g2,
        instruments_section.g3,
        instruments_section.a1,
        instruments_section.a2,
        instruments_section.a3,
    )
    try:
        gyros = [
            dataclasses.replace(item, **override.model_dump(exclude_none=True))
            for item, override in zip(paper.gyros, overrides[:3], strict=True)
        ]
        accelerometers = [
            dataclasses.replace(item, **override.model_dump(exclude_none=True))
            for item, override in zip(paper.accelerometers, overrides[3:], strict=True)
        ]
        return dataclasses.replace(
            paper,
            gyros=(gyros[0], gyros[1], gyros[2]),
            accelerometers=(accelerometers[0], accelerometers[1], accelerometers[2]),
        )
    except InvalidInputError as error:
        raise PlanError(f"[instruments] tables: {error}") from None


def true_parameters(plan: Plan) -> FloatArray:
    """The parameters (the order of :func:`strapdown.calibration.parameters.parameter_table`)
    the simulated bench of ``plan`` is built with: its ``true`` block's (default the nominal's)
    ratios and dry friction, the biases of its ``errors`` on top of the block's
    ``pickoff_bias_rad`` and the misalignments of its ``errors``: what a calibration from its
    recordings should recover."""
    true_block = block_of(plan.true if plan.true is not None else plan.nominal)
    values = nominal_vector(parameter_table(true_block))
    errors = simulation.errors_of_section(plan.errors)
    for name, part in zip(instruments.INSTRUMENTS, INSTRUMENT_SLICES, strict=True):
        pickoff = errors.pickoff.get(name, instruments.PickoffErrors())
        values[part.start + BIAS] += pickoff.bias_rad
        values[part][MISALIGNMENT] = errors.misalignment_rad.get(name, (0.0, 0.0, 0.0))
    return values


def plan_motions(plan: Plan) -> list[BenchMotion]:
    """The truth of every segment of ``plan``."""
    return [segment_motion(plan, index) for index in range(len(plan.segments))]


def forward_angles(
    motions: Sequence[BenchMotion],
    block: SensorBlock,
    max_step_s: float = sensors.DEFAULT_MAX_STEP_S,
    misalignment_rad: Mapping[str, FloatArray] | None = None,
) -> list[sensors.DeflectionAngles]:
    """The ideal angles of ``block`` in each segment (full physics, started on the slow manifold
    of the segment's first sample), its instruments misaligned by ``misalignment_rad``
    (rotation vectors by instrument name, as :func:`strapdown.sensors.deflection_angles`)."""
    return [
        sensors.deflection_angles(
            motion.t_s,
            motion.omega_b_rad_s,
            motion.omega_dot_b_rad_s2,
            motion.w_b_m_s2,
            block,
            "full",
            max_step_s,
            misalignment_rad=misalignment_rad,
        )
        for motion in motions
    ]


class IdealRun(NamedTuple):
    """The true block's angles over a plan before the pick-off errors: the segments'
    ``motions``, the ``beta_rad`` and ``phi_rad`` (N, 3) of all segments one after another
    (misalignment applied) and each segment's forward-model ``flags``."""

    motions: list[BenchMotion]
    beta_rad: FloatArray
    phi_rad: FloatArray
    flags: list[npt.NDArray[np.uint32]]


def ideal_run(plan: Plan, max_step_s: float = sensors.DEFAULT_MAX_STEP_S) -> IdealRun:
    """The angles of the plan's ``true`` block (default: the nominal one) under each segment's
    motion, with the misalignment of the plan's ``errors``, before the pick-off errors."""
    true_block = block_of(plan.true if plan.true is not None else plan.nominal)
    misalignment = simulation.errors_of_section(plan.errors).misalignment_rad
    motions = plan_motions(plan)
    betas, phis, flags = [], [], []
    for motion in motions:
        segment_flags = np.zeros(motion.t_s.shape[0], dtype=np.uint32)

        def forward(
            omega: FloatArray, omega_dot: FloatArray, w: FloatArray, t_s: FloatArray = motion.t_s
        ) -> tuple[FloatArray, FloatArray]:
            nonlocal segment_flags
            angles = sensors.deflection_angles(
                t_s, omega, omega_dot, w, true_block, "full", max_step_s
            )
            segment_flags = segment_flags | angles.flags
            return angles.beta_rad, angles.phi_rad

        beta, phi = instruments.misaligned_angles(
            forward, motion.omega_b_rad_s, motion.omega_dot_b_rad_s2, motion.w_b_m_s2, misalignment
        )
        betas.append(beta)
        phis.append(phi)
        flags.append(segment_flags)
    return IdealRun(motions, np.concatenate(betas), np.concatenate(phis), flags)


def read_with_errors(plan: Plan, run: IdealRun, seed: int | None = None) -> list[Recording]:
    """The recordings of ``run`` read with the plan's pick-off errors (noise drawn from
    ``seed``, default the plan's ``errors.seed``; the segments' samples drawn as one run,
    segment after segment)."""
    errors = simulation.errors_of_section(plan.errors)
    beta_all, phi_all = instruments.apply_pickoff_errors(
        run.beta_rad, run.phi_rad, errors.pickoff, errors.seed if seed is None else seed
    )
    bounds = np.cumsum([0, *(m.t_s.shape[0] for m in run.motions)])
    return [
        Recording(
            motion.t_s,
            beta_all[bounds[i] : bounds[i + 1]],
            phi_all[bounds[i] : bounds[i + 1]],
            motion.table_angle_rad,
            run.flags[i],
        )
        for i, motion in enumerate(run.motions)
    ]


def simulate_plan(
    plan: Plan, seed: int | None = None, max_step_s: float = sensors.DEFAULT_MAX_STEP_S
) -> list[Recording]:
    """The recordings a bench would give for ``plan``: :func:`ideal_run` read with the pick-off
    errors (:func:`read_with_errors`)."""
    return read_with_errors(plan, ideal_run(plan, max_step_s), seed)


def recording_text(index: int, recording: Recording) -> str:
    """The CSV text of segment ``index``'s recording."""
    buffer = io.StringIO()
    buffer.write(",".join(RECORDING_COLUMNS) + "\n")
    table = np.column_stack(
        [recording.t_s, recording.beta_rad, recording.phi_rad, recording.table_angle_rad]
    )
    for row, flag in zip(table, recording.flags, strict=True):
        buffer.write(f"{index}," + ",".join(f"{v:.17g}" for v in row) + f",{int(flag)}\n")
    return buffer.getvalue()


def _read_one(path: Path) -> dict[int, npt.NDArray[np.float64]]:
    """The rows of one recording by segment index: (n, 8) arrays of t_s, the six angles, the
    table angle and the flags. Read by the angle-log readers of ``strapdown process``
    (:func:`strapdown.logs.open_log`: CSV, Parquet, HDF5 or MAT by the extension; columns by
    name, so extra columns are ignored; every value finite, a bad one named by row)."""
    reader = logs.open_log(path, RECORDING_COLUMNS, integer_columns=("segment", "flags"))
    columns = logs.read_all(reader)
    if not columns:
        raise InvalidInputError(f"recording {str(path)!r} has no rows")
    segment = np.asarray(columns["segment"])
    flags = np.asarray(columns["flags"])
    for name, values in (("segment", segment), ("flags", flags)):
        bad = np.flatnonzero((values < 0) | (values > np.iinfo(np.uint32).max))
        if bad.size:
            raise InvalidInputError(
                f"recording {str(path)!r}, {reader.row_name(int(bad[0]))}: column {name!r} is "
                f"{int(values[bad[0]])}; must be a non-negative integer"
                + (" below 2**32" if name == "flags" else "")
            )
    table = np.column_stack([np.asarray(columns[name]) for name in RECORDING_COLUMNS[1:-1]])
    table = np.column_stack([table, flags.astype(np.float64)])
    return {int(index): table[segment == index] for index in np.unique(segment)}


def read_recordings(paths: Sequence[str | Path], plan: Plan) -> list[Recording]:
    """The recordings in the files ``paths`` (CSV, Parquet, HDF5 or MAT, read by the angle-log
    readers of :mod:`strapdown.logs`), one :class:`Recording` per segment of ``plan``, checked
    against it (every segment present once, its sample times the plan's)."""
    rows: dict[int, npt.NDArray[np.float64]] = {}
    for path in paths:
        for index, segment_rows in _read_one(Path(path)).items():
            if index in rows:
                raise InvalidInputError(f"segment {index} appears in more than one recording")
            rows[index] = segment_rows
    expected = set(range(len(plan.segments)))
    if set(rows) != expected:
        raise InvalidInputError(
            f"the recordings hold segments {sorted(rows)}; plan {plan.name!r} has segments "
            f"{sorted(expected)}"
        )
    recordings = []
    for index in range(len(plan.segments)):
        table = rows[index]
        t_s = table[:, 0]
        planned = plan.segment_times_s(index)
        if t_s.shape != planned.shape or not np.allclose(t_s, planned, atol=1e-9, rtol=0.0):
            raise InvalidInputError(
                f"segment {index}: {t_s.shape[0]} samples whose times are not the plan's "
                f"{planned.shape[0]} samples at {plan.rate_hz} Hz from 0 s"
            )
        recordings.append(
            Recording(
                np.ascontiguousarray(planned),
                np.ascontiguousarray(table[:, 1:4]),
                np.ascontiguousarray(table[:, 4:7]),
                np.ascontiguousarray(table[:, 7]),
                table[:, 8].astype(np.uint32),
            )
        )
    return recordings
