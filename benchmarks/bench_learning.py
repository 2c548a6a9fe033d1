"""ask() + tell() latency of every sampler at every dimension (median and p95, in ms).

    python benchmarks/bench_learning.py [--users 3] [--rounds 30] [--dims 8 16 32]
        [--samplers ...] [--preset paper] [--candidates N] [--split] [--repeat R]
        [--option KEY=VALUE ...]

One BLAS thread (set before numpy loads). Each user is an argmax user with w* uniform in
the unit ball; the time of round t is the wall time of ask() plus tell(), and the CPU time
this process spent on them (the figure to trust when other jobs share the machine). The
goal: p95 under 5 ms at d = 32 for cmaes-ig and infogain, and for every sampler in discrete
mode over 1500 candidates (``--candidates 1500``), with the default posterior.
``--option KEY=VALUE`` (repeatable) sets a learner option (a ``LearnerConfig`` field, as
``rankapp simulate --learner-option``), e.g. ``--option move_kernel=hmc``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from rankapp.learning import SAMPLERS, PreferenceLearner  # noqa: E402
from rankapp.learning.presets import parse_options  # noqa: E402
from rankapp.simulation.users import sample_w_star  # noqa: E402


def bench_user(dim: int, user: int, n_candidates: int | None
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """The benchmark's user ``user``: w* uniform in the unit ball and, for discrete mode,
    ``n_candidates`` random rows of the box (None: continuous)."""
    rng = np.random.default_rng(1000 + user)
    w = sample_w_star(dim, rng)
    return w, None if n_candidates is None else rng.uniform(-1, 1, (n_candidates, dim))


def latencies(sampler: str, dim: int, users: int, rounds: int, preset: str | None,
              n_candidates: int | None, repeat: int = 1,
              options: dict[str, object] | None = None) -> dict[str, np.ndarray]:
    """Times (s) of ``users`` x ``rounds`` rounds: ``wall`` and ``cpu`` of ask() + tell(),
    and the CPU time of ``ask`` and of ``tell`` apart (a sampler's own cost beside the
    shared belief update). ``repeat`` > 1 runs it all that many times (the same queries:
    the learners are seeded) and keeps each round's least time, which takes out what other
    jobs on a shared machine add. ``options``: learner options (LearnerConfig fields)."""
    runs = [_latencies_once(sampler, dim, users, rounds, preset, n_candidates, options)
            for _ in range(repeat)]
    return {k: np.min([run[k] for run in runs], axis=0) for k in runs[0]}


def _latencies_once(sampler: str, dim: int, users: int, rounds: int, preset: str | None,
                    n_candidates: int | None,
                    options: dict[str, object] | None = None) -> dict[str, np.ndarray]:
    times: dict[str, list[float]] = {"wall": [], "cpu": [], "ask": [], "tell": []}
    for user in range(users):
        w, cands = bench_user(dim, user, n_candidates)
        learner = PreferenceLearner(dim=dim, sampler=sampler, query_size=4, seed=user,
                                    preset=preset, candidates=cands, options=options)
        for _ in range(rounds):
            start, start_cpu = time.perf_counter(), time.process_time()
            q = learner.ask()
            mid_cpu = time.process_time()
            learner.tell([int(i) for i in np.argsort(-(q.features @ w))])
            end_cpu = time.process_time()
            times["wall"].append(time.perf_counter() - start)
            times["cpu"].append(end_cpu - start_cpu)
            times["ask"].append(mid_cpu - start_cpu)
            times["tell"].append(end_cpu - mid_cpu)
    return {k: np.array(v) for k, v in times.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--users", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--dims", type=int, nargs="+", default=[8, 16, 32])
    ap.add_argument("--samplers", nargs="+", default=list(SAMPLERS), choices=SAMPLERS)
    ap.add_argument("--preset", choices=("paper",), default=None)
    ap.add_argument("--candidates", type=int, default=None,
                    help="discrete mode with this many random candidate rows")
    ap.add_argument("--split", action="store_true",
                    help="also the CPU time of ask() and of tell() apart")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run everything this many times and keep each round's least time "
                         "(for a machine other jobs share)")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="a learner option (LearnerConfig field), e.g. move_kernel=hmc; "
                         "repeatable")
    args = ap.parse_args()
    try:
        options = parse_options(args.option)
    except ValueError as err:
        ap.error(str(err))
    mode = "continuous" if args.candidates is None else f"discrete, N={args.candidates}"
    best = f", least of {args.repeat} runs" if args.repeat > 1 else ""
    print(f"ask()+tell() latency, ms ({args.users} users x {args.rounds} rounds{best}, {mode}, "
          f"preset={args.preset or 'default'}"
          + "".join(f", {spec}" for spec in args.option) + ", 1 BLAS thread, load average "
          f"{os.getloadavg()[0]:.1f})")
    print(f"{'':<26}{'wall':>20}{'CPU (this process)':>24}"
          + (f"{'ask CPU':>18}{'tell CPU':>18}" if args.split else ""))
    print(f"{'sampler':<22}{'d':>4}{'median':>9}{'p95':>9}{'max':>9}{'median':>9}{'p95':>9}"
          + f"{'median':>9}{'p95':>9}" * (2 if args.split else 0))
    for sampler in args.samplers:
        for dim in args.dims:
            ms = {k: 1e3 * v for k, v in latencies(sampler, dim, args.users, args.rounds,
                                                   args.preset, args.candidates,
                                                   args.repeat, options).items()}
            t = ms["wall"]
            row = f"{sampler:<22}{dim:>4}{np.median(t):>9.2f}{np.percentile(t, 95):>9.2f}" \
                f"{t.max():>9.2f}"
            for key in ("cpu", "ask", "tell") if args.split else ("cpu",):
                row += f"{np.median(ms[key]):>9.2f}{np.percentile(ms[key], 95):>9.2f}"
            print(row, flush=True)

if __name__ == "__main__":
    main()
