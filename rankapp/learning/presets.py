"""Learner configurations: the default (faithful posterior) and the authors' ``paper`` one."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

from rankapp.learning.belief import LIKELIHOODS, MOVE_KERNELS
from rankapp.learning.infogain import SEARCHES

#: LearnerConfig.cma_rates: pycma's own learning rates, or those of Hansen's tutorial.
CMA_RATES: tuple[str, ...] = ("pycma", "tutorial")
#: field -> its allowed values, checked when a configuration is made.
CHOICES: dict[str, tuple[str, ...]] = {
    "belief": ("smc", "importance"), "likelihood": LIKELIHOODS, "ig_search": SEARCHES,
    "move_kernel": MOVE_KERNELS, "infogain_search": SEARCHES, "box": ("clip", "resample"),
    "reveal_form": ("plain", "log"), "cma_rates": CMA_RATES,
    "infogain_objective": ("mutual", "plugin"), "spread_tell": ("shown", "shrunk"),
}


@dataclass(frozen=True)
class LearnerConfig:
    """Every tunable of the learning core. ``PreferenceLearner(options=...)`` overrides fields.

    belief: "smc" (resample + Metropolis moves) or "importance" (fixed particles).
    likelihood: "ranking" (the full Plackett-Luce ranking) or "top" (the top choice only).
    n_moves, move_budget: Metropolis moves after each resampling: at least ``n_moves``, and
        up to ``move_budget / (rounds + 10)`` (max 40): more while few rankings make moves
        cheap, so every round costs about the same as the last.
    move_kernel: the SMC belief's moves: "imh" (the default: ``imh_moves`` independence
        moves, proposals from a Gaussian fitted to the particles, then ``imh_walk``
        random-walk moves, every phase), "rwm" (random-walk Metropolis only, ``n_moves`` /
        ``move_budget`` a phase: the moves before the eighth round bit for bit), "mala"
        (Metropolis-adjusted Langevin, preconditioned by the particles' covariance) or "hmc"
        (Hamiltonian trajectories that reflect off the unit sphere, as many per phase as
        the random walk's moves: set ``n_moves`` / ``move_budget`` for fewer).
    hmc_steps, hmc_radial: with "hmc", the leapfrog steps per trajectory and the radial
        Metropolis moves (w -> lambda w) after each.
    move_space: where the random walk moves: "span" (the span of the told queries' item
        differences, the rest of w drawn exactly, while that span is smaller than R^d) or
        "full" (all of R^d, as before the sixth round).
    n_candidates: D, the CMA-ES samples per query for cmaes-ig / cmaes-kmeans.
    ig_samples: M, belief samples that estimate information gain.
    ig_pool: cmaes-ig lets IG choose only among the ``ig_pool`` candidates the posterior
        mean rates highest (None: among all D, Algorithm 1 taken literally).
    ig_search: subset search of cmaes-ig ("exhaustive", "greedy", "medoids").
    infogain_pool / infogain_search / infogain_samples: the pool size, search and belief
        samples (M) of the ``infogain`` sampler.
    infogain_objective: "mutual" (the mutual information, eq. 3, over that pool) or "plugin"
        (the authors' baseline: top-choice entropy at the posterior mean minus its mean over
        the particles, climbed locally in the box; ``rankapp.learning.plugin_ig``).
    box: how CMA-ES samples meet the box: "clip", or "resample" (redraw, then clip).
    box_budget: most redraws per query with "resample" (each sample gets at most 100).
    cma_rates: CMA-ES learning rates c1, cmu, cs, damps: "pycma" (its defaults) or
        "tutorial" (Hansen's tutorial, as in the ``cmaes`` package the authors used).
    pool_spread: cmaes-ig draws its D candidates from N(x0, (k sigma)^2 C), k = pool_spread
        times the noise factor below.
    center_pull: x0 above, from CMA-ES's mean m toward the belief's estimate:
        x0 = m + center_pull (t - m), t = clip(|m| e / |e|, -1, 1), e the posterior mean (0:
        x0 is m, as in the paper and before the tenth round; 1: t; None, the default: 1 in
        continuous mode, 0.5 in discrete mode, where a full pull costs the shown rows' reward
        percentile: docs/learning.md). CMA-ES is told the shown points moved back by
        x0 - m.
    spread_consistency, spread_power, spread_max: the noise factor,
        clip((spread_consistency / c) ** spread_power, 1, spread_max), c the user's
        consistency: the utility scale their last ``noise_window`` rankings give over the
        one ``noise_reference`` consistent users drawn from the belief would give
        (``rankapp.learning.noise``; ``noise_samples`` belief draws score each ranking).
        None: no noise adaptation (neither widening nor tempering).
    spread_rank: None (the default) or j: c is read against the j-th lowest of the
        reference users' own scales instead of their pooled scale
        (``RationalityEstimate.floor_consistency``): c < 1 then says the user reads less
        consistent than all but j - 1 of K consistent users do by chance, where the pooled
        ratio reads below 1 in 20-40 % of an argmax user's rounds at d = 32. Measured with
        spread_consistency 1.5 and spread_first 2.25 (docs/learning.md, "A noise factor
        judged against the reference users' spread"); off by default.
    spread_first: the noise factor of the first query, before any ranking to judge the
        user by (None: the rule's own, 1 with the pooled c).
    temper_rank: as spread_rank, for the tempering's c (None: the pooled c).
    ig_consistency: cmaes-ig scores IG with the belief's draws of beta * w times
        min(1, c) ** ig_consistency, c the user's consistency (the pooled one above): for a
        user who reads less consistent than the belief's draws a ranking of close items
        says less, so IG asks for items further apart (0: at the belief's own rationality,
        as before the eleventh round; needs ``spread_consistency``, the noise estimate).
    spread_tell: what CMA-ES is told of a widened query: "shrunk" (each shown point pulled
        back toward its mean by the noise factor: the point its own distribution would have
        drawn, ranked the same under any linear reward) or "shown" (the points as shown,
        which inflates its step size after every widened query); either way moved back by
        x0 - m first.
    temper_consistency, belief_temper, temper_evidence: while c < temper_consistency and
        the posterior probability that the user is less consistent than the reference users
        exceeds temper_evidence (None: no such check), the belief reads the rankings at
        rationality clip(belief_temper * s, 1, beta), s the estimated scale (0: never).
    temper_step: the most that rationality changes in one round, as a factor up or down
        (None: to its target at once; above 1, and a step under 1.22 is never taken, as
        changes under 20 % are ignored). A step of 1.5 keeps the particles from collapsing
        when a whole history is re-read at another rationality (docs/learning.md, "Tempering
        by steps").
    reveal_weight: lambda of ``informative-revealing``, IG (bits) + lambda * b(Q) (Habibian et
        al. eq. 15; 0 is informative only, inf is ``revealing``).
    reveal_form: "plain" (lambda * b(Q), eq. 15 as written) or "log" (lambda * log b(Q), not
        in the paper).
    reveal_memory: how many earlier questions the person is modelled to remember (the
        authors' bounded memory, 3); 0: none.
    reveal_questions / reveal_samples / reveal_hypotheses: candidate questions scored per
        query, belief samples (z* and IG), and the person's hypotheses about z (prior P(z)).
    """

    belief: str = "smc"
    n_particles: int = 1000
    likelihood: str = "ranking"
    n_moves: int = 8
    move_budget: int = 320
    resample_below: float = 0.5
    move_kernel: str = "imh"
    imh_moves: int = 2
    imh_walk: int = 6
    hmc_steps: int = 4
    hmc_radial: int = 1
    move_space: str = "span"
    n_candidates: int = 200
    ig_samples: int = 256
    ig_pool: int | None = 45
    ig_search: str = "greedy"
    infogain_pool: int = 100
    infogain_samples: int = 128
    infogain_search: str = "greedy"
    infogain_objective: str = "mutual"
    box: str = "resample"
    box_budget: int = 2000
    cma_rates: str = "pycma"
    pool_spread: float = 1.0
    center_pull: float | None = None
    spread_consistency: float | None = 1.0
    spread_power: float = 1.5
    spread_max: float = 3.0
    spread_rank: int | None = None
    spread_first: float | None = None
    temper_rank: int | None = None
    spread_tell: str = "shrunk"
    ig_consistency: float = 1.0
    noise_window: int = 10
    noise_scales: int = 11
    noise_samples: int = 256
    noise_reference: int = 16
    temper_consistency: float = 0.35
    belief_temper: float = 1.5
    temper_step: float | None = 1.5
    temper_evidence: float | None = 0.75
    reveal_weight: float = 1.0
    reveal_form: str = "plain"
    reveal_memory: int = 3
    reveal_questions: int = 64
    reveal_samples: int = 64
    reveal_hypotheses: int = 64

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"learner option {name} must be one of {allowed}, "
                                 f"not {getattr(self, name)!r}")
        if self.center_pull is not None and not 0.0 <= self.center_pull <= 1.0:
            raise ValueError(f"learner option center_pull must be within [0, 1] (or none), "
                             f"not {self.center_pull!r}")
        if not self.ig_consistency >= 0.0:
            raise ValueError(f"learner option ig_consistency must be 0 or more, not "
                             f"{self.ig_consistency!r}")
        if self.temper_step is not None and not self.temper_step > 1.0:
            raise ValueError(f"learner option temper_step must be above 1 (or none), not "
                             f"{self.temper_step!r}")

    def with_options(self, options: dict[str, Any] | None) -> LearnerConfig:
        """A copy with ``options`` applied; unknown names raise ValueError."""
        if not options:
            return self
        known = {f.name for f in fields(self)}
        unknown = sorted(set(options) - known)
        if unknown:
            raise ValueError(f"unknown learner option(s) {unknown}; known: {sorted(known)}")
        return replace(self, **options)


def parse_options(specs: Sequence[str]) -> dict[str, Any]:
    """``["KEY=VALUE", ...]`` (``--learner-option``) -> learner options, each value converted
    to its LearnerConfig field's type (``none`` for an optional one); ValueError, one line,
    for an unknown name, a value of the wrong type or one a field refuses."""
    types = {f.name: str(f.type) for f in fields(LearnerConfig)}
    out: dict[str, Any] = {}
    for spec in specs:
        key, sep, text = spec.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key:
            raise ValueError(f"learner option {spec!r}: give KEY=VALUE, e.g. reveal_form=log")
        if key not in types:
            raise ValueError(f"unknown learner option {key!r}; known: {', '.join(types)}")
        kind = types[key]
        try:
            if "None" in kind and text.lower() == "none":
                out[key] = None
            elif kind.startswith("int"):
                out[key] = int(text)
            elif kind.startswith("float"):
                out[key] = float(text)
            else:
                out[key] = text
        except ValueError:
            raise ValueError(f"learner option {key}={text!r}: {key} takes "
                             f"{kind.replace(' | None', ' or none')}") from None
    LearnerConfig().with_options(out)  # the fields' own checks (choices)
    return out


#: preset name -> configuration. None is the default.
PRESETS: dict[str | None, LearnerConfig] = {
    None: LearnerConfig(),
    "default": LearnerConfig(),
    # The authors' released configuration: 5000 fixed importance-weighted particles updated
    # with the top choice only; CMA-ES as their ``cmaes`` package runs it (the tutorial's
    # learning rates, samples clipped to the box, the clipped points told); their CMA-ES-IG
    # is the sampler "cmaes-kmeans" (centroids of 100 clipped samples) and their IG the
    # plug-in score climbed in the box (docs/learning.md, "The paper preset").
    "paper": LearnerConfig(belief="importance", n_particles=5000, likelihood="top",
                           box="clip", cma_rates="tutorial", n_candidates=100,
                           infogain_objective="plugin", spread_consistency=None,
                           center_pull=0.0, ig_pool=30),
}


def get_preset(name: str | None) -> LearnerConfig:
    """The configuration of preset ``name`` (None or "default", or "paper")."""
    try:
        return PRESETS[name]
    except KeyError:
        names = ", ".join(repr(k) for k in PRESETS if k is not None)
        raise ValueError(f"unknown preset {name!r}; choose None, {names}") from None
