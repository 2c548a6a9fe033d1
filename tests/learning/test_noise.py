"""The user's rationality (utility scale), estimated from how well rankings were predicted."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning.noise import RationalityEstimate


def _pl_ranking(utilities: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return np.argsort(-(utilities + rng.gumbel(size=utilities.shape)))


@pytest.mark.parametrize("scale", [1.0, 3.0, 10.0])
def test_rationality_estimate_recovers_the_scale_of_synthetic_rankings(scale: float) -> None:
    rng = np.random.default_rng(int(scale))
    w = np.array([0.6, -0.8, 0.0])
    est = RationalityEstimate(window=200)
    for _ in range(200):
        x = rng.uniform(-1, 1, (4, 3))
        est.observe(x, _pl_ranking(scale * x @ w, rng), w[None, :])
    assert est.scale() == pytest.approx(scale, rel=0.25)


def test_rationality_estimate_reads_only_the_last_window_and_starts_at_the_grid_centre() -> None:
    rng = np.random.default_rng(0)
    w = np.array([1.0, 0.0])
    est = RationalityEstimate(window=40)
    assert est.scale() == pytest.approx(10 ** 0.5)  # geometric centre of 0.1 .. 100
    for _ in range(100):  # a consistent user first ...
        x = rng.uniform(-1, 1, (4, 2))
        est.observe(x, np.argsort(-(x @ w)), w[None, :])
    assert est.scale() > 30
    for _ in range(40):  # ... then a coin-flipping one: the window forgets the first
        x = rng.uniform(-1, 1, (4, 2))
        est.observe(x, rng.permutation(4), w[None, :])
    assert est.scale() < 1.0


def test_an_uncertain_belief_is_not_mistaken_for_a_noisy_user() -> None:
    """Directions spread around the truth: rankings by the truth still read as consistent,
    rankings at rationality 1 as noisy."""
    rng = np.random.default_rng(4)
    w = np.array([1.0, 0.0, 0.0, 0.0])
    draws = w + 0.5 * rng.standard_normal((64, 4))
    draws /= np.linalg.norm(draws, axis=1, keepdims=True)
    consistent, noisy = RationalityEstimate(window=50), RationalityEstimate(window=50)
    for _ in range(50):
        x = rng.uniform(-1, 1, (4, 4))
        consistent.observe(x, np.argsort(-(x @ w)), draws)
        noisy.observe(x, _pl_ranking(x @ w, rng), draws)
    assert consistent.scale() > 4 * noisy.scale()


def test_the_posterior_from_per_ranking_predictives_equals_the_batched_formula() -> None:
    """Each told ranking's predictive is computed once when told (in single precision);
    the posterior over the window equals computing every ranking's afresh at every ask in
    double precision, to single precision's accuracy."""
    from rankapp.learning.choice import ranking_log_prob

    rng = np.random.default_rng(12)
    est, rewards = RationalityEstimate(window=6), []
    for _ in range(15):
        x = rng.uniform(-1, 1, size=(4, 8))
        directions = rng.standard_normal((64, 8))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        ranking = rng.permutation(4)
        est.observe(x, ranking, directions)
        rewards.append(directions @ x[ranking].T)
        u = est.scales[:, None, None, None] * np.stack(rewards[-6:])[None]
        ll = ranking_log_prob(u, axis=-1)
        top = ll.max(axis=2, keepdims=True)
        lp = (np.log(np.exp(ll - top).mean(axis=2)) + top[..., 0]).sum(axis=1)
        expected = lp - (lp.max() + np.log(np.exp(lp - lp.max()).sum()))
        np.testing.assert_allclose(est.log_posterior(), expected, rtol=0, atol=2e-5)


def _spread_draws(w: np.ndarray, spread: float, rng: np.random.Generator, m: int
                  ) -> np.ndarray:
    draws = w + spread * rng.standard_normal((m, len(w)))
    return draws / np.linalg.norm(draws, axis=1, keepdims=True)


@pytest.mark.parametrize("spread", [0.15, 0.4])
def test_consistency_compares_the_user_with_consistent_users_drawn_from_the_belief(
        spread: float) -> None:
    """Scored against a belief however uncertain, a user as consistent as the belief's own
    draws reads about 1, a rationality-1 user far below."""
    rng = np.random.default_rng(0)
    d = 16
    centre = np.ones(d) / np.sqrt(d)
    # the truth is one more draw of the belief, as it is for a well-calibrated posterior
    w = _spread_draws(centre, spread, rng, 1)[0]
    consistent, noisy = RationalityEstimate(window=30), RationalityEstimate(window=30)
    for _ in range(30):
        x = rng.uniform(-1, 1, (4, d))
        draws = _spread_draws(centre, spread, rng, 256 + 16)
        consistent.observe(x, np.argsort(-(x @ w)), draws[16:], draws[:16])
        noisy.observe(x, _pl_ranking(x @ w, rng), draws[16:], draws[:16])
    assert 0.5 < consistent.consistency() < 2.5
    assert noisy.consistency() < 0.2 * consistent.consistency()


