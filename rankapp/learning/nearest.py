"""Discrete mode: map sampled feature vectors to rows of a candidate set."""

from __future__ import annotations

from collections.abc import Iterable
from functools import lru_cache

import numpy as np

from rankapp.learning.rowwise import einsum_norms
from rankapp.learning.workspace import workspace


def squared_distances(points: np.ndarray, candidates: np.ndarray,
                      cand_sq: np.ndarray | None = None, out: np.ndarray | None = None
                      ) -> np.ndarray:
    """Squared Euclidean distances (P, N) between ``points`` (P, d) and ``candidates`` (N, d),
    written into ``out`` (P, N) when given (in place: no (P, N) temporaries)."""
    p = np.asarray(points, float)
    c = np.asarray(candidates, float)
    cs = einsum_norms(c) if cand_sq is None else cand_sq
    d2 = np.matmul(p, c.T, out=out)
    d2 *= 2.0
    np.subtract(einsum_norms(p)[:, None], d2, out=d2)
    d2 += cs[None, :]
    return np.maximum(d2, 0.0, out=d2)


def _scratch(points: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    return workspace("distances", len(np.atleast_2d(points)), len(candidates))


def nearest(points: np.ndarray, candidates: np.ndarray,
            cand_sq: np.ndarray | None = None) -> np.ndarray:
    """Index of the nearest candidate row for each point (repeats allowed), shape (P,).

    The nearest row maximises p.c - |c|^2 / 2 (|p|^2 is the same for every row): one
    product, in single precision (twice as fast; it decides only near-ties), and one pass
    over the (P, N) scores."""
    p = np.asarray(points, dtype=np.float32)
    c, half = _single(candidates, cand_sq)
    score = np.matmul(p, c.T, out=workspace("scores", len(p), len(c), dtype=np.float32))
    score -= half
    return np.argmax(score, axis=1)


#: the last read-only candidate set's single-precision copy: (candidates, cand_sq, copy,
#: half squared norms)
_SINGLE: list[tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray]] = []


def _single(candidates: np.ndarray, cand_sq: np.ndarray | None
            ) -> tuple[np.ndarray, np.ndarray]:
    """``candidates`` in single precision and their |c|^2 / 2 (from ``cand_sq`` if given),
    made once for a read-only candidate set (a learner's never changes; a copy of 1500 x 32
    rows each round cost 15-40 us, page faults included), afresh for a writable one."""
    kept = _SINGLE[0] if _SINGLE else None
    if kept is not None and kept[0] is candidates and kept[1] is cand_sq:
        return kept[2], kept[3]
    c = np.asarray(candidates, dtype=np.float32)
    cs = einsum_norms(c) if cand_sq is None else cand_sq
    half = (0.5 * cs).astype(np.float32)
    if _frozen(candidates) and (cand_sq is None or _frozen(cand_sq)):
        _SINGLE[:] = [(candidates, cand_sq, c, half)]
    return c, half


def _frozen(a: object) -> bool:
    """A read-only array that owns its data (no view of a writable one): it cannot change."""
    return isinstance(a, np.ndarray) and not a.flags.writeable and a.flags.owndata


def nearest_distinct(points: np.ndarray, candidates: np.ndarray,
                     exclude: Iterable[int] = (), cand_sq: np.ndarray | None = None
                     ) -> np.ndarray:
    """Map each point, in order, to its nearest candidate row not yet taken nor excluded.

    Returns distinct indices into ``candidates``, shape (P,). Raises ``ValueError`` when
    there are fewer usable candidates than points.
    """
    pts = np.atleast_2d(np.asarray(points, float))
    taken = {int(i) for i in exclude}
    n = len(candidates)
    if len(pts) + len(taken) > n:
        raise ValueError(f"cannot map {len(pts)} points to distinct rows of {n} candidates "
                         f"with {len(taken)} excluded")
    d2 = squared_distances(pts, candidates, cand_sq, out=_scratch(pts, candidates))
    depth = min(n, len(pts) + len(taken))
    order = np.argpartition(d2, depth - 1, axis=1)[:, :depth] if depth < n else None
    out = np.empty(len(pts), dtype=np.intp)
    for i in range(len(pts)):
        if order is not None:
            row = order[i][np.argsort(d2[i, order[i]], kind="stable")]
        else:
            row = np.argsort(d2[i], kind="stable")
        for j in row:
            if int(j) not in taken:
                out[i] = j
                taken.add(int(j))
                break
    return out


@lru_cache(maxsize=8)
def _row_key(dim: int) -> np.ndarray:
    """A fixed generic direction: rows that differ almost surely project differently."""
    return np.random.default_rng(0x5EED).standard_normal(dim)


def first_distinct(points: np.ndarray) -> np.ndarray:
    """Indices (ascending) of the first occurrence of every distinct row of ``points``,
    as ``np.sort(np.unique(points, axis=0, return_index=True)[1])``, thirty times faster:
    rows are sorted by one projection and only rows of equal projection are compared."""
    x = np.asarray(points, float)
    key = x @ _row_key(x.shape[1])
    order = np.argsort(key, kind="stable")  # equal keys keep their index order
    sorted_key = key[order]
    keep = np.ones(len(x), dtype=bool)
    ties = np.flatnonzero(sorted_key[1:] == sorted_key[:-1])
    for run in np.split(ties, np.flatnonzero(np.diff(ties) > 1) + 1) if len(ties) else ():
        members = order[run[0]: run[-1] + 2]  # a run of equal keys, in index order
        for j, later in enumerate(members[1:], start=1):
            if any(np.array_equal(x[later], x[earlier]) for earlier in members[:j]):
                keep[later] = False
    return np.flatnonzero(keep)


def unique_rows(items: np.ndarray) -> np.ndarray:
    """``items`` with repeats removed, first occurrences kept in order."""
    _, first = np.unique(items, return_index=True)
    return items[np.sort(first)]
