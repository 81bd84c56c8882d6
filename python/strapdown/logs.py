"""Readers of recorded logs (issue 13, item 5): columns chosen by name from CSV, Parquet, HDF5 and
MATLAB ``.mat`` files, read in chunks so that memory follows the chunk, not the file.

:func:`open_log` returns a :class:`LogReader` whose :meth:`~LogReader.chunks` yields
:class:`Chunk` objects: the chosen columns of consecutive rows as float64 arrays (or int64 for
the columns asked as integers, such as time in ticks), the index of the chunk's first data row
and the bytes of the file read so far (for a progress bar's ETA). Every value handed out is
finite: a NaN, an infinity or an empty field is refused with
:class:`~strapdown.errors.InvalidInputError` naming the column and the row. A missing column is
refused listing the file's columns and the close names, and the configuration key that asked
for it (``keys`` of :func:`open_log`).

Formats (by default from the extension, :data:`EXTENSIONS`):

- ``csv``: text with one header line of column names and any one-character delimiter (parsed
  by pyarrow's streaming CSV reader on one thread). A byte-order mark is refused (the first
  column's name would silently differ), as is a row with a different number of fields than the
  header. Rows are named by their line in the file (the header is line 1).
- ``parquet``: Apache Parquet (pyarrow), read batch by batch; the progress counts the row
  groups' bytes.
- ``hdf5``: a 1-D numeric dataset per column, named by its path in the file (``imu/gyro_x``),
  or a field of a compound dataset (a table, as pandas/PyTables and many loggers write), named
  ``table/field``; read slice by slice (h5py), each table once per chunk.
- ``mat``: MATLAB files; v7.3 files are HDF5 and are read as such, slice by slice (a variable,
  or a struct's field as ``s/gx``, each a MATLAB column or row vector, stored transposed; its
  ``MATLAB_class`` numeric); older (v5) files are read by :func:`scipy.io.loadmat`, which loads
  the chosen variables whole (the v5 format compresses each variable as one block), once twice
  their size is known to fit in the available memory.

Rows of the binary formats are named by their index from 0 (``row 0`` is the first sample).

Units (:data:`UNITS`; the factor to SI): ``rad``, ``deg``, ``rad_s``, ``deg_s``, ``deg_h``,
``m_s2``, ``g`` (standard gravity 9.80665 m/s², CGPM 1901) and the velocity increment
``m_s``. :func:`to_si` applies a column's scale factor and then its unit's factor.
"""

from __future__ import annotations

import csv
import difflib
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol, get_args

import numpy as np
import numpy.typing as npt

from strapdown import _resources
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError

__all__ = [
    "EXTENSIONS",
    "MATLAB_ITEM_BYTES",
    "STANDARD_GRAVITY_M_S2",
    "UNITS",
    "Chunk",
    "LogFormat",
    "LogReader",
    "format_of",
    "open_log",
    "read_all",
    "to_si",
    "unit_factor",
]

LogFormat = Literal["csv", "parquet", "hdf5", "mat"]
"""The log formats :func:`open_log` reads."""

EXTENSIONS: dict[str, LogFormat] = {
    ".csv": "csv",
    ".txt": "csv",
    ".tsv": "csv",
    ".dat": "csv",
    ".parquet": "parquet",
    ".pq": "parquet",
    ".h5": "hdf5",
    ".hdf5": "hdf5",
    ".hdf": "hdf5",
    ".mat": "mat",
}
"""The format of a log by its file name's extension (lower case), when ``format`` is not given."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""The standard acceleration of gravity g_n (m/s², exact by definition): the unit ``g``."""

UNITS: dict[str, float] = {
    "rad": 1.0,
    "deg": math.pi / 180.0,
    "rad_s": 1.0,
    "deg_s": math.pi / 180.0,
    "deg_h": math.pi / 180.0 / 3600.0,
    "m_s2": 1.0,
    "g": STANDARD_GRAVITY_M_S2,
    "m_s": 1.0,
}
"""Each column unit and its factor to the SI unit of its quantity (rad, rad/s, m/s², m/s)."""

