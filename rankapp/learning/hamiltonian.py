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

#: the most reflections of one particle in one drift; a trajectory that would need more is
#: rejected (the count is the same run backwards, so the rule keeps reversibility)
MAX_REFLECTIONS = 50

Gradient = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def reflect_drift(x: np.ndarray, q: np.ndarray, eps: np.ndarray, cov: np.ndarray,
                  new: np.ndarray) -> np.ndarray:
    """Move each row of ``x`` (in the unit ball) for time ``eps`` (n, 1) at velocity ``q``
    (both updated in place), reflecting ``q`` off the unit sphere, whose normal in the
    metric ``cov`` is ``cov @ w``, at the exact crossing points (found in double
    precision). ``new`` is an (n, d) scratch buffer. Returns the indices of the rows that
    met more than :data:`MAX_REFLECTIONS` reflections (left where they got to)."""
    np.multiply(q, eps, out=new)
    new += x
    out = np.flatnonzero(np.einsum("ij,ij->i", new, new) > 1.0)  # crossed the sphere
    if not len(out):
        np.copyto(x, new)
        return out
    xs, qs = x[out].astype(np.float64), q[out].astype(np.float64)
    left = eps[out, 0].astype(np.float64)
    np.copyto(x, new)
    active = np.arange(len(out))
    for _ in range(MAX_REFLECTIONS + 1):
        xa, qa, la = xs[active], qs[active], left[active]
        a = np.maximum(np.einsum("ij,ij->i", qa, qa), 1e-300)
        b = np.einsum("ij,ij->i", xa, qa)
        c = np.einsum("ij,ij->i", xa, xa) - 1.0
        # the later root of |x + s q|^2 = 1 (x inside, or on the sphere after a reflection)
        s = np.maximum((np.sqrt(np.maximum(b * b - a * c, 0.0)) - b) / a, 0.0)
        hit = s < la
        s = np.where(hit, s, la)
        xa += s[:, None] * qa
        la -= s
        xh = xa[hit]
        normal = xh @ cov
        coef = 2.0 * np.einsum("ij,ij->i", qa[hit], xh) / np.einsum("ij,ij->i", xh, normal)
        qa[hit] -= coef[:, None] * normal
        xs[active], qs[active], left[active] = xa, qa, la
        active = active[hit]
        if not len(active):
            break
    x[out], q[out] = xs, qs
    return out[active]


def leapfrog(x: np.ndarray, q: np.ndarray, f: np.ndarray, eps: np.ndarray, steps: int,
             grad: Gradient, cov: np.ndarray, new: np.ndarray,
             ) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` leapfrog steps of size ``eps`` (n, 1) from positions ``x`` with velocities
    ``q`` and forces ``f`` = C grad ll(x) (all three updated in place), every drift
    reflecting off the unit sphere (:func:`reflect_drift`). ``grad(x)`` returns ll(x) and
    the force at x. Returns ll at the end (``grad``'s buffer) and a mask of the rows that
    met too many reflections."""
    stuck = np.zeros(len(x), dtype=bool)
    half = eps * 0.5
    np.multiply(f, half, out=new)
    q += new
    ll = np.empty(0)
    for i in range(steps):
        stuck[reflect_drift(x, q, eps, cov, new)] = True
        ll, force = grad(x)
        np.copyto(f, force)
        np.multiply(f, eps if i < steps - 1 else half, out=new)  # two half kicks in one
        q += new
    return ll, stuck
