"""``cmaes-kmeans``: the authors' released CMA-ES-IG: k-means centroids of CMA-ES samples.

D (200) samples of CMA-ES's distribution are clipped to the box and clustered into |Q|
groups; the centroids are shown (nearest distinct candidate rows in discrete mode) and
CMA-ES is told the features shown. No information gain is computed.
"""

from __future__ import annotations

import numpy as np

from rankapp.learning.samplers.cmaes import CMASampler


def _squared_distances_to(x: np.ndarray, centre: np.ndarray, out: np.ndarray) -> np.ndarray:
    """|x_i - centre|^2 for each row of ``x`` (n, d), through ``out`` (n, d)."""
    np.subtract(x, centre, out=out)
    np.multiply(out, out, out=out)
    return out.sum(axis=1)


def _cluster_means(x: np.ndarray, label: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Mean of the rows of each label (the old centre where a cluster is empty), exactly as
    ``x[label == j].mean(axis=0)``: the rows grouped by one stable sort, each group summed
    by the same reduction, without mean()'s overhead."""
    grouped = x[np.argsort(label, kind="stable")]
    counts = np.bincount(label, minlength=len(c))
    new = c.copy()
    start = 0
    for j, count in enumerate(counts.tolist()):
        if count:
            new[j] = np.add.reduce(grouped[start:start + count], axis=0) / count
            start += count
    return new


def kmeans(x: np.ndarray, k: int, rng: np.random.Generator, iterations: int = 20) -> np.ndarray:
    """k-means centroids (k, d) of ``x`` (n, d): k-means++ seeding, Lloyd iterations."""
    x = np.asarray(x, float)
    out = np.empty_like(x)
    centres = [x[int(rng.integers(len(x)))]]
    d2 = _squared_distances_to(x, centres[0], out)  # to the nearest centre so far
    for j in range(1, k):
        if j > 1:  # only the newest centre's distances are new
            np.minimum(d2, _squared_distances_to(x, centres[-1], out), out=d2)
        total = d2.sum()
        idx = int(rng.choice(len(x), p=d2 / total)) if total > 0 else int(rng.integers(len(x)))
        centres.append(x[idx])
    c = np.array(centres)
    previous = None
    for _ in range(iterations):
        # nearest centre by |c|^2 - 2 x.c (|x|^2 is the same for every centre): one product
        # instead of n k d differences
        label = np.argmin(np.einsum("ij,ij->i", c, c) - 2.0 * (x @ c.T), axis=1)
        if previous is not None and np.array_equal(label, previous):
            break  # c is already these clusters' means: the next ones would equal it
        previous = label
        new = _cluster_means(x, label, c)
        if np.all(np.abs(new - c) <= 1e-8 + 1e-5 * np.abs(c)):  # np.allclose, minus its overhead
            break
        c = new
    return c


class CMAESKMeansSampler(CMASampler):

    def propose(self) -> tuple[np.ndarray, np.ndarray | None]:
        ctx = self.ctx
        pts = self.cma.sample_in_box(ctx.config.n_candidates, ctx.config.box,
                                     budget=ctx.config.box_budget)
        centres = kmeans(pts, ctx.query_size, ctx.rng)
        if ctx.discrete:
            return self.realise(centres)
        _, first = np.unique(centres, axis=0, return_index=True)
        if len(first) < ctx.query_size:  # degenerate clusters: top up with distinct samples
            feats, _ = self.pad_pool(self.pool(np.vstack([centres[np.sort(first)], pts]))[0],
                                     None)
            return feats[: ctx.query_size], None
        return centres, None
