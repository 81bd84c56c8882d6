"""Estimation of the instrument ratios, pick-off biases, misalignments and dry friction from
bench recordings (issue 15; spec section 3; the parameters of
:mod:`strapdown.calibration.parameters`).

1. **Equation error** (start values): each instrument's equation divided by H (or m L) is linear
   in its ratios once β, β̇, β̈ are known; they are taken from the readings by Savitzky–Golay
   differentiation and one linear least-squares solve per instrument gives a biased but close
   start (a weak prior towards nominal keeps unexcited ratios there).
2. **Plan check** at the start: the Fisher information JᵀJ/σ² of the output error. A parameter
   whose predicted σ exceeds its own scale (the nominal ratio, or 1 mrad for a bias) is
   *unobservable* by the plan: it is held at its nominal value and named in a warning. One above
   :data:`WEAK_RELATIVE_SIGMA` of its scale is estimated but named as weakly observable.
3. **Output error**: robust Gauss–Newton (iteratively reweighted with the ``soft_l1`` loss at
   5σ, the loss of :func:`scipy.optimize.least_squares`; see :func:`_gauss_newton` for why not
   ``least_squares`` itself) on the readings minus the full forward model
   (:func:`strapdown.sensors.deflection_angles`) of the block with the current ratios, plus the
   biases. Samples flagged saturated or stuck in friction, or at a stop, are left out. The
   Jacobian is by forward differences; because every angle depends on its own instrument only,
   one forward run per parameter kind perturbs that parameter of all six instruments at once
   (8 runs per Jacobian: four ratios, three misalignment axes, which the core applies per
   instrument in one run, and Q_co/(mL); the bias column is exact).
4. **Uncertainty**: per instrument, s² (JᵀJ)⁻¹ with J at the solution and s² the residual
   variance of the inliers (|r| < 5σ); the correlations; residual diagnostics (RMS, reduced χ²,
   lag-1 autocorrelation, outliers left out).

The forward model is integrated with one sub-step per sample on static segments (exact at steady
state), at most 0.5/ω_max on rate and centrifuge segments and 0.08/ω_max on oscillations (ω_max the
largest natural frequency of the instruments or of the oscillation): a model error below 1 % of
a 1 µrad noise against the bench's 5e-5 s sub-steps; see ``docs/calibration.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from scipy.signal import savgol_filter

from strapdown._validation import FloatArray
from strapdown.calibration.bench import BenchMotion
from strapdown.calibration.parameters import (
    BIAS,
    FRICTION,
    FRICTION_SCALE_M_S2,
    INSTRUMENT_SLICES,
    ParameterInfo,
    block_with,
    channel_of,
    misalignment_of,
    nominal_vector,
    parameter_table,
    ratios_of,
)
from strapdown.calibration.plan import Plan
from strapdown.calibration.simulate import (
    EXCLUDED_FLAGS,
    SATURATED,
    Recording,
    block_of,
    forward_angles,
    plan_motions,
)
from strapdown.errors import InvalidInputError, NumericalError
from strapdown.instruments import INSTRUMENTS
from strapdown.sensors import SensorBlock

__all__ = [
    "DEFAULT_NOISE_STD_RAD",
    "WEAK_RELATIVE_SIGMA",
    "Calibration",
    "FisherCheck",
    "check_plan",
    "estimate",
    "noise_of_plan",
    "segment_steps_s",
]

WEAK_RELATIVE_SIGMA = 0.05
"""A parameter whose σ exceeds this fraction of its scale is reported as weakly observable."""

DEFAULT_NOISE_STD_RAD = 1e-6
"""Reading noise the plan check assumes where the plan states none (rad per sample)."""

_STEP = 1e-5  # forward-difference step in normalised units
_OUTLIER_SIGMAS = 5.0
_AXES = {"G1": (2, 0, 1), "G2": (0, 1, 2), "G3": (1, 2, 0)}  # (k, i, j) of each output axis
_AXES.update({"A" + name[1]: axes for name, axes in _AXES.items()})
_KINDS = (0, 1, 2, 3, 5, 6, 7, FRICTION)  # parameter kinds with a Jacobian run (not the bias)
_COUNTS = np.array([part.stop - part.start for part in INSTRUMENT_SLICES])
# Q_co/(mL) whose derivative is taken here instead of at a smaller value (in units of its
# scale): at 0 the model has a kink (any Q_co > 0 starts a turning pendulum stuck).
_FRICTION_PROBE = 0.1
_STATIC_SAMPLES = 4  # samples of a static segment the forward model is run on
_START_PASSES = 3  # equation-error solves, each with the bias of the one before removed
_REFRESH_RATIO = 0.25  # a held Jacobian is made anew when a step exceeds this part of the last
_STOP_SIGMAS = 1e-2  # Gauss-Newton stops when the point is this many σ from the fixed point
_NOISE_SAMPLES = 50  # fewest differences a noise estimate is made from
_JACOBIAN_REUSE = 1e-3  # largest move (normalised units) after which the Jacobian is made anew


def segment_steps_s(plan: Plan, block: SensorBlock) -> list[float]:
    """The forward model's largest sub-step (s) in each segment of ``plan``."""
    natural = [math.sqrt(g.spring_rate_n_m_rad / g.inertia_kg_m2) for g in block.gyros]
    natural += [math.sqrt(a.spring_rate_n_m_rad / a.inertia_kg_m2) for a in block.accelerometers]
    steps = []
    for segment in plan.segments:
        omega_max = max(*natural, 2.0 * math.pi * float(segment.frequency_hz or 0.0))
        step = 1.0 / plan.rate_hz
        if segment.kind == "oscillation":
            step = min(step, 0.08 / omega_max)
        elif segment.kind != "static":
            step = min(step, 0.5 / omega_max)
        steps.append(step)
    return steps