DEFAULT_CHUNK_ROWS = 1 << 16
"""Rows per chunk unless the caller chooses: 64 Ki rows of a few columns are a few MB."""

_CSV_BLOCK_BYTES = 1 << 20
_BOMS = {
    b"\xef\xbb\xbf": "UTF-8",
    b"\xff\xfe": "UTF-16 little-endian",
    b"\xfe\xff": "UTF-16 big-endian",
}

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class Chunk:
    """Consecutive rows of a log: ``columns`` maps each chosen column's name to its values
    (float64, or int64 for the integer columns), ``first_row`` is the index from 0 of the
    chunk's first data row, ``bytes_read`` how much of the file has been read so far."""

    first_row: int
    columns: dict[str, Any]
    bytes_read: int

    @property
    def rows(self) -> int:
        """The number of rows in the chunk."""
        return len(next(iter(self.columns.values()))) if self.columns else 0


class LogReader(Protocol):
    """A log opened by :func:`open_log`."""

    path: Path
    format: LogFormat
    total_bytes: int

    def chunks(self) -> Iterator[Chunk]:
        """The chosen columns in chunks of consecutive rows, in file order."""
        ...

    def row_name(self, index: int) -> str:
        """How the error messages name data row ``index`` (from 0): a CSV line, a row index."""
        ...


def format_of(path: Path, format: LogFormat | None = None) -> LogFormat:
    """``format`` if given (checked), else the format of ``path``'s extension."""
    if format is not None:
        if format not in get_args(LogFormat):
            raise InvalidInputError(
                f"input.format = {format!r}: must be one of {list(get_args(LogFormat))}"
            )
        return format
    suffix = path.suffix.lower()
    if suffix not in EXTENSIONS:
        raise InvalidInputError(
            f"cannot tell the format of {str(path)!r} from its extension {suffix!r}: give "
            f"input.format (one of {list(get_args(LogFormat))}); known extensions: "
            f"{', '.join(sorted(EXTENSIONS))}"
        )
    return EXTENSIONS[suffix]


def to_si(values: FloatArray, unit: str, scale: float = 1.0, *, key: str = "unit") -> FloatArray:
    """``values`` times ``scale`` times the factor of ``unit`` (:data:`UNITS`); ``key`` names the
    configuration key in the message of an unknown unit. A factor of 1 leaves the values
    bit for bit as they are."""
    factor = unit_factor(unit, key=key)
    result = values
    if scale != 1.0:
        result = result * scale
    if factor != 1.0:
        result = result * factor
    return result


def unit_factor(unit: str, *, key: str = "unit") -> float:
    """The factor of ``unit`` to SI (:data:`UNITS`); ``key`` names the configuration key in the
    message of an unknown unit."""
    if unit not in UNITS:
        raise InvalidInputError(f"{key} = {unit!r}: unknown unit; allowed: {', '.join(UNITS)}")
    return UNITS[unit]


def _file_size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError as error:
        reason = error.strerror or str(error)
        raise InvalidInputError(f"cannot read log {str(path)!r}: {reason}") from None


class _MissingColumnError(InvalidInputError):
    """A column the log lacks; :func:`open_log` adds the configuration key that asked for it."""

    def __init__(self, path: Path, name: str, available: Sequence[str]) -> None:
        shown = ", ".join(repr(c) for c in list(available)[:40])
        more = f" and {len(available) - 40} more" if len(available) > 40 else ""
        close = _close_names(name, available)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        super().__init__(
            f"log {str(path)!r} has no column {name!r}; its columns are "
            f"{shown or 'none'}{more}{hint}"
        )
        self.column = name


def _close_names(name: str, available: Sequence[str]) -> list[str]:
    """The columns whose last path part is close to ``name``'s, ignoring case: compared
    whole, a long shared prefix (``imu/table/``) would make every column look close."""

    def tail(column: str) -> str:
        return column.rsplit("/", 1)[-1].casefold()

    matches = difflib.get_close_matches(tail(name), {tail(c) for c in available}, cutoff=0.75)
    return [column for column in available if tail(column) in matches][:3]


