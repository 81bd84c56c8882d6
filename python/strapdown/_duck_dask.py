"""xarray's test "is this data a dask array?" without importing dask (issue 12, "Faster files").

No numerics here: this module only changes what a result costs to build (docs/architecture.md,
"Results as xarray"). For every new variable xarray checks whether its data is a dask array, and
to know dask's array type it imports ``dask.array`` the first time it asks when dask is
installed: about 0.3 s of CPU (with ``scipy.fft``), a tenth of ``strapdown run paper``, although
every array in a result is a numpy one. :func:`register` gives xarray, in its cache of duck-array
modules, a dask entry whose array type is :class:`DaskArrayOnceImported`: an ``isinstance``
check against it is that against ``dask.array.Array`` once ``dask.array`` is imported (by
whoever needs it), and False before, when no dask array can exist. The answer is the same; only
the import is saved. The entry's ``module``, ``version`` and ``available`` are looked up when
asked. Without the cache (another xarray version) nothing is changed.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import sys
from typing import Any

__all__ = ["DaskArrayOnceImported", "register"]


def _dask_array_type() -> type | None:
    # A module half-way through its import (another thread) has no Array yet, nor any instance.
    array = getattr(sys.modules.get("dask.array"), "Array", None)
    return array if isinstance(array, type) else None


class _OnceImported(type):
    def __instancecheck__(cls, instance: Any) -> bool:
        array = _dask_array_type()
        return array is not None and isinstance(instance, array)

    def __subclasscheck__(cls, subclass: type) -> bool:
        array = _dask_array_type()
        return array is not None and issubclass(subclass, array)


class DaskArrayOnceImported(metaclass=_OnceImported):
    """Stands for ``dask.array.Array`` in ``isinstance``: the same answer, without the import."""


def register() -> None:
    """Put the dask entry in xarray's duck-array cache, unless dask.array is already imported or
    xarray has asked already."""
    from xarray.namedarray import pycompat

    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    base = getattr(pycompat, "DuckArrayModule", None)
    if not isinstance(cache, dict) or not isinstance(base, type) or "dask" in cache:
        return
    if "dask.array" in sys.modules:
        return

    class _Dask(base):  # type: ignore[misc, valid-type]
        """xarray's record of the dask module, read when asked instead of at its creation."""

        def __init__(self) -> None:  # the base imports dask.array here
            pass

        @property
        def module(self) -> Any:
            return importlib.import_module("dask") if self.available else None

        @property
        def version(self) -> Any:
            from packaging.version import Version

            return Version(importlib.metadata.version("dask") if self.available else "0.0.0")

        @property
        def available(self) -> bool:
            return importlib.util.find_spec("dask") is not None

        @property
        def type(self) -> tuple[type, ...]:
            return (DaskArrayOnceImported,)

    cache["dask"] = _Dask()
