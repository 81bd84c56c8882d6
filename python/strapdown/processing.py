"""Navigating a recorded log (issue 13, items 5 and 6): the ``CONFIG.toml`` schema of
``strapdown process`` and the streaming run, reader → units and body axes → navigator.

A log holds either the deflection angles β and φ of this project's instruments (``kind =
"angles"``: the compensation of blocks 1–2 at ``[compensation] level`` with the sensor block of
``[instruments]``, then blocks 3–7; spec sections 4–8) or the samples of a conventional IMU
(``kind = "imu"``): body rates and specific forces, or angle and velocity increments, in the
named body axes (``frd``, ``flu`` or the paper's), turned once into the paper's axes at input.
The columns are chosen by name, each group with its unit (:data:`strapdown.logs.UNITS`) and each
column with an optional scale factor (``[input.scale]``): SI value = raw × scale × unit factor.
Time is in seconds, or in integer ticks with ``tick_rate_hz``.

Time stamps (``[time]``), the rule the docs state (``docs/process.md``):

- the nominal interval Δ is ``sample_interval_s`` if given, else the median of the log's first
  1000 intervals (those of the first chunk if it is shorter; chunks are 65 536 rows by default);
- a time that does not increase is an error naming the row;
- an interval longer than (1 + ``gap_tolerance``)·Δ is a gap, handled by ``gap_policy``:
  ``stop`` (the default: an error naming the row), ``bridge`` (IMU logs: the run integrates over
  the gap as over any interval, and the first output row at or after it carries
  ``time_gap`` = 1) or ``split`` (the log is cut there; each segment is navigated on its own
  from ``[initial]``);
- any shorter interval is jitter: an IMU run integrates over it as it is; an angle log's
  compensation needs even sampling, so within a segment every interval must be within the core's
  relative tolerance (``INTERVAL_TOLERANCE``, 1e-6) of the segment's mean interval, as for
  :func:`strapdown.process_angles`.

Defaults by context (item 6): a recorded log is real data, so an unset ``[initial] ellipsoid``
is WGS-84, ``[earth] gravity_model`` the WGS-84 normal field (``wgs84-normal``) and ``rotation``
on; scenarios keep the paper's. :func:`defaults_in_force` lists every default a run uses, for
``summary.json`` and the command's output.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal, cast

import numpy as np
import xarray as xr
from pydantic import BaseModel, Field, ValidationError, model_validator

from strapdown import _core, logs, navigation
from strapdown._validation import FloatArray
from strapdown.earth import GravityModelName
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.frames import BodyAxesName, body_axes_matrix
from strapdown.logs import LogFormat
from strapdown.navigation import NavigationConfig
from strapdown.scenario import (
    AidingSection,
    Compensation,
    GeodeticInitial,
    Instruments,
    Navigation,
    Outputs,
    PositiveFloat,
    _Section,
)

__all__ = [
    "CONTEXT_DEFAULTS",
    "EarthSection",
    "Gap",
    "InputSection",
    "ProcessConfig",
    "ProcessRun",
    "TimeSection",
    "defaults_in_force",
    "load_config",
    "navigation_config",
    "parse_config",
    "process",
    "run",
]

Columns3 = Annotated[list[Annotated[str, Field(min_length=1)]], Field(min_length=3, max_length=3)]

RATE_UNITS = ("rad_s", "deg_s", "deg_h")
"""Units of body-rate columns."""
ANGLE_INCREMENT_UNITS = ("rad", "deg")
"""Units of angle-increment columns (and of β, φ)."""
FORCE_UNITS = ("m_s2", "g")
"""Units of specific-force columns."""
VELOCITY_INCREMENT_UNITS = ("m_s",)
"""Units of velocity-increment columns."""

REAL_DATA_GRAVITY: GravityModelName = "wgs84-normal"
"""The gravity model of a log whose ``[earth] gravity_model`` is unset: the WGS-84 normal field."""
NOMINAL_INTERVALS = 1000
"""How many of the first intervals give the nominal interval (their median)."""


class InputSection(_Section):
    """``[input]``: the log's kind, format and columns (names as in the file)."""

    kind: Literal["imu", "angles"]
    format: LogFormat | None = None
    delimiter: Annotated[str, Field(min_length=1, max_length=1)] = ","
    time_column: Annotated[str, Field(min_length=1)]
    time_unit: Literal["s", "ticks"] = "s"
    tick_rate_hz: PositiveFloat | None = None
    gyro_columns: Columns3 | None = None
    gyro_unit: str | None = None
    accel_columns: Columns3 | None = None
    accel_unit: str | None = None
    body_axes: BodyAxesName | None = None
    beta_columns: Columns3 | None = None
    phi_columns: Columns3 | None = None
    angle_unit: Literal["rad", "deg"] = "rad"
    scale: dict[str, float] = Field(default_factory=dict)
    chunk_rows: Annotated[int, Field(ge=1, le=10_000_000)] = logs.DEFAULT_CHUNK_ROWS

    @model_validator(mode="after")
    def _columns_of_the_kind(self) -> InputSection:
        imu = ("gyro_columns", "gyro_unit", "accel_columns", "accel_unit", "body_axes")
        angles = ("beta_columns", "phi_columns")
        needed, refused = (imu, angles) if self.kind == "imu" else (angles, imu[:4])
        for key in needed:
            if getattr(self, key) is None:
                raise ValueError(f"input.{key}: required for kind {self.kind!r}")
        for key in refused:
            if getattr(self, key) is not None:
                raise ValueError(f"input.{key}: not allowed for kind {self.kind!r}")
        if self.kind == "angles" and self.body_axes not in (None, "paper"):
            raise ValueError(
                f"input.body_axes = {self.body_axes!r}: an angle log is in the instruments' own "
                "(the paper's) axes; give 'paper' or leave it out"
            )
        if self.kind == "imu":
            self._units_agree()
        if (self.time_unit == "ticks") != (self.tick_rate_hz is not None):
            raise ValueError(
                "input.tick_rate_hz: required when time_unit = 'ticks' and allowed only then; "
                f"time_unit is {self.time_unit!r}"
            )
        names = self.columns()
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ValueError(f"input: columns named more than once: {repeated}")
        for column, factor in self.scale.items():
            if column not in names:
                raise ValueError(
                    f"input.scale.{column}: not a column this log reads; they are {names}"
                )
            if not (math.isfinite(factor) and factor != 0.0):
                raise ValueError(f"input.scale.{column} = {factor!r}: must be finite and not 0")
        return self

    def _units_agree(self) -> None:
        gyro, accel = self.gyro_unit, self.accel_unit
        allowed_gyro = RATE_UNITS + ANGLE_INCREMENT_UNITS
        allowed_accel = FORCE_UNITS + VELOCITY_INCREMENT_UNITS
        if gyro not in allowed_gyro:
            raise ValueError(
                f"input.gyro_unit = {gyro!r}: unknown unit; allowed: {', '.join(RATE_UNITS)} "
                f"(rates) or {', '.join(ANGLE_INCREMENT_UNITS)} (angle increments)"
            )
        if accel not in allowed_accel:
            raise ValueError(
                f"input.accel_unit = {accel!r}: unknown unit; allowed: {', '.join(FORCE_UNITS)} "
                f"(specific force) or {', '.join(VELOCITY_INCREMENT_UNITS)} (velocity increments)"
            )
        if (gyro in RATE_UNITS) != (accel in FORCE_UNITS):
            raise ValueError(
                f"input.accel_unit = {accel!r} with gyro_unit = {gyro!r}: give rates with "
                "specific forces or angle increments with velocity increments"
            )

    @property
    def increments(self) -> bool:
        """True for an IMU log of angle and velocity increments."""
        return self.kind == "imu" and self.gyro_unit in ANGLE_INCREMENT_UNITS

    def vector_groups(self) -> list[tuple[list[str], str]]:
        """(columns, unit) of the two vector inputs, in the navigator's order."""
        if self.kind == "angles":
            assert self.beta_columns is not None
            assert self.phi_columns is not None
            return [(self.beta_columns, self.angle_unit), (self.phi_columns, self.angle_unit)]
        assert self.gyro_columns is not None
        assert self.accel_columns is not None
        return [
            (self.gyro_columns, str(self.gyro_unit)),
            (self.accel_columns, str(self.accel_unit)),
        ]

    def columns(self) -> list[str]:
        """Every column the log is read for: time first."""
        names = [self.time_column]
        for group, _ in self.vector_groups():
            names.extend(group)
        return names

    def column_keys(self) -> dict[str, str]:
        """Each column the log is read for and the key that names it (``input.gyro_columns[1]``),
        for the messages of a missing column."""
        keys = {self.time_column: "input.time_column"}
        for key in ("gyro_columns", "accel_columns", "beta_columns", "phi_columns"):
            for i, name in enumerate(getattr(self, key) or ()):
                keys[name] = f"input.{key}[{i}]"
        return keys


