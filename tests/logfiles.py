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


def write_log(path: Path, table: dict[str, np.ndarray[Any, Any]], delimiter: str = ",") -> Path:
    """``table`` (column name -> values) written in the format of ``path``'s suffix; HDF5
    columns go to the group ``imu/``."""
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
    elif suffix == ".h5":
        with h5py.File(path, "w") as file:
            for name, values in table.items():
                file.create_dataset(f"imu/{name}", data=values, chunks=True)
    elif suffix == ".mat":
        scipy.io.savemat(path, {k: v[:, None] for k, v in table.items()})
    return path
