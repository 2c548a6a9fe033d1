"""The Metropolis-adjusted Langevin kernel of the SMC belief (``move_kernel="mala"``): an exact
log-likelihood gradient, a kernel that leaves the posterior invariant, and the option's path."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning import PreferenceLearner
from rankapp.learning.belief import SMCBelief, _StoredRankings, uniform_ball
from rankapp.learning.presets import LearnerConfig, parse_options


def stored_rankings(likelihood: str, n_items: int, beta: float, seed: int = 0):
    rng = np.random.default_rng(seed)
    belief = SMCBelief(5, 10, beta=beta, likelihood=likelihood, rng=rng)
    for _ in range(6):
        belief._ordered.append(rng.uniform(-1, 1, (n_items, 5)))
    return belief._stored_rankings(belief._history(), 6), uniform_ball(7, 5, rng)


@pytest.mark.parametrize("likelihood", ["ranking", "top"])
@pytest.mark.parametrize("n_items", [2, 3, 4])
def test_gradient_matches_finite_differences(likelihood: str, n_items: int) -> None:
    stored, w = stored_rankings(likelihood, n_items, beta=3.0)
    ll, grad = (a.copy() for a in stored.loglik_grad(w))
    assert np.allclose(ll, stored.loglik(w), atol=1e-12)
    eps, fd = 1e-6, np.empty_like(w)
    for j in range(w.shape[1]):
        e = np.zeros(w.shape[1])
        e[j] = eps
        fd[:, j] = (stored.loglik(w + e) - stored.loglik(w - e)) / (2 * eps)
    assert np.abs(grad).max() > 1.0  # a gradient worth checking
    assert np.allclose(grad, fd, atol=1e-6)
    # single precision agrees to its rounding
    ll32, grad32 = stored.loglik_grad(w.astype(np.float32))
    assert ll32.dtype == grad32.dtype == np.float32
    assert np.allclose(ll32, ll, atol=1e-4) and np.allclose(grad32, grad, atol=1e-4)


def test_gradient_in_another_frame() -> None:
    """Given the relative utilities' matrix times A, the gradient is w.r.t. v, w = v A^T."""
    stored, w = stored_rankings("ranking", 4, beta=3.0)
    a = np.linalg.cholesky(np.cov(uniform_ball(50, 5, np.random.default_rng(1)).T))
    v = np.linalg.solve(a, w.T).T
    _, grad_w = (x.copy() for x in stored.loglik_grad(w))
    ll_v, grad_v = stored.loglik_grad(v, stored._relative_and_chosen @ a)
    assert np.allclose(ll_v, stored.loglik(w))
    assert np.allclose(grad_v, grad_w @ a)


def exact_posterior(beta: float, queries: int):
    """A belief on a 2-D posterior of a few rankings whose particles are exact draws
    (rejection from the prior), and that posterior's mean and sd on a fine grid."""
    rng, d, n = np.random.default_rng(0), 2, 4000
    w_star = np.array([0.75, -0.6])  # |w*| near 1: the ball's edge matters
    belief = SMCBelief(d, n, beta=beta, rng=np.random.default_rng(3), move_kernel="mala",
                       n_moves=0)
    for _ in range(queries):
        x = rng.uniform(-1, 1, (3, d))
        belief.update(x, np.argsort(-(x @ w_star)))
    stored = belief._stored_rankings(belief._history(), queries)
    g = np.linspace(-1, 1, 1201)
    grid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    grid = grid[np.einsum("ij,ij->i", grid, grid) <= 1.0]
    log_p = stored.loglik(grid)
    p = np.exp(log_p - log_p.max())
    p /= p.sum()
    mean = p @ grid
    sd = np.sqrt(p @ (grid - mean) ** 2)
    draws, source = [], np.random.default_rng(2)
    while sum(len(x) for x in draws) < n:
        u = uniform_ball(50_000, d, source)
        draws.append(u[source.random(len(u)) < np.exp(stored.loglik(u) - log_p.max())])
    belief.particles = np.vstack(draws)[:n]
    belief.log_weights = np.zeros(n)
    belief._ll = stored.loglik(belief.particles)
    return belief, stored, mean, sd


@pytest.mark.parametrize(("beta", "queries", "single"), [(5.0, 4, True), (10.0, 8, True),
                                                         (40.0, 6, False)])
def test_kernel_leaves_the_posterior_invariant(beta: float, queries: int, single: bool) -> None:
    """From exact draws, 100 MALA moves keep the particles' mean within 4 standard errors
    of the exact posterior's and their sd within 5 % (a missing or wrong reverse-proposal
    term moves the mean by 7-25 standard errors, a missing ball rejection by hundreds)."""
    belief, stored, mean, sd = exact_posterior(beta, queries)
    assert stored.exact32 is single  # single precision, and double (wide utilities)
    check_phase_keeps_posterior(belief, stored, mean, sd, (0.4, 0.75), 0.95)


def check_phase_keeps_posterior(belief: SMCBelief, stored: _StoredRankings, mean: np.ndarray,
                                sd: np.ndarray, acceptance: tuple[float, float],
                                moved: float) -> None:
    """A phase of 100 moves from exact draws: acceptance within ``acceptance``, more than
    ``moved`` of the particles moved, all in the ball, mean within 4 standard errors of the
    exact posterior's, sd within 5 %, and the kept log-likelihoods right."""
    start = belief.particles.copy()
    belief.n_moves = belief.max_moves = 100
    belief._resample_move()
    assert acceptance[0] < belief.last_acceptance < acceptance[1]
    w = belief.particles
    assert np.linalg.norm(w, axis=1).max() <= 1.0
    assert np.mean(np.linalg.norm(w - start, axis=1) > 0) > moved  # the particles moved
    se = sd / np.sqrt(len(w))
    assert np.all(np.abs(w.mean(axis=0) - mean) < 4 * se)
    assert np.allclose(w.std(axis=0), sd, rtol=0.05)
    assert np.allclose(belief._ll, stored.loglik(w), atol=1e-3)  # the kept log-likelihoods


def test_option_reaches_the_belief_and_learns_at_d32() -> None:
    assert LearnerConfig().move_kernel == "imh"  # the default: independence moves
    options = parse_options(["move_kernel=mala"])
    learner = PreferenceLearner(dim=32, sampler="cmaes-ig", query_size=4, seed=0,
                                options=options)
    assert learner.belief.move_kernel == "mala"
    rng = np.random.default_rng(1)
    w_star = rng.standard_normal(32)
    w_star /= np.linalg.norm(w_star)
    for _ in range(15):
        q = learner.ask()
        learner.tell([int(i) for i in np.argsort(-(q.features @ w_star))])
    assert learner.belief.resamples >= 5
    assert 0.3 < learner.belief.last_acceptance < 0.8
    m = learner.belief.mean()
    assert m @ w_star / np.linalg.norm(m) > 0.7  # (0.84 with the random-walk moves)
    with pytest.raises(ValueError, match="move_kernel"):
        parse_options(["move_kernel=nuts"])