class TimeSection(_Section):
    """``[time]``: the time-stamp rule of the module note."""

    gap_tolerance: Annotated[float, Field(gt=0.0, le=1.0e6)] = 0.5
    gap_policy: Literal["stop", "bridge", "split"] = "stop"
    sample_interval_s: PositiveFloat | None = None


class EarthSection(_Section):
    """``[earth]``: the gravity model and the Earth's rotation (unset: the real-data defaults of
    the module note)."""

    gravity_model: GravityModelName | None = None
    rotation: bool | None = None


class ProcessConfig(_Section):
    """A validated ``CONFIG.toml`` of ``strapdown process`` (:func:`load_config`)."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$")]
    description: str = ""
    input: InputSection
    time: TimeSection = Field(default_factory=TimeSection)
    initial: GeodeticInitial
    earth: EarthSection = Field(default_factory=EarthSection)
    instruments: Instruments = Field(default_factory=Instruments)
    compensation: Compensation = Field(default_factory=Compensation)
    navigation: Navigation = Field(default_factory=Navigation)
    outputs: Outputs = Field(default_factory=Outputs)
    aiding: AidingSection = Field(default_factory=AidingSection)

    @model_validator(mode="after")
    def _policy_of_the_kind(self) -> ProcessConfig:
        if self.input.kind == "angles" and self.aiding.vertical == "barometric":
            raise ValueError(
                "aiding.vertical = 'barometric': per-sample heights are read with IMU logs; an "
                "angle log takes 'known-height' or 'off'"
            )
        column = self.aiding.height_column
        if column is not None and column in self.input.columns():
            raise ValueError(f"aiding.height_column = {column!r} is already an input column")
        if self.input.kind == "angles" and self.time.gap_policy == "bridge":
            raise ValueError(
                "time.gap_policy = 'bridge': an angle log's compensation needs even sampling "
                "and cannot bridge a gap; use 'stop' or 'split'"
            )
        return self

    def columns(self) -> list[str]:
        """Every column the log is read for: the input's, then the aiding's height."""
        height = self.aiding.height_column
        return self.input.columns() + ([height] if height is not None else [])

    def column_keys(self) -> dict[str, str]:
        """Each column the log is read for and the key that names it."""
        height = self.aiding.height_column
        extra = {height: "aiding.height_column"} if height is not None else {}
        return self.input.column_keys() | extra

    @property
    def ellipsoid(self) -> str:
        """The ellipsoid in force."""
        return self.initial.ellipsoid

    @property
    def gravity_model(self) -> GravityModelName:
        """The gravity model in force."""
        if self.earth.gravity_model is not None:
            return self.earth.gravity_model
        return REAL_DATA_GRAVITY

    @property
    def rotation(self) -> bool:
        """Whether the Earth rotates in this run."""
        return True if self.earth.rotation is None else self.earth.rotation


def _message(error: dict[str, Any], model: type[BaseModel]) -> str:
    location = tuple(p for p in error["loc"] if not (isinstance(p, str) and "[" in p))
    path = ".".join(str(p) for p in location)
    text = str(error["msg"]).removeprefix("Value error, ")
    if error["type"] == "extra_forbidden":
        section: Any = model
        for part in location[:-1]:
            fields = getattr(section, "model_fields", {})
            section = fields[part].annotation if part in fields else None
        keys = sorted(getattr(section, "model_fields", {}))
        return f"{path}: unknown key; allowed keys here: {', '.join(keys) or 'none'}"
    if error["type"] == "missing":
        return f"{path}: required key is missing"
    if not location or text.startswith(path):
        return text
    return f"{path} = {error['input']!r}: {text}"


def parse_config(text: str, source: str = "config") -> ProcessConfig:
    """The process configuration in the TOML ``text``; ``source`` names it in messages. A
    UTF-8 byte-order mark is allowed, as in scenarios."""
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{source} is not valid TOML: {error}") from None
    try:
        return ProcessConfig.model_validate(data)
    except ValidationError as error:
        problems = "; ".join(
            _message(cast(dict[str, Any], e), ProcessConfig) for e in error.errors()
        )
        raise ScenarioError(f"{source} is not a valid process configuration: {problems}") from None


def load_config(path: str | Path) -> ProcessConfig:
    """The process configuration in the TOML file ``path``."""
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) and error.strerror else error
        raise ScenarioError(f"cannot read config file {str(file)!r}: {reason}") from None
    return parse_config(text, f"config file {str(file)!r}")


CONTEXT_DEFAULTS = {  # why each default by context is what it is (printed by the command)
    "initial.ellipsoid": "real data: WGS-84 (scenarios keep the paper's triaxial Krasovsky)",
    "earth.gravity_model": "real data: WGS-84 normal gravity (scenarios keep MacCullagh)",
    "earth.rotation": "real data: the Earth rotates (scenarios keep the paper's non-rotating)",
}


def defaults_in_force(config: ProcessConfig, log: str | Path | None = None) -> dict[str, Any]:
    """Every key of ``config`` left out, with the value the run uses: ``{"section.key": value}``,
    the real-data defaults of the module note among them; ``input.format`` from the extension of
    ``log`` when it is given."""
    found: dict[str, Any] = {}

    def walk(model: BaseModel, prefix: str) -> None:
        for key in type(model).model_fields:
            value = getattr(model, key)
            if isinstance(value, BaseModel):
                walk(value, f"{prefix}{key}.")
            elif key not in model.model_fields_set:
                found[f"{prefix}{key}"] = value

    for section in ("input", "time", "initial", "earth", "navigation", "outputs", "aiding"):
        walk(getattr(config, section), f"{section}.")
    if config.input.kind == "angles":
        walk(config.compensation, "compensation.")
        if not config.instruments.model_fields_set:
            found["instruments"] = "the paper's sensor block (Table 1)"
    if config.input.kind == "imu":
        del found["input.angle_unit"]
    elif config.input.body_axes is None:
        found["input.body_axes"] = "paper"
    if config.input.format is None and log is not None:
        found["input.format"] = logs.format_of(Path(log))
    if config.initial.velocity_ned_m_s is None:
        found["initial.velocity_ned_m_s"] = [0.0, 0.0, 0.0]
    found["earth.gravity_model"] = (
        config.gravity_model if config.earth.gravity_model is None else None
    )
    found["earth.rotation"] = config.rotation if config.earth.rotation is None else None
    return {key: value for key, value in found.items() if value is not None}


def navigation_config(config: ProcessConfig) -> NavigationConfig:
    """The :class:`~strapdown.navigation.NavigationConfig` of ``config`` (the real-data defaults
    applied): the geodetic site and local-level initial state of ``[initial]``
    (:meth:`strapdown.scenario.GeodeticInitial.navigation_fields`), the paper's body axes (the
    log's are turned at input, :func:`run`)."""
    return NavigationConfig(
        **config.initial.navigation_fields(),
        gravity_model=config.gravity_model,
        earth_rotation=config.rotation,
        decimation=config.outputs.decimation,
        attitude_method=config.navigation.attitude_method,
        vertical_aiding=config.aiding.vertical_aiding(),
    )


