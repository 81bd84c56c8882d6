"""The log readers (strapdown.logs, issue 13 item 5): every format gives back the numbers written
by an independent writer (numpy text, pyarrow, h5py, scipy.io), bit for bit and in chunks; bad
logs are refused naming the row or column; a bounded fuzz of the CSV reader."""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd
import pytest
import scipy.io
from hypothesis import given, settings
from hypothesis import strategies as st
from logfiles import LAYOUTS, column_prefix, write_log, write_mat73

from strapdown import _resources, logs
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


@pytest.mark.parametrize(("suffix", "layout"), LAYOUTS)
def test_every_format_reads_back_bit_for_bit_in_chunks(
    tmp_path: Path, suffix: str, layout: str
) -> None:
    table = _table()
    path = write_log(tmp_path / f"log{suffix}", table, layout=layout)
    names = [column_prefix(suffix, layout) + name for name in table]
    reader = logs.open_log(path, names, chunk_rows=128)
    chunks = list(reader.chunks())
    assert len(chunks) >= 1000 // 128 // 2  # read in pieces, not whole
    assert [c.first_row for c in chunks] == list(np.cumsum([0] + [c.rows for c in chunks[:-1]]))
    assert chunks[-1].bytes_read == reader.total_bytes
    assert all(a.bytes_read <= b.bytes_read for a, b in itertools.pairwise(chunks))
    for name, stored in zip(names, table, strict=True):
        got = np.concatenate([c.columns[name] for c in chunks])
        np.testing.assert_array_equal(got, table[stored])


def test_hdf5_columns_mix_datasets_and_fields_of_tables_read_slice_by_slice(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two compound datasets (integer ticks among float fields) and a plain dataset: each
    table is read once per chunk, a slice of rows, never whole (h5py's reads counted)."""
    rows = 1000
    table = _table(rows)
    gyro = np.empty(rows, [("tick", "<i8"), ("gx", "<f8"), ("gy", "<f4"), ("spare", "<f8")])
    gyro["tick"] = 2**60 + np.arange(rows) * 3
    gyro["gx"], gyro["gy"], gyro["spare"] = table["gx"], table["gy"], math.nan
    accel = np.empty(rows, [("az", ">f8")])  # big-endian, as some loggers write
    accel["az"] = table["gz"]
    path = tmp_path / "log.h5"
    with h5py.File(path, "w") as file:
        file.create_dataset("gyro/records", data=gyro, chunks=(100,))
        file.create_dataset("accel", data=accel, chunks=(100,))
        file.create_dataset("t_s", data=table["t_s"])
    names = ["t_s", "gyro/records/tick", "gyro/records/gx", "gyro/records/gy", "accel/az"]
    reader = logs.open_log(path, names, integer_columns=["gyro/records/tick"], chunk_rows=300)
    spans: list[tuple[str, int]] = []
    original = h5py.Dataset.__getitem__

    def counted(self: h5py.Dataset, key: Any, **options: Any) -> Any:
        got = original(self, key, **options)
        spans.append((self.name, int(np.asarray(got).size)))
        return got

    monkeypatch.setattr(h5py.Dataset, "__getitem__", counted)
    got = logs.read_all(reader)
    monkeypatch.undo()
    assert got["gyro/records/tick"].dtype == np.int64
    assert got["gyro/records/tick"].tolist() == gyro["tick"].tolist()
    np.testing.assert_array_equal(got["gyro/records/gx"], table["gx"])
    np.testing.assert_array_equal(got["gyro/records/gy"], table["gy"].astype(np.float32))
    np.testing.assert_array_equal(got["accel/az"], table["gz"])
    np.testing.assert_array_equal(got["t_s"], table["t_s"])
    assert sorted({name for name, _ in spans}) == ["/accel", "/gyro/records", "/t_s"]
    assert max(size for _, size in spans) <= 300  # slices of a chunk, never the file
    assert [name for name, _ in spans].count("/gyro/records") == 4  # 4 chunks, once each


def _hdf5_table(path: Path, rows: int = 10) -> Path:
    records = np.zeros(rows, [("t_s", "<f8"), ("gx", "<f8"), ("block", "<f8", (3,))])
    records["t_s"] = np.arange(rows) / 100.0
    with h5py.File(path, "w") as file:
        file.create_dataset("log", data=records)
    return path


def test_a_table_named_whole_or_a_block_field_is_refused_with_its_fields(tmp_path: Path) -> None:
    path = _hdf5_table(tmp_path / "log.h5")
    _refused(
        path,
        r"column 'log' is a table \(a compound dataset\) with the fields 't_s', 'gx', "
        r"'block': name one of them as 'log/t_s'",
        columns=["log"],
    )
    _refused(path, r"column 'log/block' holds \(3,\) values per row", columns=["log/block"])
    _refused(
        path,
        r"has no column 'log/GX'; its columns are 'log/t_s', 'log/gx', 'log/block'; did you "
        r"mean 'log/gx'\?$",
        columns=["log/t_s", "log/GX"],
    )


def test_pandas_hdf5_tables_are_read_by_field(tmp_path: Path) -> None:
    """pandas (through PyTables) writes ``format="table"``: with ``data_columns=True`` a field
    per column; without, one block field per type, refused with its shape."""
    table = _table(1000)
    frame = pd.DataFrame(table)
    path = tmp_path / "log.h5"
    frame.to_hdf(path, key="imu", format="table", data_columns=True)
    names = [f"imu/table/{name}" for name in table]
    reader = logs.open_log(path, names, chunk_rows=300)
    assert [chunk.rows for chunk in reader.chunks()] == [300, 300, 300, 100]
    got = logs.read_all(logs.open_log(path, names, chunk_rows=300))
    for name in table:
        np.testing.assert_array_equal(got[f"imu/table/{name}"], table[name])
    _refused(
        path,
        r"has no column 'imu/table/GYRO'; its columns are 'imu/table/index', 'imu/table/t_s', "
        r"'imu/table/gx', 'imu/table/gy', 'imu/table/gz'$",  # its indexes are left out
        columns=["imu/table/GYRO"],
    )
    blocks = tmp_path / "blocks.h5"
    frame.to_hdf(blocks, key="imu", format="table")
    _refused(
        blocks,
        r"column 'imu/table/values_block_0' holds \(4,\) values per row",
        columns=["imu/table/values_block_0"],
    )


def test_matlab_v73_files_are_read_in_slices_of_the_transposed_vectors(tmp_path: Path) -> None:
    """A v7.3 file as MATLAB writes it (hdf5storage): a column vector N×1 is HDF5's 1×N,
    a row vector 1×N is HDF5's N×1; both, an int64 counter and a struct's field read back
    exactly and in slices."""
    table = _table(50)
    path = write_mat73(
        tmp_path / "log.mat",
        {
            "t_s": table["t_s"][:, None],
            "gx": table["gx"][None, :],
            "tick": (2**60 + np.arange(50, dtype=np.int64))[:, None],
            "imu": {"gz": table["gz"][:, None]},
        },
    )
    assert path.read_bytes()[:128].startswith(b"MATLAB 7.3 MAT-file")
    with h5py.File(path, "r") as file:
        assert file["t_s"].shape == (1, 50)
        assert file["gx"].shape == (50, 1)
    columns = ["t_s", "gx", "tick", "imu/gz"]
    reader = logs.open_log(path, columns, integer_columns=["tick"], chunk_rows=16)
    assert [chunk.rows for chunk in reader.chunks()] == [16, 16, 16, 2]
    got = logs.read_all(logs.open_log(path, columns, integer_columns=["tick"], chunk_rows=16))
    np.testing.assert_array_equal(got["t_s"], table["t_s"])
    np.testing.assert_array_equal(got["gx"], table["gx"])
    np.testing.assert_array_equal(got["imu/gz"], table["gz"])
    assert got["tick"].tolist() == (2**60 + np.arange(50)).tolist()


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("text", r"column 'x' is a MATLAB char variable, not numbers; allowed classes: double"),
        (np.zeros((0, 1)), r"column 'x' is an empty MATLAB array: it has no rows"),
        (np.full((5, 1), 1 + 2j), r"column 'x' is complex; give real columns"),
        ({"a": np.zeros((5, 1))}, r"has no column 'x'; its columns are 't_s', 'x/a'"),
    ],
)
def test_matlab_v73_variables_that_are_not_numeric_columns_are_refused(
    tmp_path: Path, value: Any, match: str
) -> None:
    """char (stored as uint16) and an empty array (stored as its dimensions) would otherwise
    pass as numbers."""
    path = write_mat73(tmp_path / "log.mat", {"t_s": np.zeros((5, 1)), "x": value})
    _refused(path, match, columns=["t_s", "x"])


