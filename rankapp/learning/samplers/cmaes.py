"""``cmaes``: the query is |Q| samples of pycma's N(m, sigma^2 C) inside the box.

pycma runs with ``popsize = query_size``, ``CMA_mirrors = 0`` (no mirrored card) and
``verbose = -9`` (no banner); samples are drawn numpy-side from its mean, step size and
covariance with the learner's own generator, so queries are reproducible whatever else uses
numpy's global state. Bounds are handled numpy-side (``LearnerConfig.box``: redraw samples
outside the box, then clip; or clip); CMA-ES is told the features actually shown, with
fitness = position in the ranking.

``LearnerConfig.cma_rates``: "pycma" (its own defaults) or "tutorial": the learning rates of
Hansen's tutorial (arXiv:1604.00772, eqs. 55-58), which the CyberAgent ``cmaes`` package the
paper's authors used implements, set through pycma's multipliers (``CMA_rankone``,
``CMA_rankmu``) and its step-size attributes (``adapt_sigma.cs``, ``.damps``).
"""

from __future__ import annotations

import sys
import warnings
from types import ModuleType

import numpy as np

from rankapp.learning.nearest import first_distinct
from rankapp.learning.normals import standard_normal32
from rankapp.learning.presets import CMA_RATES
from rankapp.learning.samplers.base import Sampler, SamplerContext

#: What pycma imports only for what rankapp never uses: ``kendalltau`` for its surrogate
#: fitness models (it falls back to its own) and matplotlib for its plots (it goes without).
_OPTIONAL_FOR_CMA = ("scipy.stats", "matplotlib")


def _import_cma() -> ModuleType:
    """pycma, imported without scipy.stats and matplotlib when nothing has loaded them yet.

    scipy.stats costs about half a second and matplotlib.pyplot about 0.9 s here: without
    them every front end (and every simulation worker) starts that much sooner. Both stay
    importable afterwards.
    """
    if "cma" in sys.modules:
        return sys.modules["cma"]
    blocked = [name for name in _OPTIONAL_FOR_CMA if name not in sys.modules]
    for name in blocked:
        sys.modules[name] = None  # type: ignore[assignment]  # makes the import fail
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "Could not import matplotlib.pyplot ..."
            import cma
    finally:
        for name in blocked:
            if sys.modules.get(name, 0) is None:
                del sys.modules[name]
    return cma


cma = _import_cma()


def tutorial_rates(dim: int, mueff: float) -> dict[str, float]:
    """c1, cmu, cs, damps of Hansen's tutorial (2016) for dimension ``dim`` and mu_eff.

    pycma departs from them: its c1 carries a factor min(1, popsize / 6), its cmu an offset
    0.25 in the numerator, its cs a 3 instead of 5 in the denominator. At popsize 4 and
    d = 16 its c1 is 2/3, its cmu 2.7 times the tutorial's.
    """
    c1 = 2.0 / ((dim + 1.3) ** 2 + mueff)
    cmu = min(1.0 - c1, 2.0 * (mueff - 2.0 + 1.0 / mueff) / ((dim + 2) ** 2 + mueff))
    cs = (mueff + 2.0) / (dim + mueff + 5.0)
    damps = 1.0 + 2.0 * max(0.0, ((mueff - 1.0) / (dim + 1.0)) ** 0.5 - 1.0) + cs
    return {"c1": c1, "cmu": cmu, "cs": cs, "damps": damps}


