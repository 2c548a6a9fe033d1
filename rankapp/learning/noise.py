"""How consistent the user is: a running estimate of the rationality behind their rankings.

People are not argmax rankers. Under Plackett-Luce, a ranking of items whose utilities
``s * w·x`` differ by much less than 1 is close to a coin flip, so how far apart the shown
items must be to teach anything depends on the user's scale ``s`` (rationality times |w|).
:class:`RationalityEstimate` keeps every told query (best first) and gives the posterior of
``s`` on a log grid, with the reward direction fixed at the learner's current estimate
(a plug-in: the grid posterior costs a few hundred exps per query, nothing next to the
belief). Rankings that the estimated direction explains well give a high ``s``; rankings
it explains badly, whether because the user is noisy or because the direction is still
wrong, a low one, and both call for queries whose items differ more.
"""

from __future__ import annotations

import numpy as np

from rankapp.learning.workspace import workspace32

#: The scales the posterior is kept on: 0.1 .. 100, log-uniform prior.
SCALES: np.ndarray = np.logspace(-1.0, 2.0, 31)


#: Exponents are floored here in single precision: e^-80 is still a normal float32 (exps of
#: denormals are slow), and next to the 1 they are added to it is nothing.
_FLOOR = np.float32(-80.0)


def _distinct(codes: list[int]) -> tuple[list[int], list[int]]:
    """As ``np.unique(codes, return_index=True, return_inverse=True)[1:]`` for a few small
    integers: the first place of each distinct code (in the codes' order) and each code's
    position among them."""
    first: dict[int, int] = {}
    for i, c in enumerate(codes):
        first.setdefault(c, i)
    rank = {c: j for j, c in enumerate(sorted(first))}
    return [first[c] for c in sorted(first)], [rank[c] for c in codes]


