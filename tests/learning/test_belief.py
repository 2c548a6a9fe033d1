"""The SMC belief is a faithful posterior that concentrates on w*, with a healthy ESS."""

from __future__ import annotations

import numpy as np

from rankapp.learning.belief import ImportanceBelief, SMCBelief, uniform_ball


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def weighted_stats(belief) -> tuple[np.ndarray, np.ndarray]:
    m = belief.mean()
    return m, np.sqrt(belief.weights @ (belief.particles - m) ** 2)


def test_uniform_ball_prior() -> None:
    x = uniform_ball(20000, 4, np.random.default_rng(0))
    r = np.linalg.norm(x, axis=1)
    assert r.max() <= 1.0
    assert abs(np.mean(r <= 0.5) - 0.5**4) < 0.01  # P(|w| <= r) = r^d
    assert np.allclose(x.mean(axis=0), 0.0, atol=0.02)


def test_smc_matches_a_large_importance_sampler() -> None:
    """Same Plackett-Luce rankings: the SMC posterior (1000 particles, resampled and moved)
    has the mean and spread of a 200k-particle importance sampler, a reference here at d=3."""
    rng = np.random.default_rng(0)
    w_star = 0.8 * unit(rng.standard_normal(3))
    smc = SMCBelief(3, 1000, beta=10.0, rng=np.random.default_rng(1))
    reference = ImportanceBelief(3, 200_000, beta=10.0, likelihood="ranking",
                                 rng=np.random.default_rng(2))
    noise = np.random.default_rng(3)
    for _ in range(15):
        x = rng.uniform(-1, 1, size=(4, 3))
        ranking = np.argsort(-(10.0 * x @ w_star + noise.gumbel(size=4)))
        smc.update(x, ranking)
        reference.update(x, ranking)
    assert smc.resamples >= 2  # the moves were exercised
    m_smc, sd_smc = weighted_stats(smc)
    m_ref, sd_ref = weighted_stats(reference)
    assert np.abs(m_smc - m_ref).max() < 0.03
    assert np.allclose(sd_smc, sd_ref, rtol=0.2)


def test_concentrates_on_w_star_with_healthy_ess_at_d32() -> None:
    d, n = 32, 1000
    rng = np.random.default_rng(4)
    w_star = unit(rng.standard_normal(d))
    smc = SMCBelief(d, n, beta=10.0, rng=np.random.default_rng(5))
    fixed = ImportanceBelief(d, 5000, beta=10.0, likelihood="ranking",
                             rng=np.random.default_rng(6))
    alignments, ess, distinct = [], [], []
    for _ in range(30):
        x = rng.uniform(-1, 1, size=(4, d))
        ranking = np.argsort(-(x @ w_star))
        smc.update(x, ranking)
        fixed.update(x, ranking)
        alignments.append(unit(smc.mean()) @ w_star)
        ess.append(smc.ess)
        distinct.append(len(np.unique(smc.particles, axis=0)))
    assert min(ess) >= n / 2  # resample-move keeps it above the threshold every round
    assert smc.resamples >= 10
    # ESS >= N/2 holds by construction after resampling; what shows health is that the
    # moves restore diversity every round (without them it falls to a handful of particles)
    assert min(distinct) > 0.8 * n
    assert 0.1 < smc.last_acceptance < 0.6
    assert alignments[-1] > 0.8 and alignments[-1] > alignments[4] + 0.2
    assert fixed.ess < 5  # what the fixed importance weights come to at d = 32
    assert unit(fixed.mean()) @ w_star < alignments[-1] - 0.2


def test_concentrates_at_d8_and_top_choice_learns_less() -> None:
    rng = np.random.default_rng(7)
    w_star = unit(rng.standard_normal(8))
    full = SMCBelief(8, 1000, beta=10.0, rng=np.random.default_rng(8))
    top = SMCBelief(8, 1000, beta=10.0, likelihood="top", rng=np.random.default_rng(8))
    for _ in range(30):
        x = rng.uniform(-1, 1, size=(4, 8))
        ranking = np.argsort(-(x @ w_star))
        full.update(x, ranking)
        top.update(x, ranking)
    assert unit(full.mean()) @ w_star > 0.97
    assert unit(full.mean()) @ w_star > unit(top.mean()) @ w_star
    assert np.all(np.linalg.norm(full.particles, axis=1) <= 1.0)


def test_move_likelihood_equals_the_reference_for_both_likelihoods_and_any_beta() -> None:
    """The Metropolis moves' batched log-likelihood (unshifted when beta * |x| allows, the
    shifted one otherwise) equals the per-query reference for every particle."""
    from rankapp.learning.belief import _StoredRankings

    rng = np.random.default_rng(9)
    history = rng.uniform(-1, 1, size=(4 * 7, 6))
    w = uniform_ball(300, 6, rng)
    for likelihood in ("ranking", "top"):
        for beta, unshifted in ((10.0, True), (500.0, False)):
            stored = _StoredRankings(history, 7, beta, likelihood)
            assert stored.unshifted is unshifted
            reference = SMCBelief(6, 10, beta=beta, likelihood=likelihood)._loglik(w, history, 7)
            assert np.allclose(stored.loglik(w), reference, rtol=1e-12, atol=1e-9)


def test_interleaved_beliefs_share_no_state_through_the_workspace() -> None:
    """Scratch buffers are reused across calls: two beliefs updated in turn end exactly as
    each does alone."""
    rng = np.random.default_rng(10)
    x = rng.uniform(-1, 1, size=(12, 4, 8))
    rankings = [rng.permutation(4) for _ in range(12)]

    def alone(seed: int) -> np.ndarray:
        b = SMCBelief(8, 500, rng=np.random.default_rng(seed), move_budget=320)
        for q, r in zip(x, rankings, strict=True):
            b.update(q, r)
        return b.particles

    a, b = (SMCBelief(8, 500, rng=np.random.default_rng(s), move_budget=320) for s in (1, 2))
    for q, r in zip(x, rankings, strict=True):
        a.update(q, r)
        b.update(q[::-1], r)
    assert np.array_equal(a.particles, alone(1))
    assert a.resamples >= 3


def test_set_beta_reweights_to_the_posterior_at_the_new_rationality() -> None:
    """A belief built at beta 10 and switched to beta 2 holds (up to Monte Carlo error) the
    posterior of a belief that read the same rankings at beta 2 from the start."""
    from rankapp.learning.belief import SMCBelief

    rng = np.random.default_rng(3)
    w_star = np.array([0.8, -0.3, 0.2])
    told = [(rng.uniform(-1, 1, (4, 3)), None) for _ in range(12)]
    told = [(x, np.argsort(-(2.0 * x @ w_star + rng.gumbel(size=4)))) for x, _ in told]
    switched = SMCBelief(3, 4000, beta=10.0, rng=np.random.default_rng(1), move_budget=320)
    direct = SMCBelief(3, 4000, beta=2.0, rng=np.random.default_rng(2), move_budget=320)
    for x, r in told:
        switched.update(x, r)
        direct.update(x, r)
    before = switched.mean()
    switched.set_beta(2.0)
    assert switched.beta == 2.0
    np.testing.assert_allclose(switched.mean(), direct.mean(), atol=0.05)
    assert np.linalg.norm(before - direct.mean()) > 2 * np.linalg.norm(
        switched.mean() - direct.mean())  # the switch moved it, toward the beta-2 posterior
    # the next ranking is read at the new rationality
    x = rng.uniform(-1, 1, (4, 3))
    switched.update(x, np.arange(4))
    direct.update(x, np.arange(4))
    np.testing.assert_allclose(switched.mean(), direct.mean(), atol=0.05)