class CMAState:
    """A pycma strategy fed by ``rng``; ``sample(n)`` points, ``tell`` a ranked query."""

    def __init__(self, dim: int, sigma0: float, popsize: int, rng: np.random.Generator,
                 x0: np.ndarray | None = None, rates: str = "pycma") -> None:
        if popsize < 3:
            raise ValueError("CMA-ES samplers need query_size >= 3 (pycma's smallest population)")
        if rates not in CMA_RATES:
            raise ValueError(f"cma_rates must be one of {CMA_RATES}, not {rates!r}")
        self.rng = rng
        self._asked = False
        # A bound method (not a closure): copy.deepcopy of the learner then feeds the copy's
        # pycma from the copy's generator, so a snapshot continues exactly like the original.
        opts = {"popsize": popsize, "CMA_mirrors": 0, "verbose": -9, "randn": self._randn,
                "seed": float("nan"), "tolx": 0, "tolfun": 0,  # nan: leave np.random alone
                "tolflatfitness": 10**9, "tolstagnation": 10**9, "tolfunhist": 0}
        mean0 = np.zeros(dim) if x0 is None else np.asarray(x0, float)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = cma.CMAEvolutionStrategy(mean0, sigma0, opts)
            if rates == "tutorial":
                self.es = self._with_tutorial_rates(mean0, sigma0, opts)

    def _with_tutorial_rates(self, mean0: np.ndarray, sigma0: float,
                             opts: dict[str, object]) -> cma.CMAEvolutionStrategy:
        """A fresh strategy whose c1, cmu, cs, damps are :func:`tutorial_rates`' (pycma
        multiplies its own c1 and cmu by ``CMA_rankone`` and ``CMA_rankmu`` in every tell)."""
        sp = self.es.sp
        own = self.es.sm.parameters(mueff=sp.weights.mueff, lam=sp.weights.lambda_)
        want = tutorial_rates(len(mean0), sp.weights.mueff)
        es = cma.CMAEvolutionStrategy(mean0, sigma0, {
            **opts, "CMA_rankone": want["c1"] / own["c1"], "CMA_rankmu": want["cmu"] / own["cmu"]})
        es.adapt_sigma.cs = want["cs"]  # kept: pycma sets only attributes that are None
        es.adapt_sigma.damps = want["damps"]
        return es

    def _randn(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)

    def sample(self, n: int, spread: float = 1.0, center: np.ndarray | None = None
               ) -> np.ndarray:
        """``n`` raw (unbounded) samples of N(c, (spread sigma)^2 C), (n, d), drawn
        numpy-side; c is CMA-ES's mean m unless ``center`` is given.

        One ``es.ask(1)`` per round brings pycma's eigendecomposition up to date (and lets
        ``tell`` follow); the samples themselves are m + sigma * B D z, z from ``rng``
        (Box-Muller, :func:`rankapp.learning.normals.standard_normal32`).
        """
        es = self.es
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if not self._asked:
                es.ask(1)
                self._asked = True
        root = es.sm.B * es.sm.D  # C^(1/2) up to a rotation: root @ root.T == C
        scale = spread * es.sigma * np.asarray(es.sigma_vec.scaling, dtype=float)
        z = standard_normal32(self.rng, n * len(root)).reshape(n, len(root))
        x = np.matmul(z.astype(float), root.T)
        x *= scale
        x += es.mean if center is None else center
        return x

    def sample_in_box(self, n: int, box: str = "clip", tries: int = 100,
                      budget: int = 2000, spread: float = 1.0,
                      center: np.ndarray | None = None) -> np.ndarray:
        """``n`` samples inside [-1, 1]^d: clipped ("clip"), or ("resample") each sample
        outside redrawn up to ``min(tries, budget // n)`` times (so large pools stay fast),
        then clipped if still outside. Redraws come from one stream drawn in blocks sized
        to what the first draws' inside rate says is needed."""
        x = self.sample(n, spread, center)
        if box == "resample":
            outside = np.abs(x) > 1.0  # rows with any coordinate outside (a bool product:
            out = (outside @ np.ones(x.shape[1], dtype=bool)).nonzero()[0]  # np.any's 1.4x)
            if len(out):
                per_sample = min(tries, max(1, budget // max(n, 1)))
                rate = (n - len(out) + 1) / (n + 2)  # inside, estimated from the first draws
                targets, rows = self._redraw(len(out), per_sample, rate, spread, center)
                if len(targets):
                    x[out[targets]] = rows
        return np.clip(x, -1.0, 1.0)

    def _redraw(self, count: int, tries: int, rate: float, spread: float,
                center: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Sample i of ``count`` takes the first draw inside the box among its ``tries``
        draws of one stream, each sample going on where the last one stopped: exactly the
        law of redrawing each in turn. Returns (which samples found one, those draws)."""
        draw = _BoxDraws(self.es, spread, self.rng, center)
        expected = (1.0 - (1.0 - rate) ** tries) / rate  # draws used per sample, on average
        found: list[np.ndarray] = []  # rows inside the box, in stream order
        positions: list[int] = []  # their places in the stream
        total = start = taken = i = 0
        targets: list[int] = []
        while i < count:  # sample i's tries are draws start .. start + tries - 1
            while taken >= len(positions) and total < start + tries:
                k = min(max(16, int(1.25 * expected * (count - i))), count * tries - total)
                inside, rows = draw.inside(k)
                found.append(rows)
                positions.extend((inside + total).tolist())
                total += k
            # the samples whose tries all come before the next draw inside keep their own
            # sample (clipped later); the one whose tries reach it takes it
            nxt = positions[taken] if taken < len(positions) else total
            fails = (nxt - start) // tries
            i, start = i + fails, start + fails * tries
            if taken < len(positions) and i < count:
                targets.append(i)
                i, start, taken = i + 1, nxt + 1, taken + 1
        rows = np.concatenate(found)[: len(targets)] if found else np.empty((0, 0))
        return np.array(targets, dtype=np.intp), rows

    def tell(self, features: np.ndarray, ranking: np.ndarray) -> None:
        """Tell the shown points with fitness = position in the ranking (0 = best)."""
        fitness = [0.0] * len(ranking)
        for position, row in enumerate(np.asarray(ranking, dtype=np.intp).tolist()):
            fitness[row] = float(position)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(list(np.asarray(features, float)), fitness)
        self._asked = False

    @property
    def mean(self) -> np.ndarray:
        return np.asarray(self.es.mean, dtype=float)

    @property
    def sigma(self) -> float:
        return float(self.es.sigma)


class _BoxDraws:
    """Draws of N(c, (spread sigma)^2 C) (c = ``center``, else CMA-ES's mean) tested against
    the box a few coordinates at a time.

    With a lower-triangular root L of the covariance (coordinates ordered most likely
    outside first), coordinate j of m + L z needs only z_0..z_j: a draw is dropped at the
    first block of coordinates that leaves the box, before the normals of the rest are
    drawn. Same law as drawing whole vectors, for a fraction of the normals when most
    draws fall outside.
    """

    STAGES = (4, 8, 16)  # coordinates tested before drawing the next ones

    def __init__(self, es: cma.CMAEvolutionStrategy, spread: float,
                 rng: np.random.Generator, center: np.ndarray | None = None) -> None:
        self.rng = rng
        mean = np.asarray(es.mean if center is None else center, dtype=float)
        root = (es.sm.B * es.sm.D) * (spread * es.sigma)
        scaling = np.asarray(es.sigma_vec.scaling, dtype=float)
        if scaling.ndim or scaling != 1.0:  # (pycma's default scaling is 1: times 1 is exact)
            root *= np.broadcast_to(scaling, mean.shape)[:, None]
        cov = root @ root.T
        sd = np.sqrt(np.diag(cov))
        self.order = np.argsort(-(np.abs(mean) - 1.0) / sd, kind="stable")
        d = len(mean)
        try:
            permuted = np.take(np.take(cov, self.order, axis=0), self.order, axis=1)
            self.lower = np.linalg.cholesky(permuted)
            self.stages = [s for s in self.STAGES if s < d] + [d]
        except np.linalg.LinAlgError:  # not positive definite in floating point: one stage
            self.order, self.lower, self.stages = np.arange(d), root, [d]
        self.mean = mean[self.order]
        lower32, mean32 = self.lower.astype(np.float32), self.mean.astype(np.float32)
        starts = [0, *self.stages[:-1]]  # each stage's new coordinates: root rows, mean
        self._blocks = [(lower32[done:stop, :stop].T, mean32[done:stop])
                        for done, stop in zip(starts, self.stages, strict=True)]

    def inside(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Of ``k`` draws, the indices of those inside the box and those draws (float)."""
        alive = np.arange(k)
        z = None
        for lower_t, mean in self._blocks:
            width = len(mean)
            new = standard_normal32(self.rng, len(alive) * width).reshape(len(alive), width)
            # (the first stage reads the normals' workspace buffer in place: z[ok] below
            # copies the survivors before the next stage draws into it again)
            z = new if z is None else np.concatenate([z, new], axis=1)
            x = z @ lower_t
            x += mean
            np.abs(x, out=x)
            if len(x) < 32:  # the largest |coordinate|: numpy's max over short rows is
                top = x.max(axis=1)  # fast for a few rows only, 10x slower for many
            else:
                top = x[:, 0].copy()
                for j in range(1, width):
                    np.maximum(top, x[:, j], out=top)
            ok = top <= 1.0
            alive, z = alive[ok], z[ok]
            if not len(alive):
                return alive, np.empty((0, len(self.mean)))
        rows = np.empty((len(alive), len(self.mean)))
        rows[:, self.order] = z.astype(float) @ self.lower.T + self.mean
        return alive, rows


class CMASampler(Sampler):
    """Base of the CMA-ES samplers: a :class:`CMAState` told every ranked query shown."""

    def __init__(self, ctx: SamplerContext) -> None:
        super().__init__(ctx)
        self.cma = CMAState(ctx.dim, ctx.sigma0, ctx.query_size, ctx.rng,
                            rates=ctx.config.cma_rates)

    def observe(self, features: np.ndarray, ranking: np.ndarray) -> None:
        self.cma.tell(features, ranking)


class CMAESSampler(CMASampler):
    """Plain CMA-ES: shows |Q| distinct clipped samples (nearest distinct rows if discrete)."""


    def propose(self) -> tuple[np.ndarray, np.ndarray | None]:
        q = self.ctx.query_size
        cfg = self.ctx.config

        def draw() -> np.ndarray:
            return self.cma.sample_in_box(q, cfg.box, budget=cfg.box_budget)

        if self.ctx.discrete:
            return self.realise(draw())
        pts = draw()
        for _ in range(10):  # clipped samples can collide on corners: redraw the repeats
            first = first_distinct(pts)
            if len(first) == q:
                return pts, None
            pts = np.vstack([pts[first], draw()])[:q]
        feats, _ = self.pad_pool(self.pool(pts)[0], None)
        return feats[:q], None
