"""The simulation metrics on cases worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, stats

from rankapp.simulation.metrics import (
    RegretMeter,
    alignment,
    auc,
    curve_auc,
    mean_se,
    quality,
    regret,
    regret_points,
)


def test_alignment_is_cosine() -> None:
    assert alignment(np.array([2.0, 0.0]), np.array([0.5, 0.5])) == pytest.approx(np.sqrt(0.5))
    assert alignment(np.array([1.0, 0.0]), np.array([-3.0, 0.0])) == pytest.approx(-1.0)
    assert alignment(np.zeros(3), np.ones(3)) == 0.0


def test_quality_is_mean_cosine_of_items() -> None:
    w = np.array([0.3, 0.0])
    items = np.array([[1.0, 0.0], [0.0, 2.0], [-1.0, 1.0]])
    assert quality(items, w) == pytest.approx((1.0 + 0.0 - np.sqrt(0.5)) / 3)


def test_regret_is_zero_for_the_true_weights_and_hand_computed_otherwise() -> None:
    rng = np.random.default_rng(0)
    w_star = np.array([0.6, -0.2, 0.1])
    points = rng.standard_normal((5000, 3))
    assert regret(w_star, w_star, points) == 0.0
    assert regret(5 * w_star, w_star, points) == 0.0  # scale does not matter
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [0.6, 0.6]])
    meter = RegretMeter(np.array([1.0, 0.0]), pts)
    assert meter(np.array([0.0, 1.0])) == pytest.approx(1.0)
    assert meter(np.array([1.0, 1.0])) == pytest.approx(0.4)
    assert meter(np.array([1.0, 0.2])) == 0.0


def test_regret_averages_m_w_star_one_minus_alignment_over_the_points() -> None:
    """Over the draw of the N(0, I) points, regret is M |w*| (1 - cos(ŵ, w*)), M = E max of
    the points' N(0, 1) projections: why regret is pinned by alignment (docs/learning.md,
    "Regret is pinned by alignment")."""
    dim, n, draws, cos = 8, 5000, 400, 0.8
    rng = np.random.default_rng(3)
    w_star = 0.7 * np.eye(dim)[0]
    w_hat = 2.5 * (cos * np.eye(dim)[0] + np.sqrt(1 - cos**2) * np.eye(dim)[1])
    values = [regret(w_hat, w_star, regret_points(dim, rng, n)) for _ in range(draws)]
    m = integrate.quad(lambda x: x * n * stats.norm.cdf(x) ** (n - 1) * stats.norm.pdf(x),
                       -10, 10, limit=200)[0]
    se = np.std(values, ddof=1) / np.sqrt(draws)
    assert abs(np.mean(values) - m * 0.7 * (1 - cos)) < 4 * se


def test_auc_trapezoid_with_dx_one_over_rounds() -> None:
    ones = np.ones(30)
    assert auc(ones) == pytest.approx(29 / 30)
    # the leading 0 on alignment: (0 + 1)/2 * 1/30 + 29 * 1/30
    assert auc(ones, leading_zero=True) == pytest.approx(29.5 / 30)
    assert curve_auc("alignment", ones) == pytest.approx(29.5 / 30)
    assert curve_auc("quality", ones) == pytest.approx(29 / 30)
    ramp = np.array([0.0, 0.5, 1.0])  # dx = 1/3: (0 + .5)/2/3 + (.5 + 1)/2/3
    assert auc(ramp) == pytest.approx(1 / 3)
    assert auc(ramp, leading_zero=True) == pytest.approx(1 / 3)
    batch = np.stack([ones, 2 * ones])
    np.testing.assert_allclose(auc(batch), [29 / 30, 58 / 30])


def test_mean_and_standard_error() -> None:
    mean, se = mean_se(np.array([1.0, 2.0, 3.0, 4.0]))
    assert mean == pytest.approx(2.5)
    assert se == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)
