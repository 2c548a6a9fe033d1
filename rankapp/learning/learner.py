"""PreferenceLearner: ask for a query, tell its ranking, read the estimated reward weights."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from rankapp.learning.belief import make_belief
from rankapp.learning.presets import LearnerConfig, get_preset
from rankapp.learning.rowwise import einsum_norms
from rankapp.learning.sampler_registry import REGISTRY
from rankapp.learning.samplers import SAMPLER_CLASSES, SamplerContext

#: Sampler names accepted by PreferenceLearner (the registry's order).
SAMPLERS: tuple[str, ...] = tuple(REGISTRY)


@dataclass(frozen=True)
class Query:
    """One query: ``features`` (query_size, dim); ``items`` rows of the candidates, or None."""

    features: np.ndarray
    items: tuple[int, ...] | None
    round: int


class PreferenceLearner:
    """Learns a linear reward r(x) = w·x from rankings of small queries.

    Ranking convention: ``tell(ranking)`` takes row indices into the pending query's
    ``features``, **best first** (``ranking[0]`` is the item the user likes most), and must be
    a permutation of ``range(query_size)``. A ranking is read as successive Plackett-Luce
    choices without replacement with rationality ``beta``; the default belief uses all of it.

    Continuous mode (``candidates=None``) proposes points of the box [-1, 1]^dim; discrete
    mode proposes distinct rows of ``candidates`` (N, dim). ``preset="paper"`` selects the
    authors' released configuration (see :mod:`rankapp.learning.presets`); ``options``
    overrides single fields of the configuration. Same seed, same calls: same queries.
    """

    def __init__(self, dim: int, sampler: str = "cmaes-ig", query_size: int = 4,
                 seed: int = 0, beta: float = 10.0, sigma0: float = 0.5,
                 candidates: np.ndarray | None = None, preset: str | None = None,
                 options: dict[str, Any] | None = None) -> None:
        if int(dim) != dim or dim < 1:
            raise ValueError(f"dim must be a positive integer, not {dim!r}")
        if sampler not in SAMPLER_CLASSES:
            raise ValueError(f"unknown sampler {sampler!r}; choose one of {', '.join(SAMPLERS)}")
        if int(query_size) != query_size or query_size < 2:
            raise ValueError(f"query_size must be an integer >= 2, not {query_size!r}")
        if not beta > 0 or not sigma0 > 0:
            raise ValueError("beta and sigma0 must be positive")
        self.dim, self.query_size = int(dim), int(query_size)
        self.beta, self.sigma0, self.seed = float(beta), float(sigma0), int(seed)
        self.preset = preset
        self.config: LearnerConfig = get_preset(preset).with_options(options)
        self.candidates = self._check_candidates(candidates)
        self.sampler_name = sampler
        belief_seq, sampler_seq = np.random.SeedSequence(self.seed).spawn(2)
        cfg = self.config
        self.belief = make_belief(cfg.belief, self.dim, self.beta,
                                  np.random.default_rng(belief_seq),
                                  n_particles=cfg.n_particles, likelihood=cfg.likelihood,
                                  n_moves=cfg.n_moves, resample_below=cfg.resample_below,
                                  move_budget=cfg.move_budget, move_kernel=cfg.move_kernel,
                                  hmc_steps=cfg.hmc_steps, hmc_radial=cfg.hmc_radial,
                                  move_space=cfg.move_space, imh_moves=cfg.imh_moves,
                                  imh_walk=cfg.imh_walk)
        cand = self.candidates
        cand_sq = None if cand is None else einsum_norms(cand)
        if cand_sq is not None:
            cand_sq.setflags(write=False)  # as the candidates: never changed
        ctx = SamplerContext(
            dim=self.dim, query_size=self.query_size, beta=self.beta, sigma0=self.sigma0,
            rng=np.random.default_rng(sampler_seq), belief=self.belief, config=cfg,
            candidates=cand, cand_sq=cand_sq)
        self.sampler = SAMPLER_CLASSES[sampler](ctx)
        self._pending: Query | None = None
        self.rounds = 0
        self.history: list[tuple[Query, tuple[int, ...]]] = []

    def _check_candidates(self, candidates: np.ndarray | None) -> np.ndarray | None:
        if candidates is None:
            return None
        c = np.array(candidates, dtype=float)
        if c.ndim != 2 or c.shape[1] != self.dim:
            raise ValueError(f"candidates must have shape (N, {self.dim}), got {c.shape}")
        if len(c) < self.query_size:
            raise ValueError(f"need at least query_size={self.query_size} candidates, "
                             f"got {len(c)}")
        if not np.all(np.isfinite(c)):
            raise ValueError("candidates contain NaN or infinite values")
        c.setflags(write=False)
        return c

    @property
    def discrete(self) -> bool:
        return self.candidates is not None

    def __deepcopy__(self, memo: dict[int, Any]) -> PreferenceLearner:
        """An independent copy that goes on exactly like this learner (undo snapshots).

        What is never changed after it is made is shared, not copied: the candidates, the
        configuration, and every told query (the history and the belief's stored rankings)."""
        for shared in (self.candidates, self.sampler.ctx.cand_sq, self.config,
                       *self.history, *getattr(self.belief, "_ordered", ())):
            if shared is not None:
                memo[id(shared)] = shared
        new = type(self).__new__(type(self))
        memo[id(self)] = new
        for name, value in self.__dict__.items():
            setattr(new, name, copy.deepcopy(value, memo))
        return new

    def ask(self) -> Query:
        """The pending query (a new one if none is pending)."""
        if self._pending is None:
            features, items = self.sampler.propose()
            features = np.array(features, dtype=float)
            features.setflags(write=False)
            self._pending = Query(
                features=features,
                items=None if items is None else tuple(int(i) for i in items),
                round=self.rounds)
        return self._pending

    def skip(self) -> Query:
        """Drop the pending query without learning from it and return a fresh one."""
        self._pending = None
        return self.ask()

    def tell(self, ranking: Sequence[int]) -> None:
        """Learn from the ranking of the pending query: row indices, best first."""
        if self._pending is None:
            raise ValueError("tell() needs a pending query: call ask() first")
        order = self._check_ranking(ranking)
        query = self._pending
        self.belief.update(query.features, order)
        self.sampler.observe(query.features, order)
        self.history.append((query, tuple(int(i) for i in order)))
        self.rounds += 1
        self._pending = None

    def _check_ranking(self, ranking: Sequence[int]) -> np.ndarray:
        q = self.query_size
        try:
            values = list(ranking)
        except TypeError:
            raise ValueError(f"ranking must be a sequence of {q} row indices, best first") from None
        ok = len(values) == q and all(
            isinstance(v, int | np.integer) and not isinstance(v, bool) for v in values)
        if not ok or sorted(int(v) for v in values) != list(range(q)):
            raise ValueError(f"ranking must be a permutation of 0..{q - 1} (row indices of "
                             f"the query, best first), got {values!r}")
        return np.array(values, dtype=np.intp)

    def estimate(self) -> np.ndarray:
        """Unit-norm posterior mean direction of the reward weights, shape (dim,)."""
        m = self.belief.mean()
        norm = float(np.linalg.norm(m))
        if norm < 1e-12:
            out = np.zeros(self.dim)
            out[0] = 1.0
            return out
        return m / norm

    def predicted_best(self) -> int:
        """Discrete mode: index of the candidate with the highest estimated reward."""
        if self.candidates is None:
            raise ValueError("predicted_best() needs candidates (discrete mode)")
        return int(np.argmax(self.candidates @ self.estimate()))

    @property
    def ess(self) -> float:
        """Effective sample size of the belief's particles."""
        return self.belief.ess