def test_consistency_is_one_before_any_reference() -> None:
    est = RationalityEstimate()
    assert est.consistency() == 1.0
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (4, 3))
    est.observe(x, np.arange(4), _spread_draws(np.ones(3), 0.3, rng, 8))
    assert est.consistency() == 1.0  # no reference users given
    assert est.log_posterior(reference=True) == pytest.approx(
        np.full(len(est.scales), -np.log(len(est.scales))))


def test_reference_users_rank_by_their_own_direction() -> None:
    """One reference user equal to the scoring direction reads as highly consistent, one
    pointing the other way as a coin flipper or worse."""
    rng = np.random.default_rng(2)
    w = np.array([1.0, 0.0, 0.0])
    same, opposite = RationalityEstimate(window=50), RationalityEstimate(window=50)
    for _ in range(50):
        x = rng.uniform(-1, 1, (4, 3))
        same.observe(x, np.arange(4), w[None, :], reference=w[None, :])
        opposite.observe(x, np.arange(4), w[None, :], reference=-w[None, :])
    assert same.scale(reference=True) > 30
    assert opposite.scale(reference=True) < 0.5


def test_only_the_window_is_kept_and_the_estimate_equals_one_fed_the_window_alone() -> None:
    """Rankings older than the window are dropped (a long session's snapshots stay small),
    which changes nothing: the estimate equals one told only the last ``window`` rankings."""
    rng = np.random.default_rng(5)
    w = np.array([0.6, -0.8, 0.0])
    refs = rng.standard_normal((4, 3))
    told = []
    for _ in range(25):
        x = rng.uniform(-1, 1, (4, 3))
        told.append((x, _pl_ranking(3.0 * x @ w, rng)))
    full, last = RationalityEstimate(window=10), RationalityEstimate(window=10)
    for x, r in told:
        full.observe(x, r, w[None, :], refs)
    for x, r in told[-10:]:
        last.observe(x, r, w[None, :], refs)
    assert full.rounds == 25 and len(full._predictive) == len(full._reference) == 10
    assert full.scale() == last.scale() and full.consistency() == last.consistency()


def test_single_precision_predictive_stays_exact_for_extreme_utilities() -> None:
    """Box corners at d = 32 under the grid's largest scale give utility gaps of hundreds:
    the single-precision predictive matches the double-precision Plackett-Luce formula
    (whose shift-and-fallback handles them) for likely and very unlikely rankings alike."""
    from rankapp.learning.choice import ranking_log_prob

    rng = np.random.default_rng(3)
    est = RationalityEstimate()
    w = rng.standard_normal(32)
    directions = w + 0.1 * rng.standard_normal((64, 32))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    x = np.sign(rng.standard_normal((6, 4, 32)))  # six queries of box corners, ranked
    x = np.take_along_axis(x, np.argsort(-(x @ w), axis=1)[..., None], axis=1)
    x[3:] = x[3:, ::-1]  # the last three worst first
    got = est._log_predictive(x, directions)  # (S, 6)
    u = est.scales[:, None, None, None] * np.einsum("knd,md->knm", x, directions)[None]
    ll = ranking_log_prob(u, axis=2)  # (S, 6, M)
    top = ll.max(axis=-1, keepdims=True)
    want = np.log(np.exp(ll - top).mean(axis=-1)) + top[..., 0]
    assert want.min() < -200  # some rankings are very unlikely at the large scales
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-4)


def test_inconsistency_probability_is_high_only_for_a_noisy_user() -> None:
    """P(s < s_ref) stays well below 1 for users as consistent as the reference users
    (the truth one more belief draw), near 1 for rationality-1 users; 0.5 before any
    reference."""
    assert RationalityEstimate().inconsistency_probability() == 0.5
    d = 8
    centre = np.ones(d) / np.sqrt(d)
    consistent, noisy = [], []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        w = _spread_draws(centre, 0.2, rng, 1)[0]
        ok, bad = RationalityEstimate(window=20), RationalityEstimate(window=20)
        for _ in range(20):
            x = rng.uniform(-1, 1, (4, d))
            draws = _spread_draws(centre, 0.2, rng, 256 + 16)
            ok.observe(x, np.argsort(-(x @ w)), draws[16:], draws[:16])
            bad.observe(x, _pl_ranking(x @ w, rng), draws[16:], draws[:16])
        consistent.append(ok.inconsistency_probability())
        noisy.append(bad.inconsistency_probability())
    assert max(consistent) < 0.8 and np.mean(consistent) < 0.5
    assert min(noisy) > 0.99


