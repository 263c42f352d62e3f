"""Sweep throughput: episodes per second of each planner on paper-map3, and the speed-up of parallel sweeps.

    python benchmarks/sweep.py [--seeds 4] [--planners avoa,apf] [--markdown]

Part 1 runs every registered planner (the paper's ten by default) serially on paper-map3 for the
given seeds and reports episodes/s and ms per step. Part 2 runs one fixed suite (paper-map3 and
paper-map2 × six planners × seeds) through `run_suite` into a fresh store with the serial
executor, local processes with 1 and 2 workers, and a Dask LocalCluster of 2 worker processes,
and reports wall time and speed-up over serial (start-up of the pool or cluster included).
Part 3 (``--references N``) measures the reference paths of N dense static maps (random circles,
one map per seed): a sweep of 1-step episodes on them, serially and on 2 worker processes into a
fresh store (the references computed in the workers), then again on the warm store (all cached),
with the time until the progress bar's first task appears (before: only after every reference).
Timings only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from vulturenav.bench.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from vulturenav.bench.runner import run_suite
from vulturenav.bench.store import Store
from vulturenav.bench.suite import PAPER_PLANNERS, make_suite
from vulturenav.planners import available, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

SPEEDUP_PLANNERS = ("avoa", "apso", "fuzzy-wdo", "dwa", "apf", "tangentbug")


def machine() -> str:
    """A one-line description of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}, {platform.system()}"


def planner_throughput(planners, seeds: int) -> list[tuple[str, float, float, str]]:
    """(planner, episodes/s, ms per step, outcomes) on paper-map3, serially in this process."""
    scenario = load_scenario("paper-map3")
    out = []
    for name in planners:
        t0, steps, outcomes = time.perf_counter(), 0, []
        for seed in range(seeds):
            ep = simulate(scenario, make_planner(name), seed, record_infos=False)
            steps += ep.steps
            outcomes.append(ep.outcome)
        dt = time.perf_counter() - t0
        summary = ", ".join(f"{o} {outcomes.count(o)}" for o in sorted(set(outcomes)))
        out.append((name, seeds / dt, 1e3 * dt / max(1, steps), summary))
    return out


def load() -> str:
    """The 1-minute load average (other jobs on a shared machine distort every timing)."""
    return f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "n/a"


def speedups(seeds: int, repeat: int = 3) -> list[tuple[str, float, int, str, float, float]]:
    """(executor, wall s, episodes, load before, start-up s, busy) of one suite on each executor, into fresh stores.

    Each executor runs ``repeat`` times, interleaved with the others, and keeps its fastest run (the one
    least disturbed by other jobs). Start-up is the wall time of a trivial 2-episode suite (1 step
    each): pool or cluster start and teardown. Busy is the episodes' summed wall time over the sweep's
    wall time: how many episodes ran at once on average (2.0 = both workers always busy), which does
    not depend on how much CPU other jobs leave us, unlike the speed-up.
    """
    suite = make_suite("sweep-bench", ["paper-map3", "paper-map2"], SPEEDUP_PLANNERS, seeds)
    trivial = make_suite("trivial", ["paper-map3"], ["straight"], 2, max_steps=1)
    runs = [("serial", SerialExecutor), ("processes ×1", lambda: ProcessExecutor(1)),
            ("processes ×2", lambda: ProcessExecutor(2)), ("dask LocalCluster ×2", lambda: DaskExecutor("local", 2))]
    best: dict[str, tuple] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeat):
            for i, (label, factory) in enumerate(runs):
                t0 = time.perf_counter()
                run_suite(trivial, Path(tmp) / f"trivial{k}-{i}.sqlite", factory())
                startup = time.perf_counter() - t0
                before = load()
                t0 = time.perf_counter()
                db = Path(tmp) / f"{k}-{i}.sqlite"
                res = run_suite(suite, db, factory())
                wall = time.perf_counter() - t0
                with Store.open(db) as store:
                    busy = sum(r["wall_time_s"] or 0.0 for r in store.rows()) / wall
                if res.errors:  # e.g. code being edited under a spawned worker: not a fair timing
                    print(f"({label}: {res.errors} episodes failed, run not counted)", file=sys.stderr)
                    continue
                run = (label, wall, res.ran, before, startup, busy)
                if label not in best or run[1] < best[label][1]:
                    best[label] = run
    return [best[label] for label, _ in runs if label in best]


