"""Hamiltonian trajectories inside the unit ball that reflect off its sphere.

The target is exp(ll(w)) on the unit ball (zero outside); the momentum's metric is the
inverse of a covariance C = L L^T (the particles'), so the frame v = L^-1 w is whitened and
there the kinetic energy is |p|^2 / 2. These functions work in the frame w with the
velocity q = L p (dw/dt = q, kinetic energy q^T C^-1 q / 2, a kick adds eps C grad ll).
In the frame v the ball is an ellipsoid; its normal at a point w of the sphere is L^T w
(the gradient of |L v|^2), so the specular reflection p -> p - 2 (p.n) n, n = L^T w /
|L^T w|, reads in the frame w: q -> q - 2 (q.w) / (w^T C w) C w. It keeps q^T C^-1 q (the
energy) and is its own inverse; a drift with such reflections at the exact crossing
points is the billiard flow, which keeps volume and runs back when q is negated, so
leapfrog steps made of it are a valid proposal for one Metropolis test of the total
energy (reflective HMC, Afshar & Domke 2015, for an infinite potential step).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rankapp.learning.rowwise import row_dots

#: the most reflections of one particle in one drift (default); a trajectory that would
#: need more is rejected: the count is the same run backwards, so the rule keeps
#: reversibility (at d = 32, round 1: 1-4 % of the particles need a third reflection in a
#: drift, 0.4-0.8 % a fourth)
MAX_REFLECTIONS = 3

Gradient = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def _later_root(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The later root s >= 0 of |x + s q|^2 = 1, given a = |q|^2, b = x.q, c = |x|^2 - 1
    (x inside the sphere or on it), in the form without cancellation for either sign of b."""
    with np.errstate(divide="ignore", invalid="ignore"):  # (the branch not taken)
        root = np.sqrt(np.maximum(b * b - a * c, 0.0))
        s = np.where(b > 0, -c / (np.abs(b) + root), (root - b) / np.maximum(a, 1e-30))
    return np.maximum(s, 0.0, out=s)


def reflect_drift(x: np.ndarray, q: np.ndarray, eps: np.ndarray, cov: np.ndarray,
                  new: np.ndarray, max_reflections: int = MAX_REFLECTIONS) -> np.ndarray:
    """Move each row of ``x`` (in the unit ball) for time ``eps`` (n, 1) at velocity ``q``
    (both updated in place), reflecting ``q`` off the unit sphere, whose normal in the
    metric ``cov`` is ``cov @ w``, at the exact crossing points, in ``x``'s precision.
    ``new`` is an (n, d) scratch buffer. Returns the indices of the rows that would meet
    more than ``max_reflections`` reflections (left at their last one: to be rejected).

    Every row takes part in the first reflection (most rows cross the sphere in a drift
    early on: gathering them would cost more than it saves); the few that reflect again
    are gathered. Between reflections x.q and |x|^2 follow from the last ones: at a
    crossing |x|^2 = 1, and a reflection negates x.q."""
    left = eps[:, 0]
    a, b = row_dots(q, q), row_dots(x, q)
    s = _later_root(a, b, row_dots(x, x) - 1.0)
    hit = s < left
    if not hit.any():
        np.multiply(q, eps, out=new)
        x += new
        return np.flatnonzero(hit)
    np.minimum(s, left, out=s)
    np.multiply(q, s[:, None], out=new)
    x += new
    left = left - s
    b += s * a  # x.q at the crossing, then negated by the reflection
    np.matmul(x, cov, out=new)  # the normals C w (used where hit)
    with np.errstate(divide="ignore", invalid="ignore"):
        coef = np.where(hit, 2.0 * b / row_dots(x, new), 0.0)
    new *= coef[:, None].astype(new.dtype)
    q -= new
    b = np.negative(b)  # (only the rows hit matter from here)
    # the rows reflected go on for their time left, reflecting again where they must
    active = np.flatnonzero(hit)
    xa, qa, la, ba = x[active], q[active], left[active], b[active]
    stuck = active[:0]
    for k in range(1, max_reflections + 1):
        aa = row_dots(qa, qa)
        s = _later_root(aa, ba, np.zeros_like(ba))  # on the sphere
        hit = s < la
        if k == max_reflections:  # these stay at their last reflection
            stuck = active[hit]
            s = np.where(hit, 0.0, la)
            hit[:] = False
        else:
            s = np.where(hit, s, la)
        xa += s[:, None] * qa
        x[active], q[active] = xa, qa
        active, xa, qa, la, ba = active[hit], xa[hit], qa[hit], la[hit] - s[hit], ba[hit]
        if not len(active):
            break
        ba += s[hit] * aa[hit]
        normal = xa @ cov
        with np.errstate(divide="ignore", invalid="ignore"):
            qa -= (2.0 * ba / row_dots(xa, normal))[:, None].astype(qa.dtype) * normal
        np.negative(ba, out=ba)
    return stuck


def leapfrog(x: np.ndarray, q: np.ndarray, f: np.ndarray, eps: np.ndarray, steps: int,
             grad: Gradient, cov: np.ndarray, new: np.ndarray,
             max_reflections: int = MAX_REFLECTIONS) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` leapfrog steps of size ``eps`` (n, 1) from positions ``x`` with velocities
    ``q`` and forces ``f`` = C grad ll(x) (all three updated in place), every drift
    reflecting off the unit sphere (:func:`reflect_drift`). ``grad(x)`` returns ll(x) and
    the force at x. Returns ll at the end (``grad``'s buffer) and a mask of the rows that
    met more than ``max_reflections`` in a drift."""
    stuck = np.zeros(len(x), dtype=bool)
    half = eps * 0.5
    np.multiply(f, half, out=new)
    q += new
    ll = np.empty(0)
    for i in range(steps):
        stuck[reflect_drift(x, q, eps, cov, new, max_reflections)] = True
        ll, force = grad(x)
        np.copyto(f, force)
        np.multiply(f, eps if i < steps - 1 else half, out=new)  # two half kicks in one
        q += new
    return ll, stuck
