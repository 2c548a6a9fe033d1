"""Interleaved A/B latency of two rankapp source trees: ask() + tell() CPU per round.

    python benchmarks/bench_ab.py OLD_TREE NEW_TREE [--samplers cmaes-ig ...] [--users 24]
        [--dim 32] [--candidates N] [--repeat 3] [--option KEY=VALUE ...]

A tree is a folder holding a ``rankapp`` package (a checkout, or a copy of one). Each tree
runs in its own worker process (one BLAS thread), and the two go in lockstep: round t of
user u is run by one, then by the other, the first alternating from round to round, so
both meet the machine as it is within the same few milliseconds. On a shared or
throttled machine, where the speed swings by half within minutes, that is what makes a
change of a few percent visible; runs of ``bench_learning.py`` minutes apart cannot.
The users are ``bench_learning.py``'s (argmax, w* uniform in the unit ball; discrete mode
over random rows). Each round's time is the least over ``--repeat`` runs; reported per
tree are the median and p95 CPU ms, then the paired difference per round (new − old) and
whether the two trees asked the very same queries (a hash of every query's features).
Read the difference, not the level: each round starts with the caches the other process
left, so the times run 5-10 % above ``bench_learning.py``'s. The same tree against itself
reads a difference within its standard error (−0.009 ± 0.032 ms for ``cmaes-ig``, 12 users).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import hashlib  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402


def worker() -> None:
    """Serve one tree: ``learner SAMPLER DIM USER CANDIDATES OPTIONS...`` makes a learner,
    ``round`` runs one ask() + tell() and answers its CPU ms and the query's hash."""
    from bench_learning import bench_user  # (this folder: the script's own)

    from rankapp.learning import PreferenceLearner
    from rankapp.learning.presets import parse_options

    learner = w = None
    for line in sys.stdin:
        cmd = line.split()
        if cmd[0] == "learner":
            sampler, dim, user, n_cand = cmd[1], int(cmd[2]), int(cmd[3]), int(cmd[4])
            w, cands = bench_user(dim, user, n_cand or None)
            learner = PreferenceLearner(dim=dim, sampler=sampler, query_size=4, seed=user,
                                        candidates=cands,
                                        options=parse_options(cmd[5:]) or None)
            print("ok", flush=True)
        elif cmd[0] == "round":
            start = time.process_time()
            q = learner.ask()
            learner.tell([int(i) for i in np.argsort(-(q.features @ w))])
            ms = 1e3 * (time.process_time() - start)
            digest = hashlib.sha256(np.ascontiguousarray(q.features).tobytes()).hexdigest()
            print(f"{ms:.6f} {digest[:16]}", flush=True)


class Tree:
    """A worker process running one tree's rankapp."""

    def __init__(self, path: Path) -> None:
        if not (path / "rankapp" / "__init__.py").is_file():
            raise SystemExit(f"{path} holds no rankapp package (give the folder above it)")
        env = {**os.environ, "PYTHONPATH": str(path.resolve())}
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker"], env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def request(self, line: str) -> str:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline()
        if not answer:
            raise SystemExit(f"a worker failed on: {line}")
        return answer.strip()

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait(timeout=10)


def compare(trees: list[Tree], sampler: str, dim: int, users: int, rounds: int,
            n_cand: int, repeat: int, options: list[str]) -> tuple[np.ndarray, bool]:
    """(2, users * rounds) least CPU ms per round of each tree, and whether every query
    was the same in both."""
    best = np.full((2, users * rounds), np.inf)
    same = True
    for rep in range(repeat):
        for user in range(users):
            for tree in trees:
                tree.request(f"learner {sampler} {dim} {user} {n_cand} {' '.join(options)}")
            for r in range(rounds):
                order = (0, 1) if (r + rep + user) % 2 == 0 else (1, 0)
                answers = {}
                for j in order:
                    ms, digest = trees[j].request("round").split()
                    i = user * rounds + r
                    best[j, i] = min(best[j, i], float(ms))
                    answers[j] = digest
                same &= answers[0] == answers[1]
    return best, same


def main() -> None:
    from rankapp.simulation.metrics import mean_se  # (here: a worker imports its own tree's)

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--samplers", nargs="+", default=["cmaes-ig"])
    ap.add_argument("--users", type=int, default=24)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--dim", type=int, default=32)
    ap.add_argument("--candidates", type=int, default=0,
                    help="discrete mode with this many random candidate rows (0: continuous)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="a learner option for both trees (repeatable)")
    args = ap.parse_args()
    trees = [Tree(args.old), Tree(args.new)]
    mode = "continuous" if not args.candidates else f"discrete, N={args.candidates}"
    print(f"ask()+tell() CPU ms, {args.old} against {args.new}: {args.users} users x "
          f"{args.rounds} rounds, d = {args.dim}, {mode}, least of {args.repeat}, in lockstep, "
          f"1 BLAS thread, load average {os.getloadavg()[0]:.1f}")
    print("| sampler | old median / p95 | new median / p95 | new − old per round: mean ± SE, "
          "median | same queries |")
    print("|---|---|---|---|---|")
    try:
        for sampler in args.samplers:
            best, same = compare(trees, sampler, args.dim, args.users, args.rounds,
                                 args.candidates, args.repeat, args.option)
            diff = best[1] - best[0]
            se = float(mean_se(diff)[1])
            cells = [f"{np.median(b):.2f} / {np.percentile(b, 95):.2f}" for b in best]
            print(f"| `{sampler}` | {cells[0]} | {cells[1]} | {diff.mean():+.3f} ± {se:.3f}, "
                  f"{np.median(diff):+.3f} | {'yes' if same else 'no'} |", flush=True)
    finally:
        for tree in trees:
            tree.close()


if __name__ == "__main__":
    if sys.argv[1:2] == ["--worker"]:
        worker()
    else:
        main()
