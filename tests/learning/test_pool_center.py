"""cmaes-ig's pool centre: pulled from CMA-ES's mean toward the belief's estimate."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning import PreferenceLearner


def _ranked(learner: PreferenceLearner, w: np.ndarray, rounds: int) -> list[float]:
    """Rank ``rounds`` queries by w (an argmax user); the mean cosine of each query's items
    to w (the query quality of the simulation study)."""
    quality = []
    for _ in range(rounds):
        x = np.asarray(learner.ask().features, float)
        quality.append(float(np.mean(x @ w / (np.linalg.norm(x, axis=1) * np.linalg.norm(w)))))
        learner.tell([int(i) for i in np.argsort(-(x @ w))])
    return quality


def _expected_center(learner: PreferenceLearner, pull: float) -> np.ndarray:
    """m + pull (t - m), t the point of CMA-ES's norm along the posterior mean, clipped."""
    mean, estimate = learner.sampler.cma.mean, learner.belief.mean()
    target = np.clip(estimate * np.linalg.norm(mean) / np.linalg.norm(estimate), -1.0, 1.0)
    return mean + pull * (target - mean)


@pytest.mark.parametrize("pull", [0.5, 1.0])
def test_the_centre_lies_toward_the_estimate_at_cma_es_norm(pull: float) -> None:
    rng = np.random.default_rng(4)
    w = rng.standard_normal(8)
    learner = PreferenceLearner(dim=8, seed=2, options={"center_pull": pull})
    _ranked(learner, w, 6)
    mean, estimate = learner.sampler.cma.mean, learner.belief.mean()
    center = learner.sampler.pool_center(estimate)
    np.testing.assert_allclose(center, _expected_center(learner, pull))

    def cos(a: np.ndarray) -> float:
        return float(a @ estimate / (np.linalg.norm(a) * np.linalg.norm(estimate)))

    assert cos(center) > cos(mean)


def test_no_pull_draws_the_pool_at_cma_es_mean() -> None:
    learner = PreferenceLearner(dim=8, seed=2, options={"center_pull": 0.0})
    _ranked(learner, np.ones(8), 3)
    learner.ask()
    assert learner.sampler.center is None


@pytest.mark.parametrize("discrete", [False, True])
def test_the_default_pull_is_full_in_continuous_mode_and_half_in_discrete(discrete: bool) -> None:
    """center_pull None (the default): 1 over the box, 0.5 over a dataset's rows, where a
    full pull lowers the shown rows' reward percentile (docs/learning.md)."""
    rng = np.random.default_rng(5)
    rows = rng.uniform(-1.0, 1.0, (300, 6)) if discrete else None
    learner = PreferenceLearner(dim=6, seed=1, candidates=rows)
    assert learner.config.center_pull is None
    _ranked(learner, rng.standard_normal(6), 5)
    np.testing.assert_allclose(learner.sampler.pool_center(learner.belief.mean()),
                               _expected_center(learner, 0.5 if discrete else 1.0))
