"""The log readers (strapdown.logs, issue 13 item 5): every format gives back the numbers written
by an independent writer (numpy text, pyarrow, h5py, scipy.io), bit for bit and in chunks; bad
logs are refused naming the row or column; a bounded fuzz of the CSV reader."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
import scipy.io
from hypothesis import given, settings
from hypothesis import strategies as st
from logfiles import write_log

from strapdown import logs
from strapdown.errors import InvalidInputError

COLUMNS = ["t_s", "gx", "gy", "gz"]


def _table(rows: int = 1000) -> dict[str, np.ndarray[Any, Any]]:
    rng = np.random.default_rng(7)
    return {
        "t_s": np.arange(rows) / 100.0,
        "gx": rng.normal(size=rows),
        "gy": rng.normal(size=rows) * 1e-7,
        "gz": rng.normal(size=rows) * 1e5,
    }


def _hdf5_names(table: dict[str, Any]) -> list[str]:
    return [f"imu/{name}" for name in table]


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".h5", ".mat"])
def test_every_format_reads_back_bit_for_bit_in_chunks(tmp_path: Path, suffix: str) -> None:
    table = _table()
    path = write_log(tmp_path / f"log{suffix}", table)
    names = _hdf5_names(table) if suffix == ".h5" else list(table)
    reader = logs.open_log(path, names, chunk_rows=128)
    chunks = list(reader.chunks())
    assert len(chunks) >= 1000 // 128 // 2  # read in pieces, not whole
    assert [c.first_row for c in chunks] == list(np.cumsum([0] + [c.rows for c in chunks[:-1]]))
    assert chunks[-1].bytes_read == reader.total_bytes
    assert all(a.bytes_read <= b.bytes_read for a, b in itertools.pairwise(chunks))
    for name, stored in zip(names, table, strict=True):
        got = np.concatenate([c.columns[name] for c in chunks])
        np.testing.assert_array_equal(got, table[stored])


def test_matlab_v73_files_are_read_as_hdf5(tmp_path: Path) -> None:
    """A v7.3 file: the 128-byte MATLAB header, then HDF5 with each column vector stored as
    (1, N) (MATLAB's column-major order); written here with h5py's user block."""
    table = _table(50)
    path = tmp_path / "log.mat"
    with h5py.File(path, "w", userblock_size=512) as file:
        for name, values in table.items():
            file.create_dataset(name, data=values[np.newaxis, :])
    with path.open("r+b") as stream:
        stream.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64".ljust(116) + b"\0" * 12)
    got = logs.read_all(logs.open_log(path, list(table), chunk_rows=16))
    for name, values in table.items():
        np.testing.assert_array_equal(got[name], values)


def test_any_delimiter_and_spaces_around_header_names(tmp_path: Path) -> None:
    path = tmp_path / "log.txt"
    path.write_text("t_s ; gx\n0.0;1.5\n0.01;-2.25\n", encoding="ascii")
    got = logs.read_all(logs.open_log(path, ["gx", "t_s"], delimiter=";"))
    np.testing.assert_array_equal(got["gx"], [1.5, -2.25])
    np.testing.assert_array_equal(got["t_s"], [0.0, 0.01])


def test_integer_ticks_are_exact_beyond_2_to_53(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    ticks = [2**60 + 1, 2**60 + 3]
    path.write_text(f"tick,gx\n{ticks[0]},0\n{ticks[1]},1\n", encoding="ascii")
    got = logs.read_all(logs.open_log(path, ["tick", "gx"], integer_columns=["tick"]))
    assert got["tick"].dtype == np.int64
    assert got["tick"].tolist() == ticks


def test_units_and_scale_convert_to_si() -> None:
    values = np.array([1.0, -2.0])
    np.testing.assert_array_equal(logs.to_si(values, "rad_s"), values)
    assert logs.to_si(values, "deg", 1.0)[0] == math.pi / 180.0
    assert logs.to_si(values, "deg_h")[1] == pytest.approx(-2.0 * math.pi / 180.0 / 3600.0)
    assert logs.to_si(values, "g", 2.0)[0] == pytest.approx(2.0 * 9.80665, rel=1e-15)
    with pytest.raises(InvalidInputError, match=r"input.gyro_unit = 'rpm': unknown unit"):
        logs.to_si(values, "rpm", key="input.gyro_unit")


def _refused(path: Path, match: str, **options: Any) -> None:
    with pytest.raises(InvalidInputError, match=match):
        logs.read_all(logs.open_log(path, options.pop("columns", ["t_s", "gx"]), **options))


def test_missing_column_is_named_with_the_files_columns(tmp_path: Path) -> None:
    for suffix in (".csv", ".parquet", ".mat"):
        path = write_log(tmp_path / f"log{suffix}", _table(10))
        _refused(path, r"has no column 'gyro_x'; its columns are .*'gx'", columns=["gyro_x"])
    path = write_log(tmp_path / "log.h5", _table(10))
    _refused(path, r"has no column 'gx'; its columns are .*'imu/gx'", columns=["gx"])


def test_nan_row_is_named(tmp_path: Path) -> None:
    table = _table(300)
    table["gx"][217] = math.nan
    _refused(write_log(tmp_path / "log.csv", table), r"line 219 \(data row 217\): column 'gx'")
    _refused(write_log(tmp_path / "log.parquet", table), r"row 217: column 'gx' is nan")


def test_empty_field_is_named(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t_s,gx\n0,1\n0.01,\n", encoding="ascii")
    _refused(path, r"line 3 \(data row 1\): column 'gx' is nan \(empty or not finite\)")


def test_text_in_a_number_column_is_named(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t_s,gx\n0,1\n0.01,2\n0.02,abc\n", encoding="ascii")
    _refused(path, r"line 4 \(data row 2\): column 'gx' is 'abc', not a number")


def test_wrong_column_count_is_named(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t_s,gx,gy\n0,1,2\n0.01,2\n", encoding="ascii")
    _refused(path, r"line 3: 2 fields where the header has 3")


def test_empty_files_are_refused(tmp_path: Path) -> None:
    empty = tmp_path / "empty.csv"
    empty.write_bytes(b"")
    _refused(empty, r"is empty")
    header_only = tmp_path / "header.csv"
    header_only.write_text("t_s,gx\n", encoding="ascii")
    _refused(header_only, r"has a header line but no data rows")
    for suffix in (".parquet", ".h5", ".mat"):
        zero = tmp_path / f"zero{suffix}"
        zero.write_bytes(b"")
        _refused(zero, r"is empty \(0 bytes\)")
    rows0 = write_log(tmp_path / "rows0.parquet", {"t_s": np.zeros(0), "gx": np.zeros(0)})
    _refused(rows0, r"has no rows")


@pytest.mark.parametrize(
    ("mark", "name"),
    [(b"\xef\xbb\xbf", "UTF-8"), (b"\xff\xfe", "UTF-16 little-endian")],
)
def test_byte_order_mark_is_refused(tmp_path: Path, mark: bytes, name: str) -> None:
    path = tmp_path / "log.csv"
    path.write_bytes(mark + b"t_s,gx\n0,1\n")
    _refused(path, rf"line 1: starts with a {name} byte-order mark")


def test_wrong_delimiter_is_diagnosed(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t_s;gx\n0;1\n", encoding="ascii")
    _refused(path, r"seems delimited by ';': set input.delimiter")


def test_unknown_format_and_columns_of_unequal_length(tmp_path: Path) -> None:
    _refused(tmp_path / "log.xyz", r"cannot tell the format .* from its extension '.xyz'")
    path = tmp_path / "log.mat"
    scipy.io.savemat(path, {"t_s": np.zeros((5, 1)), "gx": np.zeros((4, 1))})
    _refused(path, r"the columns differ in length: 't_s' has 5, 'gx' has 4")


def test_ticks_that_are_not_integers_are_refused(tmp_path: Path) -> None:
    path = write_log(tmp_path / "log.parquet", {"t_s": np.array([0.0, 1.5]), "gx": np.zeros(2)})
    _refused(
        path, r"row 1: column 't_s' must hold integer ticks, 1.5 is not", integer_columns=["t_s"]
    )


_CSV_ALPHABET = st.sampled_from(list('0123456789.,-+eE nNaAiIfF\t;"\r\n\x00\xef\xbb\xbf'))


@settings(max_examples=150, deadline=None)
@given(body=st.text(_CSV_ALPHABET, max_size=120), header=st.booleans())
def test_fuzzed_csv_gives_numbers_or_a_typed_refusal(
    tmp_path_factory: pytest.TempPathFactory, body: str, header: bool
) -> None:
    """Random bytes after (or instead of) a header: the reader returns finite floats for the
    columns or raises InvalidInputError; nothing else escapes."""
    path = tmp_path_factory.mktemp("fuzz") / "log.csv"
    path.write_bytes((("t_s,gx\n" if header else "") + body).encode("utf-8", "surrogatepass"))
    try:
        got = logs.read_all(logs.open_log(path, ["t_s", "gx"], chunk_rows=3))
    except InvalidInputError:
        return
    assert got["t_s"].dtype == np.float64
    assert got["t_s"].shape == got["gx"].shape
    assert np.all(np.isfinite(got["t_s"]))
    assert np.all(np.isfinite(got["gx"]))
