"""Test plans for the bench calibration (issue 15): a TOML file that names the bench's site, the
sampling rate, the nominal sensor block, optionally the "true" block and pick-off errors a
simulated bench uses, and a sequence of table motions (``[[segments]]``).

Segment kinds (every segment also takes ``duration_s`` and the block's mounting on the table,
``mount_euler_deg`` = yaw, pitch, roll of the body axes against the local level frame L of
spec section 1 (north, up, east), at table angle 0):

- ``static``: the table at rest; gravity and Earth rate act on the block;
- ``rate``: the table turns at ``rate_rad_s`` about the body-fixed axis ``axis_b``;
- ``oscillation``: the table angle is ``amplitude_rad · sin(2π frequency_hz t + phase_rad)``
  about ``axis_b`` (excites B, b, I and k_D);
- ``centrifuge``: the table turns at ``rate_rad_s`` about ``axis_b`` with the block at
  ``radius_b_m`` (the vector from the spin axis to the block, body axes, m).

A turning segment's table angle starts from ``table_angle0_rad`` (default 0; for oscillations
the angle about which it oscillates). :func:`strapdown.calibration.bench.measured_plan` refits
these motion parameters to a recorded table-angle column.

The nominal and true blocks use the scenario format's ``[instruments]`` tables
(:class:`strapdown.scenario.Instruments`) and the pick-off errors its ``[instrument_errors]``
tables (:class:`strapdown.scenario.InstrumentErrorsSection`). A bad plan raises
:class:`PlanError` naming the key path, the bad value and what is allowed.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from strapdown._resources import check_expected_size
from strapdown.earth import ELLIPSOIDS, GravityModelName
from strapdown.errors import ScenarioError
from strapdown.scenario import InstrumentErrorsSection, Instruments

__all__ = ["Plan", "PlanError", "Segment", "Site", "load_plan", "parse_plan"]

SegmentKind = Literal["static", "rate", "oscillation", "centrifuge"]
"""The table motions of a plan."""

PLAN_SAMPLE_MEMORY_BYTES = 1200
"""Bytes of memory per sample of a plan, about twice what was measured: ``calibration
simulate`` and the fits hold every segment's truth, readings and flags at once (peak growth
per sample under ``tracemalloc``: 523 B for ``simulate_plan`` and a segment's CSV text, 613 B
for ``check_plan``). A plan whose samples would not fit in the memory available is refused."""
PLAN_SAMPLE_FILE_BYTES = 300
"""Bytes per sample of the recording CSVs (11 columns, ``%.17g``: 168 B measured)."""

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class PlanError(ScenarioError):
    """A calibration plan that cannot be used; the message names the key path and value."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class Site(_Section):
    """Where the bench stands: geocentric latitude and east longitude (degrees), the ellipsoid
    and the gravity model that give gravity there (spec section 7)."""

    latitude_deg: Annotated[float, Field(ge=-90.0, le=90.0)] = 50.0
    longitude_deg: Annotated[float, Field(ge=-180.0, le=360.0)] = 36.25
    ellipsoid: str = "krasovsky_triaxial"
    gravity_model: GravityModelName = "maccullagh"

    @model_validator(mode="after")
    def _known_ellipsoid(self) -> Site:
        if self.ellipsoid not in ELLIPSOIDS:
            raise ValueError(f"site.ellipsoid must be one of {sorted(ELLIPSOIDS)}")
        return self


class Segment(_Section):
    """One table motion; see the module notes for what each kind takes."""

    kind: SegmentKind
    duration_s: Annotated[float, Field(gt=0.0, le=86_400.0)]
    mount_euler_deg: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    axis_b: Vector3 | None = None
    rate_rad_s: float | None = None
    amplitude_rad: Annotated[float, Field(gt=0.0, le=np.pi)] | None = None
    frequency_hz: Annotated[float, Field(gt=0.0)] | None = None
    radius_b_m: Vector3 | None = None
    table_angle0_rad: float = 0.0
    phase_rad: float = 0.0

    @model_validator(mode="after")
    def _what_the_kind_needs(self) -> Segment:
        needs: dict[str, tuple[str, ...]] = {
            "static": (),
            "rate": ("axis_b", "rate_rad_s"),
            "oscillation": ("axis_b", "amplitude_rad", "frequency_hz"),
            "centrifuge": ("axis_b", "rate_rad_s", "radius_b_m"),
        }
        optional = ("axis_b", "rate_rad_s", "amplitude_rad", "frequency_hz", "radius_b_m")
        wanted = needs[self.kind]
        for key in optional:
            given = getattr(self, key) is not None
            if key in wanted and not given:
                raise ValueError(f"{key}: required for kind {self.kind!r} (needs {list(wanted)})")
            if key not in wanted and given:
                raise ValueError(
                    f"{key}: not allowed for kind {self.kind!r}; it takes {list(wanted) or 'none'}"
                )
        if self.kind == "static" and self.table_angle0_rad != 0.0:
            raise ValueError("table_angle0_rad: not allowed for kind 'static' (no table axis)")
        if self.kind != "oscillation" and self.phase_rad != 0.0:
            raise ValueError(f"phase_rad: allowed for kind 'oscillation' only, not {self.kind!r}")
        if self.axis_b is not None and not np.linalg.norm(self.axis_b) > 0.0:
            raise ValueError(f"axis_b = {self.axis_b}: must not be the zero vector")
        return self

    @property
    def unit_axis_b(self) -> np.ndarray:
        """``axis_b`` normalised (a zero vector for a static segment)."""
        if self.axis_b is None:
            return np.zeros(3)
        axis = np.asarray(self.axis_b, dtype=np.float64)
        return axis / np.linalg.norm(axis)


