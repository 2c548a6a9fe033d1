"""What a query reveals to the person: the human-perspective model of Habibian, Jonnavittula
and Losey, "Here's What I've Learned: Asking Questions that Reveal Reward Learning" (THRI
2022, arXiv 2107.01995), re-implemented for linear rewards r(x) = w·x over features x.

* Learned behaviour (their eq. 4): for reward weights w the robot would show
  ``x_w = argmax_x w·x``: the corner ``sign(w)`` of the box, or the best candidate row.
* What the robot has learned (eqs. 5-7): ``z* = (mu, sigma)`` in R^2d, the mean and standard
  deviation of ``x_w`` over its belief: where it is sure, sigma is small.
* What a question shows (eq. 12): ``e(Q) = (mean, std)`` of its items' features.
* The person's reading (eq. 11): ``P(Q | z) ~ exp(-|e(Q) - z|^2)``.
* The person's belief (eq. 10): ``b_H(z) ~ P(z) prod P(Q_t | z)`` over the ``memory`` questions
  they remember; P(z) uniform over the box of possible (mean, std).
* How much a new question Q reveals z*: the person's belief in z* after Q, against their
  belief so far, ``b(Q) = P(Q | z*) / (E_{z ~ b_H}[P(Q | z)] + P(Q | z*))``; a revealing
  question maximises it (eq. 13).

``b_H`` is carried as importance weights on fixed prior draws of z (the authors sample it by
Metropolis-Hastings): the same posterior expectation, and cheap to update.
"""

from __future__ import annotations

import numpy as np

from rankapp.learning.rowwise import einsum_norms


def best_rows(weights: np.ndarray, candidates: np.ndarray, k: int = 1) -> np.ndarray:
    """The ``k`` candidate rows each row of ``weights`` (M, d) rates highest, best first:
    indices (M, k) (k argmax passes: cheaper than a partition for small k)."""
    u = np.atleast_2d(weights) @ candidates.T  # (M, N)
    rows = np.empty((len(u), k), dtype=np.intp)
    at = np.arange(len(u))
    for j in range(k):
        rows[:, j] = np.argmax(u, axis=1)
        u[at, rows[:, j]] = -np.inf
    return rows


def learned_items(weights: np.ndarray, candidates: np.ndarray | None) -> np.ndarray:
    """Eq. 4: the item each row of ``weights`` (M, d) rates best, (M, d): box corners
    ``sign(w)`` in continuous mode, the argmax candidate rows in discrete mode."""
    w = np.atleast_2d(weights)
    if candidates is None:
        return np.where(w >= 0.0, 1.0, -1.0)
    return candidates[best_rows(w, candidates)[:, 0]]


def embedding(items: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """(mean, std) of ``items`` (..., n, d) over axis -2 -> (..., 2d): eq. 12 for a query,
    eqs. 5-7 for the learned items of belief samples (``weights`` (n,) normalised)."""
    x = np.asarray(items, float)
    if weights is None:
        mu = x.mean(axis=-2)
        var = np.maximum((x * x).mean(axis=-2) - mu * mu, 0.0)
    else:
        mu = weights @ x
        var = np.maximum(weights @ (x * x) - mu * mu, 0.0)
    return np.concatenate([mu, np.sqrt(var)], axis=-1)


def embedding_box(dim: int, candidates: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds (2d,) of (mean, std) over sets of items: means within the
    features' range ([-1, 1], or the candidates' per-feature range), stds within half of it."""
    if candidates is None:
        lo, hi = -np.ones(dim), np.ones(dim)
    else:
        lo, hi = candidates.min(axis=0), candidates.max(axis=0)
    return np.concatenate([lo, np.zeros(dim)]), np.concatenate([hi, (hi - lo) / 2.0])


def prior_hypotheses(dim: int, candidates: np.ndarray | None, n: int,
                     rng: np.random.Generator) -> np.ndarray:
    """``n`` draws (n, 2d) from the person's prior P(z) over what the robot may have
    learned: uniform over :func:`embedding_box`."""
    lo, hi = embedding_box(dim, candidates)
    return rng.uniform(lo, hi, size=(n, 2 * dim))


def _log_reading(questions: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Eq. 11, log P(Q | z) = -|e(Q) - z|^2 up to a constant: (C, 2d) x (H, 2d) -> (C, H)."""
    qq = einsum_norms(questions)
    zz = einsum_norms(z)
    return 2.0 * (questions @ z.T) - qq[:, None] - zz[None, :]


def _logsumexp(a: np.ndarray, axis: int) -> np.ndarray:
    top = a.max(axis=axis, keepdims=True)
    return np.squeeze(top, axis) + np.log(np.exp(a - top).sum(axis=axis))


def log_belief_weights(hypotheses: np.ndarray, remembered: np.ndarray) -> np.ndarray:
    """Eq. 10: log b_H over the prior draws ``hypotheses`` (H, 2d), normalised, after the
    person saw the ``remembered`` question embeddings (R, 2d)."""
    if not len(remembered):
        return np.full(len(hypotheses), -np.log(len(hypotheses)))
    log_w = _log_reading(remembered, hypotheses).sum(axis=0)
    return log_w - _logsumexp(log_w, 0)


def log_revealed(questions: np.ndarray, z_star: np.ndarray, hypotheses: np.ndarray,
                 remembered: np.ndarray) -> np.ndarray:
    """log b(Q) for each question embedding (C, 2d): how much the question reveals z* to a
    person whose belief so far is b_H after the ``remembered`` embeddings (R, 2d),
    ``log P(Q|z*) - log(E_{b_H}[P(Q|z)] + P(Q|z*))``."""
    log_w = log_belief_weights(hypotheses, remembered)
    own = _log_reading(questions, z_star[None])[:, 0]  # (C,)
    rest = _log_reading(questions, hypotheses)  # (C, H)
    rest += log_w[None, :]
    top = np.maximum(rest.max(axis=1), own)
    np.subtract(rest, top[:, None], out=rest)
    total = np.exp(rest, out=rest).sum(axis=1) + np.exp(own - top)
    return own - top - np.log(total)
