"""Hamiltonian moves that reflect off the unit sphere (``move_kernel="hmc"``): the
reflection's geometry, a reversible trajectory, a kernel that leaves the posterior
invariant, and the option's path."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning import PreferenceLearner
from rankapp.learning.belief import SMCBelief, uniform_ball
from rankapp.learning.hamiltonian import leapfrog, reflect_drift
from rankapp.learning.presets import parse_options
from tests.learning.test_mala import check_phase_keeps_posterior, exact_posterior, stored_rankings


def anisotropic_cov(d: int, seed: int = 0) -> np.ndarray:
    """A covariance with axes 0.05-0.5 in random directions (an ellipsoid's metric)."""
    rng = np.random.default_rng(seed)
    basis, _ = np.linalg.qr(rng.standard_normal((d, d)))
    return (basis * np.linspace(0.05, 0.5, d) ** 2) @ basis.T


def energy(q: np.ndarray, cov: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", q @ np.linalg.inv(cov), q) / 2


def test_reflection_keeps_the_energy_and_the_ball() -> None:
    """A long flat drift from near the sphere: every particle reflects several times, ends
    in the ball and keeps q^T C^-1 q (the mirror of the naive normal w, not C w, changes it
    by up to tens of percent)."""
    d, n = 6, 400
    cov = anisotropic_cov(d)
    rng = np.random.default_rng(1)
    x = uniform_ball(n, d, rng) * 0.999
    q = rng.standard_normal((n, d)) @ np.linalg.cholesky(cov).T
    e0, x0 = energy(q, cov), x.copy()
    eps, new = np.full((n, 1), 0.5), np.empty((n, d))
    crossings = np.zeros(n, dtype=int)
    for _ in range(40):
        before = q.copy()
        assert not len(reflect_drift(x, q, eps, cov, new, max_reflections=100))
        crossings += np.any(q != before, axis=1)
        assert np.einsum("ij,ij->i", x, x).max() <= 1.0 + 1e-12
    assert crossings.min() >= 2  # every particle met the sphere, most many times
    assert np.allclose(energy(q, cov), e0, rtol=1e-10)
    assert not np.allclose(x, x0)
    # with the wrong normal (the sphere's in the frame w, ignoring the metric) it breaks
    x, q = x0.copy(), rng.standard_normal((n, d)) @ np.linalg.cholesky(cov).T
    e0 = energy(q, cov)
    for _ in range(10):
        reflect_drift(x, q, eps, np.eye(d), new, max_reflections=100)
    assert np.abs(energy(q, cov) / e0 - 1).max() > 0.1


def test_reflection_at_the_exact_crossing_point() -> None:
    """A particle on a chord is reflected where it meets the sphere, by the metric's
    normal C w: from the centre at velocity w = (0.6, 0.8) for time 1.5, with C = diag(4, 1),
    it meets the sphere at w after time 1 and leaves with w - 2 (q.w) / (w^T C w) C w."""
    x, q = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])
    reflect_drift(x, q, np.array([[1.5]]), np.eye(2), np.empty((1, 2)))
    assert np.allclose(x, [[0.5, 0.0]]) and np.allclose(q, [[-1.0, 0.0]])
    w, cov = np.array([0.6, 0.8]), np.diag([4.0, 1.0])
    x, q = np.zeros((1, 2)), w[None].copy()
    reflect_drift(x, q, np.array([[1.5]]), cov, np.empty((1, 2)))
    out = w - 2 * (w @ w) / (w @ cov @ w) * (cov @ w)
    assert np.allclose(q, [out]) and np.allclose(x, [w + 0.5 * out])
    assert np.allclose(energy(q, cov), energy(w[None], cov))


def test_a_drift_needing_too_many_reflections_is_reported_and_stays_in_the_ball() -> None:
    """A chord of length 10 in the unit ball needs at least 4 reflections: with at most 3
    the row is reported (its trajectory is rejected) and left on the sphere; others not."""
    x = np.array([[0.0, 0.0], [0.0, 0.0]])
    q = np.array([[1.0, 0.0], [0.0, 0.01]])
    stuck = reflect_drift(x, q, np.array([[10.0], [10.0]]), np.eye(2), np.empty((2, 2)),
                          max_reflections=3)
    assert list(stuck) == [0]
    assert np.isclose(np.linalg.norm(x[0]), 1.0) and np.allclose(x[1], [0.0, 0.1])
    assert np.allclose(np.abs(q[0]), [1.0, 0.0])


