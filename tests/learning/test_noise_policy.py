"""cmaes-ig's noise policy: who gets a widened pool or a tempered belief, and what CMA-ES
is told of a widened query."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from rankapp.learning import PreferenceLearner


@pytest.mark.parametrize("pull", [0.0, 1.0])
@pytest.mark.parametrize("tell", ["shrunk", "shown"])
def test_cma_es_is_told_a_widened_query_pulled_back_to_its_own_scale(tell: str,
                                                                     pull: float) -> None:
    """spread_consistency 100 reads every user as inconsistent: the pool is 3x wider
    (spread_max), around the centre x0. With "shrunk" CMA-ES ends as if told
    mean + (x - x0) / 3 for every shown x, with "shown" as if told mean + (x - x0); with
    center_pull 0, x0 is the mean."""
    learner = PreferenceLearner(dim=6, seed=1, options={"spread_consistency": 100.0,
                                                         "spread_tell": tell,
                                                         "center_pull": pull})
    rng = np.random.default_rng(0)
    w = rng.standard_normal(6)
    for _ in range(3):
        x = np.asarray(learner.ask().features, float)
        assert learner.sampler.spread == pytest.approx(3.0)
        order = np.argsort(-(x @ w))
        twin = copy.deepcopy(learner)
        mean = twin.sampler.cma.mean
        center = mean if learner.sampler.center is None else learner.sampler.center
        assert (learner.sampler.center is None) == (pull == 0.0)
        learner.tell([int(i) for i in order])
        shrunk = mean + (x - center) / 3.0
        twin.sampler.cma.tell(shrunk if tell == "shrunk" else mean + (x - center), order)
        np.testing.assert_allclose(learner.sampler.cma.mean, twin.sampler.cma.mean)
        assert learner.sampler.cma.sigma == pytest.approx(twin.sampler.cma.sigma)
        if tell == "shrunk":  # pulled back points never take a larger step than shown ones
            assert not np.allclose(shrunk, x)
        if pull and learner.sampler.noise.rounds > 1:  # the centre is not CMA-ES's mean
            assert not np.allclose(center, mean)


def _session(user: str, dim: int = 8, rounds: int = 30, options: dict[str, float | None] | None = None,
             seed: int = 0) -> tuple[list[float], list[float]]:
    """Spread of every query and the belief's rationality after every ranking."""
    rng = np.random.default_rng(7 + seed)
    w = rng.standard_normal(dim)
    learner = PreferenceLearner(dim=dim, seed=3 + seed, options=options)
    spreads, betas = [], []
    for _ in range(rounds):
        x = np.asarray(learner.ask().features, float)
        spreads.append(learner.sampler.spread)
        order = np.argsort(-(x @ w)) if user == "consistent" else rng.permutation(len(x))
        learner.tell([int(i) for i in order])
        betas.append(learner.belief.beta)
    return spreads, betas


def test_a_consistent_user_is_never_tempered_and_keeps_a_narrow_pool() -> None:
    spreads, betas = _session("consistent")
    assert betas == [10.0] * len(betas)
    assert np.mean(spreads[-10:]) < 1.2


def test_tempering_waits_for_evidence_that_the_user_is_less_consistent() -> None:
    """With temper_consistency 10 every c reads low: the belief is still never tempered
    for a consistent user, because P(s < s_ref) stays below temper_evidence; without that
    check it is tempered from the first ranking."""
    _, gated = _session("consistent", rounds=12, options={"temper_consistency": 10.0})
    _, ungated = _session("consistent", rounds=12, options={"temper_consistency": 10.0,
                                                            "temper_evidence": None})
    assert gated == [10.0] * len(gated)
    assert ungated[0] < 10.0


def test_a_coin_flipping_user_gets_a_wide_pool_and_a_tempered_belief() -> None:
    spreads, betas = _session("random")
    assert min(spreads[-10:]) > 2.5  # (at most spread_max, 3)
    assert max(betas[-10:]) < 5.0


_FLOOR = {"spread_rank": 4, "spread_consistency": 1.5}


def test_the_floor_rule_widens_nothing_before_the_first_ranking() -> None:
    """spread_rank: no reference users yet, so the first query is CMA-ES's own (the
    shipped rule's c = 1 gives the same with spread_consistency 1)."""
    learner = PreferenceLearner(dim=8, seed=2, options=_FLOOR)
    learner.ask()
    assert learner.sampler.spread == 1.0


def _widened(seed: int, options: dict[str, float | None] | None) -> float:
    """The share of a consistent user's rounds 6-30 at d = 16 whose pool was widened."""
    spreads, _ = _session("consistent", dim=16, options=options, seed=seed)
    return float(np.mean(np.array(spreads[5:]) > 1.0))


#: the tenth round's IG and widening law, under which the floor rule was measured
_TENTH = {"ig_consistency": 0.0, "spread_power": 2.0}


def test_the_floor_rule_keeps_a_consistent_user_narrow_and_widens_a_coin_flipper() -> None:
    """d = 16, six consistent users, IG at the belief's rationality: the pooled c widens
    their pools in about a third of their rounds (a noisy ratio; 20-56 % by user), c
    against the third-lowest reference user's scale in half as many or fewer; a coin
    flipper is widened either way."""
    pooled = np.mean([_widened(seed, _TENTH) for seed in range(6)])
    floor = np.mean([_widened(seed, {"spread_rank": 3, **_TENTH}) for seed in range(6)])
    assert pooled > 0.15
    assert floor < 0.6 * pooled
    flipper, _ = _session("random", dim=16, options={"spread_rank": 3, **_TENTH})
    assert np.mean(flipper[-10:]) > 2.0  # (at most spread_max, 3)


def test_the_belief_is_tempered_by_steps_of_at_most_temper_step() -> None:
    """A coin flipper's belief goes down from beta = 10 by steps of at most 1.5x a round
    (and so takes several rounds to get low); with temper_step None it drops at once."""
    _, stepped = _session("random", rounds=20)
    _, at_once = _session("random", rounds=20, options={"temper_step": None})
    ratios = np.exp(np.abs(np.diff(np.log([10.0, *stepped]))))
    assert ratios.max() <= 1.5 + 1e-9
    assert min(stepped) < 10.0 / 1.5 ** 2  # it went several steps down
    first = next(i for i, b in enumerate(stepped) if b < 10.0)
    assert stepped[first] == pytest.approx(10.0 / 1.5)
    jumps = np.exp(np.abs(np.diff(np.log([10.0, *at_once]))))
    assert jumps.max() > 1.8


@pytest.mark.parametrize("step", [1.0, 0.5, -2.0])
def test_a_temper_step_of_at_most_1_is_refused(step: float) -> None:
    with pytest.raises(ValueError, match="temper_step must be above 1"):
        PreferenceLearner(dim=4, options={"temper_step": step})


def test_ig_at_the_users_consistency_widens_a_consistent_user_less() -> None:
    """The widening feeds on itself for a consistent user (docs/learning.md, "The widening
    feeds on itself"); with IG scored at the user's consistency and the gentler law (the
    defaults) the same six consistent users at d = 16 are widened in 13 % of their rounds
    6-30, against 35 % with the tenth round's IG and law."""
    now = np.mean([_widened(seed, None) for seed in range(6)])
    before = np.mean([_widened(seed, _TENTH) for seed in range(6)])
    assert now < 0.6 * before
