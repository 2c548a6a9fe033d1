"""Information gain of a query (the paper's equation 3) and searches for the best subset.

``IG(Q) = H(mean_m p(r | w_m)) - mean_m H(p(r | w_m))`` over all |Q|! rankings r and
posterior samples w_m: the mutual information between the user's ranking and w.
Subset searches pick ``k`` of a pool of candidate feature vectors:

* ``exhaustive``: every k-subset of the pool (use on a reduced pool, <= ~12 items);
* ``greedy``: from the item of widest reward spread, add the item that raises IG most;
* ``medoids``: k-medoids of the pool in feature space (the paper's approximation).
"""

from __future__ import annotations

import itertools
from functools import lru_cache
from math import comb

import numpy as np

from rankapp.learning.choice import _TINY, all_rankings_log_prob, permutations
from rankapp.learning.workspace import workspace

SEARCHES: tuple[str, ...] = ("exhaustive", "greedy", "medoids")

#: Single precision's counterpart of ``_TINY``: set sums below it are redone in double.
_TINY32 = 1e-30

#: Largest number of subsets the exhaustive search scores at once.
MAX_SUBSETS = 20000


def _entropy(p: np.ndarray, axis: int) -> np.ndarray:
    """-sum p log p along ``axis`` (0 log 0 = 0)."""
    terms = np.log(np.maximum(p, np.finfo(p.dtype).tiny))
    terms *= p
    return -terms.sum(axis=axis)


