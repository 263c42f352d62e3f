"""What path ratio an online planner that cannot see the U's back wall from the mouth can get on generated U-traps.

    python benchmarks/utrap_bound.py [--scenes 10] [--gen-seed 7]

A planner navigating under the free-space assumption (unknown = free; D*-style) drives along the
straight line from the start towards the goal, into the U (the arms are parallel to it and the
mouth faces the robot), until its lidar shows the back wall. Two numbers per scene, each the
length of "straight until point P, then the shortest path from P to the goal in the true map"
divided by the reference length (the shortest path from the start):

* ``first sight``: P is the first point of the line within sensor range of the back wall. No
  planner whose path is that straight line until the back wall comes into view can do better, even
  one that knew the whole map from that moment on: a lower bound for free-space navigation.
* ``closed``: P is the first point from which both ends of the back wall are within range, i.e.
  the lidar can have shown the U closed (no gap at the corners the robot could fit through). A
  free-space planner that turns back only once it knows the U is closed gets about this.

Nothing is asserted; the numbers go in docs/planner.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys

import numpy as np
from shapely.geometry import LineString, Point

from vulturenav.generate import generate, reference


def _via(scene: dict, p: np.ndarray) -> float:
    """Length of start -> p in a straight line, then the true shortest path p -> goal."""
    moved = {**scene, "robot": {**scene["robot"], "start": [float(p[0]), float(p[1])]}}
    return float(np.hypot(*(p - np.asarray(scene["robot"]["start"])))) + reference(moved)


def bounds(scene: dict) -> tuple[float, float, float]:
    """(reference length, first-sight ratio, closed ratio) of one utrap scene."""
    rng_ = scene["sensor"]["range"]
    s, g = np.asarray(scene["robot"]["start"], float), np.asarray(scene["target"]["position"], float)
    back = scene["obstacles"][2]  # utrap.build: the two arms, then the back wall
    a, b = np.asarray(back["from"], float), np.asarray(back["to"], float)
    face = LineString([a, b]).buffer(back["thickness"] / 2, cap_style="flat")
    ref = reference(scene)
    ts = np.linspace(0.0, 1.0, 4001)
    line = s + ts[:, None] * (g - s)
    first = next(q for q in line if face.distance(Point(q)) <= rng_)
    closed = next(q for q in line if max(np.hypot(*(q - a)), np.hypot(*(q - b))) <= rng_)
    return ref, _via(scene, first) / ref, _via(scene, closed) / ref


def main(argv=None) -> int:
    """Print the two ratios per scene and their means."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--gen-seed", type=int, default=7)
    args = ap.parse_args(argv)
    rows = [bounds(sc) for sc in generate("utrap", args.scenes, args.gen_seed)]
    print(f"utrap, generation seed {args.gen_seed}, {args.scenes} scenes: straight-then-shortest path / reference")
    print("| scene | reference (m) | first sight | closed |\n|---|---|---|---|")
    for i, (ref, lo, hi) in enumerate(rows):
        print(f"| {i} | {ref:.1f} | {lo:.2f} | {hi:.2f} |")
    print(f"| mean | | {statistics.fmean(r[1] for r in rows):.2f} | {statistics.fmean(r[2] for r in rows):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
