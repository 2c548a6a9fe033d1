"""Which definition of regret could give the paper's Table 1 regret? (docs/learning.md)

Re-runs the users of ``rankapp simulate table1 --preset paper`` (same seeds, so the
baseline row equals that command's regret cells) and records, every round, the estimate
ŵ, the highest-weight particle, the CMA-ES mean and the items shown. Then scores each
regret definition on the same runs, AUC as Table 1 (trapezoid, dx = 1/30), mean over
users; the paper's value in parentheses on the first row. Two more rows:

- "expected over X": regret averaged over the draw of the 5000 N(0, I) points. For
  x̂ = argmax ŵ·x it is M |w*| (1 - cos(ŵ, w*)) each round, M = E max of 5000 N(0, 1)
  (the part of w* orthogonal to ŵ is independent of the choice), so its AUC is
  M |w*| (29/30 - A + c1/60) with A the alignment AUC and c1 the first round's
  alignment: regret is pinned by alignment, whatever the sampler.
- "mean / sd over fresh point sets": the regret cell when only the 5000 points are
  redrawn (the same runs, the same alignment).

    python benchmarks/regret_definitions.py --users 100
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from scipy import integrate, stats

from rankapp.learning import PreferenceLearner
from rankapp.simulation.grid import user_seed
from rankapp.simulation.metrics import N_REGRET_POINTS, RegretMeter, curve_auc, regret_points
from rankapp.simulation.paper import paper_value
from rankapp.simulation.runner import user_spec, user_streams
from rankapp.simulation.users import sample_w_star

Record = dict[str, np.ndarray]


def record(sampler: str, dim: int, users: int, rounds: int = 30, seed: int = 0) -> Record:
    """One table cell's runs, as the preset's Table 1 makes them, with what each round shows."""
    keys = ("w_hat", "map", "mean", "shown")
    out: dict[str, list] = {k: [] for k in (*keys, "w_star", "points")}
    for u in range(users):
        rng_w, rng_pts, rng_noise, learner_seed = user_streams(user_seed(seed, dim, u))
        w_star = sample_w_star(dim, rng_w)
        points = regret_points(dim, rng_pts)
        user = user_spec("argmax", 10.0).make(w_star, rng_noise, rounds)
        learner = PreferenceLearner(dim=dim, sampler=sampler, query_size=4, seed=learner_seed,
                                    beta=10.0, sigma0=0.5, candidates=None, preset="paper")
        per_round: dict[str, list] = {k: [] for k in keys}
        for _ in range(rounds):
            shown = np.asarray(learner.ask().features, float)
            learner.tell([int(i) for i in user.rank(shown)])
            belief = learner.belief
            cma = getattr(learner.sampler, "cma", None)
            per_round["w_hat"].append(np.asarray(learner.estimate(), float))
            per_round["map"].append(belief.particles[int(np.argmax(belief.log_weights))])
            per_round["mean"].append(np.full(dim, np.nan) if cma is None else cma.mean)
            per_round["shown"].append(shown)
            user.next_round()
        for k in keys:
            out[k].append(np.asarray(per_round[k], float))
        out["w_star"].append(w_star)
        out["points"].append(points)
    return {k: np.asarray(v) for k, v in out.items()}


def regret_of_estimate(w_hat: np.ndarray, w_star: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(users, rounds) regret of x̂ = argmax_X ŵ·x, x* = argmax_X w*·x (Table 1's meter)."""
    meters = [RegretMeter(w_star[u], points[u]) for u in range(len(w_star))]
    return np.array([[meter(w) for w in w_hat[u]] for u, meter in enumerate(meters)])


