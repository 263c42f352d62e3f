"""Planning time per step of the metaheuristic planners, and AVOA against mealpy's OriginalAVOA.

    python benchmarks/planners.py [--seeds 5] [--mealpy-seeds 2]

1. Every metaheuristic planner (avoa, avoa-paper, apso, pso, gwo, wdo, grid) on paper-map3 and
   paper-dynamic-obstacles: median and p95 of the time of ``plan()`` over all decisions, and over
   the decisions that ran the optimizer (the others head straight or give up).
2. The ``avoa`` planner side by side with the same planner whose optimizer is mealpy's
   OriginalAVOA (``pip install "vulturenav[mealpy]"``), same budget (10 agents, 10 iterations),
   same episodes: the ratio of the median decision times.

Targets (issue 4): avoa median decision <= 0.3 ms; >= 20x faster than through mealpy.
Timings depend on the machine and its load; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

from vulturenav.optim import methods, register_method
from vulturenav.optim.result import OptimizeResult
from vulturenav.planners import make_planner
from vulturenav.planners.base import Planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

PLANNERS = ("avoa", "avoa-paper", "apso", "pso", "gwo", "wdo", "grid")
SCENES = ("paper-map3", "paper-dynamic-obstacles")


def mealpy_avoa(fun, lb, ub, n, T, rng, x0, record):
    """vulturenav.optim method that runs mealpy's OriginalAVOA on ``fun`` at budget n x T."""
    from mealpy import AVOA, FloatVar

    problem = {"obj_func": lambda x: float(fun(np.asarray(x, dtype=float)[None, :])[0]),
               "bounds": FloatVar(lb=lb.tolist(), ub=ub.tolist()), "minmax": "min", "log_to": None}
    # mealpy evaluates its initial population, then pop_size per epoch: T - 1 epochs = n * T evaluations
    model = AVOA.OriginalAVOA(epoch=max(1, T - 1), pop_size=n)
    best = model.solve(problem, seed=int(rng.integers(2**31)))
    return OptimizeResult(np.asarray(best.solution, dtype=float), float(best.target.fitness), n * T, T,
                          np.empty(0), "mealpy-avoa")


class CpuTimed(Planner):
    """Wraps a planner and records the CPU time (thread time) of each plan() call."""

    def __init__(self, inner: Planner):
        self.inner, self.name, self.cpu_ms, self.optimizer_ms = inner, inner.name, [], []

    def reset(self, task, rng=None):
        self.inner.reset(task, rng)
        minimize = self.inner.minimizer  # time the optimizer call alone, too

        def timed(*args, **kwargs):
            t0 = time.thread_time_ns()
            res = minimize(*args, **kwargs)
            self.optimizer_ms.append((time.thread_time_ns() - t0) * 1e-6)
            return res

        self.inner.minimizer = timed

    def plan(self, observation):
        t0 = time.thread_time_ns()
        cmd = self.inner.plan(observation)
        self.cpu_ms.append((time.thread_time_ns() - t0) * 1e-6)
        return cmd


def decision_times(planner: str, scene: str, seeds, **options):
    """Wall-clock and CPU times (ms) of every decision, and a mask of those that ran the optimizer."""
    scenario = load_scenario(scene)
    wall, cpu, opt, optimizer, escape = [], [], [], [], []
    for seed in seeds:
        timed = CpuTimed(make_planner(planner, options))
        ep = simulate(scenario, timed, seed=seed)
        wall.append(ep.planner_ms)
        cpu.append(np.array(timed.cpu_ms[: len(ep.planner_ms)]))
        opt.append(np.array([bool(i) and i["mode"] not in ("straight", "gave_up") for i in ep.infos]))
        escape.append(np.array([bool(i) and i["mode"].startswith("escape") for i in ep.infos]))
        optimizer.append(np.array(timed.optimizer_ms))
    decision_times.optimizer_ms = np.concatenate(optimizer)
    decision_times.escape = np.concatenate(escape)
    return np.concatenate(wall), np.concatenate(cpu), np.concatenate(opt)


def stats(x: np.ndarray) -> str:
    """'median / p95' of a sample (ms)."""
    return f"{np.median(x):6.3f} / {np.percentile(x, 95):6.2f}" if len(x) else "     - /      -"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="episodes per planner and scene")
    ap.add_argument("--mealpy-seeds", type=int, default=2, help="episodes for the mealpy comparison")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {load:.1f} at start")
    import numba

    print(f"numba {numba.__version__} (sensing, Eq. 5 and AVOA compiled; kernels warmed in reset(), not timed)")
    print("wall = time.perf_counter around plan() (as the simulator records it); cpu = thread CPU time")
    print(f"\nplan() time per decision, ms (median / p95), seeds 0-{args.seeds - 1}")
    print(f"{'planner':8} {'scene':24} {'wall, all':>17} {'cpu, all':>17} {'cpu, optimizer steps':>21} {'opt':>4}")
    for scene in SCENES:
        for planner in PLANNERS:
            wall, cpu, opt = decision_times(planner, scene, range(args.seeds))
            print(f"{planner:8} {scene:24} {stats(wall):>17} {stats(cpu):>17} {stats(cpu[opt]):>21} "
                  f"{opt.mean():4.0%}", flush=True)

    try:
        import mealpy  # noqa: F401
    except ImportError:
        print("\nmealpy is not installed (pip install 'vulturenav[mealpy]'): comparison skipped")
        return 0
    if "mealpy-avoa" not in methods():
        register_method("mealpy-avoa", mealpy_avoa, description="mealpy OriginalAVOA (benchmark only)")
    print(f"\navoa planner: vulturenav.optim AVOA vs mealpy 3 OriginalAVOA, seeds 0-{args.mealpy_seeds - 1}, cpu ms")
    print(f"{'scene':24} {'optimizer':11} {'all decisions':>17} {'optimizer steps':>17} {'  of which escape':>17} "
          f"{'  not escaping':>17} {'minimize() call':>17}")
    for scene in SCENES:
        parts = {"vulturenav": [], "mealpy": []}
        for seed in range(args.mealpy_seeds):  # interleaved, so that both see the same machine load
            for label, options in (("vulturenav", {}), ("mealpy", {"optimizer": "mealpy-avoa"})):
                _, cpu, opt = decision_times("avoa", scene, [seed], **options)
                parts[label].append((cpu, opt, decision_times.escape, decision_times.optimizer_ms))
        rows = {}
        for label, runs in parts.items():
            cpu, opt, esc, minimize_ms = (np.concatenate(x) for x in zip(*runs))
            rows[label] = (cpu, cpu[opt], cpu[opt & esc], cpu[opt & ~esc], minimize_ms)
            print(f"{scene:24} {label:11} " + " ".join(f"{stats(x):>17}" for x in rows[label]))
        ratios = [np.median(t) / np.median(o) if len(o) and len(t) else float("nan")
                  for o, t in zip(rows["vulturenav"], rows["mealpy"])]
        print(f"{scene:24} {'ratio':11} " + " ".join(f"{r:>16.1f}x" for r in ratios), flush=True)
    print("ratio = mealpy median / vulturenav median; the optimizer steps are where the two differ")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