def _check_finite(chunk: Chunk, reader: LogReader) -> None:
    for name, values in chunk.columns.items():
        # A finite sum proves every value finite in one pass with no temporary; a sum that is
        # not (a NaN, an infinity, or finite values overflowing) sends to the exact search.
        if values.dtype.kind != "f" or math.isfinite(np.add.reduce(values)):
            continue
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(
                f"log {str(reader.path)!r}, {reader.row_name(chunk.first_row + i)}: column "
                f"{name!r} is {float(values[i])!r} (empty or not finite); every value must be a "
                "finite number"
            )


def _as_column(values: Any, name: str, integer: bool, reader: Any, first_row: int) -> Any:
    """A reader's raw column as float64 or int64, refusing what is not numeric."""
    array = np.asarray(values)
    where = f"log {str(reader.path)!r}"
    if array.dtype.kind not in "biuf":
        raise InvalidInputError(
            f"{where}: column {name!r} has type {array.dtype}, not numbers; give numeric columns"
        )
    if integer:
        if array.dtype.kind == "f":
            whole = np.isfinite(array) & (array == np.round(array))
            if not np.all(whole):
                i = int(np.flatnonzero(~whole)[0])
                raise InvalidInputError(
                    f"{where}, {reader.row_name(first_row + i)}: column {name!r} must hold "
                    f"integer ticks, {float(array[i])!r} is not an integer"
                )
        return np.ascontiguousarray(array, dtype=np.int64)
    return np.ascontiguousarray(array, dtype=np.float64)


