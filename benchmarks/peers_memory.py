"""The cost per step of the peers' memory of seen points (dwa, tangentbug, option `memory`) as it grows.

    python benchmarks/peers_memory.py [--length 2000] [--repeat 200] [--save now.json] [--before before.json]

Two parts, both run on whatever `vulturenav` is importable, so that one run on the code before a change
(``PYTHONPATH=old/src python benchmarks/peers_memory.py --save before.json``) and one on this code
(``--before before.json``) print side by side:

* ``memory``: a ``planners._scan.PointMemory`` holding N remembered points (1k, 10k, 20k: cells along a
  straight wall 1.5 m beside the robot, its lidar 5 m / 360 beams) and the robot driving on along the wall
  0.1 m a step: the median CPU time (µs) of one step's memory work, ``update()`` and the points a planner
  then receives (``near(position, 5.85)`` where PointMemory has it; before it, ``points()``: every one).
  At 20k the cap (``max_points`` = 20,000) trims a point or two every step.
* ``wall``: `dwa` and `tangentbug` driving the length of a wall (``--length`` m, default 2 km: 20,000 steps
  at 1 m/s and dt 0.1 s): the median CPU time (ms) of ``plan()`` over the steps with about 1k and 10k
  points remembered (0.8x to 1.25x: some 450 and 4500 steps) and 20k (19k or more, the cap cutting: the
  last ~1000 steps), and the CPU time (s) of ``plan()`` over the
  whole episode. The episode's outcome, steps and a SHA-256 of its poses and commands are printed: the
  same digest in both runs means the same decisions, bit for bit.

Timings depend on the machine and its load (printed: the load average at the start and the end);
nothing here is asserted.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import time
from pathlib import Path

import numpy as np
from families import (  # benchmarks/, beside this file
    ArgumentError,
    check_range,
    one_line_errors,
)
from peers import MAX_BEFORE_BYTES, CpuTimed

from vulturenav import safe_yaml
from vulturenav.cli._common import check_output
from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.outputs import write_text
from vulturenav.planners import _scan, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

SIZES = (1000, 10000, 20000)
WALL_Y = 1.5  # the wall's distance from the robot's line (m)
REACH = 5.85  # a little more than tangentbug's point_reach here (range 5 + r 0.3 + margin 0.15 + 0.1 = 5.55)


def wall_observation(x: float, sensor: SensorSpec, step: int) -> Observation:
    """The scan of a robot at (x, 0), heading along +x, beside the wall y = WALL_Y (an endless line)."""
    angles = sensor.relative_angles.copy()
    s = np.sin(angles)
    with np.errstate(divide="ignore"):
        r = np.where(s > 1e-9, WALL_Y / s, np.inf)
    hit = r < sensor.range
    ranges = np.where(hit, r, sensor.range)
    return Observation(step=step, t=0.1 * step, position=np.array([x, 0.0]), heading=0.0, angles=angles,
                       ranges=ranges, hit=hit, target=np.array([1e4, 0.0]))


def memory_step_us(size: int, repeat: int) -> float:
    """Median µs of one step of the memory's work with ``size`` points remembered (see the module's docstring)."""
    sensor = SensorSpec(range=5.0, fov_deg=360, beams=360)
    task = Task(start=np.zeros(2), heading=0.0, target=np.array([1e4, 0.0]), target_tolerance=0.5, robot_radius=0.3,
                speed=1.0, dt=0.1, max_turn_rate=None, bounds=(-10.0, -10.0, 1e4, 10.0), sensor=sensor, max_steps=10)
    mem = _scan.PointMemory()
    count = (lambda: len(mem)) if hasattr(mem, "__len__") else (lambda: len(mem.keys))
    x, k = 0.0, 0
    while count() < size:  # fill: 8 m jumps, each scan adds the ~80 cells of wall it sees
        mem.update(wall_observation(x, sensor, k), task)
        x, k = x + 8.0, k + 1
    x -= 8.0
    query = (lambda p: mem.near(p, REACH)) if hasattr(mem, "near") else (lambda p: mem.points())
    times = []
    for _ in range(repeat):
        x, k = x + 0.1, k + 1
        obs = wall_observation(x, sensor, k)
        t0 = time.thread_time()
        mem.update(obs, task)
        query(obs.position)
        times.append(time.thread_time() - t0)
    return 1e6 * float(np.median(times))


def long_wall(length: float) -> object:
    """A straight wall ``length`` m long, 1.5 m to the left of the robot's way from (-1, 0) to (length + 1, 0)."""
    steps = math.ceil((length + 2.0) / 0.1)
    return load_scenario({
        "name": f"long-wall-{length:g}", "description": "benchmark: a long wall beside the way",
        "world": {"bounds": [-5.0, -5.0, length + 5.0, 5.0], "dt": 0.1, "max_steps": steps + 500},
        "robot": {"start": [-1.0, 0.0], "heading": 0.0, "radius": 0.3, "speed": 1.0},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 360},
        "target": {"position": [length + 1.0, 0.0], "tolerance": 0.5},
        "obstacles": [{"type": "wall", "from": [0.0, WALL_Y + 0.1], "to": [length, WALL_Y + 0.1], "thickness": 0.2}],
    })


