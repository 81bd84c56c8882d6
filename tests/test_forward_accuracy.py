"""Accuracy of the `full` forward model (issue 14; spec section 3) after its integrator became
the three-stage Radau IIA method with one step per 1 kHz sample.

- Against the base commit's own angles (``tests/reference/forward_reference.npz``, made by
  ``tests/reference/make_forward_reference.py`` at 44d535a: classical Runge–Kutta with
  sub-steps of 5e-5 s, itself within 1.7e-14 rad of the same at 1e-5 s): within 1e-12 rad on
  the built-in ``launch`` and ``manoeuvre`` scenarios.
- Against an independent integration of the spec's equations by ``scipy.integrate.solve_ivp``
  (DOP853, rtol 1e-12) on a motion that the forward model's interpolation represents exactly
  (cubic polynomials), started at rest.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from reference.make_forward_reference import angles
from scipy.integrate import solve_ivp

from strapdown.sensors import OUTPUT_AXIS, SensorBlock, deflection_angles

REFERENCE = Path(__file__).parent / "reference" / "forward_reference.npz"


@pytest.mark.parametrize("name", ["launch", "manoeuvre"])
def test_angles_match_the_base_commit_reference(name: str) -> None:
    reference = np.load(REFERENCE)
    stride = int(reference[f"{name}_stride"])
    t_s, beta_rad, phi_rad = angles(name)
    np.testing.assert_array_equal(t_s[::stride], reference[f"{name}_t_s"])
    for key, read in (("beta_rad", beta_rad), ("phi_rad", phi_rad)):
        difference = np.abs(read[::stride] - reference[f"{name}_{key}"])
        assert difference.max() <= 1e-12, (name, key, difference.max())


def _cubic(t_s: np.ndarray, coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values and derivatives (N, 3) of per-axis cubics c0 + c1 t + c2 t² + c3 t³."""
    powers = np.stack([np.ones_like(t_s), t_s, t_s**2, t_s**3], axis=1)
    slopes = np.stack([np.zeros_like(t_s), np.ones_like(t_s), 2 * t_s, 3 * t_s**2], axis=1)
    return powers @ coefficients, slopes @ coefficients


OMEGA = np.array([[0.05, -0.02, 0.1], [0.3, 0.1, -0.2], [-0.4, 0.2, 0.1], [0.2, -0.1, 0.05]])
W = np.array([[0.3, 9.5, -0.4], [2.0, -1.0, 0.5], [-1.5, 2.0, 1.0], [0.8, -0.6, -0.4]])


def _element_ode(block: SensorBlock, n: int, gyro: bool):  # type: ignore[no-untyped-def]
    """The spec's equation of instrument n (G or A) as a first-order system in (x, ẋ)."""
    k = OUTPUT_AXIS[n]
    i, j = (k + 1) % 3, (k + 2) % 3

    def rhs(t: float, y: np.ndarray) -> list[float]:
        x, v = y
        omega, omega_dot = (a[0] for a in _cubic(np.array([t]), OMEGA))
        w, _ = (a[0] for a in _cubic(np.array([t]), W))
        s, c = np.sin(x), np.cos(x)
        if gyro:
            g = block.gyros[n]
            torque = (
                g.angular_momentum_kg_m2_s * (omega[i] * c + omega[j] * s)
                + g.q_kg_m2
                * ((omega[i] ** 2 - omega[j] ** 2) * s * c - omega[i] * omega[j] * np.cos(2 * x))
                - g.inertia_kg_m2 * omega_dot[k]
            )
            a = (torque - g.spring_rate_n_m_rad * x - g.damping_n_m_s_rad * v) / g.inertia_kg_m2
        else:
            p = block.accelerometers[n]
            torque = (
                p.mass_kg * p.arm_m * (w[i] * c + w[j] * s)
                + p.d_kg_m2
                * ((omega[j] ** 2 - omega[i] ** 2) * s * c + omega[i] * omega[j] * np.cos(2 * x))
                - p.inertia_kg_m2 * omega_dot[k]
            )
            a = (torque - p.spring_rate_n_m_rad * x - p.damping_n_m_s_rad * v) / p.inertia_kg_m2
        return [v, a]

    return rhs


def test_angles_match_solve_ivp_on_a_cubic_motion_from_rest() -> None:
    block = SensorBlock.paper()
    t_s = np.arange(301) / 1000.0
    omega, omega_dot = _cubic(t_s, OMEGA)
    w, _ = _cubic(t_s, W)
    angles = deflection_angles(t_s, omega, omega_dot, w, block, start="rest")
    settled = t_s >= 0.1
    for gyro, read in ((True, angles.beta_rad), (False, angles.phi_rad)):
        for n in range(3):
            solution = solve_ivp(
                _element_ode(block, n, gyro),
                (0.0, t_s[-1]),
                [0.0, 0.0],
                method="DOP853",
                t_eval=t_s,
                rtol=1e-12,
                atol=1e-16,
            )
            assert solution.success
            difference = np.abs(read[:, OUTPUT_AXIS[n]] - solution.y[0])
            # The start-up transient from rest (ringing at up to 1 kHz) is followed to 1e-11
            # rad (1.1e-12 seen); once it has died out the angles agree to 1e-12 rad.
            assert difference.max() <= 1e-11, (gyro, n, difference.max())
            assert difference[settled].max() <= 1e-12, (gyro, n, difference[settled].max())