@dataclasses.dataclass(frozen=True)
class Gap:
    """A gap in the time stamps: before data ``row`` (from 0; ``where`` as the messages name it)
    at ``t_s``, the interval ``interval_s`` where the nominal one is ``nominal_s`` (s)."""

    row: int
    where: str
    t_s: float
    interval_s: float
    nominal_s: float


@dataclasses.dataclass
class ProcessRun:
    """What :func:`run` gives: one Dataset per segment (one unless ``gap_policy = "split"``),
    the gaps met, the rows read and the defaults in force."""

    segments: list[xr.Dataset]
    gaps: list[Gap]
    rows: int
    defaults: dict[str, Any]


class _Times:
    """The time-stamp rule over consecutive chunks: refuses a time that does not increase and
    finds the gaps (the module note)."""

    def __init__(self, config: ProcessConfig, reader: logs.LogReader) -> None:
        self._reader = reader
        self._tolerance = config.time.gap_tolerance
        self._policy = config.time.gap_policy
        self.nominal_s = config.time.sample_interval_s
        self._previous_s: float | None = None

    def _nominal(self, t_s: FloatArray) -> float | None:
        """Δ: the configured interval, else the median of the first intervals, up to
        :data:`NOMINAL_INTERVALS` of them, of the first chunk with two rows or more."""
        if self.nominal_s is None and t_s.size > 1:
            self.nominal_s = float(np.median(np.diff(t_s[: NOMINAL_INTERVALS + 1])))
        return self.nominal_s

    def check(self, t_s: FloatArray, first_row: int) -> list[Gap]:
        """The gaps before rows of this chunk (``t_s``, its first row ``first_row``)."""
        previous = self._previous_s
        steps = np.diff(t_s) if previous is None else np.diff(t_s, prepend=previous)
        offset = 1 if previous is None else 0
        # Reductions first (no temporary per row); the rows are looked for only when one fails.
        if steps.size and not steps.min() > 0.0:
            i = int(np.flatnonzero(~(steps > 0.0))[0]) + offset
            before = float(t_s[i - 1]) if i > 0 else previous
            raise InvalidInputError(
                f"log {str(self._reader.path)!r}, {self._reader.row_name(first_row + i)}: time "
                f"{float(t_s[i])!r} s does not increase (the row before has {before!r} s); time "
                "stamps must increase strictly"
            )
        self._previous_s = float(t_s[-1])
        nominal = self._nominal(t_s)
        if nominal is None or not steps.size:
            return []
        limit = nominal * (1.0 + self._tolerance)
        gaps: list[Gap] = []
        if not steps.max() > limit:
            return gaps
        for k in np.flatnonzero(steps > limit):
            i = int(k) + offset
            gap = Gap(
                first_row + i,
                self._reader.row_name(first_row + i),
                float(t_s[i]),
                float(steps[k]),
                nominal,
            )
            if self._policy == "stop":
                raise InvalidInputError(
                    f"log {str(self._reader.path)!r}, {gap.where}: a gap of {gap.interval_s:.9g} "
                    f"s before t = {gap.t_s!r} s, where the sample interval is {nominal:.9g} s "
                    f"and time.gap_tolerance = {self._tolerance:g} allows up to {limit:.9g} s; "
                    "set time.gap_policy = 'bridge' or 'split' to go on past it"
                )
            gaps.append(gap)
        return gaps