class _Model:
    """The output-error model: the six predicted readings over the samples used (``masks``, one
    (N, 6) array per segment) for a parameter vector, with the Jacobian by ratio kind."""

    def __init__(
        self,
        plan: Plan,
        motions: Sequence[BenchMotion],
        nominal: SensorBlock,
        masks: Sequence[np.ndarray] | None = None,
    ) -> None:
        self.motions = list(motions)
        self.nominal = nominal
        self.table = parameter_table(nominal)
        self.scales = np.array([p.scale for p in self.table])
        self.values0 = nominal_vector(self.table)
        self.steps = segment_steps_s(plan, nominal)
        self.static = [segment.kind == "static" for segment in plan.segments]
        if masks is None:
            masks = [np.ones((m.t_s.shape[0], 6), dtype=bool) for m in self.motions]
        self.masks = list(masks)
        # Per segment and reading: None when every sample is used (no copy through a mask).
        self._kept = [
            [None if mask[:, c].all() else np.ascontiguousarray(mask[:, c]) for c in range(6)]
            for mask in self.masks
        ]
        self.forward_runs = 0

    def values(self, x: FloatArray) -> FloatArray:
        return self.values0 + self.scales * x

    def _angles(self, values: FloatArray, index: int) -> list[FloatArray]:
        """The six readings of segment ``index`` over its used samples (the forward model adds
        each block's ``pickoff_bias_rad``)."""
        block = block_with(self.nominal, values)
        misalignment = {
            name: vector for name, vector in misalignment_of(values).items() if np.any(vector)
        }
        motion = self.motions[index]
        count = motion.t_s.shape[0]
        short = self.static[index] and count > _STATIC_SAMPLES
        if short:
            # Constant inputs from a start on the slow manifold: the model's angles are the
            # steady state at every sample, so a few samples give them all.
            motion = BenchMotion(*(array[:_STATIC_SAMPLES] for array in motion))
        angles = forward_angles([motion], block, self.steps[index], misalignment)[0]
        readings = []
        for c, name in enumerate(INSTRUMENTS):
            kind, column = channel_of(name)
            source = (angles.beta_rad if kind == "beta" else angles.phi_rad)[:, column]
            kept = self._kept[index][c]
            if short:
                used = count if kept is None else int(kept.sum())
                readings.append(np.full(used, source[-1]))
            else:
                readings.append(np.ascontiguousarray(source if kept is None else source[kept]))
        return readings

    def predict_many(self, vectors: Sequence[FloatArray]) -> list[list[FloatArray]]:
        """For each parameter vector (physical units) the six readings over the used samples of
        all segments one after another; the forward runs go to two threads (the core releases
        the GIL)."""
        jobs = [(v, i) for v in vectors for i in range(len(self.motions))]
        for values, _ in jobs:
            # The ratios must describe a valid block; the error names the instrument.
            block_with(self.nominal, values)
        with ThreadPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(lambda job: self._angles(*job), jobs))
        self.forward_runs += len(vectors)
        out: list[list[FloatArray]] = []
        count = len(self.motions)
        for n in range(len(vectors)):
            segments = results[n * count : (n + 1) * count]
            out.append([np.concatenate([seg[c] for seg in segments]) for c in range(6)])
        return out


@dataclass(frozen=True)
class FisherCheck:
    """The plan check: every parameter's predicted ``sigma`` (physical units) and its
    ``relative_sigma`` (σ over its scale), the names of the ``unobservable`` and ``weak`` ones,
    and the noise per instrument assumed (``noise_std_rad``)."""

    table: list[ParameterInfo]
    sigma: FloatArray
    relative_sigma: FloatArray
    unobservable: list[str]
    weak: list[str]
    noise_std_rad: FloatArray


