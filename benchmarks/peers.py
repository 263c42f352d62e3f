"""Planning time per step of the peer planners (dwa, tangentbug, fuzzy-wdo, apf) at 360 and 720 beams.

    python benchmarks/peers.py [--planners dwa tangentbug] [--seeds 3] [--save now.json] [--before before.json]
    python benchmarks/peers.py --builtins [--seeds 3]      # the table of docs/baselines.md, "Measured results"
    python benchmarks/peers.py --fuzzy [--dev] [--set params_file=old.json] [--workers 2]  # Fuzzy-WDO's held-out table

Scenes: the test family of small cylinders (tests/peer_scenes.py: 40 static ones, r 0.075 m; a
crowd of 12 moving ones), paper-map3, paper-map5 and paper-dynamic-obstacles, each with its lidar
set to 360 and to 720 beams. Per planner and beam count: the median and p95 of the CPU time of
``plan()`` over every step of every episode (and the mean). ``--save`` writes the figures as JSON; ``--before``
prints a saved run (e.g. of the code before a change) side by side with this one.
Timings depend on the machine and its load; nothing here is asserted (issue 14's target: dwa and
tangentbug <= 1 ms median per step at 720 beams).

``--builtins``: every planner on the seven built-in scenarios (their own lidar), seeds 0 .. seeds-1:
outcome counts, the mean path of the reached episodes, and the CPU time of ``plan()`` per step
(median / p95 over all steps), as a Markdown table.

``--fuzzy``: `fuzzy-wdo` on the scenes held out from its tuning (docs/baselines.md, "Fuzzy-WDO before
and after"): generated clutter and crowd of generation seed 7, clutter of seed 1,
paper-dynamic-obstacles seeds 0-9, the other built-ins, the test families of tests/peer_scenes.py,
and, for reference, its training scenes (``--dev``: generation seed 3 and the training scenes).
Per group: reached / timeout or gave up / collision / circling (episodes with at least one 10 s window of
circling in place, ``vulturenav.metrics.circling_windows``) and the mean path of the reached ones.

Every argument is checked before anything runs (``families.py``'s checks): ``--set`` read as the CLI reads it and
validated by the planner, ``--save``'s folder, ``--before`` a JSON file of at most 1 MB, 1 to 256 workers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from families import (  # noqa: E402
    MAX_WORKERS,
    ArgumentError,
    check_planners,
    check_range,
    one_line_errors,
)
from peer_scenes import clutter, crowd, with_beams  # noqa: E402

from vulturenav import safe_yaml  # noqa: E402
from vulturenav.bench.suite import MAX_SEEDS  # noqa: E402
from vulturenav.cli._common import check_output  # noqa: E402
from vulturenav.metrics import circling_windows, path_length  # noqa: E402
from vulturenav.options import OptionsError, parse_set_items  # noqa: E402
from vulturenav.outputs import write_text  # noqa: E402
from vulturenav.planners import make_planner  # noqa: E402
from vulturenav.planners.base import Planner  # noqa: E402
from vulturenav.sim import simulate  # noqa: E402

BEAMS = (360, 720)


class CpuTimed(Planner):
    """Wraps a planner and records the CPU time (thread time) of each plan() call, in ms."""

    def __init__(self, inner: Planner):
        self.inner, self.name, self.cpu_ms = inner, inner.name, []

    def reset(self, task, rng=None):
        self.inner.reset(task, rng)

    def plan(self, observation):
        t0 = time.thread_time()
        cmd = self.inner.plan(observation)
        self.cpu_ms.append(1e3 * (time.thread_time() - t0))
        return cmd


def scenes(beams: int, seeds: int) -> list:
    """(scene, seed) pairs of one beam count."""
    out = [(clutter(40, beams=beams), s) for s in range(seeds)]
    out += [(crowd(beams=beams), s) for s in range(seeds)]
    out += [(with_beams(n, beams, max_steps=300), 0) for n in ("paper-map3", "paper-map5", "paper-dynamic-obstacles")]
    return out


def measure(planner: str, beams: int, seeds: int) -> dict:
    """Median, p95 and mean (ms) of plan() over all steps of the scenes, and the number of steps."""
    timed = CpuTimed(make_planner(planner))
    for scene, seed in scenes(beams, seeds):
        simulate(scene, timed, seed=seed, record_infos=False)
    ms = np.asarray(timed.cpu_ms)
    return {"median_ms": float(np.median(ms)), "p95_ms": float(np.percentile(ms, 95)), "mean_ms": float(ms.mean()),
            "steps": int(len(ms))}


BUILTINS = ("paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5", "paper-dynamic-obstacles",
            "paper-dynamic-target")


def builtin_rows(planners: list[str], seeds: int) -> None:
    """Print outcomes, mean path (reached) and plan() CPU ms per step of each planner on each built-in."""
    print("| planner | scenario | reached | collision | timeout | gave_up | mean path (reached) | plan() CPU ms/step median / p95 |")
    print("|---|---|---|---|---|---|---|---|")
    for p in planners:
        for name in BUILTINS:
            timed, outcomes, paths = CpuTimed(make_planner(p)), [], []
            for seed in range(seeds):
                ep = simulate(name, timed, seed=seed, record_infos=False)
                outcomes.append(ep.outcome)
                if ep.outcome == "reached":
                    paths.append(float(np.hypot(*np.diff(ep.trajectory, axis=0).T).sum()))
            ms = np.asarray(timed.cpu_ms)
            path = f"{np.mean(paths):.1f} m" if paths else "–"
            counts = " | ".join(str(outcomes.count(k)) for k in ("reached", "collision", "timeout", "gave_up"))
            print(f"| `{p}` | {name} | {counts} | {path} | {np.median(ms):.2f} / {np.percentile(ms, 95):.2f} |", flush=True)


def fuzzy_groups(dev: bool = False) -> list[tuple[str, list]]:
    """The held-out (and training) groups of `fuzzy-wdo`'s table: (label, [(scenario, episode seed), ...]).

    ``dev``: the development groups instead (generation seed 3 and the training scenes), the scenes
    design changes are judged on before the held-out ones are looked at.
    """
    from vulturenav.generate import generate
    from vulturenav.planners.fuzzy_wdo import training_scenes
    from vulturenav.scenario import load_scenario

    gen = lambda family, n, seed=7: [(load_scenario(d), 0) for d in generate(family, n=n, seed=seed)]  # noqa: E731
    training = ("training scenes (not held out)", [(s, 0) for s in training_scenes()])
    if dev:
        return [("generated clutter, seed 3, 12 scenes", gen("clutter", 12, 3)),
                ("generated crowd, seed 3, 8 scenes", gen("crowd", 8, 3)), training]
    return [
        ("generated clutter, seed 7, 12 scenes", gen("clutter", 12)),
        ("generated clutter, seed 1, 8 scenes (the issue's)", gen("clutter", 8, 1)),
        ("generated crowd, seed 7, 10 scenes", gen("crowd", 10)),
        ("paper-dynamic-obstacles, seeds 0-9", [(load_scenario("paper-dynamic-obstacles"), s) for s in range(10)]),
        *[(name, [(load_scenario(name), 0)]) for name in BUILTINS if name != "paper-dynamic-obstacles"],
        ("test family clutter, 40 cylinders, seeds 0-7, 500 steps", [(clutter(40, max_steps=500), s) for s in range(8)]),
        ("test family clutter, 20 cylinders, seeds 0-5, 500 steps", [(clutter(20, max_steps=500), s) for s in range(6)]),
        ("test family crowd, 12 moving cylinders, seeds 0-7, 300 steps", [(crowd(), s) for s in range(8)]),
        training,
    ]


def fuzzy_episode(job: tuple, options: dict) -> dict:
    """Outcome, path, circling windows and steps of one `fuzzy-wdo` episode (scenario, seed)."""
    scene, seed = job
    ep = simulate(scene, make_planner("fuzzy-wdo", options), seed=seed, record_infos=False)
    w = scene.world
    return {"outcome": ep.outcome, "path": path_length(ep.trajectory), "steps": ep.steps,
            "circling": circling_windows(ep.trajectory, w.dt, scene.robot.speed)}


def fuzzy_rows(options: dict, workers: int, dev: bool = False) -> dict:
    """Print `fuzzy-wdo`'s held-out table (Markdown) and return its rows (label -> episode results)."""
    from concurrent.futures import ProcessPoolExecutor
    from functools import partial

    groups = fuzzy_groups(dev)
    jobs = [job for _, js in groups for job in js]
    with ProcessPoolExecutor(workers) as pool:
        results = list(pool.map(partial(fuzzy_episode, options=options), jobs, chunksize=1))
    print("| scenes | reached / timeout or gave up / collision / circling | mean path (reached) | circling windows |")
    print("|---|---|---|---|")
    out, k = {}, 0
    for label, js in groups:
        rs, k = results[k:k + len(js)], k + len(js)
        out[label] = rs
        count = lambda o: sum(r["outcome"] == o for r in rs)  # noqa: E731
        paths = [r["path"] for r in rs if r["outcome"] == "reached"]
        circ = sum(r["circling"] > 0 for r in rs)
        path = f"{np.mean(paths):.1f} m" if paths else "–"
        print(f"| {label} | {count('reached')} / {count('timeout') + count('gave_up')} / {count('collision')} / {circ} "
              f"| {path} | {', '.join(str(r['circling']) for r in rs)} |", flush=True)
    return out


