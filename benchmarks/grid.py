"""Occupancy grids: lidar scans, loading, one simulation step and the reference path (medians).

Targets (issue 15): 360 beams of 10 m on a 1000 x 1000 grid at 0.05 m in <= 0.5 ms per scan; a grid
of 10^6 cells loads in < 1 s. Maps are drawn here into a temporary folder (nothing is downloaded).
Usage: python benchmarks/grid.py [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from vulturenav import gridmap
from vulturenav.core import Command
from vulturenav.reference import reference_path
from vulturenav.scenario import load_scenario, scenario_from_map
from vulturenav.world import World


def floor_plan(n: int = 1000, res: float = 0.05, seed: int = 0) -> np.ndarray:
    """A 50 m x 50 m floor: walls every 5 m with 1 m doors, and 1 % of the cells in small clutter."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((n, n), bool)
    step, door = round(5 / res), round(1 / res)
    for k in range(0, n, step):
        occ[k:k + 4, :] = True
        occ[:, k:k + 4] = True
    for k in range(0, n, step):
        for m in range(0, n, step):
            occ[k:k + 4, m + step // 2:m + step // 2 + door] = False
            occ[m + step // 2:m + step // 2 + door, k:k + 4] = False
    clutter = rng.integers(0, n - 3, (n * n // 1600, 2))
    for i, j in clutter:
        occ[i:i + 4, j:j + 4] = True
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return occ


def clear_point(grid, near, clearance: float = 0.6) -> tuple[float, float]:
    """The point of a small lattice around ``near`` farthest from the occupied cells (at least ``clearance``)."""
    xs = np.linspace(-2, 2, 41)
    pts = np.array([(near[0] + dx, near[1] + dy) for dx in xs for dy in xs])
    d = grid.signed_distance(pts)
    assert d.max() >= clearance
    return tuple(map(float, pts[int(np.argmax(d))]))


def median_ms(fn, repeats: int) -> float:
    """Median wall time of ``fn()`` in ms."""
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t) * 1e3)
    return statistics.median(out)


def main() -> None:
    """Print the medians."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}; medians")
    res, n = 0.05, 1000
    angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    plan = floor_plan(n, res)
    empty = np.zeros((n, n), bool)
    for label, occ in (("empty (every beam runs 10 m)", empty), ("floor plan (rooms, clutter)", plan)):
        grid = gridmap.OccupancyGrid(occ, res, (0.0, 0.0))
        grid.ray_cast((25.0, 25.0), angles, 10.0)  # compile
        rng = np.random.default_rng(1)
        poses = rng.uniform(5, 45, (args.repeats, 2))
        poses = poses[~occ[(poses[:, 1] / res).astype(int), (poses[:, 0] / res).astype(int)]]
        it = iter(np.resize(poses, (args.repeats * 2, 2)))
        ms = median_ms(lambda: grid.ray_cast(next(it), angles, 10.0), args.repeats)
        print(f"scan, 360 beams x 10 m, 1000x1000 @ 0.05 m, {label}: {ms:.3f} ms  (target <= 0.5 ms)")

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        img = np.where(plan[::-1], 0, 254).astype(np.uint8)
        (tmp / "big.pgm").write_bytes(f"P5\n{n} {n}\n255\n".encode() + img.tobytes())
        (tmp / "big.yaml").write_text("image: big.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
        from PIL import Image

        Image.fromarray(img).save(tmp / "big.png")
        (tmp / "png.yaml").write_text("image: big.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
        rows = ["".join("@" if c else "." for c in row) for row in plan[::-1]]
        (tmp / "big.map").write_text(f"type octile\nheight {n}\nwidth {n}\nmap\n" + "\n".join(rows) + "\n")

        def uncached(path, **kw):
            gridmap._load_cached.cache_clear()
            return gridmap.load_grid(path, **kw)

        for label, path in (("map_server YAML + PGM", "big.yaml"), ("map_server YAML + PNG", "png.yaml"),
                            ("MovingAI .map", "big.map")):
            ms = median_ms(lambda: uncached(tmp / path), 7)
            print(f"load 10^6 cells, {label}: {ms:.0f} ms  (target < 1000 ms)")
        grid = gridmap.load_grid(tmp / "big.yaml")
        start, goal = (clear_point(grid, (2.5, 2.5)), clear_point(grid, (47.5, 47.5)))
        ms = median_ms(lambda: (gridmap._load_cached.cache_clear(),
                                scenario_from_map(tmp / "big.yaml", start, goal, robot={"radius": 0.25})), 5)
        print(f"scenario_from_map on it (load + every check): {ms:.0f} ms")
        scen = scenario_from_map(tmp / "big.yaml", start, goal, robot={"radius": 0.25})
        world = World(scen, 0)
        shapes = world.shapes()

        def step():
            world.observe(shapes)
            world.advance(Command(heading=float(np.pi / 4)))
            world.position, world.step_count = np.array(start), 0  # stay in the open room

        print(f"one world step on it (scan + contact + clearance): {median_ms(step, args.repeats):.3f} ms")
        t = time.perf_counter()
        ref = reference_path(scen)
        print(f"reference path across it: {time.perf_counter() - t:.2f} s, length {ref.length:.2f} m "
              f"(straight line {np.hypot(goal[0] - start[0], goal[1] - start[1]):.2f} m)")

    office = load_scenario("office-floor")
    t = time.perf_counter()
    ref = reference_path(office)
    print(f"reference path, office-floor (600x400): {time.perf_counter() - t:.2f} s, length {ref.length:.2f} m")


if __name__ == "__main__":
    main()
