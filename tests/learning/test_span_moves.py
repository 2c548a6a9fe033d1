"""Moves in the span of the told queries: the same likelihood in fewer coordinates, the rest
of w drawn exactly, so the posterior is kept."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning.belief import ImportanceBelief, SMCBelief, _StoredRankings, uniform_ball


def told(rng: np.random.Generator, t: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """``t`` queries of 4 items, item-major as the belief stores them, ranked by a w*."""
    w_star = rng.standard_normal(d)
    queries = [rng.uniform(-1, 1, (4, d)) for _ in range(t)]
    ordered = np.stack([q[np.argsort(-(q @ w_star))] for q in queries])  # (t, 4, d)
    return ordered.transpose(1, 0, 2).reshape(-1, d), w_star


def reference_posterior(queries: np.ndarray, beta: float) -> ImportanceBelief:
    """A 300k-particle importance sampler told ``queries`` (t, 4, d), each best first."""
    reference = ImportanceBelief(queries.shape[2], 300_000, beta, "ranking",
                                 np.random.default_rng(3))
    for q in queries:
        reference.update(q, np.arange(4))
    return reference


@pytest.mark.parametrize("likelihood", ["ranking", "top"])
def test_rankings_in_span_coordinates_score_as_in_the_full_space(likelihood: str) -> None:
    d, t = 32, 5  # 15 differences: 16 coordinates
    history, _ = told(np.random.default_rng(0), t, d)
    stored = _StoredRankings(history, t, 10.0, likelihood)
    basis, span = stored.in_span()
    m = span.relative.shape[1]
    assert m == 16
    np.testing.assert_allclose(basis.T @ basis, np.eye(d), atol=1e-12)
    # every difference lies in the first m columns' span
    inside = stored.relative @ basis[:, :m] @ basis[:, :m].T
    np.testing.assert_allclose(inside, stored.relative, atol=1e-12)
    w = uniform_ball(200, d, np.random.default_rng(1))
    np.testing.assert_allclose(span.loglik(w @ basis[:, :m]), stored.loglik(w), rtol=1e-10)
    a32 = (w @ basis[:, :m]).astype(np.float32)
    np.testing.assert_allclose(span.loglik_single(a32), stored.loglik(w), rtol=1e-4)


def test_no_span_once_the_differences_fill_the_space() -> None:
    d = 32
    for t, expected in ((1, 8), (2, 8), (3, 16), (8, 24), (9, None), (20, None)):
        history, _ = told(np.random.default_rng(t), t, d)
        got = _StoredRankings(history, t, 10.0, "ranking").in_span()
        assert (None if got is None else got[1].relative.shape[1]) == expected, t


@pytest.mark.parametrize("d", [32, 9])
def test_span_moves_keep_the_posterior_including_the_unseen_directions(d: int) -> None:
    """Two rankings (8 moved coordinates; 24 drawn at d = 32, 1 at d = 9): after resampling
    and moving every round, the particles' mean, their squared norm and its part outside
    the span match a 300k-particle importance sampler. Drawing the rest with the radius
    law of the whole ball (u^(1/d) instead of u^(1/(d-m))) misses the norm by .014 at
    d = 32, not drawing its radius at all by .058."""
    beta = 3.0
    rng = np.random.default_rng(2)
    history, w_star = told(rng, 2, d)
    queries = history.reshape(4, 2, d).transpose(1, 0, 2)  # already best first
    reference = reference_posterior(queries, beta)
    means, norms, outside = [], [], []
    for seed in range(4):
        smc = SMCBelief(d, 4000, beta, "ranking", np.random.default_rng(10 + seed),
                        resample_below=1.01, move_budget=320, move_space="span")
        for q in queries:
            smc.update(q, np.arange(4))
        assert smc.resamples == 2
        basis, span = smc._stored_rankings(smc._history(), 2).in_span()
        perp = basis[:, span.relative.shape[1]:]
        means.append(smc.mean())
        norms.append(smc.weights @ np.einsum("ij,ij->i", smc.particles, smc.particles))
        outside.append(smc.weights @ ((smc.particles @ perp) ** 2).sum(axis=1))
    ref_sq = np.einsum("ij,ij->i", reference.particles, reference.particles)
    ref_out = ((reference.particles @ perp) ** 2).sum(axis=1)
    assert np.abs(np.mean(means, axis=0) - reference.mean()).max() < 0.02
    assert abs(np.mean(norms) - reference.weights @ ref_sq) < 0.006
    assert abs(np.mean(outside) - reference.weights @ ref_out) < 0.006


def test_the_span_moves_are_the_default_learners_and_full_moves_remain_an_option() -> None:
    from rankapp.learning import PreferenceLearner

    assert PreferenceLearner(dim=8).belief.move_space == "span"
    assert PreferenceLearner(dim=8, options={"move_space": "full"}).belief.move_space == "full"
    with pytest.raises(ValueError, match="move_space"):
        SMCBelief(8, 100, move_space="diagonal")