class _CsvReader:
    """A CSV log read by pyarrow's streaming reader on one thread."""

    format: LogFormat = "csv"

    def __init__(
        self,
        path: Path,
        columns: Sequence[str],
        integer_columns: Sequence[str],
        delimiter: str,
        chunk_rows: int,
    ) -> None:
        self.path = path
        self.total_bytes = _file_size(path)
        self._columns = list(columns)
        self._integer = set(integer_columns)
        self._delimiter = delimiter
        self._chunk_rows = chunk_rows
        self.names = self._header()

    def row_name(self, index: int) -> str:
        return f"line {index + 2} (data row {index})"

    def _header(self) -> list[str]:
        try:
            with self.path.open("rb") as stream:
                head = stream.read(1 << 16)
        except OSError as error:
            reason = error.strerror or str(error)
            raise InvalidInputError(f"cannot read log {str(self.path)!r}: {reason}") from None
        where = f"log {str(self.path)!r}"
        for mark, encoding in _BOMS.items():
            if head.startswith(mark):
                raise InvalidInputError(
                    f"{where}, line 1: starts with a {encoding} byte-order mark; save the file "
                    "as UTF-8 (or ASCII) without a byte-order mark"
                )
        if not head.strip():
            raise InvalidInputError(f"{where} is empty: it needs a header line and data rows")
        first, *rest = re.split(rb"\r\n|\n|\r", head, maxsplit=1)
        if not rest and len(head) == 1 << 16:
            raise InvalidInputError(f"{where}, line 1: the header line is longer than 64 KiB")
        try:
            header = first.decode("utf-8")
            names = [name.strip() for name in next(csv.reader([header], delimiter=self._delimiter))]
        except UnicodeDecodeError as error:
            raise InvalidInputError(f"{where}, line 1: not UTF-8 text ({error})") from None
        except (csv.Error, StopIteration) as error:
            raise InvalidInputError(f"{where}, line 1: not a header line ({error})") from None
        if len(set(names)) != len(names):
            repeated = sorted({n for n in names if names.count(n) > 1})
            raise InvalidInputError(f"{where}, line 1: column names repeated: {repeated}")
        if len(names) == 1 and self._delimiter not in header:
            guess = next((d for d in (",", ";", "\t", " ", "|") if d in header), None)
            if guess is not None and guess != self._delimiter:
                raise InvalidInputError(
                    f"{where}, line 1: no {self._delimiter!r} in the header; the file seems "
                    f"delimited by {guess!r}: set input.delimiter"
                )
        for name in self._columns:
            if name not in names:
                raise _MissingColumnError(self.path, name, names)
        return names

    def _parse_error(self, error: Exception, first_row: int) -> InvalidInputError:
        """The row of a conversion error (a field that is not a number) found by reading the
        file again as text, on the error path only."""
        indices = {name: self.names.index(name) for name in self._columns}
        with self.path.open(encoding="utf-8", errors="replace", newline="") as stream:
            rows = csv.reader(stream, delimiter=self._delimiter)
            next(rows, None)
            for index, row in enumerate(rows):
                if index < first_row:
                    continue
                for name, column in indices.items():
                    text = row[column].strip() if column < len(row) else ""
                    if text == "":
                        continue
                    try:
                        int(text) if name in self._integer else float(text)
                    except ValueError:
                        kind = "an integer" if name in self._integer else "a number"
                        return InvalidInputError(
                            f"log {str(self.path)!r}, {self.row_name(index)}: column {name!r} "
                            f"is {text!r}, not {kind}"
                        )
        return InvalidInputError(f"log {str(self.path)!r}: cannot be parsed as CSV: {error}")

    def chunks(self) -> Iterator[Chunk]:
        import pyarrow as pa
        from pyarrow import csv as arrow_csv

        bad_rows: list[Any] = []

        def refuse(row: Any) -> str:
            bad_rows.append(row)
            return "error"

        types = {
            name: (pa.int64() if name in self._integer else pa.float64()) for name in self._columns
        }
        source = pa.OSFile(str(self.path), "rb")
        try:
            reader = arrow_csv.open_csv(
                source,
                read_options=arrow_csv.ReadOptions(
                    use_threads=False,
                    block_size=_CSV_BLOCK_BYTES,
                    skip_rows=1,
                    column_names=self.names,
                ),
                parse_options=arrow_csv.ParseOptions(
                    delimiter=self._delimiter, invalid_row_handler=refuse
                ),
                convert_options=arrow_csv.ConvertOptions(
                    include_columns=self._columns,
                    column_types=types,
                    strings_can_be_null=False,
                ),
            )
        except (pa.ArrowInvalid, pa.ArrowTypeError) as error:
            source.close()
            if bad_rows:
                raise self._column_count_error(bad_rows[0]) from None
            if "Empty CSV file" in str(error):
                raise InvalidInputError(
                    f"log {str(self.path)!r} has a header line but no data rows"
                ) from None
            raise self._parse_error(error, 0) from None
        try:
            yield from self._batches(reader, source, bad_rows)
        finally:
            source.close()

    def _column_count_error(self, row: Any) -> InvalidInputError:
        line = f"line {row.number}" if row.number is not None else "a row"
        return InvalidInputError(
            f"log {str(self.path)!r}, {line}: {row.actual_columns} fields where the header has "
            f"{row.expected_columns} ({row.text[:80]!r})"
        )

    def _batches(self, reader: Any, source: Any, bad_rows: list[Any]) -> Iterator[Chunk]:
        import pyarrow as pa

        first_row = 0
        pending: list[dict[str, Any]] = []
        pending_rows = 0
        while True:
            try:
                batch = reader.read_next_batch()
            except StopIteration:
                break
            except (pa.ArrowInvalid, pa.ArrowTypeError) as error:
                if bad_rows:
                    raise self._column_count_error(bad_rows[0]) from None
                raise self._parse_error(error, first_row + pending_rows) from None
            pending.append(
                {
                    name: _as_column(
                        batch.column(name).to_numpy(zero_copy_only=False),
                        name,
                        name in self._integer,
                        self,
                        first_row + pending_rows,
                    )
                    for name in self._columns
                }
            )
            pending_rows += batch.num_rows
            # A parse block holds about 4 MiB of text: handed out chunk_rows at a time.
            while pending_rows >= self._chunk_rows:
                joined = _joined(pending)
                head = {name: values[: self._chunk_rows] for name, values in joined.items()}
                chunk = Chunk(first_row, head, source.tell())
                first_row += self._chunk_rows
                pending_rows -= self._chunk_rows
                pending = [{name: values[self._chunk_rows :] for name, values in joined.items()}]
                _check_finite(chunk, self)
                yield chunk
        if pending_rows:
            chunk = Chunk(first_row, _joined(pending), self.total_bytes)
            first_row += pending_rows
            _check_finite(chunk, self)
            yield chunk
        if first_row == 0:
            raise InvalidInputError(f"log {str(self.path)!r} has a header line but no data rows")


