"""cmaes-ig scores IG at the rationality the user's rankings show (``ig_consistency``)."""

from __future__ import annotations

import numpy as np
import pytest

import rankapp.learning.samplers.cmaes_ig as cmaes_ig
from rankapp.learning import PreferenceLearner
from rankapp.learning.infogain import information_gain


def _draws_scored(monkeypatch: pytest.MonkeyPatch, consistency: float,
                  options: dict[str, float]) -> np.ndarray:
    """The belief draws IG chose the first query with, the user reading ``consistency``
    (patched: the noise estimate's reading of the rankings is tested in test_noise.py)."""
    seen: list[np.ndarray] = []

    def select(search, pool, k, samples, beta, rng):
        seen.append(np.array(samples))
        return real_select(search, pool, k, samples, beta, rng)

    real_select = cmaes_ig.select
    monkeypatch.setattr(cmaes_ig, "select", select)
    monkeypatch.setattr(cmaes_ig.RationalityEstimate, "consistency", lambda self: consistency)
    PreferenceLearner(dim=6, seed=5, options=options).ask()
    assert len(seen) == 1
    return seen[0]


@pytest.mark.parametrize("power", [1.0, 0.5])
def test_a_less_consistent_user_gets_ig_at_their_rationality(monkeypatch, power) -> None:
    """Read at consistency 0.25, IG's draws of beta * w are scaled by 0.25 ** power; the
    same learner with ig_consistency 0 draws the very same w (the scaling takes no random
    numbers) and scores them at the belief's beta."""
    plain = _draws_scored(monkeypatch, 0.25, {"ig_consistency": 0.0})
    scaled = _draws_scored(monkeypatch, 0.25, {"ig_consistency": power})
    np.testing.assert_array_equal(scaled, plain * 0.25 ** power)


def test_a_consistent_user_gets_ig_at_the_beliefs_rationality(monkeypatch) -> None:
    plain = _draws_scored(monkeypatch, 1.7, {"ig_consistency": 0.0})
    np.testing.assert_array_equal(_draws_scored(monkeypatch, 1.7, {}), plain)


def test_at_a_lower_rationality_ig_prefers_items_further_apart() -> None:
    """Why: of two queries whose differences point the same way, the one with the wider
    gaps is the more informative for a noisy user, and not for a near-argmax one."""
    rng = np.random.default_rng(0)
    w = rng.standard_normal((400, 3)) * 0.3 + np.array([1.0, 0.0, 0.0])
    close = np.array([[0.1, 0.0, 0.0], [0.0, 0.05, 0.0], [-0.1, 0.0, 0.05]])
    wide = close * 8.0
    gain = {beta: (information_gain(wide, w, beta) - information_gain(close, w, beta))
            for beta in (0.5, 30.0)}
    assert gain[0.5] > 0.0 > gain[30.0]
