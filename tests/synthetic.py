"""A small result dataset in the layout of docs/architecture.md ("Results as xarray"), with known
numbers, for the output and figure tests."""

from __future__ import annotations

import numpy as np
import xarray as xr


def result_dataset(samples: int = 201, seed: int = 7) -> xr.Dataset:
    """A dataset of the navigation result layout: dimensions ``time`` (coordinate ``t_s``) and
    ``axis``; random numbers of every sign and magnitude so that a lost digit shows."""
    rng = np.random.default_rng(seed)
    t_s = np.arange(samples) / 1000.0
    vector = ("time", "axis")
    scalar = ("time",)

    def values(*shape: int, scale: float = 1.0) -> np.ndarray:
        return rng.standard_normal(shape) * scale * 10.0 ** rng.integers(-6, 7, size=shape)

    flags = np.zeros(samples, dtype=np.uint32)
    if samples > 6:
        flags[3] = 1 << 0
        flags[5] = (1 << 1) | (1 << 8)
        flags[-1] = 1 << 9
    return xr.Dataset(
        {
            "a_i_m_s2": (vector, values(samples, 3), {"units": "m/s^2", "frame": "I"}),
            "v_i_m_s": (vector, values(samples, 3), {"units": "m/s", "frame": "I"}),
            "r_i_m": (vector, values(samples, 3), {"units": "m", "frame": "I"}),
            "q_ib": (("time", "quaternion"), values(samples, 4), {"frame": "I to B"}),
            "yaw_rad": (scalar, values(samples), {"units": "rad"}),
            "pitch_rad": (scalar, values(samples), {"units": "rad"}),
            "roll_rad": (scalar, values(samples), {"units": "rad"}),
            "latitude_rad": (scalar, values(samples), {"units": "rad"}),
            "longitude_rad": (scalar, values(samples), {"units": "rad"}),
            "height_m": (scalar, values(samples), {"units": "m"}),
            "omega_b_rad_s": (vector, values(samples, 3), {"units": "rad/s", "frame": "B"}),
            "w_b_m_s2": (vector, values(samples, 3), {"units": "m/s^2", "frame": "B"}),
            "flags": (scalar, flags),
            "beta_rad": (vector, 0.1 * np.sin(np.outer(t_s, [0.8, 1.0, 0.2]))),
            "phi_rad": (vector, 0.1 * np.sin(np.outer(t_s, [2.0, 1.1, 0.6]))),
        },
        coords={
            "t_s": ("time", t_s, {"units": "s"}),
            "axis": ["x", "y", "z"],
            "quaternion": ["w", "x", "y", "z"],
        },
        attrs={"scenario": "synthetic", "level": "paper", "scenario_digest": "0" * 64},
    )