def _joined(blocks: list[dict[str, Any]]) -> dict[str, Any]:
    if len(blocks) == 1:
        return blocks[0]
    return {name: np.concatenate([block[name] for block in blocks]) for name in blocks[0]}


class _ParquetReader:
    """A Parquet log read batch by batch (pyarrow)."""

    format: LogFormat = "parquet"

    def __init__(
        self, path: Path, columns: Sequence[str], integer_columns: Sequence[str], chunk_rows: int
    ) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.path = path
        self.total_bytes = _file_size(path)
        self._columns = list(columns)
        self._integer = set(integer_columns)
        self._chunk_rows = chunk_rows
        if self.total_bytes == 0:
            raise InvalidInputError(f"log {str(path)!r} is empty (0 bytes)")
        try:
            # Column chunks read through a 1 MiB buffer, page by page, rather than whole: a row
            # group of 10^6 rows then costs its decoded batch, not its compressed bytes too.
            self._file = pq.ParquetFile(str(path), buffer_size=1 << 20, pre_buffer=False)
        except (pa.ArrowInvalid, OSError) as error:
            raise InvalidInputError(f"log {str(path)!r} is not a Parquet file: {error}") from None
        names = self._file.schema_arrow.names
        for name in self._columns:
            if name not in names:
                raise _MissingColumnError(path, name, names)
        if self._file.metadata.num_rows == 0:
            raise InvalidInputError(f"log {str(path)!r} has no rows")

    def row_name(self, index: int) -> str:
        return f"row {index}"

    def chunks(self) -> Iterator[Chunk]:
        metadata = self._file.metadata
        total_rows = metadata.num_rows
        first_row = 0
        for batch in self._file.iter_batches(
            batch_size=self._chunk_rows, columns=self._columns, use_threads=False
        ):
            columns = {
                name: _as_column(
                    batch.column(name).to_numpy(zero_copy_only=False),
                    name,
                    name in self._integer,
                    self,
                    first_row,
                )
                for name in self._columns
            }
            chunk = Chunk(
                first_row,
                columns,
                int(self.total_bytes * (first_row + batch.num_rows) / max(total_rows, 1)),
            )
            first_row += batch.num_rows
            _check_finite(chunk, self)
            yield chunk


class _Field:
    """A field of a compound HDF5 dataset (a table: pandas/PyTables ``format="table"`` with
    ``data_columns=True``, or a logger's records), read with the table's other chosen fields."""

    def __init__(self, table: Any, field: str) -> None:
        self.table = table
        self.field = field
        self.shape = tuple(table.shape)


