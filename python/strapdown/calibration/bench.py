"""Bench motion → the truth a sensor block feels on the test table: body rate ω_b (rad/s), its
derivative ω̇_b (rad/s²) and apparent acceleration W_b (m/s²) at the block's reference point, body
axes (spec sections 1, 3 and 7).

The block is mounted on the table with the attitude C_BL0 (the Euler angles of spec section 1
against the local level frame L: north, up, east). The table turns it by the angle θ(t) about
the body-fixed axis a, so C_BL(t) = R(a, θ)ᵀ C_BL0 and, with the Earth rate Ω_L in L axes,

    ω_b  = a θ̇ + C_BL Ω_L
    ω̇_b = a θ̈ − (a θ̇) × (C_BL Ω_L)
    W_b  = −C_BL g_L + ω_b × (ω_b × r_b) + ω̇_b × r_b,

where g_L is the gravity at the site with the Earth's centrifugal part (the plumb line), from
:func:`strapdown.earth.gravity`, and r_b the vector from the spin axis to the block (centrifuge
segments; zero otherwise). θ is 0 (static), θ₀ + Ω t (rate, centrifuge) or
θ₀ + A sin(2π f t + ϕ) (oscillation), with θ̇ and θ̈ in closed form; :func:`measured_plan` refits
θ₀, Ω, A, f, ϕ to a recorded table angle (:func:`scipy.optimize.least_squares`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from strapdown import earth
from strapdown._validation import FloatArray
from strapdown.calibration.plan import Plan, Segment, Site
from strapdown.errors import InvalidInputError

__all__ = [
    "BenchMotion",
    "c_bl_from_euler",
    "measured_plan",
    "plumb_gravity_l_m_s2",
    "segment_motion",
]


class BenchMotion(NamedTuple):
    """The truth of one segment: ``t_s`` (N,), ``omega_b_rad_s``, ``omega_dot_b_rad_s2``,
    ``w_b_m_s2`` (N, 3, body axes) and the table angle ``table_angle_rad`` (N,)."""

    t_s: FloatArray
    omega_b_rad_s: FloatArray
    omega_dot_b_rad_s2: FloatArray
    w_b_m_s2: FloatArray
    table_angle_rad: FloatArray


def c_bl_from_euler(yaw_rad: float, pitch_rad: float, roll_rad: float) -> FloatArray:
    """C_BL = R_x(γ) R_z(ϑ) R_y(ψ) of spec section 1: L components → body components."""
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    return np.array(
        [
            [cy * cp, sp, -sy * cp],
            [sr * sy - cr * cy * sp, cr * cp, sr * cy + cr * sy * sp],
            [cr * sy + sr * cy * sp, -sr * cp, cr * cy - sr * sy * sp],
        ]
    )


def _site_frame(site: Site) -> tuple[FloatArray, FloatArray]:
    """(plumb-line gravity g_L (3,), m/s²; Earth rate Ω_L (3,), rad/s), both in L axes."""
    launch_site = earth.LaunchSite.from_degrees(site.latitude_deg, site.longitude_deg)
    frame = earth.launch_frame(launch_site, site.ellipsoid)
    r_o_p_m = np.asarray(frame.r_o_p_m, dtype=np.float64)
    m_lp = np.asarray(frame.m_lp, dtype=np.float64)
    omega_e_p = np.array([0.0, 0.0, earth.EARTH_RATE_RAD_S])
    attraction_p = earth.gravity(r_o_p_m, site.gravity_model, site.ellipsoid)
    plumb_p = attraction_p - np.cross(omega_e_p, np.cross(omega_e_p, r_o_p_m))
    g_l: FloatArray = m_lp.T @ plumb_p
    omega_l: FloatArray = m_lp.T @ omega_e_p
    return g_l, omega_l


def plumb_gravity_l_m_s2(site: Site) -> FloatArray:
    """The plumb-line gravity (attraction plus the Earth's centrifugal term) at the site, L axes,
    m/s²."""
    return _site_frame(site)[0]


def _table_angle(segment: Segment, t_s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    zeros = np.zeros_like(t_s)
    start = segment.table_angle0_rad
    if segment.kind == "static":
        return zeros, zeros, zeros
    if segment.kind in ("rate", "centrifuge"):
        rate = float(segment.rate_rad_s or 0.0)
        return start + rate * t_s, np.full_like(t_s, rate), zeros
    amplitude = float(segment.amplitude_rad or 0.0)
    omega = 2.0 * math.pi * float(segment.frequency_hz or 0.0)
    phase = omega * t_s + segment.phase_rad
    return (
        start + amplitude * np.sin(phase),
        amplitude * omega * np.cos(phase),
        -amplitude * omega**2 * np.sin(phase),
    )


def _fitted_segment(
    segment: Segment, t_s: FloatArray, angle_rad: FloatArray, index: int
) -> Segment:
    """``segment`` with its motion parameters refitted to the measured table angle."""
    if segment.kind == "static":
        return segment
    if segment.kind in ("rate", "centrifuge"):
        design = np.column_stack([np.ones_like(t_s), t_s])
        (start, rate), *_ = np.linalg.lstsq(design, angle_rad, rcond=None)
        return segment.model_copy(
            update={"table_angle0_rad": float(start), "rate_rad_s": float(rate)}
        )
    amplitude0 = float(segment.amplitude_rad or 0.0)
    frequency0 = float(segment.frequency_hz or 0.0)

    def residual(p: FloatArray) -> FloatArray:
        fitted: FloatArray = p[0] + p[1] * np.sin(2.0 * math.pi * p[2] * t_s + p[3]) - angle_rad
        return fitted

    start = np.array([segment.table_angle0_rad, amplitude0, frequency0, segment.phase_rad])
    fit = least_squares(residual, start, x_scale=[amplitude0, amplitude0, frequency0, 1.0])
    start_rad, amplitude, frequency, phase = (float(v) for v in fit.x)
    if amplitude < 0.0:
        amplitude, phase = -amplitude, phase + math.pi
    if not (fit.success and 0.5 * amplitude0 < amplitude < 2.0 * amplitude0):
        raise InvalidInputError(
            f"segment {index}: the recorded table angle does not fit an oscillation near "
            f"amplitude_rad = {amplitude0}, frequency_hz = {frequency0} (got amplitude "
            f"{amplitude:.6g} rad, frequency {frequency:.6g} Hz)"
        )
    return segment.model_copy(
        update={
            "table_angle0_rad": start_rad,
            "amplitude_rad": amplitude,
            "frequency_hz": frequency,
            "phase_rad": math.remainder(phase, 2.0 * math.pi),
        }
    )


def measured_plan(
    plan: Plan, t_s: Sequence[FloatArray], table_angle_rad: Sequence[FloatArray]
) -> Plan:
    """``plan`` with each turning segment's motion (start angle, rate; or centre, amplitude,
    frequency and phase) refitted by least squares to its recorded table angle (rad) at the
    times ``t_s`` (s): the table's motion as measured rather than as commanded."""
    if len(t_s) != len(plan.segments) or len(table_angle_rad) != len(plan.segments):
        raise InvalidInputError(
            f"measured_plan needs one table-angle series per segment ({len(plan.segments)})"
        )
    segments = [
        _fitted_segment(segment, np.asarray(t), np.asarray(angle), index)
        for index, (segment, t, angle) in enumerate(
            zip(plan.segments, t_s, table_angle_rad, strict=True)
        )
    ]
    return plan.model_copy(update={"segments": segments})


