"""The published results in ``docs/results/`` regenerated and checked, the way python-sgp4 checks
its published vectors: every row of every committed CSV (``<scenario>_compare.csv``,
``<scenario>_compare_inaccurate.csv``, ``convergence.csv``) is recomputed with the cases of
``docs/results/make_results.py`` and compared within a stated tolerance.

The cases are not shortened: each CSV row is a statistic of a whole run (the error at its last
sample and the largest over it), which a shorter run does not reproduce. Without the figures they
take about a minute on the two-core machine, so the test is marked ``slow`` (``make test`` runs
it: ``pyproject.toml`` deselects nothing).

Tolerances, relative to the published value, from how much the CSVs moved when only the
floating-point path changed (commit 092e04d, the fused multiply-adds of the compensation, and
adad3eb, the Newton solve of the same equations; ``git log -p docs/results/*.csv``):

- level ``full`` and the ratios to it: ``RTOL_FULL = 1e-4``. With exact instruments its errors
  are the integrators' (1e-11 rad, micrometres), the difference of two nearly equal states, so
  round-off in the compensation shows from the sixth digit on: the largest move was 3.5e-6
  (final attitude error on the launch, 4.7317150e-11 -> 4.7316984e-11 rad). A term of the model
  lost or wrong moves ``full`` towards ``paper``, by orders of magnitude.
- levels ``naive`` and ``paper`` and the ratio of the two: ``RTOL_METHOD = 1e-8``. Their errors
  are methodological (metres to kilometres) and round-off moved them by at most 1.5e-11
  (manoeuvre, inaccurate instruments, paper, final position error).
- ``convergence.csv``: the errors of ``full`` at 250, 500 and 1000 Hz within ``RTOL_FULL``; the
  observed order within ``ORDER_ATOL = 1e-3``, a bound on the order computed from two errors
  each within ``RTOL_FULL`` (log2 of a ratio off by at most 2e-4 is off by 3e-4), and far below
  the distance from 2 to the first order a broken integrator would show.
"""

from __future__ import annotations

import csv
import importlib.util
import math
from pathlib import Path
from types import ModuleType

import pytest

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"
RTOL_FULL = 1e-4
RTOL_METHOD = 1e-8
ORDER_ATOL = 1e-3
TEXT_COLUMNS = frozenset({"level", "scenario"})


def _make_results() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_results", RESULTS / "make_results.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_results = _make_results()


def _published(stem: str) -> list[dict[str, str]]:
    with (RESULTS / f"{stem}.csv").open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


def _assert_rows_match(
    stem: str, recomputed: list[dict[str, object]], tolerance: dict[str, float]
) -> None:
    """Every cell of the published ``stem``.csv against ``recomputed``: text cells equal, numbers
    within ``tolerance[column]`` relative (``observed_order`` absolute), NaN only where NaN."""
    published = _published(stem)
    assert [list(row) for row in recomputed] == [list(row) for row in published], (
        f"{stem}.csv: the columns or the number of rows differ from make_results.py's"
    )
    failures = []
    for row_number, (new, old) in enumerate(zip(recomputed, published, strict=True), start=2):
        label = next(old[column] for column in old if column in TEXT_COLUMNS)
        for column, text in old.items():
            if column in TEXT_COLUMNS:
                if str(new[column]) != text:
                    failures.append(f"line {row_number} {column}: {new[column]!r} != {text!r}")
                continue
            value, reference = float(str(new[column])), float(text)
            if math.isnan(reference) or math.isnan(value):
                same = math.isnan(reference) and math.isnan(value)
            elif column == "observed_order":
                same = abs(value - reference) <= ORDER_ATOL
            else:
                rtol = tolerance.get(label, RTOL_FULL)
                same = abs(value - reference) <= rtol * abs(reference)
            if not same:
                relative = abs(value - reference) / abs(reference) if reference else math.inf
                failures.append(
                    f"line {row_number} ({label}) {column}: recomputed {value!r}, published "
                    f"{reference!r}, relative difference {relative:.2e}"
                )
    assert not failures, f"{stem}.csv:\n" + "\n".join(failures)


_LEVEL_TOLERANCE = {"naive": RTOL_METHOD, "paper": RTOL_METHOD, "naive/paper": RTOL_METHOD}


@pytest.mark.slow
# The launch's last seconds pass A3's static stability limit (docs/model.md section 3): the
# warning is the truth, the published tables are of that run.
@pytest.mark.filterwarnings("ignore::strapdown.errors.PendulumStabilityWarning")
@pytest.mark.parametrize("scenario", ["launch", "manoeuvre"])
@pytest.mark.parametrize("instruments", ["exact", "inaccurate"])
def test_compare_tables_match_the_published_csv(scenario: str, instruments: str) -> None:
    """``<scenario>_compare[_inaccurate].csv``: every level and ratio, all six error columns."""
    errors = None if instruments == "exact" else make_results.INACCURATE
    stem = f"{scenario}_compare" + ("" if errors is None else "_inaccurate")
    rows = make_results.table_rows(make_results.comparison(scenario, errors))
    _assert_rows_match(stem, rows, _LEVEL_TOLERANCE)


@pytest.mark.slow
# The launch's A3 pendulum passes its static stability limit near the end (docs/model.md
# section 3); the published tables were made with it, and the warning says so on every run.
@pytest.mark.filterwarnings("ignore::strapdown.errors.PendulumStabilityWarning")
def test_convergence_table_matches_the_published_csv() -> None:
    """``convergence.csv``: ``full`` at 250, 500 and 1000 Hz and the observed order."""
    _assert_rows_match("convergence", make_results.convergence_rows(), {})


def test_the_tolerances_separate_round_off_from_a_change_of_level() -> None:
    """The check can fail: the published ``paper`` row is nowhere near ``full`` within the
    tolerance, nor ``full`` near ``paper``; a level computed wrongly is caught."""
    published = {row["level"]: row for row in _published("launch_compare")}
    swapped: list[dict[str, object]] = [
        {**published["paper"], "level": "full"} if row["level"] == "full" else dict(row)
        for row in _published("launch_compare")
    ]
    with pytest.raises(AssertionError, match=r"\(full\) final_position_error_m"):
        _assert_rows_match("launch_compare", swapped, _LEVEL_TOLERANCE)
    nudged: list[dict[str, object]] = [dict(row) for row in _published("launch_compare")]
    nudged[0]["final_position_error_m"] = repr(
        float(published["naive"]["final_position_error_m"]) * (1 + 10 * RTOL_METHOD)
    )
    with pytest.raises(AssertionError, match=r"\(naive\) final_position_error_m"):
        _assert_rows_match("launch_compare", nudged, _LEVEL_TOLERANCE)
