"""What ``strapdown calibrate`` writes, without plotting (issue 15): the estimated sensor block as
the scenario format's ``[instruments]`` tables, a scenario with that block (usable directly by
``strapdown run``), the table of nominal, estimated and σ, and the plan check's table.
"""

from __future__ import annotations

import json
import math
import tomllib
from typing import Any

import numpy as np

from strapdown.calibration.estimation import Calibration, FisherCheck
from strapdown.instruments import INSTRUMENTS
from strapdown.scenario import builtin_scenarios, builtin_text, parse_scenario
from strapdown.sensors import SensorBlock

__all__ = [
    "calibrated_scenario_text",
    "check_rows",
    "instruments_tables",
    "parameter_rows",
    "summary",
    "toml_text",
]


def instruments_tables(block: SensorBlock) -> dict[str, Any]:
    """The ``[instruments]`` section (a dict) that gives ``block`` exactly: every field of every
    instrument written out."""
    tables: dict[str, Any] = {}
    for name, item in zip(INSTRUMENTS, (*block.gyros, *block.accelerometers), strict=True):
        tables[name] = {
            key: float(value) for key, value in item.__dict__.items() if isinstance(value, float)
        }
    return tables


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")


def _is_table_list(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def toml_text(data: dict[str, Any], prefix: str = "") -> str:
    """``data`` (nested dicts, lists of scalars, lists of tables) as TOML text."""
    lines: list[str] = []
    scalars = {k: v for k, v in data.items() if not isinstance(v, dict) and not _is_table_list(v)}
    for key, value in scalars.items():
        lines.append(f"{_quoted(key)} = {_value(value)}")
    text = "\n".join(lines) + ("\n" if lines else "")
    for key, value in data.items():
        path = f"{prefix}{_quoted(key)}"
        if isinstance(value, dict):
            text += f"\n[{path}]\n" + toml_text(value, path + ".")
        elif _is_table_list(value):
            for entry in value:
                text += f"\n[[{path}]]\n" + toml_text(entry, path + ".")
    return text


def _quoted(key: str) -> str:
    return key if key.replace("_", "").replace("-", "").isalnum() else json.dumps(key)


def calibrated_scenario_text(scenario_or_file: str, block: SensorBlock, suffix: str) -> str:
    """The TOML of the scenario ``scenario_or_file`` (a built-in name or a file) with its
    ``[instruments]`` replaced by ``block`` and ``-suffix`` added to its name. The result is
    validated as a scenario before it is returned."""
    if scenario_or_file in builtin_scenarios():
        text = builtin_text(scenario_or_file)
    else:
        from pathlib import Path

        text = Path(scenario_or_file).read_text(encoding="utf-8")
    data = tomllib.loads(text)
    data["name"] = f"{data['name']}-{suffix}"[:64]
    data["instruments"] = {"damping_ratio": 0.7, **instruments_tables(block)}
    output = toml_text(data)
    parse_scenario(output, "calibrated scenario")
    return output


def parameter_rows(calibration: Calibration) -> list[dict[str, Any]]:
    """One row per parameter: instrument, symbol, key, unit, nominal, start (equation error),
    estimate, σ, relative σ and whether it was fitted."""
    rows = []
    for n, p in enumerate(calibration.table):
        sigma = float(calibration.sigma[n])
        estimate = float(calibration.estimate[n])
        rows.append(
            {
                "instrument": p.instrument,
                "symbol": p.symbol,
                "key": p.key,
                "unit": p.unit,
                "nominal": float(calibration.nominal[n]),
                "equation_error_start": float(calibration.start[n]),
                "estimate": estimate,
                "sigma": sigma if math.isfinite(sigma) else None,
                "relative_sigma": sigma / p.scale if math.isfinite(sigma) else None,
                "fitted": bool(calibration.free[n]),
            }
        )
    return rows


def check_rows(check: FisherCheck) -> list[dict[str, Any]]:
    """One row per parameter of the plan check: its nominal value, predicted σ and σ/scale."""
    return [
        {
            "instrument": p.instrument,
            "symbol": p.symbol,
            "key": p.key,
            "unit": p.unit,
            "nominal": p.nominal,
            "fisher_sigma": float(s) if math.isfinite(s) else None,
            "relative_sigma": float(r) if math.isfinite(r) else None,
        }
        for p, s, r in zip(check.table, check.sigma, check.relative_sigma, strict=True)
    ]


def summary(calibration: Calibration) -> dict[str, Any]:
    """The report's JSON: plan, parameters, correlations, residual diagnostics, warnings."""
    return {
        "plan": calibration.plan.name,
        "parameters": parameter_rows(calibration),
        "correlation_labels": calibration.labels,
        "correlation": np.round(calibration.correlation, 6).tolist(),
        "residuals": {
            name: {
                "rms_rad": float(calibration.residual_rms_rad[c]),
                "reduced_chi2": float(calibration.reduced_chi2[c]),
                "lag1_autocorrelation": float(calibration.lag1_autocorrelation[c]),
                "samples_used": calibration.samples_used[c],
                "samples_excluded": calibration.samples_excluded[c],
                "outliers_beyond_5_sigma": calibration.outliers[c],
                "noise_std_rad": float(calibration.check.noise_std_rad[c]),
            }
            for c, name in enumerate(INSTRUMENTS)
        },
        "unobservable": calibration.check.unobservable,
        "weakly_observable": calibration.check.weak,
        "held_at_nominal": [
            label
            for label, free in zip(calibration.labels, calibration.free, strict=True)
            if not free
        ],
        "warnings": calibration.warnings,
        "forward_runs": calibration.forward_runs,
        "wall_time_s": round(calibration.wall_time_s, 3),
    }