def _reader(path: Path, config: ProcessConfig, columns: list[str]) -> logs.LogReader:
    spec = config.input
    return logs.open_log(
        path,
        columns,
        format=spec.format,
        integer_columns=[spec.time_column] if spec.time_unit == "ticks" else [],
        delimiter=spec.delimiter,
        chunk_rows=spec.chunk_rows,
        keys=config.column_keys(),
    )


def _times_s(config: ProcessConfig, chunk: logs.Chunk) -> FloatArray:
    spec = config.input
    raw = chunk.columns[spec.time_column]
    if spec.time_unit == "ticks":
        assert spec.tick_rate_hz is not None
        return np.asarray(raw / spec.tick_rate_hz, dtype=np.float64)
    return cast(FloatArray, raw)


def _axes_permutation(body_axes: BodyAxesName) -> list[tuple[int, float]]:
    """For each of the paper's body axes, the named axis it is and the sign: the rows of
    :func:`strapdown.frames.body_axes_matrix`, each a signed unit vector."""
    if body_axes == "paper":
        return [(0, 1.0), (1, 1.0), (2, 1.0)]
    matrix = np.asarray(body_axes_matrix(body_axes))
    permutation = []
    for row in matrix:
        j = int(np.argmax(np.abs(row)))
        if abs(row[j]) != 1.0 or np.count_nonzero(row) != 1:  # pragma: no cover - the core's
            raise InvalidInputError(f"body axes {body_axes!r} are not a signed permutation")
        permutation.append((j, float(row[j])))
    return permutation


