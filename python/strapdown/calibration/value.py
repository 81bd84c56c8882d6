"""The value of a calibration (issue 15): a truth trajectory navigated at a compensation level
(:func:`strapdown.evaluation.compare_levels`) with the instruments of the plan's true block and
the navigation computer's description of them nominal, calibrated or true (spec sections 3–8).
"""

from __future__ import annotations

from strapdown import evaluation, truth
from strapdown.calibration.plan import Plan
from strapdown.calibration.simulate import block_of
from strapdown.errors import InvalidInputError
from strapdown.navigation import CompensationLevel
from strapdown.sensors import SensorBlock

__all__ = ["navigation_errors"]


def navigation_errors(
    plan: Plan,
    calibrated: SensorBlock,
    *,
    kind: truth.TrajectoryKind = "launch",
    level: CompensationLevel = "full",
    rate_hz: float = 1000.0,
    duration_s: float | None = None,
) -> dict[str, evaluation.LevelErrors]:
    """The final and largest errors of ``kind`` navigated at ``level`` with the computer's block
    ``"nominal"`` (the plan's), ``"calibrated"`` and ``"true"`` (the plan's ``true`` block, which
    is also the instruments' physics), by that name."""
    if plan.true is None:
        raise InvalidInputError(f"plan {plan.name!r} has no [true] block to navigate with")
    true_block = block_of(plan.true)
    blocks = {"nominal": block_of(plan.nominal), "calibrated": calibrated, "true": true_block}
    return {
        name: evaluation.compare_levels(
            kind,
            rate_hz=rate_hz,
            duration_s=duration_s,
            levels=(level,),
            block=block,
            true_block=true_block,
            decimation=100,
        ).levels[0]
        for name, block in blocks.items()
    }
