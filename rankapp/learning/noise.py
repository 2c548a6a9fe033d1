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

from rankapp.learning.choice import ranking_log_prob

#: The scales the posterior is kept on: 0.1 .. 100, log-uniform prior.
SCALES: np.ndarray = np.logspace(-1.0, 2.0, 31)


class RationalityEstimate:
    """Posterior of the utility scale ``s`` from how well the learner predicted each ranking.

    Each told query is scored with the reward direction the learner held when it asked it
    (prequential: a ranking never judges the estimate it helped to make, which would always
    look consistent in high dimension). ``window`` keeps only the last rankings, so the
    estimate follows the learner as its direction improves.
    """

    def __init__(self, scales: np.ndarray = SCALES, window: int = 10) -> None:
        self.scales = np.asarray(scales, dtype=float)
        self.window = int(window)
        #: each (S,): log predictive probability of one told ranking under every scale (the
        #: last ``window`` rankings: older ones are never read again)
        self._predictive: list[np.ndarray] = []
        #: each (S,): the same, averaged over the reference users' rankings of that query
        self._reference: list[np.ndarray] = []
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
        self._predictive.append(self._log_predictive(x[np.asarray(ranking, dtype=np.intp)],
                                                     directions))
        if reference is not None:
            ref = np.atleast_2d(reference)
            order = np.argsort(-(ref @ x.T), axis=1, kind="stable")  # (K, n) best first
            # the K rankings are few distinct ones: each is scored once, then each user's
            # (found by their base-n codes, which sort as the rows do: np.unique(axis=0)
            # sorts a structured copy, several times slower)
            codes = order @ (len(x) ** np.arange(order.shape[1] - 1, -1, -1))
            _, first, which = np.unique(codes, return_index=True, return_inverse=True)
            uniq = order[first]
            scored = self._log_predictive(x[uniq], directions)  # (S, distinct rankings)
            self._reference.append(scored[:, which.reshape(-1)].mean(axis=1))
        self._rounds += 1
        if self.window > 0:  # log_posterior reads only the last window
            for kept in (self._predictive, self._reference):
                del kept[: -self.window]

    def _log_predictive(self, ordered: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """log mean_m p(ranking | s * direction_m) for every scale s: ``ordered`` (n, d) one
        ranked query -> (S,), or (K, n, d) K of them -> (S, K)."""
        x = np.asarray(ordered, float)
        rewards = np.matmul(x, np.atleast_2d(directions).T)  # (..., n, M)
        rewards = np.moveaxis(rewards, -2, 0)  # items first: (n, ..., M)
        u = self.scales.reshape((1, -1) + (1,) * (rewards.ndim - 1)) * rewards[:, None]
        ll = ranking_log_prob(u, axis=0)  # (S, ..., M)
        top = ll.max(axis=-1, keepdims=True)
        return np.log(np.exp(ll - top).mean(axis=-1)) + top[..., 0]

    @property
    def rounds(self) -> int:
        return self._rounds

    def log_posterior(self, reference: bool = False) -> np.ndarray:
        """Normalised log posterior over :attr:`scales` (log-uniform prior); ``reference``:
        the one the reference users' rankings give."""
        recent = (self._reference if reference else self._predictive)[-self.window:]
        if not recent:
            return np.full(len(self.scales), -np.log(len(self.scales)))
        lp = np.stack(recent, axis=1).sum(axis=1)  # (S, T) summed over the recent rankings
        return lp - (lp.max() + np.log(np.exp(lp - lp.max()).sum()))

    def scale(self, reference: bool = False) -> float:
        """Posterior geometric mean of ``s`` (the grid's centre, 3.2, before any ranking)."""
        p = np.exp(self.log_posterior(reference))
        return float(np.exp(p @ np.log(self.scales)))

    def consistency(self) -> float:
        """The user's scale over the reference users' (1 before any reference): about 1 or
        more for a user as consistent as the belief assumes, however uncertain the belief
        still is; well below 1 for a noisier one."""
        if not self._reference:
            return 1.0
        return self.scale() / self.scale(reference=True)
