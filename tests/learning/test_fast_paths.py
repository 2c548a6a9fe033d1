"""The learning core's fast paths against their plain references."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rankapp.learning.belief import _StoredRankings, uniform_ball
from rankapp.learning.nearest import first_distinct
from rankapp.learning.normals import standard_normal32
from rankapp.learning.samplers.cmaes import CMAState, _BoxDraws
from rankapp.learning.samplers.cmaes_kmeans import kmeans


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


@pytest.mark.parametrize("likelihood", ["ranking", "top"])
def test_single_precision_loglik_of_wide_queries_rescores_overflowing_particles(
        likelihood: str) -> None:
    """Queries whose items lie far apart (beta |x_j - x_last| up to 110, as revealing
    questions' corners give) stay on the single-precision path; the particles whose exps
    overflow it (w along x_j - x_last, |w| near 1) get the double value, the rest match it."""
    rng = np.random.default_rng(5)
    dim, t = 32, 12
    history = rng.uniform(-1, 1, size=(4 * t, dim))
    far = np.sign(rng.standard_normal(dim))  # one query's best item and its opposite last
    history[0], history[3 * t] = far, -far  # (item-major: row k*t + j is item k of query j)
    stored = _StoredRankings(history, t, 10.0, likelihood)
    assert stored.single and not stored.exact32
    w = uniform_ball(400, dim, rng)
    w[:40] = far / np.linalg.norm(far) * rng.uniform(0.9, 1.0, (40, 1))  # these overflow
    double = stored.loglik(w)
    single = stored.loglik_single(w.astype(np.float32))
    assert np.all(np.isfinite(single))
    assert np.abs(single - double).max() < 1e-6 * np.abs(double).max() + 1e-3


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


def _inside_reference(draws: _BoxDraws, rng: np.random.Generator, k: int
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The staged box test with every stage's normals copied before use."""
    alive, z = np.arange(k), np.empty((k, 0), dtype=np.float32)
    for lower_t, mean in draws._blocks:
        new = standard_normal32(rng, len(alive) * len(mean)).reshape(len(alive), -1).copy()
        z = np.concatenate([z, new], axis=1)
        ok = np.abs(z @ lower_t + mean).max(axis=1) <= 1.0
        alive, z = alive[ok], z[ok]
    rows = np.empty((len(alive), len(draws.mean)))
    rows[:, draws.order] = z.astype(float) @ draws.lower.T + draws.mean
    return alive, rows


@pytest.mark.parametrize(("sigma", "k"), [(0.3, 200), (0.25, 20), (0.6, 500)])
def test_staged_box_draws_keep_their_normals_across_stages(sigma: float, k: int) -> None:
    """The first stage reads the normals' reused buffer in place: the next stage's draws
    into it must not reach the survivors (same draws, same rows as copying them)."""
    state = CMAState(32, sigma, 4, np.random.default_rng(8), x0=np.full(32, 0.4))
    state.sample(1)  # pycma's eigendecomposition up to date
    fast, plain = np.random.default_rng(9), np.random.default_rng(9)
    draws = _BoxDraws(state.es, 1.0, fast)
    got = draws.inside(k)
    want = _inside_reference(draws, plain, k)
    assert 0 < len(want[0]) < k  # some draws survive every stage, some leave
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])


def _kmeans_reference(x: np.ndarray, k: int, rng: np.random.Generator,
                      iterations: int = 20) -> np.ndarray:
    """k-means++ with every centre's distances recomputed at each pick, and Lloyd's steps by
    ``mean(axis=0)`` (the labels by the same |c|^2 - 2 x.c as the fast path)."""
    centres = [x[int(rng.integers(len(x)))]]
    for _ in range(1, k):
        d2 = np.min(((x[:, None, :] - np.array(centres)[None]) ** 2).sum(-1), axis=1)
        total = d2.sum()
        idx = int(rng.choice(len(x), p=d2 / total)) if total > 0 else int(rng.integers(len(x)))
        centres.append(x[idx])
    c = np.array(centres)
    previous = None
    for _ in range(iterations):
        label = np.argmin(np.einsum("ij,ij->i", c, c) - 2.0 * (x @ c.T), axis=1)
        if previous is not None and np.array_equal(label, previous):
            break
        previous = label
        new = np.array([x[label == j].mean(axis=0) if np.any(label == j) else c[j]
                        for j in range(k)])
        if np.allclose(new, c):
            break
        c = new
    return c


@settings(max_examples=200, deadline=None)
@given(n=st.integers(5, 60), d=st.integers(1, 8), k=st.integers(2, 5),
       repeats=st.integers(0, 3), seed=st.integers(0, 2**32 - 1))
def test_kmeans_equals_its_plain_reference(n: int, d: int, k: int, repeats: int,
                                           seed: int) -> None:
    """The fast k-means (seeding distances kept and updated by the newest centre only) gives
    the reference's centres bit for bit and leaves the generator where it does, also with
    repeated rows and corners (ties, zero distances)."""
    rng = np.random.default_rng(seed)
    x = np.clip(1.5 * rng.standard_normal((n, d)), -1, 1)
    if repeats:
        x[rng.integers(0, n, n // 2)] = x[rng.integers(0, n)]  # many copies of one row
    if repeats > 1:
        x = np.round(x)  # corners
    fast_rng, ref_rng = np.random.default_rng(seed + 1), np.random.default_rng(seed + 1)
    assert np.array_equal(kmeans(x, k, fast_rng), _kmeans_reference(x, k, ref_rng))
    assert fast_rng.bit_generator.state == ref_rng.bit_generator.state


def test_nearest_keeps_single_precision_candidates_only_for_a_set_that_cannot_change() -> None:
    """A learner's read-only candidates are converted once; a writable set changed in place
    (or a read-only view of it) is read afresh at every call."""
    from rankapp.learning import nearest as nearest_module
    from rankapp.learning.nearest import nearest

    rng = np.random.default_rng(4)
    points = rng.uniform(-1, 1, (20, 5))
    frozen = rng.uniform(-1, 1, (300, 5))
    frozen.setflags(write=False)
    first = nearest(points, frozen)
    assert nearest_module._SINGLE and nearest_module._SINGLE[0][0] is frozen
    np.testing.assert_array_equal(nearest(points, frozen), first)
    writable = frozen.copy()
    view = writable.view()
    view.setflags(write=False)
    for cands in (writable, view):
        before = nearest(points, cands)
        np.testing.assert_array_equal(before, first)
        writable[before[0]] += 10.0  # the first point's nearest row moves far away
        assert nearest(points, cands)[0] != before[0]
        writable[before[0]] -= 10.0
    brute = np.argmin(((points[:, None] - frozen[None]) ** 2).sum(-1), axis=1)
    np.testing.assert_array_equal(first, brute)