def test_trajectory_runs_back_with_negated_velocity() -> None:
    """Leapfrog steps with the likelihood's force and reflections, then the same number
    from the end with the velocity negated: back to the start (double precision)."""
    stored, _ = stored_rankings("ranking", 4, beta=3.0)
    d, n = 5, 300
    cov = anisotropic_cov(d, seed=2)
    rel = stored._relative_and_chosen
    grad_rel = rel @ cov

    def grad(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return stored.loglik_grad(x, rel, grad_rel)

    rng = np.random.default_rng(3)
    x0 = uniform_ball(n, d, rng)
    q0 = rng.standard_normal((n, d)) @ np.linalg.cholesky(cov).T
    eps = rng.uniform(0.05, 0.1, (n, 1))
    x, q, f = x0.copy(), q0.copy(), grad(x0)[1].copy()
    new = np.empty((n, d))
    h0 = energy(q0, cov) - stored.loglik(x0)
    ll, stuck = leapfrog(x, q, f, eps, 16, grad, cov, new)
    assert not stuck.any()
    h1 = energy(q, cov) - ll
    assert np.all(np.einsum("ij,ij->i", x, x) <= 1.0 + 1e-12)
    assert np.median(np.abs(h1 - h0)) < 0.2  # the energy nearly kept: a real trajectory
    # how many trajectories met the sphere: a straight run would end outside it
    straight = x0 + 16 * eps * q0
    assert np.mean(np.einsum("ij,ij->i", straight, straight) > 1) > 0.3
    q = -q
    leapfrog(x, q, f, eps, 16, grad, cov, new)
    assert np.allclose(x, x0, atol=1e-9) and np.allclose(q, -q0, atol=1e-9)


@pytest.mark.parametrize(("beta", "queries", "single", "radial"),
                         [(5.0, 4, True, 1), (10.0, 8, True, 1), (40.0, 6, False, 1),
                          (10.0, 8, True, 0)])
def test_kernel_leaves_the_posterior_invariant(beta: float, queries: int, single: bool,
                                               radial: int) -> None:
    """From exact draws, 100 trajectories (each followed by ``radial`` radial moves) keep the
    particles' mean within 4 standard errors of the exact posterior's and their sd within
    5 % (reflecting at a drift's end point instead of at the crossing moves the mean by
    10-47 standard errors, a radial move without its Jacobian lambda^d by 21-26)."""
    belief, stored, mean, sd = exact_posterior(beta, queries)
    belief.move_kernel, belief.hmc_radial = "hmc", radial
    assert stored.exact32 is single  # single precision, and double (wide utilities)
    check_phase_keeps_posterior(belief, stored, mean, sd, (0.6, 0.9), 0.99)


def test_option_reaches_the_belief_learns_at_d32_and_is_seeded() -> None:
    options = parse_options(["move_kernel=hmc", "hmc_steps=3", "n_moves=1", "move_budget=0"])
    rng = np.random.default_rng(1)
    w_star = rng.standard_normal(32)
    w_star /= np.linalg.norm(w_star)
    runs = []
    for _ in range(2):
        learner = PreferenceLearner(dim=32, sampler="cmaes-ig", query_size=4, seed=0,
                                    options=options)
        belief = learner.belief
        assert isinstance(belief, SMCBelief) and belief.move_kernel == "hmc"
        assert belief.hmc_steps == 3 and belief.hmc_radial == 1
        for _ in range(15):
            q = learner.ask()
            learner.tell([int(i) for i in np.argsort(-(q.features @ w_star))])
        runs.append(learner.belief.particles)
    assert learner.belief.resamples >= 5
    assert 0.5 < learner.belief.last_acceptance < 0.95
    m = learner.belief.mean()
    assert m @ w_star / np.linalg.norm(m) > 0.7  # (0.84 with the random-walk moves)
    assert np.array_equal(runs[0], runs[1])  # deterministic from the seed
    with pytest.raises(ValueError, match="hmc_steps"):
        PreferenceLearner(dim=4, options=parse_options(["move_kernel=hmc", "hmc_steps=0"]))