Columns = tuple[list[FloatArray], list[FloatArray], list[tuple[float, float]]]
"""A chunk's two vector inputs as :meth:`strapdown.navigation.Navigator.feed_columns` takes
them: three columns each along the paper's body axes, and (scale, signed unit factor) each."""


def _vector_columns(config: ProcessConfig, chunk: logs.Chunk) -> Columns:
    """The two vector inputs of the chunk as columns along the paper's body axes, each with the
    scale and unit factor that make it SI, the factor's sign flipped where the named axis points
    the other way: (x × scale) × factor is what :func:`strapdown.logs.to_si` and a sign flip give,
    bit for bit, and the columns are the reader's arrays, not copies."""
    spec = config.input
    permutation = _axes_permutation(spec.body_axes or "paper")
    keys = ("angle_unit", "angle_unit") if spec.kind == "angles" else ("gyro_unit", "accel_unit")
    vectors: list[list[FloatArray]] = []
    factors: list[tuple[float, float]] = []
    for (group, unit), key in zip(spec.vector_groups(), keys, strict=True):
        factor = logs.unit_factor(unit, key=f"input.{key}")
        vectors.append([chunk.columns[group[j]] for j, _ in permutation])
        factors.extend((spec.scale.get(group[j], 1.0), sign * factor) for j, sign in permutation)
    return vectors[0], vectors[1], factors


