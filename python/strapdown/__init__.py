"""strapdown: the strapdown inertial navigation system of Gordin and Kopysov (2010).

Single-axis spring-restrained rate gyros and pendulous accelerometers output deflection angles;
the kinematic-algorithmic method recovers the true angular rate and apparent acceleration from
them. Around that core: sensor physics, compensation, attitude, navigation, a triaxial Earth.
The model is described in ``docs/model.md``; units are SI and every name carries its unit and
frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from strapdown._core import __version__
from strapdown.errors import (
    InternalError,
    InvalidInputError,
    NumericalError,
    PaperMisprintWarning,
    RunStoppedError,
    StrapdownError,
)

if TYPE_CHECKING:
    from strapdown import (
        compensation,
        earth,
        evaluation,
        instruments,
        montecarlo,
        navigation,
        sensors,
        truth,
    )
    from strapdown.navigation import (
        AngleNavigator,
        IncrementNavigator,
        NavigationConfig,
        Navigator,
        VerticalAiding,
        navigate,
        navigate_batch,
        navigate_increments,
        process_angles,
    )
    from strapdown.processing import process
    from strapdown.scenario import Scenario, load_scenario
    from strapdown.simulation import compare, simulate

_SUBMODULES = frozenset(
    {
        "compensation",
        "earth",
        "evaluation",
        "instruments",
        "montecarlo",
        "navigation",
        "sensors",
        "truth",
    }
)
_LAZY = {
    "AngleNavigator": "strapdown.navigation",
    "IncrementNavigator": "strapdown.navigation",
    "NavigationConfig": "strapdown.navigation",
    "Navigator": "strapdown.navigation",
    "VerticalAiding": "strapdown.navigation",
    "navigate": "strapdown.navigation",
    "navigate_batch": "strapdown.navigation",
    "navigate_increments": "strapdown.navigation",
    "process_angles": "strapdown.navigation",
    "process": "strapdown.processing",
    "Scenario": "strapdown.scenario",
    "load_scenario": "strapdown.scenario",
    "compare": "strapdown.simulation",
    "simulate": "strapdown.simulation",
}
"""Where each public name lives. They are imported on first use (PEP 562): ``strapdown run``
starts its figures process before xarray, scipy and pydantic are imported, and a command
that needs none of them (``strapdown --version``, ``strapdown show``) does not pay for them."""


def __getattr__(name: str) -> Any:
    import importlib

    if name in _SUBMODULES:
        return importlib.import_module(f"strapdown.{name}")
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # found directly from now on
        return value
    raise AttributeError(f"module 'strapdown' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


__all__ = [
    "AngleNavigator",
    "IncrementNavigator",
    "InternalError",
    "InvalidInputError",
    "NavigationConfig",
    "Navigator",
    "NumericalError",
    "PaperMisprintWarning",
    "RunStoppedError",
    "Scenario",
    "StrapdownError",
    "VerticalAiding",
    "__version__",
    "compare",
    "compensation",
    "earth",
    "evaluation",
    "instruments",
    "load_scenario",
    "montecarlo",
    "navigate",
    "navigate_batch",
    "navigate_increments",
    "navigation",
    "process",
    "process_angles",
    "sensors",
    "simulate",
    "truth",
]
