"""Issue 12, defect 5 and the fuzzing of the readers: a replayed ``trajectory.csv`` is validated by
column name with row numbers in its messages, its rate and span must agree with the scenario
(a replay is never resampled), a UTF-8 byte-order mark is accepted in CSV and TOML; and the
scenario loader and the CSV reader, fed arbitrary bytes and mutations of valid files
(Hypothesis, bounded example counts), raise nothing but ``ScenarioError``/``InvalidInputError``.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from strapdown import outputs, truth
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.scenario import builtin_text, parse_scenario

HEADER = """name = "replayed"
[sampling]
duration_s = {duration_s}
rate_hz = {rate_hz}
[launch]
latitude_deg = 50.0
longitude_deg = 36.25
[truth]
kind = "replay"
csv_path = "{csv}"
"""


@pytest.fixture(scope="module")
def static_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """2 s of the static truth at 100 Hz, written as trajectory.csv: 201 rows."""
    sampled = truth.sample("static", np.arange(201) / 100.0)
    path = tmp_path_factory.mktemp("replay") / "trajectory.csv"
    outputs.write_csv(sampled, path)
    return path


def variant(static_csv: Path, tmp_path: Path, change: object) -> Path:
    lines = static_csv.read_text(encoding="ascii").splitlines()
    path = tmp_path / "changed.csv"
    path.write_text("\n".join(change(lines)) + "\n", encoding="utf-8")  # type: ignore[operator]
    return path


def replace_field(lines: list[str], row: int, column: int, value: str) -> list[str]:
    """``lines`` with field ``column`` of line ``row`` (1 = the header) set to ``value``."""
    fields = lines[row - 1].split(",")
    fields[column] = value
    return [*lines[: row - 1], ",".join(fields), *lines[row:]]


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda lines: lines[:1], "0 rows of samples; at least 3 are needed"),
        (lambda lines: [*lines[:5], lines[5] + ",1.0", *lines[6:]], "row 6: 24 fields, the "),
        (lambda lines: [*lines[:9], lines[9].rsplit(",", 1)[0], *lines[10:]], "row 10: 22 fields"),
        (lambda lines: replace_field(lines, 17, 8, "nan"), "row 17, column r_i_y_m: nan (every"),
        (lambda lines: replace_field(lines, 30, 3, "abc"), "row 30, column a_i_z_m_s2: 'abc' is "),
        (
            lambda lines: [*lines[:40], lines[41], lines[40], *lines[42:]],
            "row 42: t_s = 0.39 s does not follow 0.4 s",
        ),
        (
            lambda lines: [*lines[:50], *lines[52:]],
            "row 51: t_s = 0.51 s is 0.03 s after the row before; the file's step is 0.01 s",
        ),
        (lambda lines: [lines[0].replace("r_i_y_m", "r_i_why_m"), *lines[1:]], "lacks the columns"),
    ],
)
def test_bad_files_are_refused_naming_the_row(
    static_csv: Path, tmp_path: Path, change: object, fragment: str
) -> None:
    """Defect 5: a header-only file and short rows were IndexError tracebacks; NaN, order and
    gaps were reported without a row number; numpy's usecols hint leaked into messages."""
    path = variant(static_csv, tmp_path, change)
    with pytest.raises(InvalidInputError) as caught:
        truth.Replay.from_csv(path)
    message = str(caught.value)
    assert fragment in message
    assert str(path) in message
    assert "usecols" not in message


def test_columns_are_found_by_name_in_any_order(static_csv: Path, tmp_path: Path) -> None:
    lines = static_csv.read_text(encoding="ascii").splitlines()
    table = [line.split(",") for line in lines]
    order = [*range(len(table[0]))][::-1]
    path = tmp_path / "reversed.csv"
    path.write_text("\n".join(",".join(row[k] for k in order) for row in table), "ascii")
    np.testing.assert_array_equal(
        truth.Replay.from_csv(path).dataset["r_i_m"].values,
        truth.Replay.from_csv(static_csv).dataset["r_i_m"].values,
    )


def test_a_byte_order_mark_is_accepted_in_csv_and_toml(static_csv: Path, tmp_path: Path) -> None:
    """Defect 5: a UTF-8 BOM (as spreadsheet programs write) broke both readers."""
    marked = tmp_path / "marked.csv"
    marked.write_bytes(b"\xef\xbb\xbf" + static_csv.read_bytes())
    replay = truth.Replay.from_csv(marked)
    assert replay.dataset.sizes["time"] == 201
    text = "\ufeff" + HEADER.format(duration_s=2.0, rate_hz=100.0, csv=marked)
    assert parse_scenario(text).name == "replayed"


@pytest.mark.parametrize(
    ("duration_s", "rate_hz", "fragment"),
    [
        (2.0, 1000.0, "sampling.rate_hz = 1000: the replayed file"),
        (30.0, 100.0, "sampling.duration_s = 30: the replayed file"),
    ],
)
def test_rate_and_duration_must_fit_the_file(
    static_csv: Path, duration_s: float, rate_hz: float, fragment: str
) -> None:
    """Defect 5: a 100 Hz file ran with rate_hz = 1000 and a 2 s file with duration_s = 30,
    and summary.json recorded values the data does not have."""
    text = HEADER.format(duration_s=duration_s, rate_hz=rate_hz, csv=static_csv)
    with pytest.raises(ScenarioError, match=fragment):
        parse_scenario(text)
    assert parse_scenario(HEADER.format(duration_s=1.0, rate_hz=100.0, csv=static_csv))


FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
PAPER = builtin_text("paper")


@FUZZ
@given(st.binary(max_size=400))
def test_the_scenario_loader_survives_arbitrary_bytes(data: bytes) -> None:
    with contextlib.suppress(ScenarioError):
        parse_scenario(data.decode("utf-8", errors="replace"))


@FUZZ
@given(
    start=st.integers(min_value=0, max_value=len(PAPER)),
    length=st.integers(min_value=0, max_value=40),
    insert=st.text(alphabet="[]=.,\"'0123456789e+-_ abcnxyz\n#\ufeff", max_size=12),
)
def test_the_scenario_loader_survives_mutations_of_a_valid_file(
    start: int, length: int, insert: str
) -> None:
    with contextlib.suppress(ScenarioError):
        parse_scenario(PAPER[:start] + insert + PAPER[start + length :])


@FUZZ
@given(st.binary(max_size=600))
def test_the_csv_reader_survives_arbitrary_bytes(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "fuzz.csv"
    path.write_bytes(data)
    with contextlib.suppress(InvalidInputError):
        truth.Replay.from_csv(path)


@FUZZ
@given(
    row=st.integers(min_value=1, max_value=12),
    column=st.integers(min_value=0, max_value=22),
    value=st.sampled_from(["", "nan", "inf", "-0", "1e400", "x", "1,2", "0x10", " 3 ", "\ufeff"]),
    keep=st.integers(min_value=0, max_value=12),
)
def test_the_csv_reader_survives_mutations_of_a_valid_file(
    static_csv: Path, tmp_path: Path, row: int, column: int, value: str, keep: int
) -> None:
    lines = static_csv.read_text(encoding="ascii").splitlines()[:12]
    changed = replace_field(lines, row, column, value)[: keep + 1]
    path = tmp_path / "fuzz.csv"
    path.write_text("\n".join(changed), encoding="utf-8")
    with contextlib.suppress(InvalidInputError):
        truth.Replay.from_csv(path)