def _part(columns: Columns, a: int, b: int) -> Columns:
    first, second, factors = columns
    return [c[a:b] for c in first], [c[a:b] for c in second], factors


Progress = Callable[[int, int], None]
"""A progress callback: (bytes read, total bytes)."""


def _new_navigator(config: ProcessConfig, settings: NavigationConfig) -> navigation.Navigator:
    if config.input.increments:
        return navigation.IncrementNavigator(settings)
    return navigation.Navigator(settings)


def _gap_marks(result: xr.Dataset, gaps: list[Gap]) -> xr.Dataset:
    """``time_gap`` (time; uint8): 1 on the first output row at or after each bridged gap."""
    marks = np.zeros(result.sizes["time"], dtype=np.uint8)
    t_s = result["t_s"].values
    for gap in gaps:
        index = int(np.searchsorted(t_s, gap.t_s))
        if index < marks.size:
            marks[index] = 1
    return result.assign(
        time_gap=(
            ("time",),
            marks,
            {"units": "1", "frame": "", "long_name": "first output row after a bridged gap"},
        )
    )


def _run_imu(
    path: Path, config: ProcessConfig, settings: NavigationConfig, progress: Progress | None
) -> ProcessRun:
    reader = _reader(path, config, config.columns())
    times = _Times(config, reader)
    height_column = config.aiding.height_column
    segments: list[xr.Dataset] = []
    gaps: list[Gap] = []
    navigator = _new_navigator(config, settings)
    rows = 0
    for chunk in reader.chunks():
        t_s = _times_s(config, chunk)
        columns = _vector_columns(config, chunk)
        found = times.check(t_s, chunk.first_row)
        cuts = [0]
        if config.time.gap_policy == "split":
            cuts += [gap.row - chunk.first_row for gap in found]
        cuts.append(t_s.size)
        for k, (a, b) in enumerate(itertools.pairwise(cuts)):
            if k > 0:
                segments.append(navigator.result())
                navigator = _new_navigator(config, settings)
            if b > a:
                heights = None if height_column is None else chunk.columns[height_column][a:b]
                navigator.feed_columns(t_s[a:b], *_part(columns, a, b), height_m=heights)
        gaps.extend(found)
        rows += chunk.rows
        if progress is not None:
            progress(chunk.bytes_read, reader.total_bytes)
    result = navigator.result()
    if config.time.gap_policy == "bridge":
        result = _gap_marks(result, gaps)
    segments.append(result)
    return ProcessRun(segments, gaps, rows, defaults_in_force(config, path))


