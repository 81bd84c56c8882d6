"""Result files of a run: ``trajectory.csv``, ``trajectory.mat`` (MATLAB), ``trajectory.nc``
(NetCDF-4) and ``summary.json``, written atomically into an output folder.

The input is a result :class:`xarray.Dataset` laid out as in ``docs/architecture.md`` ("Results as
xarray"). The CSV columns (:data:`strapdown._layout.CSV_COLUMNS`, each naming its frame) are, in
order: ``t_s``, the total acceleration ``a_i_{x,y,z}_m_s2``, the velocity ``v_i_{x,y,z}_m_s`` and
position ``r_i_{x,y,z}_m`` in the launch-centred inertial frame I (x north, y up, z east at
launch; spec section 1), ``yaw_rad pitch_rad roll_rad``, ``latitude_rad longitude_rad height_m``
(planetocentric), the body rate ``omega_b_{x,y,z}_rad_s`` and apparent acceleration
``w_b_{x,y,z}_m_s2`` in body axes B, then the Earth-fixed position ``r_p_{x,y,z}_m`` and
Earth-relative velocity ``v_rel_p_{x,y,z}_m_s`` (P = ECEF), on a biaxial ellipsoid the geodetic
``geodetic_latitude_rad geodetic_longitude_rad geodetic_height_m``, the NED velocity
``v_north_m_s v_east_m_s v_down_m_s`` and ``local_heading_rad local_pitch_rad local_roll_rad``
(:data:`strapdown._layout.EXTRA_CSV_GROUPS`, written when the result has them), ``flags``
and, when the result has them, ``instrument_flags`` (:class:`strapdown.flags.InstrumentFlag`).
Each float is written as the shortest decimal that reads back as the same float64 (``0.003``, not
``0.0030000000000000001``; formatted by the compiled core, :func:`strapdown._core.csv_rows`, a
chunk of rows at a time), so the CSV, MAT and NetCDF files hold the same float64 numbers.

Every file is written to a temporary name and moved into place with :func:`os.replace`; a whole
run is written into a temporary folder that is renamed when complete (:func:`output_directory`),
so an interrupted run never leaves a complete-looking file or folder behind.

A truth run (:mod:`strapdown.evaluation`) also writes ``errors.csv`` (:data:`ERROR_CSV_COLUMNS`):
``t_s``, the attitude error ``attitude_error_{x,y,z}_rad`` (rotation vector of C_true C_navᵀ, body
axes), the velocity error ``velocity_error_{x,y,z}_m_s`` and the position error
``position_error_{x,y,z}_m`` (navigation minus truth, I axes), each followed by its norm.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import secrets
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from strapdown import _core
from strapdown._layout import AXES as _AXES
from strapdown._layout import CSV_COLUMNS, csv_columns, csv_groups, flag_columns
from strapdown._layout import CSV_GROUPS as _CSV_GROUPS
from strapdown.errors import InvalidInputError, OutputError, StrapdownError
from strapdown.flags import Flag, InstrumentFlag, instrument_name

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "CSV_COLUMNS",
    "ERROR_CSV_COLUMNS",
    "FLAG_BITS",
    "INSTRUMENT_FLAGS",
    "atomic_file",
    "flag_report",
    "flagged_spans",
    "instrument_flag_report",
    "output_directory",
    "summarize",
    "write_csv",
    "write_errors_csv",
    "write_json",
    "write_mat",
    "write_netcdf",
    "write_table_csv",
]


FLAG_BITS = {str(flag.name).lower(): flag.value.bit_length() - 1 for flag in Flag}
"""The per-sample flag bits of ``docs/architecture.md`` ("Per-sample flags") by name, from
:class:`strapdown.flags.Flag`."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_USER_PATH_ERRNOS = frozenset(
    {
        errno.ENAMETOOLONG,
        errno.EACCES,
        errno.EPERM,
        errno.ENOTDIR,
        errno.EISDIR,
        errno.EROFS,
        errno.ENOENT,
        errno.ELOOP,
        errno.EEXIST,
    }
)
"""OS errors that mean the path the user gave cannot be used (exit code 2); any other OS error
while writing is a failing environment (a full disk, EFBIG, EIO: exit code 1)."""


