"""What a plan tells about the parameters the fit holds (issue 15, spec section 3): the
misalignment of each instrument's axes and the accelerometers' dry friction Q_co.

:func:`held_check` adds, at the plan's nominal block, the sensitivity of every reading to

- the **misalignment** δ (rad, a rotation vector in body axes: the instrument's axes are the
  body axes turned by δ, as :func:`strapdown.instruments.misaligned_angles` applies it). Each
  reading depends on its own instrument's δ only, so one forward run with all inputs turned by
  a small rotation about body axis a gives every instrument's column for δ_a;
- the **dry friction** Q_co/(mL) (m/s²) of A1, A2, A3: two runs with a small Q_co in all three
  (the paper's block has none; the derivative is taken at 10 % of :data:`FRICTION_SCALE_M_S2`,
  see :func:`held_check`),

to the Jacobian of the estimated parameters, and gives the σ every held parameter would have if
it were fitted jointly with the others (Fisher information JᵀJ/σ² per instrument). A held
parameter whose σ exceeds its scale (:data:`MISALIGNMENT_SCALE_RAD`,
:data:`FRICTION_SCALE_M_S2`) is unobservable from the plan, one above 5 % of it weakly
observable, as in :func:`strapdown.calibration.estimation.check_plan`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from strapdown._validation import FloatArray
from strapdown.calibration import estimation
from strapdown.calibration.bench import BenchMotion
from strapdown.calibration.plan import Plan
from strapdown.calibration.simulate import block_of, plan_motions
from strapdown.instruments import INSTRUMENTS
from strapdown.sensors import SensorBlock

__all__ = ["FRICTION_SCALE_M_S2", "MISALIGNMENT_SCALE_RAD", "HeldCheck", "held_check"]

MISALIGNMENT_SCALE_RAD = 1e-3
"""Scale of a misalignment component (rad): a mounting tolerance of 1 mrad."""

FRICTION_SCALE_M_S2 = 1e-3
"""Scale of Q_co/(mL) (m/s², about 100 µg of acceleration held by friction)."""

_STEP = 1e-5  # forward-difference step, in units of the scale
_FRICTION_BASE = 0.1  # Q_co/(mL) of the friction difference's base run, in units of the scale


@dataclass(frozen=True)
class HeldCheck:
    """The held parameters' ``labels`` (``"G1 misalignment x"``, ``"A1 Q_co/(mL)"``), units,
    predicted ``sigma`` (rad or m/s²), ``relative_sigma`` (σ over the scale) and the names of the
    ``unobservable`` and ``weak`` ones."""

    labels: list[str]
    units: list[str]
    sigma: FloatArray
    relative_sigma: FloatArray
    unobservable: list[str]
    weak: list[str]


def _turned(motion: BenchMotion, rotation_vector_rad: FloatArray) -> BenchMotion:
    """``motion`` as sensed in axes turned by the rotation vector: C(δ) v = R(δ)ᵀ v."""
    to_instrument = Rotation.from_rotvec(rotation_vector_rad).inv()
    return motion._replace(
        omega_b_rad_s=to_instrument.apply(motion.omega_b_rad_s),
        omega_dot_b_rad_s2=to_instrument.apply(motion.omega_dot_b_rad_s2),
        w_b_m_s2=to_instrument.apply(motion.w_b_m_s2),
    )


def _with_friction(block: SensorBlock, normalised: float) -> SensorBlock:
    """``block`` with Q_co/(mL) raised by ``normalised`` · :data:`FRICTION_SCALE_M_S2` in every
    accelerometer."""
    accelerometers = [
        dataclasses.replace(
            a,
            friction_n_m=a.friction_n_m + normalised * FRICTION_SCALE_M_S2 * a.mass_kg * a.arm_m,
        )
        for a in block.accelerometers
    ]
    return dataclasses.replace(
        block, accelerometers=(accelerometers[0], accelerometers[1], accelerometers[2])
    )


def held_check(plan: Plan, noise_std_rad: float | None = None) -> HeldCheck:
    """The σ the misalignments and Q_co/(mL) would have from ``plan`` if fitted with the ratios
    and biases (Fisher information at the nominal block), with the noise of the plan's
    ``errors`` or ``noise_std_rad`` (rad per sample)."""
    noise = estimation.noise_of_plan(plan, noise_std_rad)
    blocks, extra = sensitivities(plan)
    sigma_rel = []
    for c in range(len(INSTRUMENTS)):
        design = np.column_stack([blocks[c], *extra[c]])
        information = design.T @ design / noise[c] ** 2
        covariance = np.linalg.pinv(information, rcond=1e-13, hermitian=True)
        diagonal = np.diag(covariance)[blocks[c].shape[1] :].copy()
        eigenvalues, vectors = np.linalg.eigh(information)
        null = eigenvalues < 1e-13 * max(float(eigenvalues.max()), 1e-300)
        if np.any(null):
            lost = np.any(np.abs(vectors[:, null]) > 1e-3, axis=1)[blocks[c].shape[1] :]
            diagonal[lost] = np.inf
        sigma_rel.extend(np.sqrt(diagonal))
    labels = list(estimation.HELD_PARAMETERS)
    units = ["m/s2" if "Q_co" in label else "rad" for label in labels]
    relative = np.array(sigma_rel)
    scales = np.array(
        [MISALIGNMENT_SCALE_RAD if unit == "rad" else FRICTION_SCALE_M_S2 for unit in units]
    )
    unobservable = [label for label, r in zip(labels, relative, strict=True) if not r <= 1.0]
    weak = [
        label
        for label, r in zip(labels, relative, strict=True)
        if estimation.WEAK_RELATIVE_SIGMA < r <= 1.0
    ]
    return HeldCheck(labels, units, relative * scales, relative, unobservable, weak)


def sensitivities(plan: Plan) -> tuple[list[FloatArray], list[list[FloatArray]]]:
    """At the plan's nominal block, per reading G1 … A3: the Jacobian block of the estimated
    parameters (N, 5) and the columns (N,) of the held ones, d reading / d parameter in rad per
    unit of scale: misalignment about body x, y, z, then Q_co/(mL) for the accelerometers."""
    nominal = block_of(plan.nominal)
    motions = plan_motions(plan)
    model = estimation._Model(plan, motions, nominal)
    base, blocks = estimation._jacobian_blocks(model, np.zeros(len(model.table)))
    extra: list[list[FloatArray]] = [[] for _ in INSTRUMENTS]
    step_rad = _STEP * MISALIGNMENT_SCALE_RAD
    for axis in range(3):
        rotation = np.zeros(3)
        rotation[axis] = step_rad
        turned = estimation._Model(plan, [_turned(m, rotation) for m in motions], nominal)
        run = turned.predict_many([model.values0])[0]
        for c in range(6):
            extra[c].append((run[c] - base[c]) / _STEP)
    # Both runs with some friction: from Q_co = 0 any friction > 0 makes a turning segment
    # start stuck (φ̇ = 0) instead of on the slow manifold, a start-up transient of up to
    # 0.02 rad that a forward difference from 0 would take for the friction's effect.
    rough = [
        estimation._Model(plan, motions, _with_friction(nominal, q)).predict_many([model.values0])[
            0
        ]
        for q in (_FRICTION_BASE, _FRICTION_BASE + _STEP)
    ]
    for c in range(3, 6):
        extra[c].append((rough[1][c] - rough[0][c]) / _STEP)
    return blocks, extra
