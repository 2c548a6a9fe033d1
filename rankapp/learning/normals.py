"""Standard normals in single precision, for the loops that draw many and keep few."""

from __future__ import annotations

import numpy as np

from rankapp.learning.workspace import workspace


def standard_normal32(rng: np.random.Generator, size: int,
                      out: np.ndarray | None = None) -> np.ndarray:
    """``size`` standard normals (float32) by the Box-Muller transform of uniforms from
    ``rng``: about twice as fast as numpy's ziggurat here. The result is a workspace buffer
    (see :mod:`rankapp.learning.workspace`): use it before the next call; or ``out``, a
    flat float32 array of ``size``, filled and returned (the same values: no copy to make)."""
    half = (size + 1) // 2
    u = rng.random((2, half), dtype=np.float32)
    radius, angle = u[0], u[1]  # in place: no temporaries
    np.negative(radius, out=radius)
    np.log1p(radius, out=radius)  # 1 - u is in (0, 1]: finite
    radius *= -2.0
    np.sqrt(radius, out=radius)
    angle *= np.float32(2.0 * np.pi)
    z = out if out is not None and size % 2 == 0 else workspace("normals", 2 * half,
                                                                 dtype=np.float32)
    np.cos(angle, out=z[:half])
    z[:half] *= radius
    np.sin(angle, out=z[half:])
    z[half:] *= radius
    if out is None:
        return z[:size]
    if z is not out:
        out[:] = z[:size]
    return out