@dataclass(frozen=True)
class Calibration:
    """The result of :func:`estimate`. Values are in physical units, ordered as ``table``."""

    plan: Plan
    table: list[ParameterInfo]
    nominal: FloatArray
    start: FloatArray
    estimate: FloatArray
    sigma: FloatArray
    correlation: FloatArray
    free: npt.NDArray[np.bool_]
    block: SensorBlock
    check: FisherCheck
    residual_rms_rad: FloatArray
    reduced_chi2: FloatArray
    lag1_autocorrelation: FloatArray
    samples_used: list[int]
    samples_excluded: list[int]
    outliers: list[int]
    residuals: list[FloatArray]
    used_masks: list[np.ndarray]
    warnings: list[str] = field(default_factory=list)
    forward_runs: int = 0
    wall_time_s: float = 0.0

    @property
    def labels(self) -> list[str]:
        """``"G1 C/H"`` … for each parameter."""
        return [f"{p.instrument} {p.symbol}" for p in self.table]


def _noise_from_plan(plan: Plan) -> FloatArray:
    noise = np.full(6, DEFAULT_NOISE_STD_RAD)
    if plan.errors is not None:
        for n, entry in enumerate(plan.errors.by_instrument().values()):
            variance = entry.noise_std_rad**2 + entry.quantization_rad**2 / 12.0
            if variance > 0.0:
                noise[n] = math.sqrt(variance)
    return noise


def noise_of_plan(plan: Plan, noise_std_rad: float | None = None) -> FloatArray:
    """The reading noise (rad per sample) a plan check assumes for G1 … A3: ``noise_std_rad``
    for all, or the plan's ``errors`` (noise and quantization; :data:`DEFAULT_NOISE_STD_RAD`
    where it states none)."""
    return _noise_from_plan(plan) if noise_std_rad is None else np.full(6, noise_std_rad)


def _jacobian_blocks(
    model: _Model, x: FloatArray, base_run: list[FloatArray] | None = None
) -> tuple[list[FloatArray], list[FloatArray]]:
    """(prediction per instrument over the used samples, Jacobian block (n_c, 8 or 9) per
    instrument, d prediction / d x in rad per normalised unit). ``base_run``, the forward run at
    ``x`` if already made, saves one run. The Q_co/(mL) column is taken at
    max(Q_co/(mL), :data:`_FRICTION_PROBE` · scale), one more run if some Q_co/(mL) is below."""
    vectors = [] if base_run is not None else [model.values(x)]
    for kind in _KINDS:
        shifted = x.copy()
        for part, count in zip(INSTRUMENT_SLICES, _COUNTS, strict=True):
            if kind < count:
                shifted[part.start + kind] += _STEP
        vectors.append(model.values(shifted))
    friction = np.array([part.start + FRICTION for part in INSTRUMENT_SLICES[3:]])
    probe = np.maximum(model.values(x)[friction] / FRICTION_SCALE_M_S2, _FRICTION_PROBE)
    probed = bool(np.any(model.values(x)[friction] / FRICTION_SCALE_M_S2 < _FRICTION_PROBE))
    if probed:
        base = x.copy()
        base[friction] = (probe * FRICTION_SCALE_M_S2 - model.values0[friction]) / model.scales[
            friction
        ]
        vectors[-1] = model.values(base)
        base[friction] += _STEP
        vectors.append(model.values(base))
    runs = model.predict_many(vectors)
    if base_run is not None:
        runs.insert(0, base_run)
    predictions, blocks = [], []
    for c, (part, count) in enumerate(zip(INSTRUMENT_SLICES, _COUNTS, strict=True)):
        base_c = runs[0][c]
        columns = []
        for kind in range(count):
            if kind == BIAS:
                columns.append(np.full(base_c.shape, model.scales[part.start + BIAS]))
                continue
            run = 1 + _KINDS.index(kind)
            origin = runs[run][c] if kind == FRICTION and probed else base_c
            shifted_run = runs[run + 1][c] if kind == FRICTION and probed else runs[run][c]
            columns.append((shifted_run - origin) / _STEP)
        predictions.append(base_c)
        blocks.append(np.column_stack(columns))
    return predictions, blocks


