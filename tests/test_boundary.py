"""The one boundary between the core and Python (issue 11): the instrument field list, the flag
bits, the compensation levels and the output columns are defined once in Rust and every Python
copy is checked against it here, so that a field added on one side only fails a test.

Independent truth: the core's own tables (``strapdown._core``), read at import; the Python side
(the dataclasses, the scenario schema, the stub and the README) is compared with them, never with
itself.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import get_args

import pytest
from pydantic import BaseModel

from strapdown import _core, navigation, scenario, sensors
from strapdown.flags import Flag

ROOT = Path(__file__).resolve().parents[1]

# (Python dataclass, scenario section, the core's table) per instrument kind.
KINDS: list[tuple[type, type[BaseModel], list[tuple[str, str, str, str]]]] = [
    (sensors.Gyro, scenario.GyroParameters, _core.GYRO_PARAMETERS),
    (sensors.Accelerometer, scenario.AccelerometerParameters, _core.ACCELEROMETER_PARAMETERS),
]


def _names(table: list[tuple[str, str, str, str]]) -> list[str]:
    return [name for name, _, _, _ in table]


@pytest.mark.parametrize(("dataclass", "section", "table"), KINDS, ids=["gyro", "accelerometer"])
def test_instrument_dataclass_has_the_cores_fields_in_order(
    dataclass: type, section: type[BaseModel], table: list[tuple[str, str, str, str]]
) -> None:
    assert [f.name for f in dataclasses.fields(dataclass)] == _names(table)


@pytest.mark.parametrize(("dataclass", "section", "table"), KINDS, ids=["gyro", "accelerometer"])
def test_scenario_schema_has_the_cores_fields_and_ranges(
    dataclass: type, section: type[BaseModel], table: list[tuple[str, str, str, str]]
) -> None:
    assert list(section.model_fields) == _names(table)
    # The schema's range of each key is the core's rule for the field.
    probes = {"> 0": (1e-9, 0.0), ">= 0": (0.0, -1e-9), "in (0, pi/2]": (math.pi / 2, 0.0)}
    for name, _, requirement, _ in table:
        if requirement == "finite":
            section.model_validate({name: -1.0})
            continue
        allowed, refused = probes[requirement]
        section.model_validate({name: allowed})
        with pytest.raises(ValueError, match=name):
            section.model_validate({name: refused})


def test_stub_names_no_instrument_field() -> None:
    """The stub types the block as an object read by attribute; it keeps no copy of the fields
    (which could drift), only the tables."""
    stub = (ROOT / "python" / "strapdown" / "_core.pyi").read_text(encoding="utf-8")
    assert "GYRO_PARAMETERS" in stub
    assert "ACCELEROMETER_PARAMETERS" in stub
    for _, _, table in KINDS:
        for name in _names(table):
            if name != "stop_rad":  # also a word of the docstring's instruments
                assert re.search(rf"\b{name}\b", stub) is None, name


def test_readme_scenario_table_lists_the_cores_fields() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    row = next(line for line in readme.splitlines() if line.startswith("| `[instruments]`"))
    gyro_part = row.split("`[instruments.G1]`–`G3`:")[1].split(";")[0]
    accelerometer_part = row.split("`[instruments.A1]`–`A3`:")[1].split(".")[0]
    assert re.findall(r"`(\w+)`", gyro_part) == _names(_core.GYRO_PARAMETERS)
    assert re.findall(r"`(\w+)`", accelerometer_part) == _names(_core.ACCELEROMETER_PARAMETERS)


def test_paper_block_is_built_from_the_cores_values_by_name() -> None:
    gyros, accelerometers = _core.paper_sensor_block(sensors.PAPER_DAMPING_RATIO)
    block = sensors.SensorBlock.paper()
    for values, gyro in zip(gyros, block.gyros, strict=True):
        assert dataclasses.asdict(gyro) == values
    for values, accelerometer in zip(accelerometers, block.accelerometers, strict=True):
        assert dataclasses.asdict(accelerometer) == values
    # Table 1 of the paper (spec section 9): H = 0.237 kg·m²/s, C = 2.8 N·m/rad, m = 30 g.
    assert block.gyros[0].angular_momentum_kg_m2_s == 0.237
    assert block.gyros[2].spring_rate_n_m_rad == 2.8
    assert block.accelerometers[1].mass_kg == 30e-3


def test_flags_are_the_cores_bits() -> None:
    assert {flag.name: flag.value for flag in Flag} == dict(_core.FLAGS)
    # docs/architecture.md: bits 0-5 for the sensors and compensation, 6 for the forward model's
    # unstable pendulum, 8-9 for navigation.
    assert [flag.value.bit_length() - 1 for flag in Flag] == [0, 1, 2, 3, 4, 5, 6, 8, 9]


def test_levels_are_the_cores() -> None:
    assert list(get_args(sensors.CompensationLevel)) == _core.LEVELS
    assert scenario.Level is sensors.CompensationLevel


def test_output_widths_are_computed_from_the_fields() -> None:
    fields = _core.output_fields()
    assert sum(width for _, width, _, _, _ in fields) == _core.OUTPUT_WIDTH
    assert {frame for _, _, _, frame, _ in fields} == {
        "",
        "I",
        "I to B",
        "P",
        "B",
        "NED",
        "NED to FRD",
    }
    assert navigation.NavigationConfig().launch_site.latitude_deg == pytest.approx(50.0, abs=1e-12)
