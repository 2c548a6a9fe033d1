"""Beliefs over the reward weights w: particles in the unit ball with a Plackett-Luce update.

* :class:`SMCBelief` (the default): sequential Monte Carlo. Importance weights are updated
  with each ranking; when the effective sample size falls below ``N * resample_below`` the
  particles are resampled (systematic) and moved by random-walk Metropolis steps on the unit
  ball that replay every stored ranking, so it stays a faithful posterior over many rounds.
* :class:`ImportanceBelief` (the paper preset): fixed particles uniform in the ball with
  importance weights and no resampling; it collapses in high dimension, as the authors' does.
"""

from __future__ import annotations

import copy

import numpy as np

from rankapp.learning.choice import ranking_log_prob, top_choice_log_prob
from rankapp.learning.gradient_moves import GradientMoves
from rankapp.learning.normals import standard_normal32
from rankapp.learning.rowwise import einsum_norms, squared_norms
from rankapp.learning.workspace import workspace, workspace32

LIKELIHOODS: tuple[str, ...] = ("ranking", "top")
#: SMCBelief's Metropolis kernels: random-walk ("rwm"), independence proposals fitted to the
#: particles followed by random-walk moves ("imh"), Metropolis-adjusted Langevin, or
#: Hamiltonian trajectories that reflect off the unit sphere ("hmc").
MOVE_KERNELS: tuple[str, ...] = ("rwm", "imh", "mala", "hmc")
#: where SMCBelief's random walk moves: all of R^d ("full"), or the span of the stored
#: queries' item differences with the rest of w drawn exactly ("span", see
#: :meth:`SMCBelief._move_in_span`).
MOVE_SPACES: tuple[str, ...] = ("full", "span")


def uniform_ball(n: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points uniform in the unit ball of R^dim."""
    x = rng.standard_normal((n, dim))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    return x * rng.random((n, 1)) ** (1.0 / dim)


def _span_log_prior(sq: np.ndarray, c32: np.float32) -> np.ndarray:
    """The span moves' log prior c log(1 - |w|^2) from squared norms ``sq`` (single
    precision): -inf on the sphere and (by rounding) beyond it."""
    with np.errstate(divide="ignore"):
        out = np.log1p(-np.minimum(sq, 1.0))
    out *= c32
    return out


def systematic_resample(weights: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` indices drawn by systematic resampling from normalised ``weights``."""
    cdf = np.cumsum(weights)
    cdf[-1] = 1.0
    positions = (rng.random() + np.arange(n)) / n
    return np.searchsorted(cdf, positions, side="left")


def _covariance(x: np.ndarray) -> np.ndarray:
    """The sample covariance of the rows of ``x`` (N, k), with 1e-9 on the diagonal."""
    return _moments(x)[2]