class _ArrayReader:
    """Columns that are arrays of equal length in an HDF5 or MATLAB file, handed out in
    slices: h5py datasets or fields of compound datasets (read slice by slice, each table once
    per chunk for all its chosen fields) or numpy arrays (loaded whole)."""

    def __init__(
        self,
        path: Path,
        format: LogFormat,
        arrays: dict[str, Any],
        integer_columns: Sequence[str],
        chunk_rows: int,
        handle: Any = None,
    ) -> None:
        self.path = path
        self.format = format
        self.total_bytes = _file_size(path)
        self._arrays = arrays
        self._integer = set(integer_columns)
        self._chunk_rows = chunk_rows
        self._handle = handle
        self._tables: dict[str, tuple[Any, list[str]]] = {}
        for source in arrays.values():
            if isinstance(source, _Field):
                entry = self._tables.setdefault(source.table.name, (source.table, []))
                entry[1].append(source.field)
        lengths = {name: _length(array, name, path) for name, array in arrays.items()}
        if len(set(lengths.values())) > 1:
            raise InvalidInputError(
                f"log {str(path)!r}: the columns differ in length: "
                + ", ".join(f"{name!r} has {n}" for name, n in lengths.items())
            )
        self._rows = next(iter(lengths.values())) if lengths else 0
        if self._rows == 0:
            raise InvalidInputError(f"log {str(path)!r}: the columns have no rows")

    def row_name(self, index: int) -> str:
        return f"row {index}"

    def _read(self, start: int, stop: int) -> dict[str, Any]:
        records = {
            key: _slice(table.fields(fields), table.shape, start, stop)
            for key, (table, fields) in self._tables.items()
        }
        return {
            name: (
                records[source.table.name][source.field]
                if isinstance(source, _Field)
                else _slice(source, source.shape, start, stop)
            )
            for name, source in self._arrays.items()
        }

    def chunks(self) -> Iterator[Chunk]:
        try:
            for start in range(0, self._rows, self._chunk_rows):
                stop = min(start + self._chunk_rows, self._rows)
                columns = {
                    name: _as_column(raw, name, name in self._integer, self, start)
                    for name, raw in self._read(start, stop).items()
                }
                chunk = Chunk(start, columns, int(self.total_bytes * stop / self._rows))
                _check_finite(chunk, self)
                yield chunk
        finally:
            if self._handle is not None:
                self._handle.close()


def _length(array: Any, name: str, path: Path) -> int:
    shape = tuple(array.shape)
    vector = [n for n in shape if n != 1]
    if len(vector) > 1 or not shape:
        raise InvalidInputError(
            f"log {str(path)!r}: column {name!r} has shape {shape}; each column must be a "
            "vector (N,), (N, 1) or (1, N)"
        )
    return vector[0] if vector else 1


def _slice(array: Any, shape: tuple[int, ...], start: int, stop: int) -> Any:
    """Rows ``start:stop`` of the vector ``array`` of ``shape`` (N,), (N, 1) or (1, N): a
    MATLAB column vector of a v7.3 file is stored transposed, as (1, N)."""
    if len(shape) == 1:
        return array[start:stop]
    if shape[0] == 1 and len(shape) == 2 and shape[1] != 1:
        return np.asarray(array[0, start:stop])
    return np.asarray(array[start:stop, ...]).reshape(-1)


MATLAB_ITEM_BYTES = {
    "double": 8,
    "single": 4,
    "int8": 1,
    "uint8": 1,
    "int16": 2,
    "uint16": 2,
    "int32": 4,
    "uint32": 4,
    "int64": 8,
    "uint64": 8,
}
"""The numeric MATLAB classes a column may have, and the bytes of one element."""

_MATLAB_HELPER_GROUPS = ("#refs#", "#subsystem#")


def _hdf5_reader(
    path: Path,
    columns: Sequence[str],
    integer_columns: Sequence[str],
    chunk_rows: int,
    format: LogFormat,
) -> _ArrayReader:
    import h5py

    if _file_size(path) == 0:
        raise InvalidInputError(f"log {str(path)!r} is empty (0 bytes)")
    try:
        handle = h5py.File(path, "r")
    except OSError as error:
        raise InvalidInputError(f"log {str(path)!r} is not an HDF5 file: {error}") from None
    try:
        arrays = {name: _hdf5_column(handle, name, path, format) for name in columns}
        return _ArrayReader(path, format, arrays, integer_columns, chunk_rows, handle)
    except BaseException:
        handle.close()
        raise


def _hdf5_column(handle: Any, name: str, path: Path, format: LogFormat) -> Any:
    """The dataset ``name`` (a path in the file), or field ``f`` of the compound dataset
    ``table`` for ``name = "table/f"``; a MATLAB variable must be a numeric array."""
    import h5py

    where = f"log {str(path)!r}: column {name!r}"
    item = handle.get(name)
    if isinstance(item, h5py.Dataset):
        fields = item.dtype.names
        if format == "mat":
            _check_matlab_variable(item, where)
        if fields is not None:
            if format == "mat" and set(fields) == {"real", "imag"}:
                raise InvalidInputError(f"{where} is complex; give real columns")
            raise InvalidInputError(
                f"{where} is a table (a compound dataset) with the fields "
                f"{', '.join(map(repr, fields))}: name one of them as {name + '/' + fields[0]!r}"
            )
        return item
    parent, _, field = name.rpartition("/")
    table = handle.get(parent) if parent else None
    if isinstance(table, h5py.Dataset) and field in (table.dtype.names or ()):
        shape = table.dtype[field].shape
        if shape:
            raise InvalidInputError(
                f"{where} holds {shape} values per row; each column must be one number per row"
            )
        return _Field(table, field)
    raise _MissingColumnError(path, name, _datasets(handle))