def segment_motion(plan: Plan, index: int) -> BenchMotion:
    """The truth of segment ``index`` of ``plan`` at its sample times."""
    segment = plan.segments[index]
    t_s = plan.segment_times_s(index)
    g_l, omega_e_l = _site_frame(plan.site)
    c_bl0 = c_bl_from_euler(*(math.radians(a) for a in segment.mount_euler_deg))
    axis = segment.unit_axis_b
    theta, theta_dot, theta_ddot = _table_angle(segment, t_s)
    turn = Rotation.from_rotvec(-theta[:, None] * axis[None, :]).as_matrix()  # R(a, θ)ᵀ
    c_bl = turn @ c_bl0
    earth_rate_b = c_bl @ omega_e_l
    table_rate_b = theta_dot[:, None] * axis[None, :]
    omega_b = table_rate_b + earth_rate_b
    omega_dot_b = theta_ddot[:, None] * axis[None, :] - np.cross(table_rate_b, earth_rate_b)
    w_b = -(c_bl @ g_l)
    if segment.radius_b_m is not None:
        radius = np.asarray(segment.radius_b_m, dtype=np.float64)
        w_b = (
            w_b
            + np.cross(omega_b, np.cross(omega_b, radius[None, :]))
            + np.cross(omega_dot_b, radius[None, :])
        )
    return BenchMotion(
        t_s,
        np.ascontiguousarray(omega_b),
        np.ascontiguousarray(omega_dot_b),
        np.ascontiguousarray(w_b),
        theta,
    )