def test_matlab_v5_is_loaded_only_if_memory_allows(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two double columns of 1000 rows are 16 000 bytes; loading takes twice that."""
    table = _table(1000)
    path = write_log(tmp_path / "log.mat", table)
    monkeypatch.setattr(_resources, "available_memory_bytes", lambda: 2 * 16_000 - 1)
    _refused(
        path,
        r"a MATLAB v5 file is loaded whole, and its columns need 0.0 MiB to load where 0.0 MiB "
        r"of memory are available; save the log as MATLAB v7.3 \(save\(..., '-v7.3'\)\) or as "
        "Parquet",
    )
    monkeypatch.setattr(_resources, "available_memory_bytes", lambda: 2 * 16_000)
    got = logs.read_all(logs.open_log(path, ["t_s", "gx"]))
    np.testing.assert_array_equal(got["gx"], table["gx"])


def test_matlab_v5_text_variables_are_refused_by_class(tmp_path: Path) -> None:
    path = tmp_path / "log.mat"
    scipy.io.savemat(path, {"t_s": np.zeros((5, 1)), "gx": "text"})
    _refused(path, r"column 'gx' is a MATLAB char variable, not numbers")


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


@pytest.mark.parametrize(("suffix", "layout"), LAYOUTS)
def test_missing_column_is_named_with_the_files_columns(
    tmp_path: Path, suffix: str, layout: str
) -> None:
    path = write_log(tmp_path / f"log{suffix}", _table(10), layout=layout)
    with pytest.raises(InvalidInputError, match=r"^log .* has no column 'gyro_x'; its") as error:
        logs.open_log(path, ["gyro_x"])
    listed = str(error.value).split("its columns are ")[1]
    prefix = column_prefix(suffix, layout)
    assert sorted(re.findall(r"'([^']*)'", listed)) == sorted(prefix + name for name in _table(1))


def test_missing_column_is_named_with_its_key(tmp_path: Path) -> None:
    path = write_log(tmp_path / "log.csv", _table(10))
    _refused(
        path,
        r"^input.gyro_columns\[0\] = 'GX': log .* has no column 'GX'; its columns are .*; did "
        r"you mean 'gx'\?$",
        columns=["t_s", "GX"],
        keys={"GX": "input.gyro_columns[0]"},
    )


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
