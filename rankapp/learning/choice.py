"""Plackett-Luce choice model in log space, vectorised over many weight vectors.

A ranking (best first) is a sequence of best choices without replacement:
``p(r | w) = prod_k exp(u_{r_k}) / sum_{j >= k} exp(u_{r_j})`` with utilities
``u = beta * X @ w``. Everything works on utility arrays whose ``axis`` holds the items of
one query in ranking order, so one call scores thousands of particles at once.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np

#: Below this a product of suffix sums of exp(u - max) counts as underflowed (exact path).
_TINY = 1e-280


@lru_cache(maxsize=16)
def permutations(n: int) -> np.ndarray:
    """All n! orderings of range(n), shape (n!, n), in itertools order (read-only)."""
    perms = np.array(list(itertools.permutations(range(n))), dtype=np.intp).reshape(-1, n)
    perms.setflags(write=False)
    return perms


def logsumexp(u: np.ndarray, axis: int = -1) -> np.ndarray:
    """log(sum(exp(u))) along ``axis``, stable for any magnitude."""
    m = np.max(u, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    out = np.log(np.sum(np.exp(u - m), axis=axis, keepdims=True)) + m
    return np.squeeze(out, axis=axis)


def _ranking_log_prob_exact(u: np.ndarray) -> np.ndarray:
    """Items on the last axis, in ranking order: one logsumexp per choice."""
    n = u.shape[-1]
    total = np.zeros(u.shape[:-1])
    for k in range(n - 1):
        total += u[..., k] - logsumexp(u[..., k:], axis=-1)
    return total


def ranking_log_prob(utilities: np.ndarray, axis: int = -1) -> np.ndarray:
    """log p(ranking) for utilities already in ranking order (best first) along ``axis``.

    Fast path: one exp per item, running suffix sums shifted by the query's maximum, and a
    single log of their product; entries where that product underflows (beta * reward gaps
    of hundreds) are redone exactly with one logsumexp per choice, so beta * reward of 1e3
    and more stays finite. Fastest with ``axis=0`` on a C-contiguous array.
    """
    u = np.asarray(utilities, dtype=float)
    if axis not in (0, -u.ndim):
        u = np.moveaxis(u, axis, 0)
    n = u.shape[0]
    if n < 2:
        return np.zeros(u.shape[1:])
    m = np.asarray(u.max(axis=0))
    # the terms go through one scratch array (no temporaries: the noise estimate's are
    # hundreds of kB); the product starts as the first suffix sum (1 * x is x exactly)
    suffix = np.asarray(u[n - 1] - m)
    np.exp(suffix, out=suffix)
    scratch = np.empty_like(suffix)
    out = np.array(-(n - 1) * m, dtype=float)
    for k in range(n - 2, -1, -1):
        np.subtract(u[k], m, out=scratch)
        suffix += np.exp(scratch, out=scratch)
        if k == n - 2:
            product = suffix.copy()
        else:
            product *= suffix
        out += u[k]
    bad = product < _TINY  # underflow: redo those entries exactly
    product[bad] = 1.0
    out -= np.log(product)
    if bad.any():
        out[bad] = _ranking_log_prob_exact(np.moveaxis(u, 0, -1)[bad])
    return out if out.ndim else out[()]


def top_choice_log_prob(utilities: np.ndarray, choice: int = 0, axis: int = -1) -> np.ndarray:
    """log p(item ``choice`` is picked first) along ``axis``: u_choice - logsumexp(u)."""
    u = np.moveaxis(np.asarray(utilities, dtype=float), axis, 0)
    return u[choice] - logsumexp(u, axis=0)


def all_rankings_log_prob(utilities: np.ndarray, axis: int = -1) -> np.ndarray:
    """log p(r) for every ranking r of the items on ``axis``.

    Returns the input shape with ``axis`` (n items) replaced by n! rankings, ordered as
    :func:`permutations` (row r lists the items best first).
    """
    u = np.moveaxis(np.asarray(utilities, dtype=float), axis, -1)
    perms = permutations(u.shape[-1])
    ordered = u[..., perms]  # (..., n!, n)
    out = ranking_log_prob(ordered, axis=-1)  # (..., n!)
    return np.moveaxis(out, -1, axis)


def ranking_log_likelihood(
    weights: np.ndarray, features: np.ndarray, ranking: np.ndarray, beta: float
) -> np.ndarray:
    """log p(ranking | w) for each row of ``weights`` (M, d); ``features`` (n, d), best first
    given by ``ranking`` (row indices)."""
    ordered = np.asarray(features, dtype=float)[np.asarray(ranking, dtype=np.intp)]
    u = beta * (np.atleast_2d(weights) @ ordered.T)  # (M, n)
    return ranking_log_prob(u, axis=-1)


def top_choice_log_likelihood(
    weights: np.ndarray, features: np.ndarray, best: int, beta: float
) -> np.ndarray:
    """log p(row ``best`` is chosen first | w) for each row of ``weights`` (M, d)."""
    u = beta * (np.atleast_2d(weights) @ np.asarray(features, dtype=float).T)
    return top_choice_log_prob(u, choice=best, axis=-1)
