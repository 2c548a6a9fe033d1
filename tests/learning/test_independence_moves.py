"""Independence moves (``move_kernel="imh"``, the default): proposals from a Gaussian fitted
to the particles, each particle's chain an exact independence sampler, so the posterior is
kept; then the random walk's moves."""

from __future__ import annotations

import numpy as np
import pytest

from rankapp.learning import LearnerConfig, PreferenceLearner
from rankapp.learning.belief import SMCBelief
from tests.learning.test_span_moves import reference_posterior, told


@pytest.mark.parametrize(("d", "t"), [(6, 5), (32, 2)])
def test_independence_moves_alone_keep_the_posterior(d: int, t: int) -> None:
    """Five rankings at d = 6 (the moves in all of R^6) and two at d = 32 (in the span of
    the told queries, the rest drawn exactly): after resampling and ten independence moves
    (no random-walk move, so nothing else mixes the particles) every round, the particles'
    mean and squared norm match a 300k-particle importance sampler. Dropping the proposal
    density from the acceptance misses the d = 6 mean by .086; proposing each particle the
    same row of normals every move (its proposal then depends on where it is) misses the
    squared norm by .007-.008."""
    beta = 3.0
    history, _ = told(np.random.default_rng(2), t, d)
    queries = history.reshape(4, t, d).transpose(1, 0, 2)  # already best first
    reference = reference_posterior(queries, beta)
    means, norms, acceptance = [], [], []
    for seed in range(4):
        smc = SMCBelief(d, 4000, beta, "ranking", np.random.default_rng(10 + seed),
                        resample_below=1.01, move_kernel="imh", imh_moves=10, imh_walk=0)
        for q in queries:
            smc.update(q, np.arange(4))
        assert smc.resamples == t
        means.append(smc.mean())
        norms.append(smc.weights @ np.einsum("ij,ij->i", smc.particles, smc.particles))
        acceptance.append(smc.last_acceptance)
    ref_sq = np.einsum("ij,ij->i", reference.particles, reference.particles)
    assert np.abs(np.mean(means, axis=0) - reference.mean()).max() < 0.02
    assert abs(np.mean(norms) - reference.weights @ ref_sq) < 0.006
    assert 0.1 < np.mean(acceptance) < 0.95  # the proposals are neither refused nor trivial


def test_each_move_proposes_every_particle_a_point_of_its_own() -> None:
    """No two particles take the same point: after one phase of independence moves alone,
    the particles that moved (those no longer at any point of before the phase) are all
    distinct, though resampling made copies of the same points."""
    history, _ = told(np.random.default_rng(5), 3, 6)
    smc = SMCBelief(6, 2000, 3.0, "ranking", np.random.default_rng(1), resample_below=0.0,
                    move_kernel="imh", imh_moves=3, imh_walk=0)
    for q in history.reshape(4, 3, 6).transpose(1, 0, 2):
        smc.update(q, np.arange(4))  # reweighted only: ESS never below 0
    before = smc.particles.astype(np.float32).astype(float)  # (the moves' precision)
    smc._resample_move()
    moved = ~(smc.particles[:, None, :] == before[None]).all(axis=2).any(axis=1)
    assert 300 < moved.sum() < 2000
    assert len(np.unique(smc.particles[moved], axis=0)) == moved.sum()
    unmoved = smc.particles[~moved]
    assert len(np.unique(unmoved, axis=0)) < len(unmoved)  # the copies resampling made


def test_the_default_learner_makes_independence_moves_and_rwm_remains() -> None:
    assert LearnerConfig().move_kernel == "imh"
    belief = PreferenceLearner(dim=8).belief
    assert (belief.move_kernel, belief.imh_moves, belief.imh_walk) == ("imh", 2, 6)
    old = PreferenceLearner(dim=8, options={"move_kernel": "rwm"}).belief
    assert old.move_kernel == "rwm"
    with pytest.raises(ValueError, match="imh_moves"):
        SMCBelief(8, 100, imh_moves=-1)
