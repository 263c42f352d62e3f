"""Planning time per step of the metaheuristic planners, and AVOA against mealpy's OriginalAVOA.

    python benchmarks/planners.py [--seeds 5] [--mealpy-seeds 2] [--families 2] [--planners avoa,grid]

1. Every metaheuristic planner (avoa, avoa-paper, apso, pso, gwo, wdo, grid) on paper-map3 and
   paper-dynamic-obstacles: median and p95 of the time of ``plan()`` over all decisions, over the
   decisions that ran the optimizer (the others head straight or give up), and over the decisions
   in which the escape (re)planned its map path (MapGuidance.plan), with the median / p95 of that
   plan() call alone.
2. ``avoa`` on ``--families`` generated scenes of each static family (clutter, utrap, maze; the
   generation seed 0, the default parameters): the same columns.
3. The ``avoa`` planner side by side with the same planner whose optimizer is mealpy's
   OriginalAVOA (``pip install "vulturenav[mealpy]"``), same budget (10 agents, 10 iterations),
   same episodes: the ratio of the median decision times.

Targets (issues 4 and 12): avoa median of optimising decisions <= 0.3 ms and their p95, escape
steps included, <= 1 ms; >= 20x faster than through mealpy. Timings depend on the machine and its
load (printed at the start and the end); nothing here is asserted.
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
        self.replanned, self.map_plan_ms = [], []  # per decision: whether the escape planned; each plan()'s time

    def reset(self, task, rng=None):
        self.inner.reset(task, rng)
        guidance = getattr(getattr(self.inner, "escape", None), "guidance", None)
        if guidance is not None:  # time the escape's map planning alone, too
            plan = guidance.plan

            def timed_plan(*args, **kwargs):
                t0 = time.thread_time_ns()
                ok = plan(*args, **kwargs)
                self.map_plan_ms.append((time.thread_time_ns() - t0) * 1e-6)
                self.replanned[-1] = True
                return ok

            guidance.plan = timed_plan
        minimize = self.inner.minimizer  # time the optimizer call alone, too

        def timed(*args, **kwargs):
            t0 = time.thread_time_ns()
            res = minimize(*args, **kwargs)
            self.optimizer_ms.append((time.thread_time_ns() - t0) * 1e-6)
            return res

        self.inner.minimizer = timed

    def plan(self, observation):
        self.replanned.append(False)
        t0 = time.thread_time_ns()
        cmd = self.inner.plan(observation)
        self.cpu_ms.append((time.thread_time_ns() - t0) * 1e-6)
        return cmd


def decision_times(planner: str, scene, seeds, **options):
    """Wall-clock and CPU times (ms) of every decision, and a mask of those that ran the optimizer.

    Also sets ``decision_times.escape`` and ``.replanned`` (masks of the decisions that escaped and
    that planned the escape's map path), ``.map_plan_ms`` (each map plan's CPU time) and
    ``.optimizer_ms`` (each minimize() call's).
    """
    scenario = load_scenario(scene)
    wall, cpu, opt, optimizer, escape, replanned, map_plan = [], [], [], [], [], [], []
    for seed in seeds:
        timed = CpuTimed(make_planner(planner, options))
        ep = simulate(scenario, timed, seed=seed)
        n = len(ep.planner_ms)
        wall.append(ep.planner_ms)
        cpu.append(np.array(timed.cpu_ms[:n]))
        opt.append(np.array([bool(i) and i["mode"] not in ("straight", "gave_up") for i in ep.infos]))
        escape.append(np.array([bool(i) and i["mode"].startswith("escape") for i in ep.infos]))
        replanned.append(np.array(timed.replanned[:n], dtype=bool))
        optimizer.append(np.array(timed.optimizer_ms))
        map_plan.append(np.array(timed.map_plan_ms))
    decision_times.optimizer_ms = np.concatenate(optimizer)
    decision_times.escape = np.concatenate(escape)
    decision_times.replanned = np.concatenate(replanned)
    decision_times.map_plan_ms = np.concatenate(map_plan)
    return np.concatenate(wall), np.concatenate(cpu), np.concatenate(opt)


def family_scenes(n: int) -> list[tuple[str, dict]]:
    """``n`` generated scenes of each static family (generation seed 0, default parameters), as (family, scene)."""
    if n <= 0:
        return []
    from vulturenav.generate import generate

    return [(fam, sc) for fam in ("clutter", "utrap", "maze") for sc in generate(fam, n, 0)]


def timing_row(label: str, wall, cpu, opt) -> str:
    """One line of the timing table: wall and cpu over all decisions, cpu over the optimising ones, over
    the replanning ones, and of the map plan() calls alone."""
    rep = decision_times.replanned
    return (f"{label:33} {stats(wall):>17} {stats(cpu):>17} {stats(cpu[opt]):>17} {opt.mean():4.0%} "
            f"{stats(cpu[rep]):>17} {rep.sum():5d} {stats(decision_times.map_plan_ms):>17}")


def stats(x: np.ndarray) -> str:
    """'median / p95' of a sample (ms)."""
    return f"{np.median(x):6.3f} / {np.percentile(x, 95):6.2f}" if len(x) else "     - /      -"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="episodes per planner and scene")
    ap.add_argument("--mealpy-seeds", type=int, default=2, help="episodes for the mealpy comparison")
    ap.add_argument("--families", type=int, default=1, help="generated scenes per static family (0: none)")
    ap.add_argument("--planners", default=",".join(PLANNERS), help="planners of the first table")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {load:.1f} at start")
    import numba

    print(f"numba {numba.__version__} (sensing, Eq. 5 and AVOA compiled; kernels warmed in reset(), not timed)")
    print("wall = time.perf_counter around plan() (as the simulator records it); cpu = thread CPU time")
    header = (f"{'planner, scene':33} {'wall, all':>17} {'cpu, all':>17} {'cpu, optimizing':>17} {'opt':>4} "
              f"{'cpu, replanning':>17} {'plans':>5} {'map plan() alone':>17}")
    print(f"\nplan() time per decision, ms (median / p95), seeds 0-{args.seeds - 1}")
    print(header)
    for scene in SCENES:
        for planner in args.planners.split(","):
            print(timing_row(f"{planner} {scene}", *decision_times(planner, scene, range(args.seeds))), flush=True)
    scenes = family_scenes(args.families)
    if scenes:
        print(f"\navoa on {args.families} generated scenes per family (generation seed 0), seeds 0-{args.seeds - 1}")
        print(header)
        for fam, sc in scenes:
            print(timing_row(f"avoa {sc['name']}", *decision_times("avoa", sc, range(args.seeds))), flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end of the timing tables")

    try:
        import mealpy  # noqa: F401
    except ImportError:
        print("\nmealpy is not installed (pip install 'vulturenav[mealpy]'): comparison skipped")
        return 0
    if args.mealpy_seeds <= 0:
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
