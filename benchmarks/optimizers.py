"""Optimizer timings, side by side with mealpy's OriginalAVOA on the identical objective.

(a) the planner-sized problem: d = 1 (a heading), pop 10, 10 iterations, a cost shaped like the seed
    paper's Eq. 5 (alpha1 dRG + alpha2 / dRO + alpha3 |theta - theta_goal|) over 360 obstacle points;
(b) the standard problem: d = 30, pop 30, 500 iterations, sphere on [-100, 100]^30.
Also the per-call overhead of minimize() for every method at the planner size with a trivial objective.
AVOA's moves are compiled with numba (a core dependency); the objective may be numpy or compiled code.

    python benchmarks/optimizers.py [--quick]

Medians of wall time; the machine may be shared, so the load average is printed with them.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import numba

from vulturenav.optim import methods, minimize
from vulturenav.optim.benchfuncs import sphere

try:
    from mealpy import AVOA as _MEALPY_AVOA
    from mealpy import FloatVar
except ImportError:                                   # optional extra: pip install -e ".[mealpy]"
    _MEALPY_AVOA = None


def eq5_cost_factory(seed: int = 0):
    """A batched cost of headings shaped like the seed paper's Eq. 5, over 360 obstacle points."""
    rng = np.random.default_rng(seed)
    robot = np.array([5.0, 5.0])
    goal = np.array([45.0, 45.0])
    step = 0.5                                         # Vln in Eqs. 1-2
    ang = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    ranges = rng.uniform(2.0, 8.0, 360)                # one lidar hit per degree
    obstacles = robot + ranges[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    theta_goal = np.arctan2(goal[1] - robot[1], goal[0] - robot[0])     # Eq. 6
    a1, a2, a3 = 1.0, 2.0, 0.5
    # |p' - q|^2 = |r - q|^2 + step^2 - 2 step u.(q - r) for the heading's unit vector u, so one
    # matrix product gives it for every obstacle point q and, in the last column, for the goal
    cols = np.vstack([obstacles, goal]) - robot
    B = -2.0 * step * cols.T
    R = (cols * cols).sum(axis=1) + step * step
    m = len(obstacles)

    def cost(H: np.ndarray) -> np.ndarray:
        th = H[:, 0]
        U = np.empty((len(th), 2))
        np.cos(th, out=U[:, 0])                                         # Eqs. 1-2: p' = p + step u
        np.sin(th, out=U[:, 1])
        E = U @ B
        E += R
        d_rg = np.sqrt(E[:, m])                                         # Eq. 3
        d_ro = np.sqrt(np.maximum(E[:, :m].min(axis=1), 0.0))           # Eq. 4, nearest of the 360 points
        th = th - theta_goal
        np.abs(th, out=th)
        th *= a3
        th += a2 / d_ro
        th += a1 * d_rg
        return th                                                       # Eq. 5
    return cost


def eq5_cost_compiled_factory(seed: int = 0):
    """The same cost compiled with numba: the kind of objective the planner uses."""
    rng = np.random.default_rng(seed)
    robot, goal, step = np.array([5.0, 5.0]), np.array([45.0, 45.0]), 0.5
    ang = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    ranges = rng.uniform(2.0, 8.0, 360)
    obstacles = robot + ranges[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    theta_goal = float(np.arctan2(goal[1] - robot[1], goal[0] - robot[0]))

    @numba.njit(cache=True)
    def kernel(H, robot, goal, obstacles, step, theta_goal, out):
        for i in range(H.shape[0]):
            th = H[i, 0]
            px = robot[0] + step * np.cos(th)                               # Eqs. 1-2
            py = robot[1] + step * np.sin(th)
            d_rg = np.sqrt((goal[0] - px) ** 2 + (goal[1] - py) ** 2)        # Eq. 3
            d2 = np.inf
            for k in range(obstacles.shape[0]):
                d2 = min(d2, (obstacles[k, 0] - px) ** 2 + (obstacles[k, 1] - py) ** 2)
            out[i] = 1.0 * d_rg + 2.0 / np.sqrt(d2) + 0.5 * abs(th - theta_goal)   # Eqs. 4-5

    def cost(H: np.ndarray) -> np.ndarray:
        out = np.empty(H.shape[0])
        kernel(H, robot, goal, obstacles, step, theta_goal, out)
        return out

    return cost


def paired_times(ours, theirs, rounds: int, inner: int = 25):
    """Median times of ours() and theirs() and the median of their per-round ratio.

    Each round times ``inner`` calls of ours (their median) right next to one call of theirs, so
    both see the same machine load; a shared machine's load drifts over a run of seconds.
    """
    for _ in range(3):
        ours()
        theirs()
    t_ours, t_theirs = np.empty(rounds), np.empty(rounds)
    for r in range(rounds):
        ts = np.empty(inner)
        for k in range(inner):
            t = time.perf_counter()
            ours()
            ts[k] = time.perf_counter() - t
        t = time.perf_counter()
        theirs()
        t_theirs[r] = time.perf_counter() - t
        t_ours[r] = np.median(ts)
    return float(np.median(t_ours)), float(np.median(t_theirs)), float(np.median(t_theirs / t_ours))


def median_time(fn, repeats: int, warmup: int = 3) -> float:
    """Median wall time of fn() in seconds."""
    for _ in range(warmup):
        fn()
    ts = np.empty(repeats)
    for k in range(repeats):
        t = time.perf_counter()
        fn()
        ts[k] = time.perf_counter() - t
    return float(np.median(ts))


def mealpy_solver(fun, lb, ub, pop, iterations, seed):
    """A closure running mealpy's OriginalAVOA with the same budget (initial pop + iterations-1 epochs)."""
    def run():
        problem = {"obj_func": lambda x: float(fun(np.asarray(x)[None, :])[0]),
                   "bounds": FloatVar(lb=list(lb), ub=list(ub)), "minmax": "min", "log_to": None}
        model = _MEALPY_AVOA.OriginalAVOA(epoch=iterations - 1, pop_size=pop)
        return model.solve(problem, seed=seed)
    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    q = args.quick
    print(f"load average: {os.getloadavg()[0]:.2f}   (cores: {os.cpu_count()}, numba {numba.__version__})")

    # ---- per-call overhead, trivial objective, planner size ----
    rng = np.random.default_rng(0)
    trivial = lambda X: X[:, 0] * X[:, 0]
    print("\nper-call time, d=1, pop 10, 10 iterations, trivial objective (seed = a Generator):")
    for m in methods():
        t = median_time(lambda m=m: minimize(trivial, [(-5.0, 5.0)], m, pop_size=10, iterations=10, seed=rng),
                        300 if q else 3000)
        print(f"  {m:7s} {t * 1e6:8.1f} us")
    t_int = median_time(lambda: minimize(trivial, [(-5.0, 5.0)], pop_size=10, iterations=10, seed=1),
                        300 if q else 3000)
    print(f"  avoa with seed=int (creates a Generator per call): {t_int * 1e6:.1f} us")

    # ---- (a) planner-sized problem ----
    costs = {"numpy": eq5_cost_factory(), "compiled": eq5_cost_compiled_factory()}
    H = np.random.default_rng(1).uniform(-5, 5, (50, 1))
    assert np.allclose(costs["compiled"](H), costs["numpy"](H), rtol=1e-12)   # the same objective
    print("\n(a) d=1, pop 10, 10 it, Eq. 5 cost over 360 points; mealpy timed in the same rounds "
          "(ratio = median over rounds of mealpy / ours)")
    for cost_name, cost in costs.items():
        t_cost = median_time(lambda c=cost: c(np.zeros((10, 1))), 1000)
        print(f"  cost written in {cost_name} (one call on 10 headings: {t_cost * 1e6:.1f} us):")
        th = mealpy_solver(cost, [-5.0], [5.0], 10, 10, 0) if _MEALPY_AVOA is not None else None
        ours = lambda c=cost: minimize(c, [(-5.0, 5.0)], "avoa", pop_size=10, iterations=10, seed=rng)
        if th is None:
            print(f"    vulturenav avoa: {median_time(ours, 2000) * 1e3:8.3f} ms")
            continue
        t_ours, t_theirs, ratio = paired_times(ours, th, 10 if q else 40)
        print(f"    vulturenav avoa: {t_ours * 1e3:8.3f} ms   mealpy {t_theirs * 1e3:7.3f} ms   ratio {ratio:5.1f}x")

    # ---- (b) standard problem ----
    B = [(-100.0, 100.0)] * 30
    print("\n(b) d=30, pop 30, 500 it, sphere")
    ours_b = median_time(lambda: minimize(sphere, B, "avoa", pop_size=30, iterations=500, seed=rng),
                         5 if q else 15, warmup=1)
    print(f"  vulturenav avoa: {ours_b * 1e3:8.1f} ms")
    if _MEALPY_AVOA is not None:
        th = mealpy_solver(sphere, [-100.0] * 30, [100.0] * 30, 30, 500, 0)
        theirs_b = median_time(th, 3 if q else 5, warmup=1)
        print(f"  mealpy AVOA    : {theirs_b * 1e3:8.1f} ms   ratio mealpy / ours: {theirs_b / ours_b:5.1f}x")
    else:
        print("  (mealpy not installed: pip install -e \".[mealpy]\")")
    print(f"\nload average now: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
