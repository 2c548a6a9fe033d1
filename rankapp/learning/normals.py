"""Standard normals in single precision, for the loops that draw many and keep few."""

from __future__ import annotations

import numpy as np

from rankapp.learning.workspace import workspace


def standard_normal32(rng: np.random.Generator, size: int) -> np.ndarray:
    """``size`` standard normals (float32) by the Box-Muller transform of uniforms from
    ``rng``: about twice as fast as numpy's ziggurat here. The result is a workspace buffer
    (see :mod:`rankapp.learning.workspace`): use it before the next call."""
    half = (size + 1) // 2
    u = rng.random((2, half), dtype=np.float32)
    radius, angle = u[0], u[1]  # in place: no temporaries
    np.negative(radius, out=radius)
    np.log1p(radius, out=radius)  # 1 - u is in (0, 1]: finite
    radius *= -2.0
    np.sqrt(radius, out=radius)
    angle *= np.float32(2.0 * np.pi)
    z = workspace("normals", 2 * half, dtype=np.float32)
    np.cos(angle, out=z[:half])
    z[:half] *= radius
    np.sin(angle, out=z[half:])
    z[half:] *= radius
    return z[:size]