def _moments(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mean of the rows of ``x`` (N, k) float64, the rows centred on it (the workspace
    buffer "centred": use it before the next call) and :func:`_covariance`."""
    mean = x.mean(axis=0)
    centred = np.subtract(x, mean, out=workspace("centred", *x.shape))
    return mean, centred, centred.T @ centred / (len(x) - 1) + 1e-9 * np.eye(x.shape[1])


def _normalise(log_w: np.ndarray) -> np.ndarray:
    w = np.exp(log_w - log_w.max())
    return w / w.sum()


class _ParticleBelief:
    """Shared parts: weighted particles, likelihood of stored queries, summaries."""

    def __init__(self, dim: int, n_particles: int, beta: float, likelihood: str,
                 rng: np.random.Generator) -> None:
        if likelihood not in LIKELIHOODS:
            raise ValueError(f"likelihood must be one of {LIKELIHOODS}, not {likelihood!r}")
        self.dim = int(dim)
        self.beta = float(beta)
        self.likelihood = likelihood
        self.rng = rng
        self.particles = uniform_ball(n_particles, dim, rng)
        self.log_weights = np.zeros(n_particles)
        self._ordered: list[np.ndarray] = []  # each (n, d): a told query, best first

    @property
    def n_particles(self) -> int:
        return len(self.particles)

    @property
    def weights(self) -> np.ndarray:
        """Normalised importance weights, shape (N,), read-only (kept until the weights
        change: ask and tell read them several times)."""
        cached = getattr(self, "_weights", None)
        if cached is None or cached[0] is not self.log_weights:
            w = _normalise(self.log_weights)
            w.setflags(write=False)
            cached = self._weights = (self.log_weights, w)
        return cached[1]

    @property
    def ess(self) -> float:
        """Effective sample size 1 / sum(w_i^2) of the normalised weights."""
        w = self.weights
        return float(1.0 / np.sum(w * w))

    def mean(self) -> np.ndarray:
        """Posterior mean of w, shape (d,)."""
        return self.weights @ self.particles

    def sample(self, m: int, rng: np.random.Generator | None = None) -> np.ndarray:
        """``m`` equally weighted draws from the belief (systematic resampling), (m, d)."""
        idx = systematic_resample(self.weights, m, rng or self.rng)
        return np.take(self.particles, idx, axis=0)  # (np.take: 2-3x the fancy index's speed)

    def utility_samples(self, m: int, rng: np.random.Generator | None = None) -> np.ndarray:
        """``m`` draws of beta * w, (m, d): the utility of x under draw j is ``x @ draws[j]``."""
        return self.beta * self.sample(m, rng)

    def _loglik(self, w: np.ndarray, items: np.ndarray, t: int) -> np.ndarray:
        """Log-likelihood of ``t`` told queries for each w (N, d); ``items`` (n * t, d) holds
        them item-major: rows k*t .. k*t + t - 1 are the k-th ranked items."""
        u = (self.beta * (items @ w.T)).reshape(-1, t, len(w))  # (n, t, N)
        ll = (ranking_log_prob(u, axis=0) if self.likelihood == "ranking"
              else top_choice_log_prob(u, axis=0))
        return ll.sum(axis=0)

    #: derived arrays kept between calls, never pickled nor deep-copied (made again on need)
    _CACHES: tuple[str, ...] = ("_history_cache", "_stored_cache")

    def __getstate__(self) -> dict[str, object]:
        return {k: v for k, v in self.__dict__.items() if k not in self._CACHES}

    def _stored_rankings(self, history: np.ndarray, t: int) -> _StoredRankings:
        """What the Metropolis moves score proposals with: ``.loglik(w)`` of all ``t`` told
        queries (``history`` as :meth:`_history`), for any batch of particles in the prior.
        Kept for the next call with the same history array and beta (a tempering round's
        replay and its second move phase read the same)."""
        kept = self.__dict__.get("_stored_cache")
        key = (self.beta, self.likelihood, t)
        if kept is not None and kept[0] is history and kept[1] == key:
            return kept[2]
        stored = _StoredRankings(history, t, self.beta, self.likelihood)
        self._stored_cache = (history, key, stored)
        return stored

    def _history(self) -> np.ndarray:
        """All told queries, item-major (n * T, d), for :meth:`_loglik`: read-only, kept
        until the next ranking, which is appended to it (a copy, not a restack of all)."""
        ordered = self._ordered
        t = len(ordered)
        kept = self.__dict__.get("_history_cache")  # (T, last query, (n * T, d) array)
        if kept is not None and kept[0] == t and kept[1] is ordered[-1]:
            return kept[2]
        if kept is not None and kept[0] == t - 1 and t > 1 and kept[1] is ordered[-2]:
            n = len(ordered[-1])
            item_major = np.concatenate([kept[2].reshape(n, t - 1, -1), ordered[-1][:, None]],
                                        axis=1)
        else:
            item_major = np.ascontiguousarray(np.stack(ordered).transpose(1, 0, 2))
        history = item_major.reshape(-1, self.dim)
        history.setflags(write=False)
        self._history_cache = (t, ordered[-1], history)
        return history

    def update(self, features: np.ndarray, ranking: np.ndarray) -> None:
        """Bayes update with one ranking (row indices of ``features``, best first)."""
        self._reweight(features, ranking)

    def set_beta(self, beta: float) -> None:
        """Read every stored ranking at rationality ``beta`` from now on: the particles are
        reweighted by the change in their likelihood (one replay of the history)."""
        beta = float(beta)
        if beta == self.beta or not self._ordered:
            self.beta = beta
            return
        history, t = self._history(), len(self._ordered)
        old = self._kept_loglik(history, t)
        self.beta = beta
        new = self._replay(history, t)
        self.log_weights = self.log_weights + (new - old)
        self.log_weights -= self.log_weights.max()
        self._replayed(new)

    def _kept_loglik(self, history: np.ndarray, t: int) -> np.ndarray:
        """Each particle's log-likelihood of the stored rankings at the current beta."""
        return self._replay(history, t)

    def _replay(self, history: np.ndarray, t: int) -> np.ndarray:
        """Each particle's log-likelihood of the stored rankings, computed afresh."""
        return self._stored_rankings(history, t).loglik(self.particles)

    def _replayed(self, ll: np.ndarray) -> None:
        """Hook: the particles' log-likelihood of every stored ranking was recomputed."""

    def _reweight(self, features: np.ndarray, ranking: np.ndarray) -> np.ndarray:
        """Store the ranking and reweight by it; returns each particle's log-likelihood."""
        ordered = np.asarray(features, dtype=float)[np.asarray(ranking, dtype=np.intp)]
        self._ordered.append(ordered)
        ll = self._loglik(self.particles, ordered, 1)
        log_weights = self.log_weights + ll
        log_weights -= log_weights.max()
        self.log_weights = log_weights  # a new array: the cached weights no longer match
        return ll


class ImportanceBelief(_ParticleBelief):
    """Fixed particles uniform in the ball, importance weights, no resampling (paper preset)."""

    def __init__(self, dim: int, n_particles: int = 5000, beta: float = 10.0,
                 likelihood: str = "top", rng: np.random.Generator | None = None) -> None:
        super().__init__(dim, n_particles, beta, likelihood, rng or np.random.default_rng())


class SMCBelief(GradientMoves, _ParticleBelief):
    """Sequential Monte Carlo: reweight, resample when ESS < N * ``resample_below``, move.

    The moves are random-walk Metropolis steps on the unit ball (the uniform prior) whose
    target is the full posterior of every stored ranking. Steps follow the particles'
    covariance (scaled 2.38^2/d, adapted toward 20-40 % acceptance): each phase draws one
    symmetric set of 2N Gaussian steps and every move gives each particle a random one of
    them, which is a valid symmetric proposal at a fraction of the cost of fresh normals.
    A phase makes ``max(n_moves, min(max_moves, move_budget // (rounds + 10)))`` moves, a
    move costing about ``rounds + 10`` replays of one query: many moves while they are
    cheap, ``n_moves`` at the last round. While the told queries' item differences span
    fewer than d dimensions (``move_space="span"``, the default), the walk moves only the
    coordinates in their span and draws the rest of w exactly (:meth:`_move_in_span`).
    ``move_kernel="imh"`` makes each phase ``imh_moves`` independence moves, proposals drawn
    from a Gaussian fitted to the particles (:meth:`_move_independent`), then ``imh_walk``
    random-walk moves, whatever the round: measured to forget its start 2-3x faster per CPU
    ms than the random walk (docs/learning.md, "Independence moves").
    ``last_acceptance`` is the last phase's mean acceptance rate. The moves run in single
    precision (any particle whose utilities leave its range rescored in double; all of them
    in double when the stored queries' utilities could leave double's unshifted range), and
    each particle's log-likelihood of the stored rankings is kept from round to round rather
    than recomputed. ``move_kernel="mala"``
    makes Metropolis-adjusted Langevin moves instead (:meth:`_move_mala`; random-walk ones
    where the stored queries' relative utilities leave exp's range): measured to mix less
    per CPU ms than the random walk at rounds 1-10 (docs/learning.md, "MALA moves").
    ``move_kernel="hmc"`` makes Hamiltonian trajectories that reflect off the unit sphere
    (:meth:`_move_hmc`), a phase making as many as it would random-walk moves: measured to
    mix the linear directions 2-3x faster per CPU ms but |w| slower, and no cheaper per
    phase (docs/learning.md, "Reflective Hamiltonian moves").
    """

    def __init__(self, dim: int, n_particles: int = 1000, beta: float = 10.0,
                 likelihood: str = "ranking", rng: np.random.Generator | None = None,
                 n_moves: int = 8, resample_below: float = 0.5, move_budget: int = 0,
                 max_moves: int = 40, move_kernel: str = "rwm", hmc_steps: int = 4,
                 hmc_radial: int = 1, move_space: str = "span", imh_moves: int = 2,
                 imh_walk: int = 6) -> None:
        super().__init__(dim, n_particles, beta, likelihood, rng or np.random.default_rng())
        if move_kernel not in MOVE_KERNELS:
            raise ValueError(f"move_kernel must be one of {MOVE_KERNELS}, not {move_kernel!r}")
        if move_space not in MOVE_SPACES:
            raise ValueError(f"move_space must be one of {MOVE_SPACES}, not {move_space!r}")
        self.move_kernel, self.move_space = move_kernel, move_space
        if hmc_steps < 1 or hmc_radial < 0:
            raise ValueError(f"hmc_steps must be >= 1 and hmc_radial >= 0, not {hmc_steps} "
                             f"and {hmc_radial}")
        self.hmc_steps, self.hmc_radial = int(hmc_steps), int(hmc_radial)
        if imh_moves < 0 or imh_walk < 0:
            raise ValueError(f"imh_moves and imh_walk must be >= 0, not {imh_moves} and "
                             f"{imh_walk}")
        self.imh_moves, self.imh_walk = int(imh_moves), int(imh_walk)
        #: MALA's step, relative to 1.65 d^(-1/6) (adapted toward 45-70 % acceptance)
        self.mala_scale = 1.0
        #: HMC's leapfrog step, relative to ``hmc_step`` d^(-1/4) (adapted toward
        #: ``hmc_acceptance``)
        self.hmc_scale = 1.0
        #: the radial moves' step in log |w|, relative to 1.5 / d (adapted toward 30-60 %)
        self.radial_scale = 1.0
        self.n_moves = int(n_moves)
        self.move_budget = int(move_budget)
        self.max_moves = int(max_moves)
        self.resample_below = float(resample_below)
        self.scale = 1.0
        self.last_acceptance = float("nan")
        self.resamples = 0
        #: each particle's log-likelihood of every stored ranking (kept, not recomputed)
        self._ll = np.zeros(n_particles)

    def _kept_loglik(self, history: np.ndarray, t: int) -> np.ndarray:
        return self._ll  # kept from round to round: no replay

    def _replay(self, history: np.ndarray, t: int) -> np.ndarray:
        stored = self._stored_rankings(history, t)
        if not stored.single:
            return stored.loglik(self.particles)
        # in single precision, as the moves score the particles
        return stored.loglik_single(self.particles.astype(np.float32)).astype(float)

    def _replayed(self, ll: np.ndarray) -> None:
        self._ll = ll
        if self.ess < self.resample_below * self.n_particles:
            self._resample_move()

    def update(self, features: np.ndarray, ranking: np.ndarray) -> None:
        self._ll = self._ll + self._reweight(features, ranking)
        if self.ess < self.resample_below * self.n_particles:
            self._resample_move()

    def _resample_move(self) -> None:
        n, d = self.n_particles, self.dim
        picked = systematic_resample(self.weights, n, self.rng)
        w, ll = np.take(self.particles, picked, axis=0), np.take(self._ll, picked)
        self.log_weights = np.zeros(n)
        self.resamples += 1
        if self.n_moves <= 0:
            self.particles, self._ll = w, ll
            return
        history, t = self._history(), len(self._ordered)
        # a move costs about (t + 10) query-replays: spend the budget, at least n_moves
        moves = max(self.n_moves, min(self.max_moves, self.move_budget // (t + 10)))
        stored = self._stored_rankings(history, t)
        independent = self.move_kernel == "imh" and stored.single
        if independent:  # every phase alike: the independence moves, then the walk's
            moves = self.imh_walk
        if self.move_kernel in ("rwm", "imh") and self.move_space == "span" and stored.single:
            span = stored.in_span()
            if span is not None:
                accepted = self._move_in_span(w, ll, *span, moves, independent)
                self.last_acceptance = accepted / max(moves + independent * self.imh_moves, 1)
                self.particles, self._ll = w, ll
                return
        if independent:  # (the walk's steps from the same covariance: still symmetric)
            moments = _moments(w)
            root = np.linalg.cholesky(moments[2])
            accepted = self._move_independent(w, ll, stored, self.imh_moves, root, moments)
            if moves:
                accepted += self._move_single(w, ll, stored, self._step_set(root, "steps"),
                                              moves)
            self.last_acceptance = accepted / max(moves + self.imh_moves, 1)
            self.particles, self._ll = w, ll
            return
        cov = _covariance(w)
        if self.move_kernel in ("mala", "hmc") and stored.incremental:  # (single: incremental)
            move = self._move_mala if self.move_kernel == "mala" else self._move_hmc
            self.last_acceptance = move(w, ll, stored, np.linalg.cholesky(cov), moves) / moves
            self.particles, self._ll = w, ll
            return
        steps = self._step_set(np.linalg.cholesky(cov), "steps")
        if stored.single:
            accepted = self._move_single(w, ll, stored, steps, moves)
        else:
            # (a reused double-precision copy: a fresh one is 512 kB of page faults)
            unit = workspace("steps64", 2 * n, d)
            np.copyto(unit, steps)
            accepted = self._move_double(w, ll, stored, unit, moves)
        self.last_acceptance = accepted / moves
        self.particles, self._ll = w, ll

    def _step_set(self, root: np.ndarray, name: str) -> np.ndarray:
        """The symmetric set of 2N random-walk steps (single precision, the workspace
        buffer ``name``: 256 kB fresh would be page faults): N draws of N(0, 2.38^2 / k
        ``root @ root.T``), k = len(root) (``root``: the covariance's Cholesky factor), and
        their negatives."""
        n, k = self.n_particles, len(root)
        root_t = (root.T * (2.38 / np.sqrt(k))).astype(np.float32)
        steps = workspace32(name, 2 * n, k)
        np.matmul(standard_normal32(self.rng, n * k).reshape(n, k), root_t, out=steps[:n])
        np.negative(steps[:n], out=steps[n:])
        return steps

    def _adapt(self, rate: float) -> bool:
        """Scale the steps toward 20-40 % acceptance; True when the scale changed."""
        if rate < 0.2:
            self.scale *= 0.8
        elif rate > 0.4:
            self.scale *= 1.25
        else:
            return False
        return True

    def _move_single(self, w: np.ndarray, ll: np.ndarray, stored: _StoredRankings,
                     steps: np.ndarray, moves: int, outer: float = 0.0) -> float:
        """``moves`` Metropolis moves of particles ``w`` whose log-likelihoods are ``ll``
        (both updated in place) in single precision, every draw of the phase made at once;
        ``steps`` is the symmetric set. The prior is the unit ball times
        ``(1 - |w|^2) ** outer``. Returns the sum of the moves' acceptance rates."""
        n, d = w.shape
        picks = self.rng.integers(0, len(steps), (moves, n))
        log_u = self.rng.random((moves, n), dtype=np.float32)
        log_u += np.float32(1e-30)
        np.log(log_u, out=log_u)
        pos, ll32 = w.astype(np.float32), ll.astype(np.float32)
        unit = steps
        # (a reused buffer: a fresh 2N x k one is page faults)
        step = np.multiply(unit, np.float32(self.scale), out=workspace32("scaled_steps",
                                                                          *unit.shape))
        prop, inner = workspace32("prop", n, d), workspace32("inner", n, d)
        diff, accept = np.empty(n, dtype=np.float32), np.empty(n, dtype=bool)
        # with few stored rankings scoring every proposal is cheaper than picking out those
        # inside the ball first
        # inside first, too, where some utilities can leave single precision's range: the
        # proposals outside would be rescored in double for nothing
        pick_inside = stored.t * (stored.n - 1) >= 24 or not stored.exact32
        accepted = 0.0
        # (numpy's vecdot is slower than einsum on rows shorter than 32)
        norms = squared_norms if d >= 32 or not outer else einsum_norms
        if outer:  # the log prior, kept as the log-likelihood is (-inf on the sphere)
            c32 = np.float32(outer)
            lp32 = _span_log_prior(norms(pos), c32)
        # only proposals outside the ball can overflow; (1 - |w|^2) is 0 only on the sphere
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            for pick, lu in zip(picks, log_u, strict=True):
                # (the arrays' own take: np.take without its Python layer)
                step.take(pick, axis=0, out=prop, mode="clip")
                prop += pos
                sq = norms(prop)
                if outer or pick_inside:  # scored: the proposals where the prior is > 0
                    # (a 1-d mask's nonzero(): np.flatnonzero without its Python layers)
                    scored = (sq < 1.0 if outer else sq <= 1.0).nonzero()[0]
                    ll_prop = stored.loglik_single(
                        prop.take(scored, axis=0, mode="clip", out=inner[: len(scored)]))
                    gain = ll_prop - ll32[scored]
                    if outer:  # (on the sphere: -inf, or nan, never accepted)
                        lp_prop = _span_log_prior(sq[scored], c32)
                        gain -= lp32[scored]
                        gain += lp_prop
                    local = (lu[scored] < gain).nonzero()[0]
                    ll_take = ll_prop[local]
                    take = scored[local]
                    if outer:
                        lp32[take] = lp_prop[local]
                else:
                    ll_prop = stored.loglik_single(prop)
                    np.subtract(ll_prop, ll32, out=diff)
                    np.less(lu, diff, out=accept)
                    accept &= sq <= 1.0  # the prior: the unit ball
                    take = accept.nonzero()[0]
                    ll_take = ll_prop[take]
                # (np.take into a buffer: faster than the fancy-index gather)
                pos[take] = prop.take(take, axis=0, mode="clip", out=inner[: len(take)])
                ll32[take] = ll_take
                rate = len(take) / n
                accepted += rate
                if self._adapt(rate):
                    np.multiply(unit, np.float32(self.scale), out=step)
        ll[:] = ll32
        w[:] = pos
        return accepted

    def _move_independent(self, w: np.ndarray, ll: np.ndarray, stored: _StoredRankings,
                          moves: int, root: np.ndarray,
                          moments: tuple[np.ndarray, np.ndarray, np.ndarray],
                          outer: float = 0.0) -> float:
        """``moves`` independence Metropolis-Hastings moves of particles ``w`` whose
        log-likelihoods are ``ll`` (both updated in place, single precision; needs
        ``stored.single``): proposals from N(mu, Sigma), the particles' own mean and
        covariance (Chopin 2002; ``moments``: :func:`_moments` of ``w`` in double
        precision, ``root`` the covariance's Cholesky factor), accepted with probability
        min(1, pi(y) q(x) / (pi(x) q(y))). The prior is the unit ball times
        ``(1 - |w|^2) ** outer``. Returns the sum of the moves' acceptance rates.

        One set of N standard normal rows z is drawn per phase. At move k particle i is
        proposed mu + L S_k P_k z_(i + k mod N), L the Cholesky root of Sigma, P_k a random
        permutation of the coordinates and S_k random signs, both drawn afresh each move
        and folded into L (one d x d matrix). S_k P_k z is standard normal, and a particle
        is never proposed the same row twice in a phase, so each particle's proposal is
        independent of its current state: every particle's chain is an exact independence
        sampler, at the cost of one set of normals a phase, not one a move; no two
        particles are proposed the same point."""
        if moves <= 0:  # (imh_moves=0: none of the set-up)
            return 0.0
        n, d = w.shape
        mu, centred = moments[0], moments[1]
        # log q of the current positions, up to the constant every log q shares (by the
        # inverse root: np.linalg.solve of 1000 right-hand sides costs 20x more here)
        lq = einsum_norms(centred @ np.linalg.inv(root).T)
        lq *= -0.5
        lq32 = lq.astype(np.float32)
        pos, ll32, mu32 = w.astype(np.float32), ll.astype(np.float32), mu.astype(np.float32)
        pool = standard_normal32(self.rng, n * d, out=workspace32("imh_pool", n * d))
        pool = pool.reshape(n, d)
        norms = squared_norms if d >= 32 else einsum_norms
        pool_lq = norms(pool)
        pool_lq *= np.float32(-0.5)
        images, prop = workspace32("imh_images", n, d), workspace32("prop", n, d)
        inner, mixed = workspace32("inner", n, d), np.empty((d, d))
        if outer:  # the log prior, kept as the log-likelihood is (-inf on the sphere)
            c32 = np.float32(outer)
            lp32 = _span_log_prior(norms(pos), c32)
        accepted = 0.0
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            for k in range(moves):
                # column j of L times s_j acts on coordinate perm[j] of z: mixed z = L S P z
                signs = self.rng.integers(0, 2, d) * 2.0 - 1.0
                mixed[:, self.rng.permutation(d)] = root * signs
                np.matmul(pool, mixed.T.astype(np.float32), out=images)
                images += mu32
                shift = k % n  # particle i is proposed row i + k
                prop[: n - shift] = images[shift:]
                prop[n - shift:] = images[:shift]
                sq = norms(prop)
                scored = (sq < 1.0 if outer else sq <= 1.0).nonzero()[0]
                ll_prop = stored.loglik_single(
                    prop.take(scored, axis=0, mode="clip", out=inner[: len(scored)]))
                lq_prop = pool_lq[(scored + shift) % n]
                gain = ll_prop - ll32[scored]
                gain += lq32[scored]
                gain -= lq_prop
                if outer:  # (on the sphere: -inf, or nan, never accepted)
                    lp_prop = _span_log_prior(sq[scored], c32)
                    gain -= lp32[scored]
                    gain += lp_prop
                log_u = self.rng.random(len(scored), dtype=np.float32)
                log_u += np.float32(1e-30)
                local = (np.log(log_u, out=log_u) < gain).nonzero()[0]
                take = scored[local]
                pos[take] = prop.take(take, axis=0, mode="clip", out=inner[: len(take)])
                ll32[take] = ll_prop[local]
                lq32[take] = lq_prop[local]
                if outer:
                    lp32[take] = lp_prop[local]
                accepted += len(take) / n
        ll[:] = ll32
        w[:] = pos
        return accepted

    def _move_in_span(self, w: np.ndarray, ll: np.ndarray, basis: np.ndarray,
                      stored: _StoredRankings, moves: int, independent: bool = False) -> float:
        """Random-walk moves of particles ``w`` (updated in place, ``ll`` with them) in the
        span of the stored queries' item differences: ``basis`` (d, d) orthonormal, its
        first m columns holding that span (m < d), the rest orthogonal to it.

        The stored rankings see only a = basis[:, :m]^T w. Under the uniform ball, a has the
        marginal density L(a) (1 - |a|^2)^((d - m) / 2) and the rest of w is uniform in the
        ball of radius sqrt(1 - |a|^2) orthogonal to the span: the walk moves a (m
        coordinates, steps scaled 2.38^2 / m) and the rest is then drawn exactly, so the
        directions no ranking has reached mix at once. ``stored`` is in basis coordinates
        (:meth:`_StoredRankings.in_span`). ``independent``: ``imh_moves`` independence
        moves of a first (:meth:`_move_independent`). Returns the sum of the moves'
        acceptance rates."""
        n, d = w.shape
        m = stored.relative.shape[1]
        basis32 = basis.astype(np.float32)
        # every particle in basis coordinates (single precision, as the moves): the walk
        # moves the first m, the rest are drawn afresh
        coords = np.matmul(w.astype(np.float32), basis32, out=workspace32("coords", n, d))
        a = coords[:, :m]
        moments = _moments(a.astype(float))
        accepted, root = 0.0, np.linalg.cholesky(moments[2])
        if independent:
            accepted = self._move_independent(a, ll, stored, self.imh_moves, root, moments,
                                              outer=(d - m) / 2)
        if moves:
            steps = self._step_set(root, "span_steps")
            accepted += self._move_single(a, ll, stored, steps, moves, outer=(d - m) / 2)
        # the rest: uniform in the orthogonal ball of radius sqrt(1 - |a|^2), drawn in the
        # orthogonal complement's own coordinates
        rest = coords[:, m:]
        rest[:] = standard_normal32(self.rng, n * (d - m)).reshape(n, d - m)
        radius = np.sqrt(np.clip(1.0 - einsum_norms(a), 0.0, None))
        radius *= (self.rng.random(n) ** (1.0 / (d - m))).astype(np.float32)
        radius /= np.sqrt(einsum_norms(rest))
        rest *= radius[:, None]
        w[:] = coords @ basis32.T
        return accepted

    def _move_double(self, w: np.ndarray, ll: np.ndarray, stored: _StoredRankings,
                     steps: np.ndarray, moves: int) -> float:
        """As :meth:`_move_single` in double precision, one draw at a time, for stored
        queries whose utilities could leave single precision's range."""
        n, d = w.shape
        prop, inner = workspace("prop", n, d), workspace("inner", n * d)
        # the steps scaled once, again only when the scale changes (rarely: a few moves in
        # a thousand), not every move
        step = np.multiply(steps, self.scale, out=workspace("step64", *steps.shape))
        uniforms = workspace("uniforms", n)
        accepted = 0.0
        for _ in range(moves):
            # each particle proposes one step of the set, drawn afresh every move
            np.take(step, self.rng.integers(0, len(steps), n), axis=0, out=prop, mode="clip")
            prop += w
            inside = einsum_norms(prop) <= 1.0  # the prior: the unit ball
            log_u = np.log(self.rng.random(out=uniforms), out=uniforms)
            if inside.all():  # scored: the proposals inside the ball, the rest are rejected
                scored, ll_prop = None, stored.loglik(prop)
                accept = log_u < ll_prop - ll
            else:
                scored = np.flatnonzero(inside)
                ll_prop = stored.loglik(np.take(prop, scored, axis=0, mode="clip",
                                                out=inner[: len(scored) * d].reshape(-1, d)))
                accept = log_u[scored] < ll_prop - ll[scored]
            take = np.flatnonzero(accept)
            ll_take = ll_prop[take]
            if scored is not None:
                take = scored[take]
            # (np.take into a buffer: faster than the fancy-index gather)
            w[take] = np.take(prop, take, axis=0, mode="clip",
                              out=inner[: len(take) * d].reshape(-1, d))
            ll[take] = ll_take
            rate = len(take) / n
            accepted += rate
            if self._adapt(rate):
                np.multiply(steps, self.scale, out=step)
        return accepted


class _StoredRankings:
    """The told queries and the log-likelihood of all of them for a batch of w in the unit
    ball; ``history`` is item-major (see ``_ParticleBelief._loglik``).

    While ``beta * |x| * (n_items - 1)`` stays far from exp's range (|w| <= 1 here), the
    Plackett-Luce terms need no shift by the maximum: the chosen items' utilities sum to one
    product with w, and each query costs one exp per item and one log; otherwise the shifted,
    underflow-safe :func:`ranking_log_prob` is used.
    """

    def __init__(self, history: np.ndarray, t: int, beta: float, likelihood: str) -> None:
        self.t, self.n = t, len(history) // t
        n = self.n
        self.likelihood = likelihood
        self.scaled = beta * history  # (n_items * t, d)
        bound = beta * float(np.sqrt(einsum_norms(history).max()))
        self.unshifted = bound * max(n - 1, 1) < 600.0
        chosen = 1 if likelihood == "top" else n - 1  # items chosen while >= 2 remain
        self.chosen = self.scaled[: chosen * t].sum(axis=0)  # (d,)
        # utilities relative to each query's last item (exp 1, never computed): a ranking's
        # probability does not change when all its items' utilities shift alike
        last = self.scaled[(n - 1) * t:]
        self.relative = (self.scaled[: (n - 1) * t].reshape(n - 1, t, -1) - last).reshape(
            (n - 1) * t, -1)
        self.chosen_relative = self.relative[: chosen * t].sum(axis=0)
        spread = float(np.sqrt(einsum_norms(self.relative).max(initial=0.0)))
        self.incremental = self.unshifted and spread * max(n - 1, 1) < 600.0
        # single precision: the exps of relative utilities (|u| <= spread) stay inside its
        # range (3e38 = e^88) for every w in the ball while spread < 80 (``exact32``); up
        # to 120, the few w whose exps overflow (|w| cos(w, x_j - x_last) > 88 / spread)
        # are rescored in double. Suffix sums are >= 1 (the last item's 1).
        self.exact32 = spread < 80.0
        self.single = self.incremental and spread < 120.0
        # suffix sums are <= n e^spread: multiply ``group`` of them before each log
        self.group = int(min(max(n - 1, 1), max(1.0, 80.0 // (spread + np.log(n)))))
        # single precision, with the chosen items' sum as a last row: one product gives both
        self.relative32 = np.vstack([self.relative, self.chosen_relative]).astype(np.float32)

    def in_span(self) -> tuple[np.ndarray, _StoredRankings] | None:
        """An orthonormal basis (d, d) whose first m columns hold the items' differences
        (m < d), and these rankings in those m coordinates (for w = basis[:, :m] a: the same
        log-likelihood of a); None when they need all d. Needs ``incremental``."""
        d = self.relative.shape[1]
        # the moved coordinates: as many as there are differences (a basis of more than
        # their span is as exact), rounded up to a multiple of 8, as numpy's products are
        # no faster at widths between
        m = -(-max(len(self.relative), 1) // 8) * 8
        if m >= d:
            return None
        basis = np.linalg.qr(self.relative.T, mode="complete")[0]  # (d, d)
        span = copy.copy(self)
        span.relative = self.relative @ basis[:, :m]
        span.chosen_relative = self.chosen_relative @ basis[:, :m]
        span.relative32 = np.vstack([span.relative, span.chosen_relative]).astype(np.float32)
        span.scaled = span.chosen = None  # (not used while incremental)
        span._relative64 = None
        return basis, span

    def loglik(self, w: np.ndarray) -> np.ndarray:
        """Sum over the stored queries of log p(ranking | w) for each row of ``w`` (M, d)."""
        n, t, m = self.n, self.t, len(w)
        if self.incremental:
            return self._loglik_relative(w)
        u = np.matmul(self.scaled, w.T, out=workspace("utilities", n * t, m))
        u = u.reshape(n, t, m)  # item k of query j: u[k, j]
        if not self.unshifted:
            ll = (ranking_log_prob(u, axis=0) if self.likelihood == "ranking"
                  else top_choice_log_prob(u, axis=0))
            return ll.sum(axis=0)
        e = np.exp(u, out=u)
        if self.likelihood == "top":
            norm = e.sum(axis=0)  # (t, m)
        else:
            for k in range(n - 2, -1, -1):  # e[k] becomes the sum of items k..n-1
                e[k] += e[k + 1]
            norm = e[0]
            for k in range(1, n - 1):
                norm *= e[k]
        np.log(norm, out=norm)
        return w @ self.chosen - norm.sum(axis=0)

    def _loglik_relative(self, w: np.ndarray) -> np.ndarray:
        n, t, m = self.n, self.t, len(w)
        u = np.matmul(self.relative, w.T, out=workspace("utilities", (n - 1) * t, m))
        e = np.exp(u, out=u).reshape(n - 1, t, m)  # item k of query j: e[k, j]; e[n-1] = 1
        if self.likelihood == "top":
            norm = e.sum(axis=0)
            norm += 1.0
        else:
            e[n - 2] += 1.0
            norm = workspace("norm", t, m)
            np.copyto(norm, e[n - 2])
            for k in range(n - 3, -1, -1):  # e[k] becomes the sum of items k..n-1
                e[k] += e[k + 1]
                norm *= e[k]
        np.log(norm, out=norm)
        return w @ self.chosen_relative - norm.sum(axis=0)

    def loglik_single(self, w: np.ndarray) -> np.ndarray:
        """:meth:`loglik` in single precision for ``w`` (M, d) float32 (needs ``single``);
        rows whose exps overflow it (only possible without ``exact32``) in double."""
        if self.exact32:
            return self._loglik32(w)
        with np.errstate(over="ignore", invalid="ignore"):
            ll = self._loglik32(w)
            bad = np.flatnonzero(~np.isfinite(ll))
        if len(bad):
            ll[bad] = self.loglik(w[bad].astype(float))
        return ll

    def _loglik32(self, w: np.ndarray) -> np.ndarray:
        n, t, m = self.n, self.t, len(w)
        u = np.matmul(self.relative32, w.T, out=workspace32("utilities", (n - 1) * t + 1, m))
        lin = u[-1]  # the chosen items' utilities, summed
        e = np.exp(u[:-1], out=u[:-1]).reshape(n - 1, t, m)  # item k of query j: e[k, j]
        if self.likelihood == "top":  # (the last item's exp is 1)
            norm = e.sum(axis=0)
            norm += 1.0
            return lin - np.log(norm, out=norm).sum(axis=0)
        e[n - 2] += 1.0
        for k in range(n - 3, -1, -1):  # e[k] becomes the sum of items k..n-1
            e[k] += e[k + 1]
        g = self.group
        for first in range(0, n - 1, g):
            for k in range(first + 1, min(first + g, n - 1)):
                e[first] *= e[k]
        logs = np.log(e[::g], out=e[::g])
        return lin - logs.sum(axis=(0, 1))

    def loglik_grad(self, w: np.ndarray, rel: np.ndarray | None = None,
                    grad_rel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`loglik` (M,) and its gradient in w (M, d) for ``w`` (M, d), in single
        precision for float32 ``w`` (needs ``single``), else double (needs ``incremental``).
        ``rel``: the relative utilities' matrix (``relative32``, or in double precision
        ``relative`` with ``chosen_relative`` as a last row) in another frame, w's; both
        results are workspace buffers, valid until the next call. ``grad_rel``: the matrix
        whose rows the gradient is made of (default ``rel``); ``rel @ A`` gives the
        gradient times A in the same product.

        Query j's items relative to its last, r_k = beta (x_k - x_last) (r_last = 0), and
        e_k = exp(r_k . w): ll_j = sum_{k < n-1} (r_k . w - log S_k), S_k = sum_{i >= k} e_i,
        so grad ll_j = sum_{k < n-1} r_k - sum_i r_i e_i sum_{k <= i} 1 / S_k (ranking), and
        r_0 - sum_i r_i e_i / S_0 for the top choice."""
        n, t, m = self.n, self.t, len(w)
        single = w.dtype == np.float32
        buf = workspace32 if single else workspace
        if rel is None:
            rel = self.relative32 if single else self._relative_and_chosen
        u = np.matmul(rel, w.T, out=buf("grad_u", (n - 1) * t + 1, m))
        lin = u[-1]  # the chosen items' utilities, summed
        e = np.exp(u[:-1], out=u[:-1]).reshape(n - 1, t, m)  # item k of query j: e[k, j]
        ll = buf("grad_ll", m)
        if self.likelihood == "top":
            norm = e.sum(axis=0)
            norm += 1.0
            np.subtract(lin, np.log(norm).sum(axis=0), out=ll)
            e /= norm
        else:
            suffix = buf("grad_suffix", n - 1, t, m)  # S_k, k < n - 1 (the last exp is 1)
            np.add(e[n - 2], 1.0, out=suffix[n - 2])
            for k in range(n - 3, -1, -1):
                np.add(e[k], suffix[k + 1], out=suffix[k])
            prod = buf("grad_prod", t, m)  # products of ``group`` S_k: no overflow
            g = self.group
            logs = np.zeros(m, dtype=w.dtype)
            for first in range(0, n - 1, g):
                np.copyto(prod, suffix[first])
                for k in range(first + 1, min(first + g, n - 1)):
                    prod *= suffix[k]
                logs += np.log(prod, out=prod).sum(axis=0)
            np.subtract(lin, logs, out=ll)
            np.reciprocal(suffix, out=suffix)
            for k in range(1, n - 1):  # sum_{k <= i} 1 / S_k (np.cumsum: 10x slower here)
                suffix[k] += suffix[k - 1]
            e *= suffix
        if grad_rel is None:
            grad_rel = rel
        grad = np.matmul(e.reshape((n - 1) * t, m).T, grad_rel[:-1],
                         out=buf("grad_g", m, len(grad_rel[0])))
        np.subtract(grad_rel[-1], grad, out=grad)
        return ll, grad

    @property
    def _relative_and_chosen(self) -> np.ndarray:
        """``relative`` with ``chosen_relative`` as a last row, in double precision."""
        cached = getattr(self, "_relative64", None)
        if cached is None:
            cached = self._relative64 = np.vstack([self.relative, self.chosen_relative])
        return cached


def make_belief(kind: str, dim: int, beta: float, rng: np.random.Generator, *,
                n_particles: int, likelihood: str, n_moves: int = 8,
                resample_below: float = 0.5, move_budget: int = 0,
                move_kernel: str = "rwm", hmc_steps: int = 4,
                hmc_radial: int = 1, move_space: str = "span", imh_moves: int = 2,
                imh_walk: int = 6) -> _ParticleBelief:
    """The belief named ``kind`` ("smc" or "importance")."""
    if kind == "smc":
        return SMCBelief(dim, n_particles, beta, likelihood, rng, n_moves, resample_below,
                         move_budget, move_kernel=move_kernel, hmc_steps=hmc_steps,
                         hmc_radial=hmc_radial, move_space=move_space, imh_moves=imh_moves,
                         imh_walk=imh_walk)
    if kind == "importance":
        return ImportanceBelief(dim, n_particles, beta, likelihood, rng)
    raise ValueError(f"belief must be 'smc' or 'importance', not {kind!r}")