class Timed(CpuTimed):
    """Wraps a planner: the CPU time (ms) of each plan() and the number of points remembered after it."""

    def __init__(self, inner):
        super().__init__(inner)
        self.remembered = []

    def plan(self, observation):
        cmd = super().plan(observation)
        mem = self.inner.memory
        self.remembered.append(len(mem) if hasattr(mem, "__len__") else len(mem.keys))
        return cmd


def wall_episode(planner: str, length: float) -> dict:
    """plan()'s CPU ms per step binned by the points remembered, the episode's CPU s, outcome and steps."""
    timed = Timed(make_planner(planner))
    ep = simulate(long_wall(length), timed, seed=0, record_infos=False)
    ms, n = np.asarray(timed.cpu_ms), np.asarray(timed.remembered)
    digest = hashlib.sha256(np.ascontiguousarray(ep.poses).tobytes() + np.ascontiguousarray(ep.commands).tobytes())
    out = {"outcome": ep.outcome, "steps": int(ep.steps), "total_s": float(ms.sum() / 1e3), "max_points": int(n.max()),
           "sha256": digest.hexdigest()[:16]}
    for size in SIZES:
        sel = (n >= 0.8 * size) & (n <= 1.25 * size) if size != SIZES[-1] else n >= 0.95 * size
        if sel.any():
            out[f"median_ms@{size}"] = float(np.median(ms[sel]))
    return out


def load() -> str:
    """The 1-minute load average and the number of CPUs."""
    return f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--length", type=float, default=2000.0, help="the wall's length (m), 10 to 5000")
    ap.add_argument("--repeat", type=int, default=200, help="memory steps timed per size, 1 to 10000")
    ap.add_argument("--planners", nargs="+", default=["tangentbug", "dwa"], choices=["tangentbug", "dwa"])
    ap.add_argument("--save", type=Path, help="write the figures to this JSON file")
    ap.add_argument("--before", type=Path, help="a JSON file written by --save, printed beside this run")
    args = ap.parse_args(argv)
    with one_line_errors():  # every value checked before anything runs (peers.py's checks)
        if not (10 <= args.length <= 5000):  # also NaN
            raise ArgumentError(f"--length: must be from 10 to 5000 m (got {args.length})")
        check_range("--repeat", args.repeat, 10000)
        check_output(args.save, "--save")
        before = {}
        if args.before is not None:
            try:
                before = json.loads(safe_yaml.read_text(args.before, MAX_BEFORE_BYTES))
            except safe_yaml.UnreadableFile as exc:
                raise ArgumentError(f"--before {args.before}: {exc.problem}") from None
            except (ValueError, RecursionError):
                raise ArgumentError(f"--before {args.before}: not JSON") from None
            if not isinstance(before, dict):
                raise ArgumentError(f"--before {args.before}: expected the JSON object that --save writes")
    start_load = load()
    now = {"memory_us": {str(n): memory_step_us(n, args.repeat) for n in SIZES}}
    now.update({f"wall/{p}": wall_episode(p, args.length) for p in args.planners})
    now["load"] = f"{start_load} at the start, {load()} at the end"
    if args.save is not None:
        write_text(args.save, json.dumps(now, indent=1) + "\n")

    def cell(run: dict, *path) -> str:
        for key in path:
            run = run.get(key, {}) if isinstance(run, dict) else {}
        return f"{run:.3g}" if isinstance(run, float) else (str(run) if run != {} else "-")

    if before:
        print(f"before: load {before.get('load', '?')}")
    print(f"now:    load {now['load']}")
    print("\n| memory step (update + the points handed on), median µs | before | now |\n|---|---|---|")
    for n in SIZES:
        print(f"| {n} points | {cell(before, 'memory_us', str(n))} | {cell(now, 'memory_us', str(n))} |")
    print(f"\n| {args.length:g} m wall, plan() CPU | before | now |\n|---|---|---|")
    for p in args.planners:
        key = f"wall/{p}"
        for n in SIZES:
            print(f"| `{p}` median ms/step at ~{n} points | {cell(before, key, f'median_ms@{n}')} "
                  f"| {cell(now, key, f'median_ms@{n}')} |")
        print(f"| `{p}` whole episode, s | {cell(before, key, 'total_s')} | {cell(now, key, 'total_s')} |")
        for label, field in (("outcome", "outcome"), ("steps", "steps"), ("most points remembered", "max_points"),
                             ("SHA-256 of poses + commands", "sha256")):
            print(f"| `{p}` {label} | {cell(before, key, field)} | {cell(now, key, field)} |")


if __name__ == "__main__":
    main()
