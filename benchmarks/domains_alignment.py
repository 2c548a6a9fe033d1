"""Are the learned features useful? Learn simulated users whose reward is linear in them.

For each domain, each simulated user has a true weight w* (uniform in the unit ball of
R^d, d = the domain's latent size) and ranks each query of 3 dataset trajectories by
Plackett-Luce on w*·features (beta = 10). A PreferenceLearner in discrete mode
(candidates = the dataset's features) asks 30 queries. Reported, mean over users:
alignment cos(w_hat, w*) after the last query and its area under the curve (dx = 1/30),
the regret of the predicted best trajectory, w*·x* - w*·x_hat, over the dataset, and
the quality of the last 10 queries: where their mean true reward falls among the dataset's
rewards (a percentile; 0.5 = no better than random). Every sampler meets the same users
(the same w*), so after each domain the samplers are listed by alignment AUC with the
paired difference of each from the next one, ± its standard error over users: the
ordering of the methods, with how sure it is.

    nice python benchmarks/domains_alignment.py --users 20
    nice python benchmarks/domains_alignment.py --samplers cmaes-ig --learner-option center_pull=0
"""

from __future__ import annotations

import argparse
import time
from itertools import pairwise

import numpy as np

from rankapp.domains import get_domain, load_dataset
from rankapp.learning import SAMPLERS, PreferenceLearner
from rankapp.learning.presets import parse_options
from rankapp.simulation.metrics import alignment, curve_auc, mean_se
from rankapp.simulation.users import PlackettLuceUser, sample_w_star


def run_user(features: np.ndarray, sampler: str, seed: int, rounds: int, beta: float,
             user_beta: float | None = None,
             options: dict[str, float | int | str | None] | None = None) -> tuple:
    rng = np.random.default_rng([seed, 7])
    w_star = sample_w_star(features.shape[1], rng)
    user = PlackettLuceUser(w_star, beta if user_beta is None else user_beta, rng)
    learner = PreferenceLearner(dim=features.shape[1], sampler=sampler, query_size=3, seed=seed,
                                beta=beta, candidates=features, options=options)
    curve, shown = [], []
    for _ in range(rounds):
        q = learner.ask()
        shown.append(float(np.mean(q.features @ w_star)))
        learner.tell(list(user.rank(q.features)))
        curve.append(alignment(learner.estimate(), w_star))
    rewards = features @ w_star
    regret = float(rewards.max() - rewards[learner.predicted_best()])
    # quality: true reward of the shown items, as a percentile of the dataset's rewards
    pct = float(np.mean(rewards[None, :] <= np.array(shown[-10:])[:, None]))
    return np.array(curve), regret, pct


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--users", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--beta", type=float, default=10.0, help="the learner's rationality")
    ap.add_argument("--user-beta", type=float, default=None,
                    help="the simulated user's rationality (default: --beta, a told learner)")
    ap.add_argument("--domains", nargs="+", default=["jaco", "blossom"])
    ap.add_argument("--samplers", nargs="+", default=list(SAMPLERS))
    ap.add_argument("--learner-option", action="append", default=[], metavar="KEY=VALUE",
                    help="a LearnerConfig field for every learner (repeatable)")
    args = ap.parse_args()
    try:
        options = parse_options(args.learner_option) or None
    except ValueError as exc:
        ap.error(str(exc))
    print(f"users={args.users} rounds={args.rounds} query=3 beta={args.beta} "
          f"user beta={args.user_beta if args.user_beta is not None else args.beta} "
          "user=Plackett-Luce, w* uniform in the unit ball"
          + (f", options {options}" if options else "") + "\n")
    print("| domain | d | sampler | alignment AUC | final alignment | final regret "
          "| quality pct | s/user |")
    print("|---|---|---|---|---|---|---|---|")
    orderings = []
    for name in args.domains:
        dom = get_domain(name)
        feats = load_dataset(dom).features
        aucs: dict[str, np.ndarray] = {}
        for sampler in args.samplers:
            t0 = time.perf_counter()
            res = [run_user(feats, sampler, 1000 + u, args.rounds, args.beta, args.user_beta,
                            options) for u in range(args.users)]
            curves = np.stack([c for c, _, _ in res])
            regrets = np.array([r for _, r, _ in res])
            pcts = np.array([p for _, _, p in res])
            sec = (time.perf_counter() - t0) / args.users
            aucs[sampler] = np.asarray(curve_auc("alignment", curves), float)
            print(f"| {name} | {feats.shape[1]} | {sampler} | "
                  f"{aucs[sampler].mean():.3f} ± {_se(aucs[sampler]):.3f} | "
                  f"{curves[:, -1].mean():.3f} ± {_se(curves[:, -1]):.3f} | "
                  f"{regrets.mean():.3f} | {pcts.mean():.2f} | {sec:.2f} |", flush=True)
        orderings.append(f"{name}: {ordering(aucs)}")
    print("\nOrdering by alignment AUC (paired difference from the next ± its standard error):")
    for line in orderings:
        print(f"- {line}")


def _se(x: np.ndarray) -> float:
    """Standard error of the mean of ``x`` (0 for a single value)."""
    return float(mean_se(x)[1])


def ordering(aucs: dict[str, np.ndarray]) -> str:
    """``"a > b (+.012 ± .004) > c ..."``: samplers by mean AUC, each with its paired
    difference from the next (the same users in the same order)."""
    names = sorted(aucs, key=lambda n: -aucs[n].mean())
    parts = [names[0]]
    for better, worse in pairwise(names):
        diff = aucs[better] - aucs[worse]
        parts.append(f"({diff.mean():+.3f} ± {_se(diff):.3f}) > {worse}")
    return " ".join(parts)


if __name__ == "__main__":
    main()
