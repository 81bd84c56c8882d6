"""strapdown: the strapdown inertial navigation system of Gordin and Kopysov (2010).

Single-axis spring-restrained rate gyros and pendulous accelerometers output deflection angles;
the kinematic-algorithmic method recovers the true angular rate and apparent acceleration from
them. Around that core: sensor physics, compensation, attitude, navigation, a triaxial Earth.
The model is described in ``docs/model.md``; units are SI and every name carries its unit and
frame.
"""

from __future__ import annotations

from strapdown import compensation, earth, evaluation, instruments, navigation, sensors, truth
from strapdown._core import __version__
from strapdown.errors import (
    InternalError,
    InvalidInputError,
    NumericalError,
    PaperMisprintWarning,
    RunStoppedError,
    StrapdownError,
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
