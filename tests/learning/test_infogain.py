"""Information gain against the direct mutual-information formula, and the subset searches."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from rankapp.learning.infogain import (
    information_gain,
    information_gain32,
    select,
    select_exhaustive,
    select_greedy,
    select_medoids,
)


def _log_sum_exp(values: list[float]) -> float:
    top = max(values)
    return top + math.log(sum(math.exp(v - top) for v in values))


def direct_mutual_information(x: np.ndarray, w: np.ndarray, beta: float) -> float:
    """I(R; W) = sum_m (1/M) sum_r p(r|w_m) log(p(r|w_m) / p(r)), rankings enumerated
    (plain Python, in log space so that beta * reward of 1e3 stays exact)."""
    def log_p_rank(perm: tuple[int, ...], wm: np.ndarray) -> float:
        u = [beta * float(xi @ wm) for xi in x]
        logp, rest = 0.0, list(perm)
        for item in perm:
            logp += u[item] - _log_sum_exp([u[j] for j in rest])
            rest.remove(item)
        return logp

    perms = list(itertools.permutations(range(len(x))))
    table = [[log_p_rank(r, wm) for r in perms] for wm in w]
    log_marginal = [_log_sum_exp([row[i] for row in table]) - math.log(len(w))
                    for i in range(len(perms))]
    return sum(math.exp(row[i]) * (row[i] - log_marginal[i])
               for row in table for i in range(len(perms))) / len(w)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_information_gain_equals_direct_formula(k: int) -> None:
    rng = np.random.default_rng(k)
    x = rng.uniform(-1, 1, size=(k, 3))
    w = rng.normal(scale=0.5, size=(7, 3))
    assert information_gain(x, w, beta=4.0) == pytest.approx(
        direct_mutual_information(x, w, 4.0), rel=1e-9, abs=1e-12)


def test_information_gain_weighted_and_batched() -> None:
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, size=(6, 4, 3))
    w = rng.normal(size=(5, 3))
    batch = information_gain(x, w, beta=2.0)
    assert batch.shape == (6,)
    assert np.allclose(batch, [information_gain(q, w, beta=2.0) for q in x])
    # integer weights = repeating samples
    counts = np.array([1, 2, 3, 1, 1])
    weighted = information_gain(x[0], w, 2.0, weights=counts / counts.sum())
    assert weighted == pytest.approx(information_gain(x[0], np.repeat(w, counts, axis=0), 2.0))


def test_single_precision_information_gain_ranks_questions_as_double_does() -> None:
    """informative-revealing's continuous questions: 64 random ones of 4 items at d = 32,
    belief samples of beta * w from tight to wide: IG to 1e-5 nats and the same best."""
    rng = np.random.default_rng(6)
    for spread in (0.3, 1.0, 3.0, 10.0):
        questions = rng.uniform(-1, 1, size=(64, 4, 32))
        samples = spread * rng.normal(size=(64, 32)) / np.sqrt(32)
        double = information_gain(questions, samples, 1.0)
        single = information_gain32(questions, samples, 1.0)
        assert single.dtype == np.float64 and single.shape == (64,)
        assert np.abs(single - double).max() < 1e-5
        assert int(np.argmax(single)) == int(np.argmax(double))


def test_information_gain_bounds_and_extremes() -> None:
    rng = np.random.default_rng(6)
    w = rng.normal(size=(40, 3))
    x = rng.uniform(-1, 1, size=(4, 3))
    ig = information_gain(x, w, beta=10.0)
    assert 0.0 <= ig <= math.log(math.factorial(4)) + 1e-12
    assert information_gain(np.zeros((4, 3)), w, beta=10.0) == pytest.approx(0.0, abs=1e-12)
    assert information_gain(x, w[:1], beta=10.0) == pytest.approx(0.0, abs=1e-12)
    # beta * reward ~ 1e3: set sums underflow and the per-ranking path takes over, exactly
    assert information_gain(100 * x, w, beta=10.0) == pytest.approx(
        direct_mutual_information(100 * x, w, 10.0), rel=1e-9, abs=1e-12)


def test_searches_return_distinct_indices_and_rank_as_expected() -> None:
    rng = np.random.default_rng(7)
    pool = rng.uniform(-1, 1, size=(9, 4))
    w = rng.normal(scale=0.4, size=(32, 4))
    best = select_exhaustive(pool, 3, w, 10.0)
    all_ig = {c: information_gain(pool[list(c)], w, 10.0)
              for c in itertools.combinations(range(9), 3)}
    assert tuple(best) == max(all_ig, key=all_ig.get)
    greedy = select_greedy(pool, 3, w, 10.0)
    medoids = select_medoids(pool, 3, rng)
    for chosen in (greedy, medoids):
        assert len(set(chosen.tolist())) == 3
    # greedy comes close to the optimum, well above a typical subset
    greedy_ig = information_gain(pool[greedy], w, 10.0)
    assert greedy_ig >= 0.9 * all_ig[tuple(best)]
    assert greedy_ig > np.mean(list(all_ig.values())) + 0.1
    assert sorted(select("exhaustive", pool[:3], 3, w, 10.0, rng).tolist()) == [0, 1, 2]
    with pytest.raises(ValueError, match="search must be"):
        select("best", pool, 3, w, 10.0, rng)


def test_row_std_equals_numpys_bit_for_bit() -> None:
    """The greedy search's first item is the argmax of this spread: it must be numpy's."""
    from rankapp.learning.infogain import _row_std

    rng = np.random.default_rng(5)
    for shape in [(30, 256), (7, 3), (1, 1000)]:
        u = rng.standard_normal(shape) * 10.0 ** rng.uniform(-3, 3)
        np.testing.assert_array_equal(_row_std(u), u.std(axis=1))
