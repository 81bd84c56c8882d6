"""What each entry point imports (issue 12, "Faster files": `strapdown run paper` in 1.5 s).

Each check runs a fresh interpreter and reads its ``sys.modules``: a module that is not imported
costs nothing, whatever the host's load.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def _modules_after(code: str) -> dict[str, object]:
    """``code`` run in a fresh interpreter; it ends by printing a JSON object."""
    process = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    result: dict[str, object] = json.loads(process.stdout.strip().splitlines()[-1])
    return result


_HEAVY = ("xarray", "pandas", "scipy", "pydantic", "matplotlib", "dask", "h5py", "pyarrow")


def test_import_strapdown_loads_its_names_on_first_use() -> None:
    code = (
        "import json, sys\n"
        "import strapdown\n"
        f"before = [name for name in {_HEAVY!r} if name in sys.modules]\n"
        "from strapdown import Scenario, simulate\n"
        "scenario = strapdown.load_scenario('paper')\n"
        "print(json.dumps({'before': before, 'scenario': isinstance(scenario, Scenario),\n"
        "    'simulate': simulate is strapdown.simulation.simulate,\n"
        "    'submodule': strapdown.navigation.__name__,\n"
        "    'listed': sorted(set(strapdown.__all__) - set(dir(strapdown)))}))\n"
    )
    result = _modules_after(code)
    assert result == {
        "before": [],
        "scenario": True,
        "simulate": True,
        "submodule": "strapdown.navigation",
        "listed": [],
    }


def test_unknown_attribute_of_strapdown_is_an_attribute_error() -> None:
    code = (
        "import json, strapdown\n"
        "try:\n"
        "    strapdown.no_such_name\n"
        "except AttributeError as error:\n"
        "    print(json.dumps({'message': str(error)}))\n"
    )
    assert _modules_after(code) == {"message": "module 'strapdown' has no attribute 'no_such_name'"}


def test_run_imports_neither_dask_arrays_nor_the_other_commands(tmp_path: Path) -> None:
    """`strapdown run` writes every file without dask.array (xarray's dask check), scipy.spatial
    (misalignments only), bokeh (the report is built in the browser) or the log readers. A
    complete run ends with ``os._exit`` (no interpreter teardown), here wrapped to list the
    modules first."""
    output = tmp_path / "run"
    code = (
        "import json, os, sys\n"
        "import strapdown.cli\n"
        "names = ('xarray', 'matplotlib', 'h5netcdf', 'scipy.io', 'dask.array', 'distributed',\n"
        "    'scipy.spatial', 'bokeh', 'zarr', 'strapdown.processing', 'strapdown.logs',\n"
        "    'strapdown.montecarlo')\n"
        "exit_now = os._exit\n"
        "def listed(code):\n"
        "    imported = [name for name in names if name in sys.modules]\n"
        "    print(json.dumps({'code': code, 'imported': imported}), flush=True)\n"
        "    exit_now(code)\n"
        "os._exit = listed\n"
        "sys.argv = ['strapdown', 'run', 'paper', '--duration-s', '1', '-o', "
        f"{str(output)!r}]\n"
        "strapdown.cli.main()\n"
    )
    process = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    *printed, last = process.stdout.strip().splitlines()
    assert json.loads(last) == {
        "code": 0,
        "imported": ["xarray", "matplotlib", "h5netcdf", "scipy.io"],
    }
    assert f"written to {output}" in " ".join(" ".join(printed).split())
    assert (output / "trajectory.nc").exists()
    assert (output / "velocity.png").exists()


def test_xarray_still_recognises_dask_arrays_imported_later() -> None:
    """strapdown._duck_dask answers xarray's dask check without the import, and the same as
    dask once it is imported: a dask-backed DataArray stays lazy and chunked."""
    code = (
        "import json, sys\n"
        "import numpy as np\n"
        "import xarray as xr\n"
        "import strapdown.navigation\n"
        "from strapdown._duck_dask import DaskArrayOnceImported\n"
        "plain = xr.Dataset({'v': ('time', np.arange(3.0))})\n"
        "before = 'dask.array' in sys.modules\n"
        "import dask.array as da\n"
        "lazy = xr.DataArray(da.ones((4, 2), chunks=(2, 2)), dims=('time', 'axis'))\n"
        "total = (lazy * 2).sum().compute()\n"
        "from xarray.namedarray import pycompat\n"
        "record = pycompat._get_cached_duck_array_module('dask')\n"
        "assert record.module is sys.modules['dask'] and record.available\n"
        "from packaging.version import Version\n"
        "assert pycompat.mod_version('dask') == Version(sys.modules['dask'].__version__)\n"
        "print(json.dumps({'before': before, 'chunks': [list(c) for c in lazy.chunks],\n"
        "    'lazy': type(lazy.data).__module__.split('.')[0],\n"
        "    'total': float(total),\n"
        "    'numpy': isinstance(plain['v'].data, DaskArrayOnceImported),\n"
        "    'dask': isinstance(lazy.data, DaskArrayOnceImported)}))\n"
    )
    assert _modules_after(code) == {
        "before": False,
        "chunks": [[2, 2], [2]],
        "lazy": "dask",
        "total": 16.0,
        "numpy": False,
        "dask": True,
    }