def _check_matlab_variable(item: Any, where: str) -> None:
    """Refuses the v7.3 variables that are not numeric arrays: an empty array (stored as its
    dimensions, with ``MATLAB_empty``) and the classes other than :data:`MATLAB_ITEM_BYTES`
    (``char`` is stored as uint16, ``logical`` as uint8: they would pass as numbers)."""
    attributes = item.attrs
    if int(np.asarray(attributes.get("MATLAB_empty", 0)).reshape(-1)[0]):
        raise InvalidInputError(f"{where} is an empty MATLAB array: it has no rows")
    matlab_class = attributes.get("MATLAB_class")
    if isinstance(matlab_class, bytes):
        matlab_class = matlab_class.decode("ascii", "replace")
    if matlab_class is not None and matlab_class not in MATLAB_ITEM_BYTES:
        raise InvalidInputError(
            f"{where} is a MATLAB {matlab_class} variable, not numbers; allowed classes: "
            f"{', '.join(MATLAB_ITEM_BYTES)}"
        )


def _datasets(handle: Any) -> list[str]:
    """The columns of the open HDF5 file ``handle``: the path of every dataset, and
    ``table/field`` for each field of a compound dataset (MATLAB's helper groups and PyTables'
    indexes left out)."""
    import h5py

    found: list[str] = []

    def visit(key: str, value: Any) -> None:
        if not isinstance(value, h5py.Dataset) or key.startswith(_MATLAB_HELPER_GROUPS):
            return
        if value.parent.attrs.get("CLASS") == b"INDEX":  # a PyTables index of a table's field
            return
        fields = value.dtype.names
        found.extend([f"{key}/{field}" for field in fields] if fields else [key])

    handle.visititems(visit)
    return found


def _mat_reader(
    path: Path, columns: Sequence[str], integer_columns: Sequence[str], chunk_rows: int
) -> _ArrayReader:
    import h5py

    if _file_size(path) == 0:
        raise InvalidInputError(f"log {str(path)!r} is empty (0 bytes)")
    if h5py.is_hdf5(path):  # v7.3: HDF5 after a 512-byte user block that holds MATLAB's header
        return _hdf5_reader(path, columns, integer_columns, chunk_rows, "mat")
    from scipy.io import loadmat, whosmat

    try:
        variables = {entry[0]: (entry[1], entry[2]) for entry in whosmat(str(path))}
    except (ValueError, TypeError, OSError, NotImplementedError) as error:
        raise InvalidInputError(f"log {str(path)!r} is not a MATLAB file: {error}") from None
    needed = 0
    for name in columns:
        if name not in variables:
            raise _MissingColumnError(path, name, list(variables))
        shape, matlab_class = variables[name]
        if matlab_class not in MATLAB_ITEM_BYTES:
            raise InvalidInputError(
                f"log {str(path)!r}: column {name!r} is a MATLAB {matlab_class} variable, not "
                f"numbers; allowed classes: {', '.join(MATLAB_ITEM_BYTES)}"
            )
        needed += math.prod(shape) * MATLAB_ITEM_BYTES[matlab_class]
    available = _resources.available_memory_bytes()  # the same free-memory rule as `run`
    # loadmat holds a compressed variable's inflated bytes and the array at once: twice its size.
    if available is not None and 2 * needed > available:
        raise InvalidInputError(
            f"log {str(path)!r}: a MATLAB v5 file is loaded whole, and its columns need "
            f"{2 * needed / 2**20:.1f} MiB to load where {available / 2**20:.1f} MiB of memory "
            "are available; save the log as MATLAB v7.3 (save(..., '-v7.3')) or as Parquet, "
            "which are read in chunks"
        )
    try:
        contents = loadmat(str(path), variable_names=list(columns), squeeze_me=False)
    except (ValueError, TypeError, OSError, NotImplementedError) as error:
        raise InvalidInputError(f"log {str(path)!r} is not a MATLAB file: {error}") from None
    arrays = {name: np.asarray(contents[name]) for name in columns}
    return _ArrayReader(path, "mat", arrays, integer_columns, chunk_rows)