class Plan(_Section):
    """A validated calibration plan; build one with :func:`load_plan` or :func:`parse_plan`."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]{1,64}$")]
    description: str = ""
    rate_hz: Annotated[float, Field(ge=10.0, le=100_000.0)]
    site: Site = Field(default_factory=Site)
    nominal: Instruments = Field(default_factory=Instruments)
    true: Instruments | None = None
    errors: InstrumentErrorsSection | None = None
    segments: Annotated[list[Segment], Field(min_length=1)]

    @model_validator(mode="after")
    def _sample_count(self) -> Plan:
        self.check_resources(error=ValueError)
        for index in range(len(self.segments)):
            if self.segment_samples(index) < 8:
                raise ValueError(
                    f"segments[{index}].duration_s gives {self.segment_samples(index)} samples; "
                    "at least 8 are needed"
                )
        nyquist_hz = self.rate_hz / 2.0
        for index, segment in enumerate(self.segments):
            if segment.frequency_hz is not None and segment.frequency_hz >= nyquist_hz / 4.0:
                raise ValueError(
                    f"segments[{index}].frequency_hz = {segment.frequency_hz}: must be below "
                    f"rate_hz / 8 = {nyquist_hz / 4.0:g} Hz"
                )
        return self

    @property
    def sample_count(self) -> int:
        """Samples of all segments together."""
        return sum(self.segment_samples(i) for i in range(len(self.segments)))

    def check_resources(
        self, folder: Path | None = None, *, error: type[Exception] = PlanError
    ) -> None:
        """Raises ``error`` when the plan's samples would not fit in the memory available or,
        with a ``folder``, its recordings in the free space there (the same check as
        ``strapdown run``'s, :func:`strapdown.pipeline.check_resources`)."""
        total = self.sample_count
        check_expected_size(
            f"the segments give {total} samples at rate_hz = {self.rate_hz}",
            total * PLAN_SAMPLE_MEMORY_BYTES,
            total * PLAN_SAMPLE_FILE_BYTES,
            folder,
            "shorten segments[*].duration_s or lower rate_hz",
            error=error,
        )

    def segment_samples(self, index: int) -> int:
        """Samples of segment ``index``: t = 0, 1/rate_hz, … up to its duration inclusive."""
        return int(np.floor(self.segments[index].duration_s * self.rate_hz + 1e-9)) + 1

    def segment_times_s(self, index: int) -> np.ndarray:
        """Sample times of segment ``index`` (s), from 0."""
        return np.arange(self.segment_samples(index), dtype=np.float64) / self.rate_hz


def _describe(error: dict[str, object]) -> str:
    location = ".".join(str(part) for part in error["loc"])  # type: ignore[attr-defined]
    kind = error["type"]
    message = str(error["msg"]).removeprefix("Value error, ")
    if kind == "extra_forbidden":
        return f"{location}: unknown key (value {error['input']!r})"
    if kind == "missing":
        return f"{location}: required key is missing"
    if not location:
        return message
    return f"{location} = {error['input']!r}: {message}"


def parse_plan(text: str, source: str = "plan") -> Plan:
    """The plan in the TOML ``text``; ``source`` names it in error messages."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise PlanError(f"{source} is not valid TOML: {error}") from None
    try:
        return Plan.model_validate(data)
    except ValidationError as error:
        problems = "; ".join(_describe(dict(e)) for e in error.errors())
        raise PlanError(f"{source} is not a valid calibration plan: {problems}") from None


def load_plan(path: str | Path) -> Plan:
    """The plan in the TOML file ``path``."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise PlanError(f"cannot read plan file {str(path)!r}: {error}") from None
    return parse_plan(text, f"plan file {str(path)!r}")
