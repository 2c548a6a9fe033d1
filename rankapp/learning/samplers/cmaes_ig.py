"""``cmaes-ig``: the paper's Algorithm 1 with the query chosen by information gain.

Each round: D samples of CMA-ES's distribution (clipped, deduplicated; nearest candidate
rows in discrete mode), M samples of the belief, and the |Q| candidates that maximise
information gain are shown; the ranking goes to both the belief and CMA-ES.

Taken literally (IG over all D) the most informative points lie far from the CMA-ES mean
and query quality collapses; so by default IG chooses only among the ``ig_pool``
candidates the posterior mean rates highest (``LearnerConfig.ig_pool``; None = literal).

The D samples are drawn around a centre pulled from CMA-ES's mean m toward the belief's
estimate (``LearnerConfig.center_pull``): the point of m's norm along the posterior mean's
direction, clipped to the box. CMA-ES is told each shown point moved back by that pull, so
its own mean and step size evolve as if it had drawn them (the ranking is the same under
any linear reward). Its mean's cosine to the user's w* trails the estimate's by .1-.15 at
d = 32; the pull brings the shown items' quality up with the belief (docs/learning.md,
"The pool's centre follows the belief").

A user who ranks less consistently than the belief assumes (``rankapp.learning.noise``)
gets a pool drawn wider, so the shown items stay far enough apart to be told apart (CMA-ES
is told those items pulled back to its own scale, so its step size is not inflated), IG
that scores the queries at the rationality they show (``LearnerConfig.ig_consistency``),
so it picks items further apart within the pool, and, once clearly inconsistent, a belief
that reads their rankings at their estimated rationality instead of the assumed one.
"""

from __future__ import annotations

import numpy as np

from rankapp.learning.infogain import select
from rankapp.learning.noise import RationalityEstimate
from rankapp.learning.samplers.base import SamplerContext
from rankapp.learning.samplers.cmaes import CMASampler

#: center_pull's default in discrete mode: half way, where a full pull lowers the shown rows'
#: reward percentile from .96 to .87-.89 on the shipped robots' datasets (docs/learning.md)
DISCRETE_PULL = 0.5