def open_log(
    path: str | os.PathLike[str],
    columns: Sequence[str],
    *,
    format: LogFormat | None = None,
    integer_columns: Sequence[str] = (),
    delimiter: str = ",",
    chunk_rows: int = DEFAULT_CHUNK_ROWS,
    keys: Mapping[str, str] | None = None,
) -> LogReader:
    """Opens the log at ``path`` to read ``columns`` (names as in the file).

    Parameters
    ----------
    path
        The log file.
    columns
        The names of the columns to read, in the order :attr:`Chunk.columns` keeps.
    format
        ``"csv"``, ``"parquet"``, ``"hdf5"`` or ``"mat"``; None for the extension's
        (:data:`EXTENSIONS`).
    integer_columns
        Columns (among ``columns``) read as int64, exactly: a time in ticks.
    delimiter
        The CSV field delimiter (one character).
    chunk_rows
        Rows per chunk (the last chunk may be shorter; a CSV chunk may be a few rows longer).
    keys
        For columns chosen by a configuration, the key that names each
        (``{"gx": "input.gyro_columns[0]"}``): the message of a missing column starts with it.

    Returns
    -------
    LogReader
        Its :meth:`~LogReader.chunks` reads the file.

    Raises
    ------
    InvalidInputError
        A file that cannot be read, an empty file, a missing column (the message lists the
        file's), a byte-order mark, an unknown format; while reading: a row with the wrong number
        of fields, a value that is not a number, NaN or infinite (naming the row and column).
    """
    log_path = Path(path)
    kind = format_of(log_path, format)
    names = list(columns)
    if not names:
        raise InvalidInputError("open_log needs at least one column to read")
    if len(set(names)) != len(names):
        raise InvalidInputError(f"columns to read are repeated: {names}")
    unknown = sorted(set(integer_columns) - set(names))
    if unknown:
        raise InvalidInputError(f"integer_columns {unknown} are not among the columns {names}")
    if isinstance(chunk_rows, bool) or not isinstance(chunk_rows, int) or chunk_rows < 1:
        raise InvalidInputError(f"chunk_rows must be a positive integer, got {chunk_rows!r}")
    try:
        return _reader(log_path, kind, names, integer_columns, delimiter, chunk_rows)
    except _MissingColumnError as missing:
        key = (keys or {}).get(missing.column)
        if key is None:
            raise
        raise InvalidInputError(f"{key} = {missing.column!r}: {missing}") from None


def _reader(
    log_path: Path,
    kind: LogFormat,
    names: list[str],
    integer_columns: Sequence[str],
    delimiter: str,
    chunk_rows: int,
) -> LogReader:
    if kind == "csv":
        if not isinstance(delimiter, str) or len(delimiter) != 1 or delimiter in '\r\n"':
            raise InvalidInputError(
                f"input.delimiter = {delimiter!r}: must be one character other than a quote "
                "or a line break"
            )
        return _CsvReader(log_path, names, integer_columns, delimiter, chunk_rows)
    if kind == "parquet":
        return _ParquetReader(log_path, names, integer_columns, chunk_rows)
    if kind == "hdf5":
        return _hdf5_reader(log_path, names, integer_columns, chunk_rows, "hdf5")
    return _mat_reader(log_path, names, integer_columns, chunk_rows)


def read_all(reader: LogReader) -> dict[str, Any]:
    """Every chunk of ``reader`` joined: the whole columns (for small logs and tests)."""
    blocks = [chunk.columns for chunk in reader.chunks()]
    return _joined(blocks) if blocks else {}
