"""Logs written by each format's own library (numpy text, pyarrow, h5py, scipy.io), never by
strapdown: the inputs of the reader and ``process`` tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import scipy.io

FORMATS = (".csv", ".parquet", ".h5", ".mat")
"""The suffixes :func:`write_log` writes, one per format."""

LAYOUTS = (
    (".csv", "columns"),
    (".parquet", "columns"),
    (".h5", "columns"),
    (".h5", "table"),
    (".mat", "columns"),
    (".mat", "v7.3"),
)
"""Each (suffix, layout) :func:`write_log` writes: every format, HDF5 also as one compound
dataset (a table) and MATLAB also as v7.3."""

MAT73_HEADER = (
    b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Tue Dec 15 14:00:00 2026 "
    b"HDF5 schema 1.00 ."
)
"""The text that opens a MATLAB v7.3 file, in MATLAB's form; padded to 116 bytes with spaces,
it is followed by the subsystem offset (8 bytes), the version 0x0200 and the endian mark."""


def column_prefix(suffix: str, layout: str = "columns") -> str:
    """What :func:`write_log` puts before each column name: the HDF5 group ``imu/``, or the
    compound dataset ``imu/table/`` of the ``table`` layout."""
    if suffix != ".h5":
        return ""
    return "imu/table/" if layout == "table" else "imu/"


def write_log(
    path: Path,
    table: dict[str, np.ndarray[Any, Any]],
    delimiter: str = ",",
    layout: str = "columns",
) -> Path:
    """``table`` (column name -> values) written in the format of ``path``'s suffix; HDF5
    columns go to the group ``imu/`` (one dataset each, or with ``layout = "table"`` the fields
    of the compound dataset ``imu/table``); ``.mat`` files are v5 unless ``layout = "v7.3"``."""
    suffix = path.suffix
    if suffix == ".csv":
        np.savetxt(
            path,
            np.column_stack(list(table.values())),
            fmt="%.17g",
            delimiter=delimiter,
            header=delimiter.join(table),
            comments="",
        )
    elif suffix == ".parquet":
        pq.write_table(pa.table(table), path, row_group_size=333)
    elif suffix == ".h5" and layout == "table":
        records = np.empty(
            len(next(iter(table.values()))), [(n, v.dtype) for n, v in table.items()]
        )
        for name, values in table.items():
            records[name] = values
        with h5py.File(path, "w") as file:
            file.create_dataset("imu/table", data=records, chunks=(64,), maxshape=(None,))
    elif suffix == ".h5":
        with h5py.File(path, "w") as file:
            for name, values in table.items():
                file.create_dataset(f"imu/{name}", data=values, chunks=True, maxshape=(None,))
    elif suffix == ".mat" and layout == "v7.3":
        write_mat73(path, {name: values[:, None] for name, values in table.items()})
    elif suffix == ".mat":
        scipy.io.savemat(path, {k: v[:, None] for k, v in table.items()})
    return path


def write_mat73(path: Path, variables: dict[str, Any]) -> Path:
    """``variables`` saved as MATLAB's ``save(path, '-v7.3')`` does: a 512-byte user block with
    the MAT header, then HDF5 with each array transposed (MATLAB's column-major N×1 column is
    HDF5's 1×N) and its ``MATLAB_class``; an empty array is stored as its dimensions with
    ``MATLAB_empty = 1``, a ``str`` as uint16 characters of class ``char``, and a dict as a
    ``struct`` group of its fields."""
    with h5py.File(path, "w", userblock_size=512, libver="earliest") as file:
        _write_mat73_group(file, variables)
    with path.open("r+b") as stream:
        stream.write(MAT73_HEADER.ljust(116) + b"\0" * 8 + b"\x00\x02IM")
    return path


_MATLAB_CLASSES = {"f8": "double", "f4": "single", "i8": "int64", "u1": "uint8", "u2": "uint16"}


def _write_mat73_group(group: Any, variables: dict[str, Any]) -> None:
    for name, value in variables.items():
        if isinstance(value, dict):
            sub = group.create_group(name)
            sub.attrs["MATLAB_class"] = np.bytes_("struct")
            _write_mat73_group(sub, value)
        elif isinstance(value, str):
            codes = np.array([[ord(c) for c in value]], dtype=np.uint16).T
            item = group.create_dataset(name, data=codes)
            item.attrs["MATLAB_class"] = np.bytes_("char")
            item.attrs["MATLAB_int_decode"] = np.int32(2)
        elif np.asarray(value).size == 0:
            shape = np.asarray(value).shape
            item = group.create_dataset(name, data=np.array(shape, dtype=np.uint64))
            item.attrs["MATLAB_class"] = np.bytes_(_MATLAB_CLASSES[np.asarray(value).dtype.str[1:]])
            item.attrs["MATLAB_empty"] = np.uint8(1)
        else:
            array = np.asarray(value)
            if np.iscomplexobj(array):
                stored = np.empty(array.T.shape, [("real", "f8"), ("imag", "f8")])
                stored["real"], stored["imag"] = array.T.real, array.T.imag
                item = group.create_dataset(name, data=stored)
                item.attrs["MATLAB_class"] = np.bytes_("double")
            else:
                item = group.create_dataset(name, data=array.T, chunks=True)
                item.attrs["MATLAB_class"] = np.bytes_(_MATLAB_CLASSES[array.dtype.str[1:]])
