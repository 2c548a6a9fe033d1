"""The learning core's fast paths against their plain references."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning.belief import _StoredRankings, uniform_ball
from rankapp.learning.nearest import first_distinct
from rankapp.learning.normals import standard_normal32
from rankapp.learning.samplers.cmaes import CMAState


def test_first_distinct_equals_numpy_unique_with_many_repeats() -> None:
    rng = np.random.default_rng(1)
    for _ in range(200):
        n, d = int(rng.integers(1, 60)), int(rng.integers(1, 6))
        x = np.clip(2 * rng.standard_normal((n, d)), -1, 1)
        if rng.random() < 0.5:
            x = np.round(x)  # corners: many repeated rows
        reference = np.sort(np.unique(x, axis=0, return_index=True)[1])
        assert np.array_equal(first_distinct(x), reference)


@pytest.mark.parametrize("likelihood", ["ranking", "top"])
@pytest.mark.parametrize(("dim", "spread"), [(8, 1.0), (32, 1.0), (32, 0.3)])
def test_single_precision_loglik_matches_double(likelihood: str, dim: int,
                                                spread: float) -> None:
    """The moves' single-precision log-likelihood (products of as many suffix sums as its
    range allows before each log) is the double one to a few 1e-7 relative."""
    rng = np.random.default_rng(dim)
    history = spread * rng.uniform(-1, 1, size=(4 * 30, dim))
    w = uniform_ball(500, dim, rng)
    stored = _StoredRankings(history, 30, 10.0, likelihood)
    assert stored.single
    double = stored.loglik(w)
    single = stored.loglik_single(w.astype(np.float32))
    assert np.abs(single - double).max() < 1e-6 * np.abs(double).max() + 1e-4


def test_box_muller_normals_are_standard() -> None:
    z = standard_normal32(np.random.default_rng(2), 200_001)
    assert z.shape == (200_001,) and z.dtype == np.float32
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1) < 0.01
    assert abs(np.mean(np.abs(z) > 1.96) - 0.05) < 0.003


def test_redraws_keep_the_law_of_redrawing_each_sample_in_turn() -> None:
    """One shared stream of redraws gives each sample outside the box the same chance to be
    redrawn inside (1 - (1 - p)^tries) as redrawing it alone, and inside points only."""
    state = CMAState(4, 0.9, 4, np.random.default_rng(3))
    x = np.array([state.sample_in_box(400, "resample", budget=800) for _ in range(20)])
    assert np.all(np.abs(x) <= 1.0)
    rate = np.mean(np.all(np.abs(state.sample(200_000)) <= 1.0, axis=1))
    clipped = np.mean(np.any(np.abs(x) == 1.0, axis=2))  # kept outside, then clipped
    expected = (1 - rate) * (1 - rate) ** 2  # outside at first, and all 2 tries outside
    assert clipped == pytest.approx(expected, rel=0.15)
