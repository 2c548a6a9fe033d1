"""Mixing per CPU ms of the SMC belief's move kernels (random-walk Metropolis, independence
moves followed by random-walk ones, MALA and Hamiltonian moves that reflect off the unit
sphere).

    python benchmarks/mix_move_kernels.py [--dim 32] [--users 3] [--rounds 1 5 15 30]
        [--kernels rwm imh mala hmc] [--rwm-moves 2 4 8 16 29] [--mala-moves 1 2 4 8]
        [--imh-walk 0 2 4 6 8] [--imh-moves 2]
        [--hmc-moves 1 2 4] [--hmc-steps 4] [--hmc-radial 1] [--hmc-step 1.0] [--repeat 3]
        [--mala-acceptance LOW HIGH] [--hmc-acceptance LOW HIGH]

One BLAS thread. The belief states are those of real ``cmaes-ig`` sessions (argmax users,
queries of 4, as ``bench_learning.py``), captured as a resample-move phase starts at the
given rounds (rankings told). From each state, a phase of k moves of each kernel starts
from the same resampled particles w0 (the same rng); printed per kernel and k, averaged
over the users: the phase's least CPU time over ``--repeat`` runs (resampling and the
covariance included), the mean squared jump |L^-1 (w_k - w0)|^2 / d in the particles'
whitened frame (L the Cholesky root of their covariance), the fraction of particles moved,
and the correlation over particles of w0 and w_k projected on the posterior mean's
direction and on the slowest principal direction (the largest correlation of the d), the
correlation of their norms |w0| and |wk| ("c_rad": a billiard in a ball keeps its
distance of closest approach, so reflections alone barely change |w|), and -ln of the
slowest direction's correlation per CPU ms ("decor/ms": for a chain whose correlation decays
geometrically, the rate at which it forgets its start). Then per round the cost and jump of
one move of each kernel (an HMC move is one trajectory of ``--hmc-steps`` leapfrog steps),
each kernel's jump per CPU ms over the random walk's ("per ms x"), and each kernel's
decorrelation per CPU ms over the random walk's, both at their most moves ("decor x").
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import copy  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from rankapp.learning import PreferenceLearner  # noqa: E402
from rankapp.learning.belief import SMCBelief, systematic_resample  # noqa: E402
from rankapp.learning.normals import standard_normal32  # noqa: E402
from rankapp.simulation.users import sample_w_star  # noqa: E402


def captured_states(dim: int, user: int, rounds: list[int]) -> dict[int, SMCBelief]:
    """The belief of a cmaes-ig session as the first move phase at each of ``rounds``
    (rankings told, or the next round that resamples) starts: deep copies."""
    rng = np.random.default_rng(1000 + user)
    w = sample_w_star(dim, rng)
    learner = PreferenceLearner(dim=dim, sampler="cmaes-ig", query_size=4, seed=user,
                                options={"move_kernel": "rwm"})  # (the states as before)
    belief = learner.belief
    states: dict[int, SMCBelief] = {}
    original = belief._resample_move

    def capture() -> None:
        told = len(belief._ordered)
        for r in rounds:
            if r not in states and told >= r:
                states[r] = copy.deepcopy(belief)
                del states[r]._resample_move  # the copy's own method, not this hook
        original()

    belief._resample_move = capture  # type: ignore[method-assign]
    while len(states) < len(rounds) and len(belief._ordered) < 2 * max(rounds):
        q = learner.ask()
        learner.tell([int(i) for i in np.argsort(-(q.features @ w))])
    return states


#: the HMC settings of the run (``--hmc-steps``, ``--hmc-radial``), set on every copy
_HMC: dict[str, int] = {}
_SCALES = {"mala": ("mala_scale",), "hmc": ("hmc_scale", "radial_scale"), "rwm": (),
           "imh": ()}
#: independence moves a phase of kernel "imh" makes before its k random-walk ones
_IMH: dict[str, int] = {"imh_moves": 2}


def _warmed_scales(state: SMCBelief, kernel: str, moves: int = 40) -> dict[str, float]:
    """MALA's or HMC's step scales after a phase of ``moves`` moves from ``state`` (a
    session carries them from round to round; the captured states are of random-walk
    sessions)."""
    b = copy.deepcopy(state)
    b.move_kernel, b.n_moves, b.max_moves, b.move_budget = kernel, moves, moves, 0
    b.rng = np.random.default_rng(12345)
    for name, value in (_HMC | _IMH).items():
        setattr(b, name, value)
    b.imh_walk = moves
    b._resample_move()
    return {name: getattr(b, name) for name in _SCALES[kernel]}


def phase(state: SMCBelief, kernel: str, moves: int, repeat: int) -> dict[str, float]:
    """One phase of ``moves`` moves of ``kernel`` from ``state``: its metrics."""
    start = copy.deepcopy(state)
    picked = systematic_resample(start.weights, start.n_particles, copy.deepcopy(start.rng))
    w0 = start.particles[picked]
    scales = _warmed_scales(state, kernel, 40 if kernel == "mala" else 10)
    best = np.inf
    for _ in range(repeat):
        b = copy.deepcopy(state)
        b.move_kernel, b.n_moves, b.max_moves, b.move_budget = kernel, moves, moves, 0
        for name, value in (scales | _HMC | _IMH).items():
            setattr(b, name, value)
        b.imh_walk = moves  # (kernel "imh": k random-walk moves after the independence ones)
        t0 = time.process_time()
        b._resample_move()
        best = min(best, time.process_time() - t0)
    wk = b.particles
    centred = w0 - w0.mean(axis=0)
    cov = centred.T @ centred / (len(w0) - 1) + 1e-9 * np.eye(w0.shape[1])
    root = np.linalg.cholesky(cov)
    jump = np.linalg.solve(root, (wk - w0).T)
    _, vecs = np.linalg.eigh(cov)
    p0, pk = w0 @ vecs, wk @ vecs
    corr = [np.corrcoef(p0[:, j], pk[:, j])[0, 1] for j in range(w0.shape[1])]
    mean_dir = w0.mean(axis=0) / np.linalg.norm(w0.mean(axis=0))
    return {"ms": 1e3 * best, "msjd": float(np.mean(jump**2)),
            "moved": float(np.mean(np.any(wk != w0, axis=1))),
            "corr_mean": float(np.corrcoef(w0 @ mean_dir, wk @ mean_dir)[0, 1]),
            "corr_worst": float(np.max(corr)), "accept": b.last_acceptance,
            "corr_radius": float(np.corrcoef(np.linalg.norm(w0, axis=1),
                                             np.linalg.norm(wk, axis=1))[0, 1]),
            "scale": getattr(b, (*_SCALES[kernel], "scale")[0])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dim", type=int, default=32)
    ap.add_argument("--users", type=int, default=3)
    ap.add_argument("--rounds", type=int, nargs="+", default=[1, 5, 15, 30])
    ap.add_argument("--rwm-moves", type=int, nargs="+", default=[2, 4, 8, 16, 29])
    ap.add_argument("--mala-moves", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--hmc-moves", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--hmc-steps", type=int, default=4,
                    help="leapfrog steps per HMC trajectory")
    ap.add_argument("--hmc-radial", type=int, default=1,
                    help="radial Metropolis moves after each HMC trajectory")
    ap.add_argument("--hmc-step", type=float, default=SMCBelief.hmc_step,
                    help="HMC's base leapfrog step, times d^(-1/4)")
    ap.add_argument("--hmc-acceptance", type=float, nargs=2, default=None,
                    metavar=("LOW", "HIGH"), help="HMC's acceptance band (default 0.6 0.85)")
    ap.add_argument("--kernels", nargs="+", default=["rwm", "mala", "hmc"],
                    choices=["rwm", "imh", "mala", "hmc"])
    ap.add_argument("--imh-walk", type=int, nargs="+", default=[0, 2, 4, 6, 8],
                    help="kernel imh: random-walk moves after the independence ones")
    ap.add_argument("--imh-moves", type=int, default=2,
                    help="kernel imh: independence moves a phase")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--mala-acceptance", type=float, nargs=2, default=None,
                    metavar=("LOW", "HIGH"), help="MALA's acceptance band (default 0.45 0.7)")
    args = ap.parse_args()
    if args.mala_acceptance:
        SMCBelief.mala_acceptance = tuple(args.mala_acceptance)
    if args.hmc_acceptance:
        SMCBelief.hmc_acceptance = tuple(args.hmc_acceptance)
    SMCBelief.hmc_step = args.hmc_step
    _HMC.update(hmc_steps=args.hmc_steps, hmc_radial=args.hmc_radial)
    _IMH.update(imh_moves=args.imh_moves)
    kernels = [k for k in ("rwm", "imh", "mala", "hmc") if k in args.kernels or k == "rwm"]
    ks_of = {"rwm": args.rwm_moves, "mala": args.mala_moves, "hmc": args.hmc_moves,
             "imh": args.imh_walk}
    states = [captured_states(args.dim, u, args.rounds) for u in range(args.users)]
    print(f"d = {args.dim}, {args.users} users; per kernel and moves k: CPU ms of the phase, "
          "mean squared whitened jump, moved, corr(w0, wk) on the mean's direction / "
          "the slowest principal direction, -ln c_worst per ms, acceptance; means over users")
    summary = []
    for r in args.rounds:
        told = [s[r].n_particles and len(s[r]._ordered) for s in states if r in s]
        print(f"\nround {r} (rankings told {told})")
        print(f"{'kernel':>6} {'k':>3} {'ms':>6} {'msjd':>6} {'msjd/ms':>7} {'moved':>5} "
              f"{'c_mean':>6} {'c_worst':>7} {'c_rad':>5} {'decor/ms':>8} {'acc':>5} "
              f"{'scale':>5}")
        per_move = {}
        for kernel in kernels:
            for k in ks_of[kernel]:
                rows = [phase(s[r], kernel, k, args.repeat) for s in states if r in s]
                m = {key: float(np.mean([row[key] for row in rows])) for key in rows[0]}
                per_move[kernel, k] = m
                print(f"{kernel:>6} {k:>3} {m['ms']:6.2f} {m['msjd']:6.3f} "
                      f"{m['msjd'] / m['ms']:7.3f} {m['moved']:5.2f} {m['corr_mean']:6.3f} "
                      f"{m['corr_worst']:7.3f} {m['corr_radius']:5.2f} {_decor(m):8.3f} "
                      f"{m['accept']:5.2f} "
                      f"{m['scale']:5.2f}")
        summary.append((r, {k: (*_per_move(per_move, k, ks_of[k]),
                                _decor(per_move[k, max(ks_of[k])])) for k in kernels}))
    rng = np.random.default_rng(0)
    normals = min(_cpu(lambda: standard_normal32(rng, 1000 * args.dim)) for _ in range(200))
    print(f"\nper move (the phases' time and jump between the fewest and most moves): "
          f"CPU us, mean squared whitened jump; {1000 * args.dim} normals alone "
          f"(standard_normal32) {1e6 * normals:.0f} us")
    head = f"{'round':>5} {'rwm us':>6} {'jump':>6}"
    for k in kernels[1:]:
        head += f" {k + ' us':>7} {'jump':>6} {'jump x':>6} {'per ms x':>8} {'decor x':>7}"
    print(head)
    for r, rows in summary:
        rwm_us, rwm_jump, rwm_decor = rows["rwm"]
        line = f"{r:>5} {rwm_us:6.0f} {rwm_jump:6.3f}"
        for k in kernels[1:]:
            us, jump, decor = rows[k]
            line += (f" {us:7.0f} {jump:6.3f} {jump / rwm_jump:6.2f} "
                     f"{jump / us / (rwm_jump / rwm_us):8.2f} {decor / rwm_decor:7.2f}")
        print(line)


def _cpu(f: Callable[[], object]) -> float:
    start = time.process_time()
    f()
    return time.process_time() - start


def _decor(m: dict[str, float]) -> float:
    """-ln of the start-to-end correlation on the slowest direction, per CPU ms."""
    return float(-np.log(max(m["corr_worst"], 1e-6)) / m["ms"])


def _per_move(rows: dict[tuple[str, int], dict[str, float]], kernel: str,
              ks: list[int]) -> tuple[float, float]:
    """A kernel's CPU us and mean squared jump per move, between its fewest and most moves."""
    lo, hi = rows[kernel, min(ks)], rows[kernel, max(ks)]
    moves = max(ks) - min(ks)
    if not moves:  # one phase length: its whole time and jump per move
        return 1e3 * hi["ms"] / max(ks), hi["msjd"] / max(ks)
    return 1e3 * (hi["ms"] - lo["ms"]) / moves, (hi["msjd"] - lo["msjd"]) / moves


if __name__ == "__main__":
    main()
