"""The SMC belief's Metropolis kernels that follow the gradient of the stored rankings'
log-likelihood: Langevin steps (MALA) and Hamiltonian trajectories that reflect off the unit
sphere, with radial moves. Both are off by default (``move_kernel``): measured to mix less
per CPU ms than the random walk, or no cheaper per phase (docs/learning.md, "MALA moves",
"Reflective Hamiltonian moves")."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from rankapp.learning.hamiltonian import MAX_REFLECTIONS, leapfrog
from rankapp.learning.normals import standard_normal32
from rankapp.learning.rowwise import squared_norms
from rankapp.learning.workspace import workspace, workspace32

if TYPE_CHECKING:
    from rankapp.learning.belief import _StoredRankings


class GradientMoves:
    """Mixin of :class:`~rankapp.learning.belief.SMCBelief`: the "mala" and "hmc" kernels.
    Uses its ``rng``, ``dim``, ``mala_scale``, ``hmc_scale``, ``radial_scale``,
    ``hmc_steps`` and ``hmc_radial``."""

    rng: np.random.Generator
    dim: int
    mala_scale: float
    hmc_scale: float
    radial_scale: float
    hmc_steps: int
    hmc_radial: int

    def _move_mala(self, w: np.ndarray, ll: np.ndarray, stored: _StoredRankings,
                   root: np.ndarray, moves: int) -> float:
        """``moves`` Metropolis-adjusted Langevin moves of particles ``w`` whose
        log-likelihoods are ``ll`` (both updated in place), preconditioned by the particles'
        covariance ``root @ root.T``; single precision while no w in the ball can overflow
        it (``exact32``). Returns the sum of the moves' acceptance rates.

        In the whitened frame v (w = v @ root.T), with G the gradient of the
        log-likelihood in v, a particle proposes v' = v + s (s/2 G + z), z standard
        normal; the reverse move needs z' = -z - s/2 (G + G'), so log alpha = ll' - ll +
        (|z|^2 - |z'|^2) / 2, and proposals outside the unit ball are rejected."""
        n, d = w.shape
        dtype = np.float32 if stored.exact32 else np.float64
        root_t = np.ascontiguousarray(root.T, dtype=dtype)
        rel = (stored.relative32 if stored.exact32 else stored._relative_and_chosen) @ root
        rel = np.ascontiguousarray(rel, dtype=dtype)  # the stored queries in the frame v
        pos = np.linalg.solve(root, w.T).T.astype(dtype)  # the particles in the frame v
        ll_cur, g_cur = stored.loglik_grad(pos, rel)
        ll_cur, g_cur = ll_cur.copy(), g_cur.copy()
        base = 1.65 / d ** (1.0 / 6.0)
        buf = (workspace32 if stored.exact32 else workspace)
        step, prop, back = buf("mala_step", n, d), buf("mala_prop", n, d), buf("mala_back", n, d)
        log_alpha = np.empty(n, dtype=dtype)
        moved = np.zeros(n, dtype=bool)
        accepted = 0.0
        with np.errstate(over="ignore", invalid="ignore"):  # proposals outside the ball
            for _ in range(moves):
                s = dtype(base * self.mala_scale)
                z = (standard_normal32(self.rng, n * d) if stored.exact32
                     else self.rng.standard_normal(n * d)).reshape(n, d)
                np.multiply(g_cur, s / 2, out=step)
                step += z
                np.multiply(step, s, out=prop)
                prop += pos
                inside = squared_norms(np.matmul(prop, root_t, out=back)) <= 1.0  # the ball
                ll_prop, g_prop = stored.loglik_grad(prop, rel)
                np.add(g_cur, g_prop, out=back)
                back *= -s / 2
                back -= z  # the reverse move's normal z'
                np.subtract(ll_prop, ll_cur, out=log_alpha)
                log_alpha += (squared_norms(z) - squared_norms(back)) / 2
                rate = self._metropolis(log_alpha, inside, moved, (pos, prop),
                                        (ll_cur, ll_prop), (g_cur, g_prop))
                accepted += rate
                self._adapt_mala(rate)
        w[moved] = pos[moved] @ root_t  # (the others keep their w exactly)
        ll[moved] = ll_cur[moved]
        return accepted

    def _metropolis(self, log_alpha: np.ndarray, allowed: np.ndarray, moved: np.ndarray,
                    *rows: tuple[np.ndarray, np.ndarray]) -> float:
        """The gradient kernels' Metropolis step: each particle where ``allowed`` is accepted
        with probability min(1, e^log_alpha); for every accepted one, row i of each
        ``(current, proposed)`` pair is copied into the current array and ``moved`` is set.
        Returns the acceptance rate."""
        dtype = log_alpha.dtype.type
        log_u = self.rng.random(len(log_alpha), dtype=dtype)
        log_u += dtype(1e-30)
        take = np.flatnonzero((np.log(log_u, out=log_u) < log_alpha) & allowed)
        for current, proposed in rows:
            current[take] = proposed[take]
        moved[take] = True
        return len(take) / len(log_alpha)

    #: the acceptance rates MALA's step is adapted toward
    mala_acceptance: tuple[float, float] = (0.45, 0.7)

    def _adapt_mala(self, rate: float) -> None:
        """MALA's step toward ``mala_acceptance``."""
        if rate < self.mala_acceptance[0]:
            self.mala_scale *= 0.9
        elif rate > self.mala_acceptance[1]:
            self.mala_scale *= 1.1

    #: HMC: the base step (times d^(-1/4), in the frame whitened by the particles'
    #: covariance), the acceptance band its scale is adapted to
    hmc_step: float = 1.0
    hmc_acceptance: tuple[float, float] = (0.6, 0.85)
    #: the most reflections in one drift (more: the trajectory is rejected)
    hmc_reflections: int = MAX_REFLECTIONS

    def _move_hmc(self, w: np.ndarray, ll: np.ndarray, stored: _StoredRankings,
                  root: np.ndarray, trajectories: int) -> float:
        """``trajectories`` Hamiltonian moves of particles ``w`` whose log-likelihoods are
        ``ll`` (both updated in place): each draws fresh momenta in the frame whitened by
        the particles' covariance ``root @ root.T``, makes ``hmc_steps`` leapfrog steps
        with the exact gradient that reflect off the unit sphere
        (:mod:`rankapp.learning.hamiltonian`), and is accepted by one Metropolis test of
        the total energy. Each particle's step is the phase's times a uniform factor in
        [0.8, 1.2] (drawn afresh each trajectory: no periodic orbits). Single precision
        while no w in the ball can overflow it (``exact32``; the crossing points in
        double). Returns the sum of the trajectories' acceptance rates."""
        n, d = w.shape
        dtype = np.float32 if stored.exact32 else np.float64
        buf = (workspace32 if stored.exact32 else workspace)
        cov = root @ root.T
        rel = stored.relative32 if stored.exact32 else stored._relative_and_chosen
        grad_rel = (rel.astype(np.float64) @ cov).astype(dtype)  # forces C grad ll at once
        root_t = np.ascontiguousarray(root.T, dtype=dtype)
        whiten = np.ascontiguousarray(np.linalg.inv(root).T, dtype=dtype)
        metric = cov.astype(dtype)

        def grad(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return stored.loglik_grad(x, rel, grad_rel)

        pos = buf("hmc_pos", n, d)
        np.copyto(pos, w)
        ll_cur, f_cur = (a.copy() for a in grad(pos))
        x, q, f = buf("hmc_x", n, d), buf("hmc_q", n, d), buf("hmc_f", n, d)
        new, p = buf("hmc_new", n, d), buf("hmc_p", n, d)
        log_alpha = np.empty(n, dtype=dtype)
        moved = np.zeros(n, dtype=bool)
        base = self.hmc_step / d ** 0.25
        accepted = 0.0
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(trajectories):
                z = (standard_normal32(self.rng, n * d) if stored.exact32
                     else self.rng.standard_normal(n * d)).reshape(n, d)
                kinetic = squared_norms(z) * 0.5
                np.matmul(z, root_t, out=q)  # the velocity dw/dt = L z
                eps = self.rng.random((n, 1), dtype=dtype)
                eps *= dtype(0.4 * base * self.hmc_scale)
                eps += dtype(0.8 * base * self.hmc_scale)
                np.copyto(x, pos)
                np.copyto(f, f_cur)
                ll_new, stuck = leapfrog(x, q, f, eps, self.hmc_steps, grad, metric, new,
                                         self.hmc_reflections)
                np.subtract(ll_new, ll_cur, out=log_alpha)
                log_alpha += kinetic
                log_alpha -= squared_norms(np.matmul(q, whiten, out=p)) * dtype(0.5)
                ok = (squared_norms(x) <= 1.0) & ~stuck  # (rounding can leave the ball)
                rate = self._metropolis(log_alpha, ok, moved, (pos, x), (ll_cur, ll_new),
                                        (f_cur, f))
                accepted += rate
                self._adapt_hmc(rate)
                for _ in range(self.hmc_radial):
                    self._radial_move(pos, ll_cur, f_cur, moved, grad, x, log_alpha)
        w[moved] = pos[moved]  # (the others keep their w exactly)
        ll[moved] = ll_cur[moved]
        return accepted

    def _radial_move(self, pos: np.ndarray, ll: np.ndarray, force: np.ndarray,
                     moved: np.ndarray, grad: Callable[[np.ndarray], tuple[np.ndarray,
                                                                            np.ndarray]],
                     prop: np.ndarray, log_alpha: np.ndarray) -> None:
        """One Metropolis move of each particle ``pos`` along its ray, w -> lambda w with
        log lambda ~ N(0, s^2): the map (w, u) -> (e^(s u) w, -u) is an involution that
        scales volume by lambda^d, so alpha = lambda^d p(lambda w) / p(w) (0 outside the ball).
        ``pos``, ``ll``, ``force`` (C grad ll) and ``moved`` are updated in place;
        ``prop`` and ``log_alpha`` are scratch."""
        n, d = pos.shape
        dtype = pos.dtype.type
        log_lam = self.rng.standard_normal(n, dtype=dtype)
        log_lam *= dtype(1.5 / d * self.radial_scale)
        lam = np.exp(log_lam)
        np.multiply(pos, lam[:, None], out=prop)
        inside = squared_norms(pos) * (lam * lam) <= 1.0
        ll_prop, f_prop = grad(prop)
        np.subtract(ll_prop, ll, out=log_alpha)
        log_alpha += dtype(d) * log_lam
        rate = self._metropolis(log_alpha, inside, moved, (pos, prop), (ll, ll_prop),
                                (force, f_prop))
        if rate < 0.3:
            self.radial_scale *= 0.9
        elif rate > 0.6:
            self.radial_scale *= 1.1

    def _adapt_hmc(self, rate: float) -> None:
        """HMC's step toward ``hmc_acceptance``."""
        if rate < self.hmc_acceptance[0]:
            self.hmc_scale *= 0.9
        elif rate > self.hmc_acceptance[1]:
            self.hmc_scale *= 1.1