MAX_BEFORE_BYTES = 1_000_000  # a saved run is a few hundred bytes


def read_before(path: Path) -> dict:
    """A run saved with ``--save``: a JSON object of planner@beams -> figures, read as a bounded regular file."""
    try:
        data = json.loads(safe_yaml.read_text(path, MAX_BEFORE_BYTES))
    except safe_yaml.UnreadableFile as exc:
        raise ArgumentError(f"--before {path}: {exc.problem}") from None
    except (ValueError, RecursionError) as exc:
        raise ArgumentError(f"--before {path}: not JSON ({str(exc).splitlines()[0] if str(exc) else 'nested too deeply'})") from None
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise ArgumentError(f"--before {path}: expected the JSON object that --save writes")
    return {k: {f: x for f, x in v.items() if isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0}
            for k, v in data.items()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--planners", nargs="+", default=["dwa", "tangentbug", "fuzzy-wdo", "apf"])
    ap.add_argument("--seeds", type=int, default=3, help="seeds of each random scene family")
    ap.add_argument("--save", type=Path, help="write the figures to this JSON file")
    ap.add_argument("--before", type=Path, help="a saved run to print side by side")
    ap.add_argument("--builtins", action="store_true", help="outcomes and times on the seven built-ins instead")
    ap.add_argument("--fuzzy", action="store_true", help="fuzzy-wdo's held-out table instead")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a fuzzy-wdo option (with --fuzzy)")
    ap.add_argument("--workers", type=int, default=2, help="processes for --fuzzy")
    ap.add_argument("--dev", action="store_true", help="with --fuzzy: the development scenes (generation seed 3)")
    args = ap.parse_args(argv)
    with one_line_errors():  # every value checked before anything runs
        check_range("--seeds", args.seeds, MAX_SEEDS)
        check_range("--workers", args.workers, MAX_WORKERS)
        check_planners(args.planners)
        try:  # as the CLI reads --set: an alias bomb is refused, not expanded
            options = parse_set_items(args.set)
        except OptionsError as exc:
            raise ArgumentError(str(exc)) from None
        check_planners(["fuzzy-wdo"], options, "--set")
        check_output(args.save, "--save")
        before = read_before(args.before) if args.before else {}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}, load {load:.1f}")
    if args.fuzzy:
        rows = fuzzy_rows(options, args.workers, args.dev)
        if args.save:
            write_text(args.save, json.dumps(rows, indent=1) + "\n")
        print(f"# load at the end {os.getloadavg()[0]:.1f}")
        return
    if args.builtins:
        builtin_rows(args.planners, args.seeds)
        print(f"# load at the end {os.getloadavg()[0]:.1f}")
        return
    now = {f"{p}@{b}": measure(p, b, args.seeds) for p in args.planners for b in BEAMS}
    head = "| planner | beams | steps | median ms | p95 ms | mean ms |"
    if before:
        head += " before: median / p95 / mean ms | speed-up: median, p95, mean |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for key, r in now.items():
        p, b = key.split("@")
        row = f"| `{p}` | {b} | {r['steps']} | {r['median_ms']:.3f} | {r['p95_ms']:.3f} | {r['mean_ms']:.3f} |"
        if before and key in before:
            o = before[key]
            ratios = ", ".join(f"{o[k] / r[k]:.1f}x" if k in o else "–" for k in ("median_ms", "p95_ms", "mean_ms"))
            old = " / ".join(f"{o[k]:.3f}" if k in o else "–" for k in ("median_ms", "p95_ms", "mean_ms"))
            row += f" {old} | {ratios} |"
        print(row, flush=True)
    if args.save:
        write_text(args.save, json.dumps(now, indent=1) + "\n")


if __name__ == "__main__":
    main()