def dense_suite(maps: int):
    """A suite of ``maps`` dense static maps (18 random circles each, one map per seed) × 1-step episodes."""
    spec = load_scenario("paper-map1").model_dump(mode="json", by_alias=True)
    spec.update(name="dense-random", world={**spec["world"], "bounds": [-2, -2, 32, 32], "max_steps": 1},
                robot={**spec["robot"], "start": [0, 0]}, target={"position": [30, 30]},
                obstacles=[{"type": "random_circles", "count": 18, "radius": [0.3, 0.9], "region": [2, 2, 28, 28]}])
    return make_suite("dense-refs", [spec], ["straight"], maps, max_steps=1)


def references(maps: int) -> list[tuple[str, float, int, float, str]]:
    """(run, wall s, references computed, s until the first progress task, load before) per run."""
    from vulturenav.bench import runner as runner_mod

    suite, out = dense_suite(maps), []
    first: list[float] = []

    class Timed(runner_mod._Progress):
        def __init__(self, *a, **kw):
            first.append(time.perf_counter())
            super().__init__(*a, **kw)

    runner_mod._Progress = Timed
    with tempfile.TemporaryDirectory() as tmp:
        for label, factory, db in (("serial, fresh store", SerialExecutor, "s.sqlite"),
                                   ("processes ×2, fresh store", lambda: ProcessExecutor(2), "p.sqlite"),
                                   ("processes ×2, warm store (cached)", lambda: ProcessExecutor(2), "p.sqlite")):
            before, first[:] = load(), []
            t0 = time.perf_counter()
            res = run_suite(suite, Path(tmp) / db, factory(), overwrite=True, progress=True)
            out.append((label, time.perf_counter() - t0, res.references, first[0] - t0, before))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--planners", default=",".join(p for p in PAPER_PLANNERS if p in dict(available())))
    ap.add_argument("--repeat", type=int, default=3, help="runs per executor; the fastest is kept")
    ap.add_argument("--speedup-only", action="store_true", help="skip the per-planner throughput")
    ap.add_argument("--references", type=int, default=0, metavar="N",
                    help="only part 3: reference paths of N dense maps, serial / 2 workers / cached")
    args = ap.parse_args()
    if args.references:
        print(f"machine: {machine()}; load average at start {load()}\n")
        print(f"## Reference paths of {args.references} dense static maps (18 random circles each)\n")
        print("| run | wall s | references computed | s to first progress | load average before |")
        print("|---|---|---|---|---|")
        for label, wall, n, first, before in references(args.references):
            print(f"| {label} | {wall:.1f} | {n} | {first:.3f} | {before} |")
        return
    print(f"machine: {machine()}; load average at start {load()}\n")
    if not args.speedup_only:
        print(f"## Planner throughput on paper-map3 (serial, {args.seeds} seeds)\n")
        print("| planner | episodes/s | ms per step | outcomes |\n|---|---|---|---|")
        for name, eps, ms, outcomes in planner_throughput(args.planners.split(","), args.seeds):
            print(f"| {name} | {eps:.2f} | {ms:.2f} | {outcomes} |")
    print(f"\n## Sweep speed-up: paper-map3 + paper-map2 × {len(SPEEDUP_PLANNERS)} planners × {args.seeds} seeds "
          f"(fastest of {args.repeat})\n")
    print("| executor | wall s | episodes/s | speed-up | start-up s | episodes running at once | load average before |")
    print("|---|---|---|---|---|---|---|")
    rows = speedups(args.seeds, args.repeat)
    base = rows[0][1]
    for label, wall, n, before, startup, busy in rows:
        print(f"| {label} | {wall:.1f} | {n / wall:.2f} | {base / wall:.2f} | {startup:.1f} | {busy:.2f} | {before} |")


if __name__ == "__main__":
    main()