class CMAESIGSampler(CMASampler):

    def __init__(self, ctx: SamplerContext) -> None:
        super().__init__(ctx)
        cfg = ctx.config
        self.noise = RationalityEstimate(
            np.logspace(-1.0, 2.0, cfg.noise_scales), window=cfg.noise_window,
            per_reference=cfg.spread_rank is not None or cfg.temper_rank is not None)
        self.spread = 1.0
        self.center: np.ndarray | None = None  # the pending query's pool centre (None: m)
        # belief draws when the pending query was asked: reference users, then predictive
        self._draws: np.ndarray | None = None

    @property
    def adaptive(self) -> bool:
        return self.ctx.config.spread_consistency is not None

    def observe(self, features: np.ndarray, ranking: np.ndarray) -> None:
        cfg = self.ctx.config
        widened = self.spread / cfg.pool_spread
        mean = self.cma.mean
        if self.center is not None:  # moved back from the pool's centre to CMA-ES's mean
            features = np.asarray(features, float) - (self.center - mean)
        if cfg.spread_tell == "shrunk" and widened > 1.0:
            # CMA-ES is told the points its own distribution would have drawn: each shown
            # point pulled back toward the mean by the noise factor (same ranking under any
            # linear reward), so the widening never inflates its step size
            features = mean + (np.asarray(features, float) - mean) / widened
        super().observe(features, ranking)
        if self._draws is None:
            return
        k = self.ctx.config.noise_reference
        # the estimate reads the points CMA-ES is told (pulled back when widened), not the
        # shown ones: measured at 100 users, scoring the shown ones loses pl:3 alignment
        # (.839 / .749 / .594 instead of .844 / .761 / .607, docs/learning.md)
        self.noise.observe(features, ranking, self._draws[k:], self._draws[:k] if k else None)
        self._temper()

    def pool_spread(self) -> float:
        """How much wider than CMA-ES's own distribution the IG pool is drawn:
        clip((spread_consistency / c) ** spread_power, 1, spread_max), c the user's
        consistency (1 for a user as consistent as the belief's own draws); with
        ``spread_rank`` j, c is the user's scale over the j-th lowest reference user's
        (1 before any ranking: no widening), and ``spread_first`` sets the first query's."""
        cfg = self.ctx.config
        if cfg.spread_consistency is None:
            return cfg.pool_spread
        if cfg.spread_first is not None and not self.noise.rounds:
            k = cfg.spread_first  # no ranking yet to judge the user by
        elif cfg.spread_rank is None:
            k = (cfg.spread_consistency / self.noise.consistency()) ** cfg.spread_power
        elif not len(self.noise.reference_scales()):  # no ranking yet: nothing to go on
            k = 1.0
        else:
            k = (cfg.spread_consistency / self.noise.floor_consistency(cfg.spread_rank)
                 ) ** cfg.spread_power
        return cfg.pool_spread * float(np.clip(k, 1.0, cfg.spread_max))

    def pool_center(self, estimate: np.ndarray) -> np.ndarray | None:
        """Where the pool is drawn, x0 = m + center_pull (t - m), t = clip(|m| e / |e|, -1, 1),
        e the posterior mean (None: at m itself, center_pull 0 or no direction yet).
        center_pull None is 1 in continuous mode and 0.5 in discrete mode."""
        pull = self.ctx.config.center_pull
        if pull is None:
            pull = DISCRETE_PULL if self.ctx.discrete else 1.0
        norm = float(np.linalg.norm(estimate))
        if not pull or norm < 1e-12:
            return None
        mean = self.cma.mean
        target = np.clip(estimate * (float(np.linalg.norm(mean)) / norm), -1.0, 1.0)
        return mean + pull * (target - mean)

    def _clearly_inconsistent(self) -> bool:
        """c below ``temper_consistency`` and, with ``temper_evidence`` set, the posterior
        probability that the user is less consistent than the reference users above it."""
        cfg = self.ctx.config
        c = (self.noise.consistency() if cfg.temper_rank is None
             else self.noise.floor_consistency(cfg.temper_rank))
        if c >= cfg.temper_consistency:
            return False
        p = cfg.temper_evidence
        return p is None or self.noise.inconsistency_probability() > p

    def _temper(self) -> None:
        """While the user reads as clearly less consistent than the belief's draws
        (:meth:`_clearly_inconsistent`), the belief reads every ranking at
        rationality clip(belief_temper * s, 1, beta), s the user's estimated scale; back
        at ``beta`` when they read as consistent again. It gets there by steps of at most a
        factor ``temper_step`` a round: re-read at once at a rationality 3-8x away, the
        history reweights the particles so unevenly that a few survive the resampling and
        the moves, fitted to them, cannot spread them out again. Changes under 20 % are
        ignored (each change replays the history once)."""
        cfg, ctx = self.ctx.config, self.ctx
        if not cfg.belief_temper:
            return
        b = ctx.beta
        if self._clearly_inconsistent():
            b = float(np.clip(cfg.belief_temper * self.noise.scale(), 1.0, ctx.beta))
        if cfg.temper_step is not None:  # a factor of temper_step at most, up or down
            now = ctx.belief.beta
            b = float(np.clip(b, now / cfg.temper_step, now * cfg.temper_step))
        if abs(np.log(b / ctx.belief.beta)) > 0.2:
            ctx.belief.set_beta(b)

    def propose(self) -> tuple[np.ndarray, np.ndarray | None]:
        ctx = self.ctx
        cfg = ctx.config
        if self.adaptive:
            w = ctx.belief.sample(cfg.noise_samples + cfg.noise_reference, ctx.rng)
            # unit rows: np.linalg.norm's own sqrt(add.reduce(w * w)), without its layers
            norm = np.sqrt(np.add.reduce(w * w, axis=1, keepdims=True))
            self._draws = w / np.maximum(norm, 1e-12, out=norm)
        self.spread = self.pool_spread()
        estimate = ctx.belief.mean()
        self.center = self.pool_center(estimate)
        samples = self.cma.sample_in_box(cfg.n_candidates, cfg.box, budget=cfg.box_budget,
                                         spread=self.spread, center=self.center)
        feats, items = self.pad_pool(*self.pool(samples))
        pool = None if cfg.ig_pool is None else max(cfg.ig_pool, ctx.query_size)
        if pool is not None and len(feats) > pool:
            score = feats @ estimate
            keep = np.sort(np.argsort(-score, kind="stable")[:pool])
            feats = feats[keep]
            items = None if items is None else items[keep]
        samples = self.utility_samples()
        if self.adaptive and cfg.ig_consistency:  # a less consistent user: IG at their rate
            c = self.noise.consistency()
            if c < 1.0:
                samples = samples * c ** cfg.ig_consistency
        chosen = select(cfg.ig_search, feats, ctx.query_size, samples, 1.0, ctx.rng)
        return feats[chosen], None if items is None else items[chosen]
