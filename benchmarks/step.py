"""Time one simulation step (world update + 360-beam lidar + continuous collision check).

Scene: 10 moving circles, 1 wall, 1 polygon. Prints the median and p95 over many steps, for each of
several blocks (the machine is shared: the spread between blocks shows how much to trust a figure).
Usage: python benchmarks/step.py [--steps N] [--blocks B]

This machine sets OPENBLAS_CORETYPE; to time numpy without it, run
``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python benchmarks/step.py``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from vulturenav.core import Command
from vulturenav.scenario import Scenario
from vulturenav.world import World

SCENE = {
    "name": "bench-step",
    "world": {"bounds": [-50, -50, 50, 50], "dt": 0.1, "max_steps": 10**6},
    "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
    "sensor": {"range": 10.0, "beams": 360, "fov_deg": 360},
    "target": {"position": [40, 40]},
    "obstacles": [
        {"type": "random_circles", "count": 10, "radius": [0.5, 1.5], "region": [-40, -40, 40, 40], "speed": [0.5, 2.0]},
        {"type": "wall", "from": [-30, 20], "to": [30, 20], "thickness": 0.3},
        {"type": "polygon", "points": [[10, -10], [20, -10], [20, 0], [15, -5], [10, 0]]},
    ],
}


def time_steps(steps: int, seed: int) -> np.ndarray:
    """Wall time (ms) of each of ``steps`` steps of the benchmark scene."""
    world = World(Scenario.model_validate(SCENE), seed=seed)
    headings = np.random.default_rng(seed).uniform(-np.pi, np.pi, steps)
    times = np.empty(steps)
    shapes = world.shapes()
    for i, h in enumerate(headings):
        if i % 100 == 0:
            world.position = np.array([0.0, 0.0])  # stay in the scene
        t0 = time.perf_counter()
        world.observe(shapes)  # 360-beam lidar
        world.advance(Command(float(h), 0.3))  # robot + obstacles + continuous contact check
        shapes = world.shapes()
        world.clearance(shapes)
        times[i] = time.perf_counter() - t0
    return times * 1e3


def main() -> None:
    """Run the benchmark and print medians."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=3000, help="steps per block")
    ap.add_argument("--blocks", type=int, default=5)
    args = ap.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
          f"load {os.getloadavg()[0]:.2f}, OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', 'unset')}")
    print(f"one step (10 moving circles, 1 wall, 1 polygon, 360 beams), {args.blocks} blocks of {args.steps} steps")
    medians = []
    for b in range(args.blocks):
        ms = time_steps(args.steps, seed=b)
        medians.append(np.median(ms))
        print(f"  block {b}: median {medians[-1]:.4f} ms   p95 {np.percentile(ms, 95):.4f} ms")
    print(f"median of block medians {np.median(medians):.4f} ms (best block {min(medians):.4f} ms); "
          f"target: median <= 0.2 ms")


if __name__ == "__main__":
    main()
