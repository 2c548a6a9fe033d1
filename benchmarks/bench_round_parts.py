"""Where an ask()+tell() round goes: CPU ms of each part, on average and in the slowest rounds.

    python benchmarks/bench_round_parts.py --sampler cmaes [--dim 32] [--candidates 1500]
        [--users 6] [--rounds 30] [--slowest 10]

One BLAS thread (set before numpy loads), the rounds of ``bench_learning.py`` (argmax users,
the same seeds). Each part is timed where it is called (process CPU time) by wrapping the
method that does it; a part that calls another counts it too. "slowest" is the mean over
the given percentage of slowest rounds, the ones that set a p95; the slowest rounds are
listed with their parts.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import functools  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from rankapp.learning import SAMPLERS, PreferenceLearner, belief, noise  # noqa: E402
from rankapp.learning.samplers import base, cmaes, cmaes_ig, cmaes_kmeans  # noqa: E402
from rankapp.learning.samplers import infogain as infogain_sampler  # noqa: E402
from rankapp.simulation.users import sample_w_star  # noqa: E402

#: (owner, attribute, label): the parts timed.
PARTS: tuple[tuple[object, str, str], ...] = (
    (belief.SMCBelief, "_resample_move", "belief: resample + moves"),
    (belief.SMCBelief, "set_beta", "belief: set_beta (tempering)"),
    (belief._ParticleBelief, "_reweight", "belief: reweight"),
    (belief._ParticleBelief, "utility_samples", "belief: samples"),
    (noise.RationalityEstimate, "observe", "noise estimate"),
    (infogain_sampler, "select", "IG search (infogain)"),
    (cmaes_ig, "select", "IG search (cmaes-ig)"),
    (cmaes.CMAState, "sample_in_box", "CMA-ES: samples in the box"),
    (cmaes.CMAState, "tell", "pycma tell"),
    (cmaes_kmeans, "kmeans", "k-means"),
    (base, "nearest_distinct", "nearest distinct rows"),
    (base, "nearest", "nearest rows"),
)


def _timed(fn: Callable[..., object], label: str, spent: dict[str, float]
           ) -> Callable[..., object]:
    @functools.wraps(fn)
    def wrapper(*args: object, **kwargs: object) -> object:
        start = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0.0) + time.process_time() - start
    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sampler", choices=SAMPLERS, default="cmaes-ig")
    ap.add_argument("--dim", type=int, default=32)
    ap.add_argument("--candidates", type=int, default=None,
                    help="discrete mode with this many random candidate rows")
    ap.add_argument("--users", type=int, default=6)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--slowest", type=float, default=10.0,
                    help="percentage of slowest rounds averaged in the second column")
    args = ap.parse_args()
    spent: dict[str, float] = {}
    for owner, attr, label in PARTS:
        if hasattr(owner, attr):
            setattr(owner, attr, _timed(getattr(owner, attr), label, spent))
    rounds: list[tuple[int, int, float, dict[str, float]]] = []
    for user in range(args.users):
        rng = np.random.default_rng(1000 + user)
        w = sample_w_star(args.dim, rng)
        cands = (None if args.candidates is None
                 else rng.uniform(-1, 1, (args.candidates, args.dim)))
        learner = PreferenceLearner(dim=args.dim, sampler=args.sampler, query_size=4,
                                    seed=user, candidates=cands)
        for r in range(args.rounds):
            spent.clear()
            start = time.process_time()
            q = learner.ask()
            learner.tell([int(i) for i in np.argsort(-(q.features @ w))])
            rounds.append((user, r, time.process_time() - start, dict(spent)))
    total = np.array([x[2] for x in rounds])
    slow = [x for x in rounds if x[2] >= np.percentile(total, 100 - args.slowest)]
    mode = "continuous" if args.candidates is None else f"discrete, N={args.candidates}"
    print(f"{args.sampler}, d = {args.dim}, {mode}, {args.users} users x {args.rounds} rounds, "
          f"CPU ms (load average {os.getloadavg()[0]:.1f}): median {1e3 * np.median(total):.2f}, "
          f"p95 {1e3 * np.percentile(total, 95):.2f}")
    print(f"{'part':<32}{'mean':>8}{f'slowest {args.slowest:g} %':>16}")
    for label in [p[2] for p in PARTS if any(p[2] in x[3] for x in rounds)]:
        mean = 1e3 * np.mean([x[3].get(label, 0.0) for x in rounds])
        tail = 1e3 * np.mean([x[3].get(label, 0.0) for x in slow])
        print(f"{label:<32}{mean:>8.2f}{tail:>16.2f}")
    print(f"{'ask() + tell()':<32}{1e3 * total.mean():>8.2f}"
          f"{1e3 * np.mean([x[2] for x in slow]):>16.2f}")
    print("slowest rounds (user, round: ms, parts):")
    for user, r, t, parts in sorted(rounds, key=lambda x: -x[2])[:8]:
        print(f"  {user}, {r:2d}: {1e3 * t:5.2f}  " + ", ".join(
            f"{k} {1e3 * v:.2f}" for k, v in parts.items() if v >= 5e-5))


if __name__ == "__main__":
    main()