@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_predictive_of_short_queries_matches_the_plackett_luce_formula(n: int) -> None:
    """The recursion starts at S_{n-2} = 1 + e (no blend): queries of two items take only
    that step, a single item none (p = 1)."""
    from rankapp.learning.choice import ranking_log_prob

    rng = np.random.default_rng(n)
    est = RationalityEstimate()
    directions = rng.standard_normal((32, 5))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    x = rng.uniform(-1, 1, (3, n, 5))
    got = est._log_predictive(x, directions)
    u = est.scales[:, None, None, None] * np.einsum("knd,md->knm", x, directions)[None]
    ll = ranking_log_prob(u, axis=2)
    top = ll.max(axis=-1, keepdims=True)
    want = np.log(np.exp(ll - top).mean(axis=-1)) + top[..., 0]
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
    if n == 1:
        np.testing.assert_array_equal(got, 0.0)


@pytest.mark.parametrize("seed", range(5))
def test_distinct_codes_are_found_as_numpy_unique_finds_them(seed: int) -> None:
    from rankapp.learning.noise import _distinct

    codes = np.random.default_rng(seed).integers(0, 6, size=16)
    _, first, which = np.unique(codes, return_index=True, return_inverse=True)
    got_first, got_which = _distinct(codes.tolist())
    assert got_first == first.tolist() and got_which == which.tolist()


def test_the_posteriors_are_kept_until_the_next_ranking_only() -> None:
    rng = np.random.default_rng(6)
    w = np.array([1.0, 0.0, 0.0])
    est = RationalityEstimate(window=5)
    x = rng.uniform(-1, 1, (4, 3))
    est.observe(x, np.argsort(-(x @ w)), w[None, :], w[None, :])
    first = est.log_posterior()
    assert est.log_posterior() is first and not first.flags.writeable
    x = rng.uniform(-1, 1, (4, 3))
    est.observe(x, rng.permutation(4), w[None, :], w[None, :])  # a new ranking: read anew
    fresh = RationalityEstimate(window=5)
    fresh._predictive, fresh._reference = list(est._predictive), list(est._reference)
    fresh._rounds = est.rounds
    np.testing.assert_array_equal(est.log_posterior(), fresh.log_posterior())
    assert est.log_posterior() is not first


def test_reference_scales_are_each_reference_users_own_scale() -> None:
    """reference_scales() (sorted) equals the scales of K estimates, each told one
    reference user's rankings as its user's (the same draws scoring them)."""
    rng = np.random.default_rng(8)
    d, k = 6, 5
    centre = np.ones(d) / np.sqrt(d)
    est = RationalityEstimate(np.logspace(-1, 2, 11), window=4, per_reference=True)
    alone = [RationalityEstimate(np.logspace(-1, 2, 11), window=4) for _ in range(k)]
    assert len(est.reference_scales()) == 0 and est.floor_consistency(1) == 1.0
    for _ in range(7):
        x = rng.uniform(-1, 1, (4, d))
        draws = _spread_draws(centre, 0.4, rng, 64 + k)
        est.observe(x, rng.permutation(4), draws[k:], draws[:k])
        for j, e in enumerate(alone):
            e.observe(x, np.argsort(-(x @ draws[j]), kind="stable"), draws[k:])
    want = np.sort([e.scale() for e in alone])
    np.testing.assert_allclose(est.reference_scales(), want, rtol=1e-6)
    assert est.floor_consistency(2) == pytest.approx(est.scale() / want[1])
    assert est.floor_consistency(k + 1) == 1.0  # fewer reference users than the rank


def test_floor_consistency_rarely_reads_a_consistent_user_low_and_a_noisy_one_always() -> None:
    """Queries of near-tied items under an uncertain belief (d = 16, 24 users): a user as
    consistent as the belief's draws reads c < 1 in about 40 % of its rounds (the pooled
    ratio is as noisy as one reference user's scale), below the third-lowest of 16
    reference users in under 20 % (3 / 17 if its rankings were independent; they share
    one truth); a rationality-1 user reads below it in nearly every round."""
    d = 16
    centre = np.ones(d) / np.sqrt(d)
    pooled, floor, noisy = [], [], []
    for seed in range(24):
        rng = np.random.default_rng(seed)
        w = _spread_draws(centre, 0.3, rng, 1)[0]
        ok = RationalityEstimate(np.logspace(-1, 2, 11), window=10, per_reference=True)
        bad = RationalityEstimate(np.logspace(-1, 2, 11), window=10, per_reference=True)
        for t in range(30):
            x = 0.3 * rng.uniform(-1, 1, d) + 0.3 * rng.standard_normal((4, d))
            draws = _spread_draws(centre, 0.3, rng, 256 + 16)
            ok.observe(x, np.argsort(-(x @ w)), draws[16:], draws[:16])
            bad.observe(x, _pl_ranking(x @ w, rng), draws[16:], draws[:16])
            if t >= 5:
                pooled.append(ok.consistency() < 1)
                floor.append(ok.floor_consistency(3) < 1)
                noisy.append(bad.floor_consistency(3) < 1)
    assert np.mean(pooled) > 0.3
    assert np.mean(floor) < min(0.25, 0.6 * np.mean(pooled))
    assert np.mean(noisy) > 0.9