@lru_cache(maxsize=8)
def _ranking_algebra(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For k items: subset masks (S, k) of the sets of size >= 2, and for every ranking
    (k!, rows as :func:`permutations`) the items chosen while >= 2 remain, A (k!, k), and
    the sets chosen from, B (k!, S): log p(r) = A @ u - B @ logsumexp_S(u)."""
    perms = permutations(k)
    subsets = [s for size in range(2, k + 1) for s in itertools.combinations(range(k), size)]
    index = {frozenset(s): i for i, s in enumerate(subsets)}
    mask = np.zeros((len(subsets), k))
    for i, s in enumerate(subsets):
        mask[i, list(s)] = 1.0
    a = np.zeros((len(perms), k))
    b = np.zeros((len(perms), len(subsets)))
    for r, perm in enumerate(perms):
        for j in range(k - 1):
            a[r, perm[j]] += 1.0
            b[r, index[frozenset(perm[j:].tolist())]] += 1.0
    return mask, a, b


def _rankings_logp(u: np.ndarray) -> np.ndarray:
    """log p(r | w_m) for every ranking: u (k, B, M) -> (k!, B, M), in u's precision.

    Each ranking's log-probability is a sum of item utilities minus the log-sum-exp of the
    nested sets it chooses from, so only the 2^k - k - 1 set sums need a log, and one matrix
    product [A, -B] @ [u; lse] gives every ranking. When a set sum underflows (extreme beta *
    reward) single precision is redone in double, and double falls back to the per-ranking
    evaluation. The result is a workspace buffer (see :mod:`rankapp.learning.workspace`):
    use it before the next call.
    """
    k, nb, nm = u.shape
    dtype = u.dtype.type
    mask, algebra = _ranking_algebra_stacked(k, dtype)
    flat = u.reshape(k, -1)
    cols = flat.shape[1]
    stacked = workspace("ig_stacked", k + len(mask), cols, dtype=dtype)  # [u; lse]
    np.copyto(stacked[:k], flat)
    m = flat.max(axis=0)
    shifted = np.subtract(flat, m, out=workspace("ig_shifted", k, cols, dtype=dtype))
    sums = np.matmul(mask, np.exp(shifted, out=shifted), out=stacked[k:])  # (S, B*M)
    if sums.min() < (_TINY if dtype is np.float64 else _TINY32):
        if dtype is np.float64:
            return all_rankings_log_prob(u, axis=0)
        return _rankings_logp(u.astype(np.float64))
    lse = np.log(sums, out=sums)
    lse += m
    logp = np.matmul(algebra, stacked, out=workspace("ig_logp", len(algebra), cols, dtype=dtype))
    return logp.reshape(-1, nb, nm)


@lru_cache(maxsize=16)
def _ranking_algebra_stacked(k: int, dtype: type) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_ranking_algebra` as (mask, [A, -B]) in ``dtype``."""
    mask, a, b = _ranking_algebra(k)
    return mask.astype(dtype), np.concatenate([a, -b], axis=1).astype(dtype)


@lru_cache(maxsize=16)
def _equal_weights(m: int, dtype: type) -> np.ndarray:
    """``np.full(m, 1 / m, dtype)``, read-only, made once per size."""
    weights = np.full(m, 1.0 / m, dtype=dtype)
    weights.setflags(write=False)
    return weights


def _ig_from_utilities(u: np.ndarray, weights: np.ndarray | None) -> np.ndarray:
    """IG for utilities ``u`` of shape (k, B, M): B queries of k items, M samples of w."""
    logp = _rankings_logp(u)  # (k!, B, M)
    r, nb, nm = logp.shape
    dtype = logp.dtype.type
    p = np.exp(logp, out=workspace("ig_p", r, nb, nm, dtype=dtype))
    logp *= p
    # means over the samples as matrix-vector products (fast)
    weights = (_equal_weights(nm, dtype) if weights is None
               else np.asarray(weights, dtype=dtype))
    marginal = (p.reshape(-1, nm) @ weights).reshape(r, nb)
    conditional = -(logp.reshape(-1, nm) @ weights).reshape(r, nb).sum(axis=0)
    return _entropy(marginal, axis=0) - conditional


def information_gain(features: np.ndarray, samples: np.ndarray, beta: float,
                     weights: np.ndarray | None = None) -> np.ndarray | float:
    """IG of one query (k, d) or a batch (B, k, d), over samples w_m (M, d).

    ``weights`` (M,), normalised, weigh the samples (default: equal). Returns nats.
    """
    x = np.asarray(features, dtype=float)
    single = x.ndim == 2
    xb = x[None] if single else x
    u = beta * np.einsum("bkd,md->kbm", xb, np.asarray(samples, dtype=float))
    ig = _ig_from_utilities(np.ascontiguousarray(u),
                            None if weights is None else np.asarray(weights, float))
    return float(ig[0]) if single else ig


def information_gain32(features: np.ndarray, samples: np.ndarray, beta: float) -> np.ndarray:
    """IG (nats) of a batch of queries (B, k, d) over samples w_m (M, d) in single precision,
    about twice as fast as :func:`information_gain`: ample to rank candidate queries whose
    IGs differ by more than its error (about 1e-6), as the greedy search ranks its own."""
    x = np.asarray(features, dtype=float)
    b, k, d = x.shape
    u = beta * (x.reshape(b * k, d) @ np.asarray(samples, dtype=float).T)  # (B k, M)
    u32 = np.ascontiguousarray(u.reshape(b, k, -1).transpose(1, 0, 2), dtype=np.float32)
    return _ig_from_utilities(u32, None).astype(float)


def select_exhaustive(pool: np.ndarray, k: int, samples: np.ndarray, beta: float) -> np.ndarray:
    """Indices (k,) of the k-subset of ``pool`` (P, d) with the highest IG (all subsets)."""
    p = len(pool)
    if comb(p, k) > MAX_SUBSETS:
        raise ValueError(f"exhaustive search over C({p}, {k}) subsets is too large; "
                         "reduce the pool or use the greedy search")
    combos = np.array(list(itertools.combinations(range(p), k)), dtype=np.intp)
    u = beta * (np.asarray(pool, float) @ np.asarray(samples, float).T)  # (P, M)
    ig = _ig_from_utilities(u[combos.T], None)
    return combos[int(np.argmax(ig))]


def select_greedy(pool: np.ndarray, k: int, samples: np.ndarray, beta: float) -> np.ndarray:
    """Greedy IG subset: start from the item whose reward varies most over the samples, then
    repeatedly add the item that gives the growing set the highest IG."""
    u = np.asarray(pool, float) @ np.asarray(samples, float).T  # (P, M)
    if beta != 1.0:  # (times 1 is exact: cmaes-ig scores beta * w draws at rationality 1)
        u *= beta
    chosen = [int(np.argmax(_row_std(u)))]
    u32 = u.astype(np.float32)  # single precision: ample to rank candidates, twice as fast
    free = np.ones(len(pool), dtype=bool)
    while len(chosen) < k:
        free[chosen] = False
        rest = free.nonzero()[0]
        subsets = np.empty((len(rest), len(chosen) + 1), dtype=np.intp)  # (np.tile is slow)
        subsets[:, :-1] = chosen
        subsets[:, -1] = rest
        gathered = workspace("ig_utilities", subsets.shape[1], len(rest), u.shape[1],
                             dtype=np.float32)
        ig = _ig_from_utilities(np.take(u32, subsets.T, axis=0, out=gathered, mode="clip"),
                                None)
        chosen.append(int(rest[int(np.argmax(ig))]))
    return np.array(chosen, dtype=np.intp)


def _row_std(u: np.ndarray) -> np.ndarray:
    """``u.std(axis=1)`` (P, M) -> (P,) by the very ufunc calls numpy's ``_var`` makes (the
    same values, bit for bit), without its Python layers."""
    count = u.shape[1]
    mean = np.add.reduce(u, axis=1, keepdims=True)
    np.true_divide(mean, count, out=mean)
    dev = np.subtract(u, mean)
    np.square(dev, out=dev)
    var = np.add.reduce(dev, axis=1)
    np.true_divide(var, count, out=var)
    return np.sqrt(var, out=var)


def select_medoids(pool: np.ndarray, k: int, rng: np.random.Generator,
                   iterations: int = 10) -> np.ndarray:
    """k-medoids of ``pool`` (k-means++ seeding, then alternate assign / re-centre)."""
    x = np.asarray(pool, float)
    d2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    medoids = [int(rng.integers(len(x)))]
    while len(medoids) < k:
        closest = d2[:, medoids].min(axis=1)
        if closest.sum() <= 0:
            rest = np.setdiff1d(np.arange(len(x)), medoids)
            medoids.append(int(rest[0]))
            continue
        medoids.append(int(rng.choice(len(x), p=closest / closest.sum())))
    med = np.array(medoids)
    for _ in range(iterations):
        label = np.argmin(d2[:, med], axis=1)
        new = med.copy()
        for c in range(k):
            members = np.flatnonzero(label == c)
            if len(members):
                new[c] = members[np.argmin(d2[np.ix_(members, members)].sum(axis=1))]
        if len(set(new.tolist())) < k or np.array_equal(new, med):
            break
        med = new
    return med


def select(search: str, pool: np.ndarray, k: int, samples: np.ndarray, beta: float,
           rng: np.random.Generator) -> np.ndarray:
    """Indices (k,) into ``pool`` chosen by the named search."""
    if len(pool) < k:
        raise ValueError(f"need at least {k} candidates, got {len(pool)}")
    if len(pool) == k:
        return np.arange(k)
    if search == "exhaustive":
        return select_exhaustive(pool, k, samples, beta)
    if search == "greedy":
        return select_greedy(pool, k, samples, beta)
    if search == "medoids":
        return select_medoids(pool, k, rng)
    raise ValueError(f"search must be one of {SEARCHES}, not {search!r}")