class RationalityEstimate:
    """Posterior of the utility scale ``s`` from how well the learner predicted each ranking.

    Each told query is scored with the reward direction the learner held when it asked it
    (prequential: a ranking never judges the estimate it helped to make, which would always
    look consistent in high dimension). ``window`` keeps only the last rankings, so the
    estimate follows the learner as its direction improves.
    """

    def __init__(self, scales: np.ndarray = SCALES, window: int = 10,
                 per_reference: bool = False) -> None:
        self.scales = np.asarray(scales, dtype=float)
        self.window = int(window)
        #: keep every reference user's score, not only their mean (:meth:`reference_scales`)
        self.per_reference = bool(per_reference)
        #: each (S,): log predictive probability of one told ranking under every scale (the
        #: last ``window`` rankings: older ones are never read again)
        self._predictive: list[np.ndarray] = []
        #: each (S,): the same, averaged over the reference users' rankings of that query
        self._reference: list[np.ndarray] = []
        #: each (S, K): every reference user's own score of that query (the K columns of one
        #: round are K independent draws of what a consistent user's ranking scores)
        self._reference_each: list[np.ndarray] = []
        self._rounds = 0

    def observe(self, features: np.ndarray, ranking: np.ndarray, directions: np.ndarray | None,
                reference: np.ndarray | None = None) -> None:
        """Store one told query's rewards under ``directions`` (M, d), unit reward directions
        drawn from the belief when it was asked, in the user's order (``ranking``: row
        indices of ``features``, best first); None skips it. ``reference`` (K, d), more
        belief draws, are K consistent users whose rankings (by their own direction) are
        scored the same way: what the estimate would read from a user the belief describes
        exactly, at the belief's current spread."""
        if directions is None:
            return
        x = np.asarray(features, float)
        ordered = x[np.asarray(ranking, dtype=np.intp)]
        if reference is None:
            self._predictive.append(self._log_predictive(ordered, directions))
        else:
            ref = np.atleast_2d(reference)
            order = np.argsort(-(ref @ x.T), axis=1, kind="stable")  # (K, n) best first
            # the K rankings are few distinct ones: each is scored once, then each user's
            # (found by their base-n codes, which sort as the rows do: np.unique(axis=0)
            # sorts a structured copy, several times slower)
            codes = (order @ (len(x) ** np.arange(order.shape[1] - 1, -1, -1))).tolist()
            first, which = _distinct(codes)
            # the user's ranking and the distinct ones in one batch: (S, 1 + distinct)
            scored = self._log_predictive(np.concatenate([ordered[None], x[order[first]]]),
                                          directions)
            each = scored[:, 1 + np.array(which)]
            self._predictive.append(scored[:, 0].copy())
            self._reference.append(each.mean(axis=1))
            if self.__dict__.get("per_reference"):
                self._each().append(each)
        self._rounds += 1
        if self.window > 0:  # log_posterior reads only the last window
            for kept in (self._predictive, self._reference, self._each()):
                del kept[: -self.window]

    def _each(self) -> list[np.ndarray]:
        """:attr:`_reference_each` (made empty for a learner pickled before it existed)."""
        each = self.__dict__.get("_reference_each")
        if each is None:
            each = self._reference_each = []
        return each

    def _log_predictive(self, ordered: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """log mean_m p(ranking | s * direction_m) for every scale s: ``ordered`` (n, d) one
        ranked query -> (S,), or (K, n, d) K of them -> (S, K).

        Single precision, safe for any utility: with M_k the largest of
        the utilities of items k..n-1, log p = sum_k (u_k - M_k) - log prod_k S_k, where
        S_k = sum_{j >= k} exp(u_j - M_k) lies in [1, n - k] and follows from S_{k+1} with one
        exp (of minus |u_k - M_{k+1}|). Since s > 0, M_k is s times the rewards' own suffix
        maximum: the maxima, the gaps and the linear term are found once for all scales.
        """
        x = np.asarray(ordered, float)
        n = x.shape[-2]
        rewards = x.reshape(-1, x.shape[-1]) @ np.atleast_2d(directions).T  # one product
        rewards = rewards.reshape(*x.shape[:-1], -1).swapaxes(-2, 0)  # (n, ..., M), a view
        shape = rewards.shape[1:]
        top = rewards[n - 1].copy()  # the rewards' suffix maximum
        lin = np.zeros(shape)  # sum_k (r_k - max_{j >= k} r_j), <= 0
        gaps, new_top = [], []
        for k in range(n - 2, -1, -1):
            gap = rewards[k] - top
            gaps.append(-np.abs(gap).astype(np.float32))
            new_top.append((gap >= 0.0).astype(np.float32))  # 1: item k is the largest left
            np.maximum(top, rewards[k], out=top)
            lin += rewards[k] - top
        s = self.scales.astype(np.float32).reshape((-1,) + (1,) * len(shape))
        # reused buffers (fresh ones of this size cost more in page faults than the work)
        full = (len(self.scales), *shape)
        suffix, product = workspace32("noise_suffix", *full), workspace32("noise_product", *full)
        e, blend = workspace32("noise_exp", *full), workspace32("noise_blend", *full)
        # S_{n-1} = 1, so S_{n-2} = 1 + e whichever item is the larger (the blend below
        # gives exactly that: 1 e = e, and (e + 1) - (1 + e) = 0), and the product is S_{n-2}
        if gaps:
            np.exp(np.multiply(s, gaps[0], out=e), out=e)
            np.add(e, 1.0, out=suffix)
            np.copyto(product, suffix)
        else:  # one item: p = 1
            suffix.fill(1.0)
            product.fill(1.0)
        for gap, is_top in zip(gaps[1:], new_top[1:], strict=True):
            np.exp(np.multiply(s, gap, out=e), out=e)  # exp(-s |u_k - M_{k+1}|)
            # S_k = 1 + S_{k+1} e where item k is the new maximum, else S_{k+1} + e: both,
            # then a blend by the 0/1 mask (a masked copy costs 5x more here)
            np.multiply(suffix, e, out=blend)
            blend += 1.0
            suffix += e
            blend -= suffix
            blend *= is_top
            suffix += blend
            product *= suffix
        ll = np.log(product, out=product)
        np.multiply(s, lin.astype(np.float32), out=e)
        ll = np.subtract(e, ll, out=ll)  # (S, ..., M)
        peak = ll.max(axis=-1, keepdims=True)
        ll -= peak
        np.maximum(ll, _FLOOR, out=ll)  # beside the largest term (1)
        mean = np.exp(ll, out=ll).mean(axis=-1, dtype=np.float64)
        return np.log(mean) + peak[..., 0]

    @property
    def rounds(self) -> int:
        return self._rounds

    def _kept(self) -> tuple[dict[bool, float], dict[bool | str, np.ndarray]]:
        """The scales and log posteriors read from the told rankings, kept until the next
        one (a cmaes-ig round reads the scales four times and the posteriors up to four)."""
        stamp = (self._rounds, len(self._predictive), len(self._reference), self.window)
        cached = self.__dict__.get("_scale_cache")
        if cached is None or len(cached) != 3 or cached[0] != stamp:  # (3: older pickles)
            cached = self._scale_cache = (stamp, {}, {})
        return cached[1], cached[2]

    def log_posterior(self, reference: bool = False) -> np.ndarray:
        """Normalised log posterior over :attr:`scales` (log-uniform prior); ``reference``:
        the one the reference users' rankings give. Read-only (kept until the next
        ranking)."""
        kept = self._kept()[1]
        if reference not in kept:
            recent = (self._reference if reference else self._predictive)[-self.window:]
            if not recent:
                lp = np.full(len(self.scales), -np.log(len(self.scales)))
            else:
                lp = np.stack(recent, axis=1).sum(axis=1)  # (S, T) summed over the rankings
                top = lp.max()
                lp = lp - (top + np.log(np.exp(lp - top).sum()))
            lp.setflags(write=False)
            kept[reference] = lp
        return kept[reference]

    def scale(self, reference: bool = False) -> float:
        """Posterior geometric mean of ``s`` (the grid's centre, 3.2, before any ranking)."""
        kept = self._kept()[0]
        if reference not in kept:
            p = np.exp(self.log_posterior(reference))
            kept[reference] = float(np.exp(p @ np.log(self.scales)))
        return kept[reference]

    def reference_scales(self) -> np.ndarray:
        """Every reference user's own scale (K,), sorted: the posterior geometric mean of s
        from that user's column of the window's scores, as :meth:`scale` reads the user's
        (kept only with ``per_reference``).
        Under the hypothesis that the user is as consistent as the belief's draws, the
        user's scale is one more draw of this distribution, so its low end is how low a
        consistent user reads by chance. Empty before any reference (and without
        ``per_reference``). Read-only."""
        kept = self._kept()[1]
        if "each" not in kept:
            recent = self._each()[-self.window:]
            if not recent:
                out = np.empty(0)
            else:
                lp = np.sum(recent, axis=0)  # (S, K) summed over the rankings
                lp = np.exp(lp - lp.max(axis=0))
                lp /= lp.sum(axis=0)
                out = np.sort(np.exp(np.log(self.scales) @ lp))
            out.setflags(write=False)
            kept["each"] = out
        return kept["each"]

    def floor_consistency(self, rank: int) -> float:
        """The user's scale over the ``rank``-th lowest of the reference users' own scales
        (:meth:`reference_scales`; 1 is the lowest): below 1 only for a user who reads
        less consistent than all but ``rank - 1`` of K consistent users do by chance, so
        about rank / (K + 1) of a consistent user's rounds, where :meth:`consistency` (the
        ratio to the reference users' pooled scale, their middle) is below 1 in about
        half. 1 before any reference (and with fewer than ``rank`` reference users)."""
        ref = self.reference_scales()
        if len(ref) < rank or rank < 1:
            return 1.0
        return self.scale() / float(ref[rank - 1])

    def inconsistency_probability(self) -> float:
        """P(s < s_ref): the posterior probability that the user ranks less consistently than
        the reference users (the two posteriors taken as independent; ties count half).
        0.5 before any reference; near 0.5 whenever the rankings say little either way."""
        if not self._reference:
            return 0.5
        user = np.exp(self.log_posterior())
        ref = np.exp(self.log_posterior(reference=True))
        above = 1.0 - np.cumsum(ref)  # P(s_ref > scales[i])
        return float(user @ above + 0.5 * (user @ ref))

    def consistency(self) -> float:
        """The user's scale over the reference users' (1 before any reference): about 1 or
        more for a user as consistent as the belief assumes, however uncertain the belief
        still is; well below 1 for a noisier one."""
        if not self._reference:
            return 1.0
        return self.scale() / self.scale(reference=True)