def _reason(error: OSError) -> str:
    return error.strerror or str(error)


def _path_error(what: str, path: Path, error: OSError) -> StrapdownError:
    """The one-line error for an OS error on ``path``: bad input if the path itself is the
    problem, an :class:`~strapdown.errors.OutputError` otherwise."""
    message = f"{what} {str(path)!r}: {_reason(error)}"
    if error.errno in _USER_PATH_ERRNOS:
        return InvalidInputError(message)
    return OutputError(message)


@contextlib.contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; moved onto ``path`` when the block ends
    without an exception, deleted otherwise. An OS error while writing (a full disk, a file over
    the size limit) raises :class:`~strapdown.errors.OutputError` naming ``path``."""
    try:
        handle, temporary = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=".partial", dir=path.parent
        )
    except OSError as error:
        raise _path_error("cannot write", path, error) from None
    os.close(handle)
    temporary_path = Path(temporary)
    try:
        # mkstemp makes the file private (0600); a result file gets the user's usual permissions.
        temporary_path.chmod(0o666 & ~_umask())
        yield temporary_path
        os.replace(temporary_path, path)
    except OSError as error:
        raise OutputError(f"cannot write {str(path)!r}: {_reason(error)}") from None
    finally:
        temporary_path.unlink(missing_ok=True)


def _lock_holder(handle: int) -> str:
    try:
        text = os.pread(handle, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return ""
    return f" (process {text})" if text.isdigit() else ""


def _exclusive_lock(handle: int) -> bool:
    """Takes an exclusive lock on the open file ``handle`` without waiting; False if another
    process holds it. The kernel releases it when the process ends, even by ``kill -9``."""
    if fcntl is None:  # pragma: no cover - no fcntl (Windows): the exclusive create is the lock
        return True
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


@contextlib.contextmanager
def _claimed(target: Path) -> Iterator[None]:
    """Holds the lock ``.NAME.lock`` beside ``target`` for the block, so that one run at a time
    writes to ``target``: a second one is refused at once, naming the folder."""
    lock_path = target.parent / f".{target.name}.lock"
    flags = os.O_RDWR | os.O_CREAT | (os.O_EXCL if fcntl is None else 0)
    while True:
        try:
            handle = os.open(lock_path, flags, 0o666 & ~_umask())
        except FileExistsError:  # pragma: no cover - without fcntl
            handle = -1
        except OSError as error:
            raise _path_error("cannot create output folder", target, error) from None
        if handle < 0 or not _exclusive_lock(handle):
            holder = _lock_holder(handle) if handle >= 0 else ""
            if handle >= 0:
                os.close(handle)
            raise InvalidInputError(
                f"output folder {str(target)!r} is being written by another run{holder}; wait "
                "for it to end or choose another folder with -o"
            )
        # The previous holder unlinks the lock file when it ends; a lock taken on a file that is
        # no longer at lock_path would not exclude a run that creates it anew: try again.
        try:
            current = os.stat(lock_path).st_ino == os.fstat(handle).st_ino
        except FileNotFoundError:
            current = False
        if current:
            break
        os.close(handle)
    try:
        os.ftruncate(handle, 0)
        os.write(handle, f"{os.getpid()}\n".encode("ascii"))
        yield
    finally:
        lock_path.unlink(missing_ok=True)
        os.close(handle)


def _remove_stale_folders(target: Path) -> None:
    """Removes the temporary folders (``.NAME.PID-XXXXXXXX.partial`` and ``.old``) that runs into
    ``target`` left when they were killed. Called with the lock held, so none is in use."""
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.[0-9]+-[0-9a-f]{{8}}\.(partial|old)$")
    with contextlib.suppress(OSError):
        for entry in target.parent.iterdir():
            if pattern.match(entry.name) and entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)


def _temporary_folder(target: Path, suffix: str) -> Path:
    while True:
        folder = target.parent / f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}.{suffix}"
        try:
            folder.mkdir(mode=0o777 & ~_umask())
        except FileExistsError:  # pragma: no cover - 2^32 names
            continue
        return folder


@contextlib.contextmanager
def output_directory(target: Path, *, force: bool = False) -> Iterator[Path]:
    """A temporary folder beside ``target`` to write a run into; renamed to ``target`` when the
    block ends without an exception, deleted otherwise.

    The target is claimed at the start (a lock beside it): a second run into the same folder is
    refused with :class:`~strapdown.errors.InvalidInputError` while the first one runs. An
    existing ``target`` is refused too unless ``force`` is set; then it is replaced only once the
    new folder is complete. Temporary folders left by killed runs into ``target`` are removed.
    A path that cannot be used raises :class:`~strapdown.errors.InvalidInputError`, a failure to
    write (a full disk) :class:`~strapdown.errors.OutputError`; both name the path.
    """
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise _path_error("cannot create output folder", target, error) from None
    with _claimed(target):
        if target.exists() and not force:
            raise InvalidInputError(
                f"output folder {str(target)!r} already exists; choose another with -o or pass "
                "--force to replace it"
            )
        if target.exists() and not target.is_dir():
            raise InvalidInputError(f"output path {str(target)!r} exists and is not a folder")
        _remove_stale_folders(target)
        try:
            staging = _temporary_folder(target, "partial")
        except OSError as error:
            raise _path_error("cannot create output folder", target, error) from None
        try:
            yield staging
            if target.exists():
                retired = _temporary_folder(target, "old")
                os.replace(target, retired / target.name)
                os.replace(staging, target)
                shutil.rmtree(retired)
            else:
                os.replace(staging, target)
        except OutputError as error:  # name the file where it was meant to be, not the staging
            raise OutputError(str(error).replace(str(staging), str(target))) from None
        except OSError as error:
            raise OutputError(
                f"cannot write output folder {str(target)!r}: {_reason(error)}"
            ) from None
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)


def _csv_table(dataset: xr.Dataset) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    blocks: list[np.ndarray[Any, Any]] = [dataset["t_s"].values[:, np.newaxis]]
    for variable, prefix, _ in csv_groups(set(map(str, dataset.data_vars))):
        values = dataset[variable].transpose("time", ...).values
        blocks.append(values if prefix else values[:, np.newaxis])
    flags = [dataset[name].values for name in flag_columns(set(map(str, dataset.data_vars)))]
    return np.hstack(blocks).astype(np.float64), np.column_stack(flags).astype(np.uint32)


_CSV_CHUNK_ROWS = 16384
"""Rows formatted at a time: the text of one chunk (about 7 MB for the trajectory's 23 columns)
is all the CSV writer holds beside the numbers."""


def _write_numeric_csv(
    path: Path,
    header: tuple[str, ...],
    numbers: np.ndarray[Any, Any],
    flags: np.ndarray[Any, Any] | None = None,
) -> None:
    """``numbers`` (N, K) as CSV rows under ``header``, each float as its shortest round-trip
    decimal, with ``flags`` (N, J) as the integer last columns when given."""
    table = np.ascontiguousarray(numbers, dtype=np.float64)
    bits = None if flags is None else np.ascontiguousarray(flags, dtype=np.uint32)
    with atomic_file(path) as temporary, temporary.open("wb") as stream:
        stream.write((",".join(header) + "\n").encode("ascii"))
        for start in range(0, table.shape[0], _CSV_CHUNK_ROWS):
            stop = start + _CSV_CHUNK_ROWS
            stream.write(
                _core.csv_rows(table[start:stop], None if bits is None else bits[start:stop])
            )


def write_csv(dataset: xr.Dataset, path: Path) -> None:
    """``trajectory.csv``: one row per sample, the columns of :data:`CSV_COLUMNS` and those of
    :data:`strapdown._layout.EXTRA_CSV_GROUPS` that ``dataset`` has."""
    numbers, flags = _csv_table(dataset)
    _write_numeric_csv(path, csv_columns(set(map(str, dataset.data_vars))), numbers, flags)


def _mat_name(name: str) -> str:
    return name if name[0].isalpha() else f"v{name}"


def write_mat(dataset: xr.Dataset, path: Path) -> None:
    """``trajectory.mat`` (MATLAB 5 format): one array per variable of ``dataset`` under the
    same name, ``t_s``, and the dataset's attributes as the struct ``attributes``."""
    from scipy.io import savemat

    contents: dict[str, Any] = {"t_s": dataset["t_s"].values}
    for name, variable in dataset.data_vars.items():
        contents[_mat_name(str(name))] = variable.transpose("time", ...).values
    contents["attributes"] = {_mat_name(str(k)): v for k, v in dataset.attrs.items()}
    with atomic_file(path) as temporary, temporary.open("wb") as stream:
        savemat(stream, contents, oned_as="column")


def write_netcdf(dataset: xr.Dataset, path: Path) -> None:
    """``trajectory.nc``: the dataset as NetCDF-4 (xarray's h5netcdf store).

    The same file as ``dataset.to_netcdf(path, engine="h5netcdf")``, written through the store
    with the HDF5 lock given: ``to_netcdf`` asks dask which scheduler is active (for its lock and
    for closing files between chunks), and importing dask and dask.distributed to learn that
    there is none costs more than writing the file. The dataset holds numpy arrays only.
    """
    from xarray.backends import H5NetCDFStore
    from xarray.backends.locks import HDF5_LOCK

    with atomic_file(path) as temporary:
        store = H5NetCDFStore.open(str(temporary), mode="w", lock=HDF5_LOCK)
        try:
            dataset.dump_to_store(store)
        finally:
            store.close()


def write_json(document: Any, path: Path) -> None:
    """``document`` as indented JSON."""
    with atomic_file(path) as temporary:
        temporary.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")


def _state(dataset: xr.Dataset, index: int) -> dict[str, Any]:
    sample = dataset.isel(time=index)
    state: dict[str, Any] = {"t_s": float(sample["t_s"])}
    for variable, _, _ in _CSV_GROUPS:
        values = sample[variable].values
        state[variable] = values.tolist() if values.ndim else float(values)
    return state


def _extremes(dataset: xr.Dataset) -> dict[str, Any]:
    extremes: dict[str, Any] = {}
    for variable, _, _ in _CSV_GROUPS:
        values = dataset[variable].transpose("time", ...).values
        extremes[variable] = {
            "min": np.min(values, axis=0).tolist(),
            "max": np.max(values, axis=0).tolist(),
        }
    return extremes


NOTABLE_FLAGS = tuple(name for name in FLAG_BITS if name != "edge_window")
"""The flags the command warns about and the figures shade: all but ``edge_window``, which marks
the first and last few samples of every run (the derivative stencil's edges)."""


def _count_and_first(
    dataset: xr.Dataset, variable: str, masks: dict[str, int]
) -> dict[str, tuple[int, float]]:
    """For each name of ``masks`` whose bits are set in some sample of ``dataset[variable]``:
    the number of samples with them and the time (s) of the first one."""
    bits = dataset[variable].values.astype(np.uint32)
    t_s = dataset["t_s"].values
    report: dict[str, tuple[int, float]] = {}
    for name, mask in masks.items():
        hit = np.flatnonzero(bits & np.uint32(mask))
        if hit.size:
            report[name] = (int(hit.size), float(t_s[hit[0]]))
    return report


def flag_report(dataset: xr.Dataset) -> dict[str, tuple[int, float]]:
    """For each flag of :data:`NOTABLE_FLAGS` set in some sample of ``dataset``: the number of
    samples with it and the time (s) of the first one."""
    return _count_and_first(
        dataset, "flags", {name: 1 << FLAG_BITS[name] for name in NOTABLE_FLAGS}
    )


INSTRUMENT_FLAGS = {str(flag.name).lower(): flag for flag in InstrumentFlag}
"""The per-instrument flags (:class:`strapdown.flags.InstrumentFlag`) by the name summary.json
gives them (``gyro_z_saturated``)."""


def instrument_flag_report(dataset: xr.Dataset) -> dict[str, tuple[int, float]]:
    """For each per-instrument flag set in some sample of ``dataset["instrument_flags"]``, by its
    console name (``"gyro z saturated"``): the number of samples with it and the time (s) of the
    first one. Empty for a result without the variable."""
    if "instrument_flags" not in dataset:
        return {}
    return _count_and_first(
        dataset, "instrument_flags", {instrument_name(f): int(f) for f in InstrumentFlag}
    )


def flagged_spans(t_s: Any, flags: Any) -> list[tuple[float, float]]:
    """The time spans (start, end) in s of consecutive samples with a flag of
    :data:`NOTABLE_FLAGS` set."""
    mask = np.uint32(sum(1 << FLAG_BITS[name] for name in NOTABLE_FLAGS))
    hit = (np.asarray(flags).astype(np.uint32) & mask) != 0
    edges = np.flatnonzero(np.diff(np.concatenate([[False], hit, [False]]).astype(np.int8)))
    times = np.asarray(t_s, dtype=np.float64)
    return [
        (float(times[a]), float(times[b - 1])) for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]


def summarize(dataset: xr.Dataset, **metadata: Any) -> dict[str, Any]:
    """The contents of ``summary.json``: the final state, the extremes of every quantity (per
    component, in the units of its name), the count of samples with each flag bit set, and
    ``metadata`` (package version, scenario digest, level, timings, ...)."""
    flags = dataset["flags"].values.astype(np.uint32)
    flag_counts = {
        name: int(np.count_nonzero(flags & np.uint32(1 << bit))) for name, bit in FLAG_BITS.items()
    }
    summary = {
        "metadata": metadata,
        "samples": int(dataset.sizes["time"]),
        "final_state": _state(dataset, -1),
        "extremes": _extremes(dataset),
        "flagged_samples": {k: v for k, v in flag_counts.items() if v},
    }
    if "instrument_flags" in dataset:
        bits = dataset["instrument_flags"].values.astype(np.uint32)
        counts = {
            name: int(np.count_nonzero(bits & np.uint32(flag)))
            for name, flag in INSTRUMENT_FLAGS.items()
        }
        summary["flagged_instruments"] = {k: v for k, v in counts.items() if v}
    return summary


def write_table_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """``rows`` (dicts with the same keys) as a CSV file with a header line; floats as their
    shortest round-trip decimal (Python's ``repr``)."""
    if not rows:
        raise InvalidInputError("a table to write needs at least one row")
    columns = list(rows[0])
    lines = [",".join(columns)]
    for row in rows:
        lines.append(
            ",".join(
                repr(value) if isinstance(value, float) else str(value) for value in row.values()
            )
        )
    with atomic_file(path) as temporary:
        temporary.write_text("\n".join(lines) + "\n", encoding="utf-8")


_ERROR_GROUPS = (
    ("attitude_error_rad", "attitude_error_norm_rad"),
    ("velocity_error_m_s", "velocity_error_norm_m_s"),
    ("position_error_m", "position_error_norm_m"),
)


def _error_columns() -> tuple[str, ...]:
    columns = ["t_s"]
    for vector, norm in _ERROR_GROUPS:
        stem, _, unit = vector.partition("_error_")
        columns += [f"{stem}_error_{axis}_{unit}" for axis in _AXES] + [norm]
    return tuple(columns)


ERROR_CSV_COLUMNS = _error_columns()
"""The columns of ``errors.csv``, in order."""


def write_errors_csv(dataset: xr.Dataset, path: Path) -> None:
    """``errors.csv`` of an evaluated truth run (:func:`strapdown.evaluation.evaluate`): one row
    per output sample, the columns of :data:`ERROR_CSV_COLUMNS`, floats as in ``trajectory.csv``."""
    blocks: list[np.ndarray[Any, Any]] = [dataset["t_s"].values[:, np.newaxis]]
    for vector, norm in _ERROR_GROUPS:
        blocks += [dataset[vector].transpose("time", "axis").values, dataset[norm].values[:, None]]
    _write_numeric_csv(path, ERROR_CSV_COLUMNS, np.hstack(blocks))