def regret_of_choice(x_hat: np.ndarray, w_star: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(users, rounds) regret of a chosen point x̂ (users, rounds, d) that need not be in X."""
    best = np.array([(points[u] @ w_star[u]).max() for u in range(len(w_star))])
    return best[:, None] - np.einsum("utd,ud->ut", x_hat, w_star)


def best_shown(r: Record) -> np.ndarray:
    """The item of each query with the highest true reward, (users, rounds, d)."""
    idx = np.argmax(np.einsum("utkd,ud->utk", r["shown"], r["w_star"]), axis=2)
    return np.take_along_axis(r["shown"], idx[:, :, None, None], axis=2)[:, :, 0]


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def expected_max(n: int) -> float:
    """E max of n independent N(0, 1)."""
    def density(x: float) -> float:
        return x * n * stats.norm.cdf(x) ** (n - 1) * stats.norm.pdf(x)
    return float(integrate.quad(density, -10, 10, limit=200)[0])


#: row label -> per-user regret curves of one cell's record (None: not defined for it).
VARIANTS: dict[str, Callable[[Record, np.random.Generator], np.ndarray | None]] = {
    "x̂ = argmax ŵ·x over 5000 N(0, I) (rankapp, the authors' code)":
        lambda r, g: regret_of_estimate(r["w_hat"], r["w_star"], r["points"]),
    "ŵ = the highest-weight particle":
        lambda r, g: regret_of_estimate(r["map"], r["w_star"], r["points"]),
    "ŵ = the CMA-ES mean":
        lambda r, g: None if np.isnan(r["mean"]).any()
        else regret_of_estimate(r["mean"], r["w_star"], r["points"]),
    "x̂ = the CMA-ES mean":
        lambda r, g: None if np.isnan(r["mean"]).any()
        else regret_of_choice(r["mean"], r["w_star"], r["points"]),
    "x̂ = the best item shown":
        lambda r, g: regret_of_choice(best_shown(r), r["w_star"], r["points"]),
    "X = 5000 uniform in the box":
        lambda r, g: regret_of_estimate(r["w_hat"], r["w_star"],
                                        g.uniform(-1, 1, r["points"].shape)),
    "X = 5000 N(0, I) clipped to the box":
        lambda r, g: regret_of_estimate(r["w_hat"], r["w_star"], np.clip(r["points"], -1, 1)),
    "w* scaled to unit norm":
        lambda r, g: regret_of_estimate(r["w_hat"], unit(r["w_star"]), r["points"]),
}


def cell_rows(r: Record, m: float, redraws: int) -> dict[str, float | None]:
    """Every row of one cell: alignment, the variants, expected over X, point-set spread."""
    g = np.random.default_rng(1)
    align = np.einsum("utd,ud->ut", unit(r["w_hat"]), unit(r["w_star"]))
    a_auc = curve_auc("alignment", align)
    rows: dict[str, float | None] = {"alignment (leading 0)": float(np.mean(a_auc))}
    for name, fn in VARIANTS.items():
        curves = fn(r, g)
        rows[name] = None if curves is None else float(np.mean(curve_auc("regret", curves)))
    norms = np.linalg.norm(r["w_star"], axis=1)
    rows["expected over X: M ‖w*‖ (29/30 - A + c1/60)"] = float(
        np.mean(m * norms * (29 / 30 - a_auc + align[:, 0] / 60)))
    cells = []
    for _ in range(redraws):
        fresh = g.standard_normal(r["points"].shape)
        cells.append(np.mean(curve_auc("regret", regret_of_estimate(r["w_hat"], r["w_star"],
                                                                      fresh))))
    rows[f"mean over {redraws} fresh point sets"] = float(np.mean(cells))
    rows[f"sd over {redraws} fresh point sets"] = float(np.std(cells, ddof=1))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--users", type=int, default=100)
    ap.add_argument("--dims", type=int, nargs="+", default=[8, 16, 32])
    ap.add_argument("--samplers", nargs="+", default=["cmaes", "cmaes-kmeans"])
    ap.add_argument("--redraws", type=int, default=10)
    args = ap.parse_args()
    t0 = time.perf_counter()
    m = expected_max(N_REGRET_POINTS)
    cols = [(s, d) for s in args.samplers for d in args.dims]
    table = {c: cell_rows(record(c[0], c[1], args.users), m, args.redraws) for c in cols}
    first = next(iter(VARIANTS))
    print(f"M = E max of {N_REGRET_POINTS} N(0, 1) = {m:.4f}; {args.users} users per cell\n")
    print("| regret AUC | " + " | ".join(f"`{s}` d={d}" for s, d in cols) + " |")
    print("|---|" + "---|" * len(cols))
    for name in table[cols[0]]:
        cells = []
        for s, d in cols:
            v = table[(s, d)][name]
            text = "—" if v is None else f"{v:.3f}"
            metric = "alignment" if name.startswith("alignment") else "regret"
            paper = paper_value(s, metric, d)
            if paper is not None and (name == first or metric == "alignment"):
                text += f" ({paper:.3f})"
            cells.append(text)
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"\n{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
