"""The value of a calibration (issue 15): a truth trajectory navigated at a compensation level
(:func:`strapdown.evaluation.compare_levels`) with the instruments of the plan's true block,
their pick-off zero offsets the plan's biases (``pickoff_bias_rad``: the readings carry them) and
their axes turned by the plan's misalignments (no noise), and the navigation computer's
description of them nominal, calibrated or true (spec sections 3–8). The computer removes the
``pickoff_bias_rad`` of its block from each reading; it has no correction for a misalignment, so
a misaligned true block leaves the same error with every computer block.
"""

from __future__ import annotations

import dataclasses

from strapdown import evaluation, instruments, simulation, truth
from strapdown.calibration.plan import Plan
from strapdown.calibration.simulate import block_of
from strapdown.errors import InvalidInputError
from strapdown.navigation import CompensationLevel
from strapdown.sensors import SensorBlock

__all__ = ["navigation_errors"]


def _with_biases(block: SensorBlock, biases_rad: list[float]) -> SensorBlock:
    """``block`` with the pick-off zero offsets ``biases_rad`` (G1 … A3) added to its own."""
    gyros = [
        dataclasses.replace(g, pickoff_bias_rad=g.pickoff_bias_rad + b)
        for g, b in zip(block.gyros, biases_rad[:3], strict=True)
    ]
    accelerometers = [
        dataclasses.replace(a, pickoff_bias_rad=a.pickoff_bias_rad + b)
        for a, b in zip(block.accelerometers, biases_rad[3:], strict=True)
    ]
    return dataclasses.replace(
        block,
        gyros=(gyros[0], gyros[1], gyros[2]),
        accelerometers=(accelerometers[0], accelerometers[1], accelerometers[2]),
    )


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
    is also the instruments' physics, with the plan's pick-off biases as its
    ``pickoff_bias_rad``), by that name."""
    if plan.true is None:
        raise InvalidInputError(f"plan {plan.name!r} has no [true] block to navigate with")
    bench_errors = simulation.errors_of_section(plan.errors)
    biases = [
        bench_errors.pickoff.get(name, instruments.PickoffErrors()).bias_rad
        for name in instruments.INSTRUMENTS
    ]
    errors = evaluation.InstrumentErrors(misalignment_rad=bench_errors.misalignment_rad)
    true_block = _with_biases(block_of(plan.true), biases)
    blocks = {"nominal": block_of(plan.nominal), "calibrated": calibrated, "true": true_block}
    return {
        name: evaluation.compare_levels(
            kind,
            rate_hz=rate_hz,
            duration_s=duration_s,
            levels=(level,),
            block=block,
            true_block=true_block,
            errors=errors,
            decimation=100,
        ).levels[0]
        for name, block in blocks.items()
    }