def _angle_segments(
    path: Path, config: ProcessConfig
) -> tuple[list[tuple[int, int, float]], list[Gap]]:
    """First pass of an angle log, over its time column: the segments as (first row, rows,
    sample interval s), the interval as :func:`strapdown._core.sample_interval` gives it."""
    reader = _reader(path, config, [config.input.time_column])
    times = _Times(config, reader)
    gaps: list[Gap] = []
    starts, firsts, lasts = [0], [], []
    previous: float | None = None
    rows = 0
    for chunk in reader.chunks():
        t_s = _times_s(config, chunk)
        found = times.check(t_s, chunk.first_row)
        if previous is None:
            firsts.append(float(t_s[0]))
        for gap in found:
            i = gap.row - chunk.first_row
            lasts.append(float(t_s[i - 1]) if i > 0 else cast(float, previous))
            starts.append(gap.row)
            firsts.append(float(t_s[i]))
        gaps.extend(found)
        previous = float(t_s[-1])
        rows += chunk.rows
    lasts.append(cast(float, previous))
    stops = [*starts[1:], rows]
    segments = []
    for start, stop, first, last in zip(starts, stops, firsts, lasts, strict=True):
        count = stop - start
        interval_s = (last - first) / (count - 1) if count > 1 else 1.0
        segments.append((start, count, interval_s))
    return segments, gaps


def _even(
    reader: logs.LogReader, t_s: FloatArray, first_row: int, interval_s: float, previous: float
) -> None:
    steps = np.diff(t_s, prepend=previous) if math.isfinite(previous) else np.diff(t_s)
    offset = 0 if math.isfinite(previous) else 1
    bad = np.flatnonzero(np.abs(steps - interval_s) > _core.INTERVAL_TOLERANCE * interval_s)
    if bad.size:
        i = int(bad[0]) + offset
        raise InvalidInputError(
            f"log {str(reader.path)!r}, {reader.row_name(first_row + i)}: the interval "
            f"{steps[bad[0]]:.9g} s before t = {float(t_s[i])!r} s is not the segment's sample "
            f"interval {interval_s:.9g} s within the relative tolerance "
            f"{_core.INTERVAL_TOLERANCE:g}: the compensation of an angle log needs even sampling"
        )


