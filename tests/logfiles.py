"""Logs written by each format's own library (numpy text, pyarrow, h5py, scipy.io, hdf5storage
for MATLAB v7.3), never by strapdown: the inputs of the reader and ``process`` tests."""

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
    """``variables`` saved as MATLAB's ``save(path, '-v7.3')`` does, by hdf5storage (written for
    MATLAB compatibility): the MAT header in a 512-byte user block, then HDF5 with each array
    transposed (MATLAB's column-major N×1 column is HDF5's 1×N) and its ``MATLAB_class``; an
    empty array stored as its dimensions with ``MATLAB_empty``, a ``str`` as uint16 characters
    of class ``char``, a dict as a ``struct`` group, a complex array as (real, imag) records."""
    import hdf5storage

    hdf5storage.savemat(str(path), variables, format="7.3", matlab_compatible=True)
    return path