def _fisher(
    model: _Model, blocks: Sequence[FloatArray], noise: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(σ physical, σ relative to scale) from the Jacobian blocks and the noise per channel."""
    sigma_x = np.empty(len(model.table))
    for c, (part, block) in enumerate(zip(INSTRUMENT_SLICES, blocks, strict=True)):
        information = block.T @ block / noise[c] ** 2
        covariance = np.linalg.pinv(information, rcond=1e-13, hermitian=True)
        diagonal = np.diag(covariance).copy()
        # Directions without information: pinv leaves them at 0, which means "unknown" here.
        eigenvalues, vectors = np.linalg.eigh(information)
        null = eigenvalues < 1e-13 * max(eigenvalues.max(), 1e-300)
        if np.any(null):
            diagonal[np.any(np.abs(vectors[:, null]) > 1e-3, axis=1)] = np.inf
        sigma_x[part] = np.sqrt(diagonal)
    return sigma_x * model.scales, sigma_x


def _classify(table: list[ParameterInfo], relative: FloatArray) -> tuple[list[str], list[str]]:
    labels = [f"{p.instrument} {p.symbol}" for p in table]
    unobservable = [label for label, r in zip(labels, relative, strict=True) if not r <= 1.0]
    weak = [
        label for label, r in zip(labels, relative, strict=True) if WEAK_RELATIVE_SIGMA < r <= 1.0
    ]
    return unobservable, weak


def check_plan(plan: Plan, noise_std_rad: float | None = None) -> FisherCheck:
    """The σ each parameter would have from ``plan`` (Fisher information at the nominal block,
    before anything is run), with the noise of the plan's ``errors`` (noise and quantization)
    or ``noise_std_rad`` (rad per sample) for every reading. The samples used are those the
    estimator would keep from the nominal block's own readings (not saturated, and for the
    pendulums not stuck in friction)."""
    nominal = block_of(plan.nominal)
    motions = plan_motions(plan)
    steps = segment_steps_s(plan, nominal)
    readings = [
        Recording(m.t_s, angles.beta_rad, angles.phi_rad, m.table_angle_rad, angles.flags)
        for m, step in zip(motions, steps, strict=True)
        for angles in forward_angles([m], nominal, step)
    ]
    model = _Model(plan, motions, nominal, _used_masks(readings, nominal))
    noise = noise_of_plan(plan, noise_std_rad)
    _, blocks = _jacobian_blocks(model, np.zeros(len(model.table)))
    sigma, relative = _fisher(model, blocks, noise)
    unobservable, weak = _classify(model.table, relative)
    return FisherCheck(model.table, sigma, relative, unobservable, weak, noise)


def _used_masks(recordings: Sequence[Recording], nominal: SensorBlock) -> list[np.ndarray]:
    """Per segment, the (N, 6) samples of each reading the fit uses: not flagged saturated, not
    at a stop and, for the pendulums, not flagged stuck in friction (a gyro has no dry friction,
    so a stuck pendulum leaves its samples in)."""
    stops = [g.stop_rad for g in nominal.gyros] + [a.stop_rad for a in nominal.accelerometers]
    masks = []
    for recording in recordings:
        good = (recording.flags & EXCLUDED_FLAGS) == 0
        unsaturated = (recording.flags & SATURATED) == 0
        mask = np.column_stack([unsaturated] * 3 + [good] * 3)
        for c, name in enumerate(INSTRUMENTS):
            kind, column = channel_of(name)
            angle = (recording.beta_rad if kind == "beta" else recording.phi_rad)[:, column]
            mask[:, c] &= np.abs(angle) < stops[c] * (1.0 - 1e-6)
        masks.append(mask)
    return masks


def _readings(recordings: Sequence[Recording]) -> list[FloatArray]:
    out = []
    for recording in recordings:
        columns = []
        for name in INSTRUMENTS:
            kind, column = channel_of(name)
            columns.append((recording.beta_rad if kind == "beta" else recording.phi_rad)[:, column])
        out.append(np.column_stack(columns))
    return out


def _equation_error_start(
    model: _Model,
    readings: Sequence[FloatArray],
    masks: Sequence[np.ndarray],
    rate_hz: float,
) -> FloatArray:
    """Start values (normalised x) from the equation error, instrument by instrument.

    The angle and its first two derivatives come from a quintic Savitzky–Golay fit over about
    10 ms (a cubic one flattens a 12 Hz oscillation's β̈ at 1 kHz enough to leave B/H 3 % off).
    The bias enters the trigonometric and cross terms too, not only the spring term, so the
    solve is repeated with the readings corrected by the bias found (:data:`_START_PASSES`)."""
    window = max(7, 2 * round(0.01 * rate_hz) + 1)
    dt = 1.0 / rate_hz
    x0 = np.zeros(len(model.table))
    ratios = ratios_of(model.nominal)
    derivatives = [
        tuple(
            savgol_filter(reading, window, 5, deriv=n, delta=dt, axis=0, mode="nearest")
            for n in range(3)
        )
        for reading in readings
    ]
    for c, name in enumerate(INSTRUMENTS):
        part = slice(INSTRUMENT_SLICES[c].start, INSTRUMENT_SLICES[c].start + BIAS + 1)
        bias = 0.0
        for _ in range(_START_PASSES):
            start = _equation_error_solve(
                model, derivatives, masks, window, c, ratios[c], bias, name
            )
            if start is None:
                break
            bias = float(start[4])
            x = (start - model.values0[part]) / model.scales[part]
        else:
            # Keep the start a valid block: spring and inertia > 0, damping ≥ 0.
            lower = -model.values0[part] / model.scales[part]
            for n in (0, 1, 2):
                if not np.isfinite(x[n]) or x[n] <= 0.5 * lower[n]:
                    x[n] = 0.0
            x[3] = x[3] if np.isfinite(x[3]) and abs(x[3]) < 1.0 else 0.0
            x[4] = x[4] if np.isfinite(x[4]) else 0.0
            x0[part] = x
    return x0


def _equation_error_solve(
    model: _Model,
    derivatives: Sequence[tuple[FloatArray, FloatArray, FloatArray]],
    masks: Sequence[np.ndarray],
    window: int,
    c: int,
    nominal_ratios: FloatArray,
    bias_rad: float,
    name: str,
) -> FloatArray | None:
    """One linear solve of instrument ``c``'s equation error with the readings less
    ``bias_rad``: its four ratios and bias (physical units), or None without usable samples."""
    k, i, j = _AXES[name]
    rows, targets = [], []
    for motion, (smoothed, rate_all, accel_all), mask in zip(
        model.motions, derivatives, masks, strict=True
    ):
        if smoothed.shape[0] < window + 2:
            continue
        angle = smoothed[:, c] - bias_rad
        rate = rate_all[:, c]
        w_i = motion.omega_b_rad_s[:, i]
        w_j = motion.omega_b_rad_s[:, j]
        sine, cosine = np.sin(angle), np.cos(angle)
        if name.startswith("G"):
            target = w_i * cosine + w_j * sine
            cross = -((w_i**2 - w_j**2) * sine * cosine - w_i * w_j * np.cos(2 * angle))
        else:
            target = (
                motion.w_b_m_s2[:, i] * cosine
                + motion.w_b_m_s2[:, j] * sine
                - ratios_of_friction(model.nominal, c) * np.sign(rate)
            )
            cross = -((w_j**2 - w_i**2) * sine * cosine + w_i * w_j * np.cos(2 * angle))
        inertial = accel_all[:, c] + motion.omega_dot_b_rad_s2[:, k]
        keep = mask[:, c].copy()
        keep[: window // 2 + 1] = False
        keep[-(window // 2 + 1) :] = False
        # Unknowns: ratio0 (spring), ratio1 (inertia), ratio2 (damping), ratio3 (cross),
        # and c0 = −ratio0 · (bias left in the angle): it enters through the spring term.
        rows.append(np.column_stack([angle, inertial, rate, cross, np.ones_like(angle)])[keep])
        targets.append(target[keep])
    if not rows:
        return None
    design = np.concatenate(rows)
    target_all = np.concatenate(targets)
    scale = np.abs(nominal_ratios).copy()
    scale[scale == 0.0] = abs(nominal_ratios[1])
    column_scale = np.append(scale, 1.0)
    scaled = design * column_scale
    gram = scaled.T @ scaled
    prior_weight = 1e-6 * max(math.sqrt(float(np.max(np.diag(gram)))), 1e-300)
    prior_rows = prior_weight * np.eye(5)[:4]
    prior_targets = prior_weight * (nominal_ratios / column_scale[:4])
    # The normal equations (5 × 5): a tall lstsq of a 30-minute plan costs ten times more, and
    # the columns, each scaled by its nominal ratio, are far from collinear.
    normal = gram + prior_rows.T @ prior_rows
    right = scaled.T @ target_all + prior_rows.T @ prior_targets
    solution, *_ = np.linalg.lstsq(normal, right, rcond=None)
    estimate = solution * column_scale
    spring = estimate[0]
    bias = bias_rad - estimate[4] / spring if spring > 0.0 else bias_rad
    return np.append(estimate[:4], bias)


def ratios_of_friction(block: SensorBlock, channel: int) -> float:
    """Q_co / (m L) of accelerometer ``channel`` (3, 4, 5 = A1, A2, A3), m/s²."""
    accelerometer = block.accelerometers[channel - 3]
    return accelerometer.friction_n_m / (accelerometer.mass_kg * accelerometer.arm_m)


def _difference_noise(
    readings: Sequence[FloatArray], masks: Sequence[np.ndarray], kinds: Sequence[str]
) -> FloatArray:
    """Each reading's white-noise σ, an estimate independent of the model: from its second
    differences (σ² = var(Δ²)/6, by the median absolute deviation) on the static segments where
    the response is constant; where fewer than :data:`_NOISE_SAMPLES` of them are usable (a
    pendulum stuck in its friction band at rest is left out), from the fourth differences
    (σ² = var(Δ⁴)/70) on the rate and centrifuge segments, whose slow response they cancel to
    far below the noise. All segments if the plan has neither."""
    noise = np.empty(6)
    for c in range(6):
        for order, chosen_kinds in ((2, ("static",)), (4, ("rate", "centrifuge"))):
            chosen = [n for n, kind in enumerate(kinds) if kind in chosen_kinds]
            joined = _differences(readings, masks, c, order, chosen)
            if joined.size >= _NOISE_SAMPLES:
                break
        else:
            joined = _differences(readings, masks, c, 2, range(len(kinds)))
        spread = np.median(np.abs(joined - np.median(joined))) * 1.4826 if joined.size else 0.0
        noise[c] = max(spread / math.sqrt(math.comb(2 * order, order)), 1e-12)
    return noise


def _differences(
    readings: Sequence[FloatArray],
    masks: Sequence[np.ndarray],
    c: int,
    order: int,
    segments: Sequence[int],
) -> FloatArray:
    """The ``order``-th differences of reading ``c`` over ``segments`` whose samples are all
    used."""
    parts = []
    for n in segments:
        mask = masks[n][:, c]
        if mask.shape[0] <= order:
            continue
        usable = np.ones(mask.shape[0] - order, dtype=bool)
        for shift in range(order + 1):
            usable &= mask[shift : shift + usable.shape[0]]
        parts.append(np.diff(readings[n][:, c], order)[usable])
    return np.concatenate(parts) if parts else np.zeros(0)


def _gauss_newton(
    model: _Model,
    x0: FloatArray,
    free: np.ndarray,
    targets: Sequence[FloatArray],
    noise: FloatArray,
    max_iterations: int,
    start: tuple[list[FloatArray], list[FloatArray]],
) -> _Solution:
    """Robust Gauss–Newton on the output error, instrument by instrument on shared forward runs
    (the Jacobian is block diagonal: each reading depends on its own instrument's parameters).

    Each iteration solves, per instrument, the normal equations of the weighted linear
    least-squares step with the weights of the ``soft_l1`` loss at 5σ (iteratively reweighted
    least squares), halves a step that raises the robust cost (at most 8 times) and keeps every
    ratio in its valid range. It stops when no step moves a parameter by more than 1 % of its
    σ, or when the contraction of the last two steps says the point reached is that close to
    the fixed point.

    The Jacobian is held between iterations (the chord method: one forward run per iteration
    instead of five) and made anew at the current point only when the steps stop shrinking
    fast (a step over :data:`_REFRESH_RATIO` of the one before): from the equation-error start
    the held Jacobian differs from the exact one by a few per cent, which slows the convergence
    only a little, and the fixed point is the same because every residual is the full model's.

    Why not :func:`scipy.optimize.least_squares`: the joint Jacobian of a 30-minute plan at 1 kHz
    is 10.8 million rows by 30 columns, 2.6 GB dense, so only its sparse ``lsmr`` trust-region
    solver fits in memory, and on this block-diagonal problem it had not converged after 30
    evaluations (150 forward runs) on the bench plan at 200 Hz, residual lag-1 autocorrelation
    0.7; this exact block solve converges in 3 to 6 iterations."""
    x = x0.copy()
    predictions, blocks = start
    last_run: list[FloatArray] | None = None

    def costs(preds: Sequence[FloatArray]) -> FloatArray:
        out = np.empty(6)
        for c in range(6):
            z = ((targets[c] - preds[c]) / (_OUTLIER_SIGMAS * noise[c])) ** 2
            out[c] = float(np.sum(2.0 * (np.sqrt(1.0 + z) - 1.0)))
        return out

    cost = costs(predictions)
    lower = _lower_bounds(model.table)
    previous = math.inf
    jacobian_x = x0
    for iteration in range(1, max_iterations + 1):
        step = np.zeros_like(x)
        largest = 0.0
        for c in range(6):
            part = INSTRUMENT_SLICES[c]
            free_c = free[part]
            r = targets[c] - predictions[c]
            weight = 1.0 / np.sqrt(1.0 + (r / (_OUTLIER_SIGMAS * noise[c])) ** 2)
            design = blocks[c][:, free_c]
            weighted = design * weight[:, None]
            inverse = np.linalg.pinv(weighted.T @ design, hermitian=True)
            solution = inverse @ (weighted.T @ r)
            step[part.start + np.flatnonzero(free_c)] = solution
            sigma = np.sqrt(np.maximum(np.diag(inverse), 1e-300)) * noise[c]
            largest = max(largest, float(np.max(np.abs(solution) / sigma)))
        fraction = np.ones(6)
        for _ in range(8):
            trial = np.maximum(x + np.repeat(fraction, _COUNTS) * step, lower)
            trial_run = model.predict_many([model.values(trial)])[0]
            trial_predictions = trial_run
            trial_cost = costs(trial_predictions)
            # A step may raise the cost by rounding only; more than that, halve it.
            worse = trial_cost > cost * (1.0 + 1e-9) + 1e-9
            if not np.any(worse):
                break
            fraction[worse] *= 0.5
        x, cost, last_run, predictions = trial, trial_cost, trial_run, trial_predictions
        # The chord iteration contracts by about ρ = this step / the last one, so the point
        # just reached is about ρ times this step from the fixed point (a full step only).
        full_step = np.all(fraction == 1.0) and math.isfinite(previous)
        contraction = largest / previous if full_step else 1.0
        if largest < _STOP_SIGMAS or (contraction < 0.5 and contraction * largest < _STOP_SIGMAS):
            return _Solution(x, iteration, True, last_run, blocks, jacobian_x)
        if largest > _REFRESH_RATIO * previous or np.any(fraction < 1.0):
            predictions, blocks = _jacobian_blocks(model, x, base_run=trial_run)
            jacobian_x, largest = x, math.inf
        previous = largest
    return _Solution(x, max_iterations, False, last_run, blocks, jacobian_x)


class _Solution(NamedTuple):
    """What :func:`_gauss_newton` ends with: the point ``x``, the ``iterations``, whether it
    ``converged``, the forward run at ``x`` (None if no step was taken) and the Jacobian
    ``blocks`` last made, at ``jacobian_x``."""

    x: FloatArray
    iterations: int
    converged: bool
    run: list[FloatArray] | None
    blocks: list[FloatArray]
    jacobian_x: FloatArray


def _lower_bounds(table: list[ParameterInfo]) -> FloatArray:
    """The smallest normalised value of each parameter that keeps the block valid: spring rates,
    inertias and Q_co/(mL) just above 0 (at 0 the friction model has its kink), dampings at 0;
    Q/H, D/(mL), the biases and the misalignments unbounded."""
    lower = np.full(len(table), -np.inf)
    for n, p in enumerate(table):
        if p.key.startswith(("spring", "inertia", "friction")):
            lower[n] = (-p.nominal / p.scale) * (1.0 - 1e-9)
        elif p.key.startswith("damping"):
            lower[n] = -p.nominal / p.scale
    return lower


def estimate(plan: Plan, recordings: Sequence[Recording], max_iterations: int = 10) -> Calibration:
    """Estimate the ratios, biases, misalignments and Q_co/(mL) of every instrument from
    ``recordings`` of ``plan`` (one per segment, as
    :func:`strapdown.calibration.simulate.read_recordings` returns).

    Raises
    ------
    InvalidInputError
        Recordings that do not match the plan, or too few usable samples.
    NumericalError
        The fit fails to give a valid block.
    """
    started = time.perf_counter()
    if len(recordings) != len(plan.segments):
        raise InvalidInputError(
            f"{len(recordings)} recordings for the {len(plan.segments)} segments of the plan"
        )
    nominal = block_of(plan.nominal)
    motions = plan_motions(plan)
    for index, (recording, motion) in enumerate(zip(recordings, motions, strict=True)):
        if recording.t_s.shape != motion.t_s.shape:
            raise InvalidInputError(
                f"segment {index}: {recording.t_s.shape[0]} samples recorded, the plan has "
                f"{motion.t_s.shape[0]}"
            )
    masks = _used_masks(recordings, nominal)
    model = _Model(plan, motions, nominal, masks)
    readings = _readings(recordings)
    used = [int(sum(m[:, c].sum() for m in masks)) for c in range(6)]
    if min(used) < 3 * int(_COUNTS.max()):
        raise InvalidInputError(
            f"too few usable samples per instrument after removing saturated and stuck ones: "
            f"{dict(zip(INSTRUMENTS, used, strict=True))}"
        )
    noise = _difference_noise(readings, masks, [segment.kind for segment in plan.segments])
    x0 = _equation_error_start(model, readings, masks, plan.rate_hz)
    predictions0, blocks0 = _jacobian_blocks(model, x0)
    sigma0, relative0 = _fisher(model, blocks0, noise)
    unobservable, weak = _classify(model.table, relative0)
    free = np.isfinite(relative0) & (relative0 <= 1.0)
    frictionless = [
        n for n, p in enumerate(model.table) if p.key.startswith("friction") and p.nominal == 0.0
    ]
    # From Q_co = 0 the model cannot move smoothly: any Q_co > 0 starts a turning pendulum
    # stuck. A nominal block without friction keeps it (named in the warnings).
    free[frictionless] = False
    if not np.all(free):
        x0 = np.where(free, x0, 0.0)
        predictions0, blocks0 = _jacobian_blocks(model, x0)
    targets = [
        np.concatenate([r[m[:, c], c] for r, m in zip(readings, masks, strict=True)])
        for c in range(6)
    ]
    solution = _gauss_newton(
        model, x0, free, targets, noise, max_iterations, (predictions0, blocks0)
    )
    x, iterations, converged = solution.x, solution.iterations, solution.converged
    if solution.run is not None and np.max(np.abs(x - solution.jacobian_x)) <= _JACOBIAN_REUSE:
        # The Jacobian last made is that of a point within 0.1 % of every ratio (1 µrad of
        # every bias): its columns differ from the solution's by about as little.
        predictions = solution.run
        blocks = solution.blocks
    else:
        predictions, blocks = _jacobian_blocks(model, x, base_run=solution.run)
    values = model.values(x)
    # Uncertainty per instrument from the inliers.
    covariance_x = np.zeros((len(model.table), len(model.table)))
    rms, chi2, lag1, outliers = np.empty(6), np.empty(6), np.empty(6), []
    residual_list = []
    for c in range(6):
        r = targets[c] - predictions[c]
        inlier = np.abs(r) < _OUTLIER_SIGMAS * noise[c]
        outliers.append(int((~inlier).sum()))
        part = INSTRUMENT_SLICES[c]
        free_c = free[part]
        block = blocks[c][inlier][:, free_c]
        dof = max(int(inlier.sum()) - int(free_c.sum()), 1)
        variance = float(np.sum(r[inlier] ** 2)) / dof
        rms[c] = math.sqrt(float(np.mean(r[inlier] ** 2)))
        chi2[c] = variance / noise[c] ** 2
        centred = r[inlier] - r[inlier].mean()
        lag1[c] = float(np.dot(centred[1:], centred[:-1]) / max(np.dot(centred, centred), 1e-300))
        inverse = np.linalg.pinv(block.T @ block, hermitian=True)
        free_index = part.start + np.flatnonzero(free_c)
        covariance_x[np.ix_(free_index, free_index)] = variance * inverse
        residual_list.append(r)
    scales = model.scales
    covariance = covariance_x * np.outer(scales, scales)
    sigma = np.sqrt(np.diag(covariance))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance / np.outer(sigma, sigma)
    correlation[~np.isfinite(correlation)] = 0.0
    np.fill_diagonal(correlation, 1.0)
    sigma = np.where(free, sigma, np.inf)
    messages = []
    if frictionless:
        messages.append(
            "held at 0, the nominal block has no dry friction (state a nominal friction_n_m to "
            "fit it): " + ", ".join(f"{model.table[n].instrument} Q_co/(mL)" for n in frictionless)
        )
    if unobservable:
        messages.append("the plan cannot observe (held at nominal): " + ", ".join(unobservable))
    if weak:
        messages.append(
            f"weakly observable (σ > {WEAK_RELATIVE_SIGMA:.0%} of the value): " + ", ".join(weak)
        )
    if not converged:
        messages.append(f"the fit did not converge in {iterations} Gauss-Newton iterations")
    check = FisherCheck(model.table, sigma0, relative0, unobservable, weak, noise)
    try:
        block_out = block_with(nominal, values)
    except InvalidInputError as error:
        raise NumericalError(f"the estimated ratios do not make a valid block: {error}") from None
    return Calibration(
        plan=plan,
        table=model.table,
        nominal=model.values0,
        start=model.values(x0),
        estimate=values,
        sigma=sigma,
        correlation=correlation,
        free=free,
        block=block_out,
        check=check,
        residual_rms_rad=rms,
        reduced_chi2=chi2,
        lag1_autocorrelation=lag1,
        samples_used=used,
        samples_excluded=[int(sum((~m[:, c]).sum() for m in masks)) for c in range(6)],
        outliers=outliers,
        residuals=residual_list,
        used_masks=masks,
        warnings=messages,
        forward_runs=model.forward_runs,
        wall_time_s=time.perf_counter() - started,
    )