def _run_angles(
    path: Path, config: ProcessConfig, settings: NavigationConfig, progress: Progress | None
) -> ProcessRun:
    from strapdown.simulation import block_of_instruments

    block = block_of_instruments(config.instruments, f"config {config.name!r}")
    reader = _reader(path, config, config.input.columns())  # every column checked before a pass
    plan, gaps = _angle_segments(path, config)
    segments: list[xr.Dataset] = []
    index = 0

    def start(k: int) -> navigation.AngleNavigator:
        return navigation.AngleNavigator(
            plan[k][2], block, level=config.compensation.level, config=settings
        )

    navigator = start(0)
    previous = math.nan
    rows = 0
    for chunk in reader.chunks():
        t_s = _times_s(config, chunk)
        columns = _vector_columns(config, chunk)
        a = 0
        while a < t_s.size:
            segment_start, count, interval_s = plan[index]
            row = chunk.first_row + a
            if row == segment_start + count:  # the next segment begins here
                segments.append(navigator.result())
                index += 1
                navigator = start(index)
                previous = math.nan
                continue
            b = min(t_s.size, segment_start + count - chunk.first_row)
            _even(reader, t_s[a:b], row, interval_s, previous)
            navigator.feed_columns(t_s[a:b], *_part(columns, a, b))
            previous = float(t_s[b - 1])
            a = b
        rows += chunk.rows
        if progress is not None:
            progress(chunk.bytes_read, reader.total_bytes)
    segments.append(navigator.result())
    return ProcessRun(segments, gaps, rows, defaults_in_force(config, path))


def run(path: str | Path, config: ProcessConfig, *, progress: Progress | None = None) -> ProcessRun:
    """Navigates the log at ``path`` as ``config`` says, streaming it in chunks;
    ``progress(bytes_read, total_bytes)`` is called after each chunk. Each segment's Dataset is
    that of :func:`strapdown.navigate` (or :func:`strapdown.process_angles`) with the attributes
    ``log``, ``config`` and ``segment`` added (and ``time_gap`` for a bridged log)."""
    log = Path(path)
    settings = navigation_config(config)
    runner = _run_angles if config.input.kind == "angles" else _run_imu
    outcome = runner(log, config, settings, progress)
    for number, segment in enumerate(outcome.segments, start=1):
        segment.attrs.update(log=str(log), config=config.name, segment=number)
    return outcome


def process(path: str | Path, config: ProcessConfig | str | Path) -> xr.Dataset:
    """Navigates the recorded log at ``path`` with ``config`` (a :class:`ProcessConfig` or the
    path of its TOML file) and returns the result Dataset (the first segment's, the only one
    unless ``time.gap_policy = "split"``: use :func:`run` for all of them).

    Raises
    ------
    InvalidInputError
        A bad configuration (:class:`~strapdown.errors.ScenarioError`) or log: a missing column,
        an unknown unit, a NaN, a time that does not increase, a gap under the ``stop`` policy,
        a wrong column count, an empty file, a byte-order mark; each names the key or the row.
    RunStoppedError
        The navigation could not go on (see :func:`strapdown.navigate`).
    """
    settings = config if isinstance(config, ProcessConfig) else load_config(config)
    return run(path, settings).segments[0]


EXAMPLES = ("process-imu", "process-angles")
"""The commented example configurations (``strapdown show process-imu``)."""


def example_text(name: str) -> str:
    """The TOML text of the example configuration ``name`` (one of :data:`EXAMPLES`)."""
    from importlib import resources

    if name not in EXAMPLES:
        raise ScenarioError(f"no example configuration {name!r}; the examples are {EXAMPLES}")
    folder = resources.files("strapdown").joinpath("process_configs")
    text: str = folder.joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return text
