"""Row-wise products of 2-d arrays, for the hot loops of the learning core."""

from __future__ import annotations

import numpy as np

_VECDOT = getattr(np, "vecdot", None)


def row_dots(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a_i . b_i of each row (numpy's vecdot where it has one: twice einsum's speed)."""
    return _VECDOT(a, b) if _VECDOT is not None else np.einsum("ij,ij->i", a, b)


def squared_norms(x: np.ndarray) -> np.ndarray:
    """|x_i|^2 of each row (:func:`row_dots`)."""
    return row_dots(x, x)


def einsum_norms(x: np.ndarray) -> np.ndarray:
    """|x_i|^2 of each row by einsum (faster than vecdot on rows shorter than 32)."""
    return np.einsum("ij,ij->i", x, x)
