"""Planning time per step of the peer planners (dwa, tangentbug, fuzzy-wdo, apf) at 360 and 720 beams.

    python benchmarks/peers.py [--planners dwa tangentbug] [--seeds 3] [--save now.json] [--before before.json]
    python benchmarks/peers.py --builtins [--seeds 3]      # the table of docs/baselines.md, "Measured results"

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
from peer_scenes import clutter, crowd, with_beams  # noqa: E402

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--planners", nargs="+", default=["dwa", "tangentbug", "fuzzy-wdo", "apf"])
    ap.add_argument("--seeds", type=int, default=3, help="seeds of each random scene family")
    ap.add_argument("--save", type=Path, help="write the figures to this JSON file")
    ap.add_argument("--before", type=Path, help="a saved run to print side by side")
    ap.add_argument("--builtins", action="store_true", help="outcomes and times on the seven built-ins instead")
    args = ap.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}, load {load:.1f}")
    if args.builtins:
        builtin_rows(args.planners, args.seeds)
        print(f"# load at the end {os.getloadavg()[0]:.1f}")
        return
    now = {f"{p}@{b}": measure(p, b, args.seeds) for p in args.planners for b in BEAMS}
    before = json.loads(args.before.read_text()) if args.before else {}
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
        args.save.write_text(json.dumps(now, indent=1) + "\n")


if __name__ == "__main__":
    main()
