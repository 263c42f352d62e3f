"""What path ratio navigation under the free-space assumption can reach on generated static scenes.

    python benchmarks/freespace_bound.py [--families utrap,maze] [--scenes 10] [--gen-seed 7]

Two measures, both divided by the scene's reference length (the shortest path in the known map):

* ``ideal``: an idealised free-space-assumption planner (D*-style navigation in unknown terrain)
  run in the simulator like any planner: every lidar hit is marked on a fine grid (cell r/4), the
  robot's centre is kept ``r + cell`` from every marked cell, the shortest 8-connected path to the
  target through all unmarked cells (unknown = free) is replanned whenever a newly marked cell
  blocks it, and the robot drives at full speed, with unlimited turning, at the farthest point of
  that path within 2 m that it sees in a straight line. No obstacle avoidance, no clearance cost,
  no stall: what free-space navigation itself costs, without any of Eq. 5's behaviour.
* ``straight`` (utrap only): the straight line from the start towards the goal up to the first
  point from which the lidar can see the back wall (within sensor range), then the true shortest
  path from there. A planner that drives that line until the back wall comes into view, even one
  that then knew the whole map, does no better: a lower bound for free-space navigation on a U
  whose arms are parallel to the line (the generator's U-traps).

Nothing is asserted; the numbers go in docs/results/utraps.md.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

import numpy as np
from scipy import ndimage
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, Point

from vulturenav.core import Command
from vulturenav.generate import generate, reference
from vulturenav.metrics import path_length
from vulturenav.planners.base import Planner
from vulturenav.planners.metaheuristic.escape import _grid_graph
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

LOOKAHEAD = 2.0  # m: the farthest path point aimed at


class FreeSpaceIdeal(Planner):
    """Shortest path on the marked grid, unknown = free; aim at the farthest path point in sight."""

    name = "freespace-ideal"

    def reset(self, task, rng=None):
        """A fresh, empty grid over the bounds."""
        super().reset(task, rng)
        self.cell = task.robot_radius / 4
        x0, y0, x1, y1 = task.bounds
        self.x0, self.y0 = x0, y0
        self.shape = (int(math.ceil((x1 - x0) / self.cell)), int(math.ceil((y1 - y0) / self.cell)))
        self.marked = np.zeros(self.shape, bool)
        cx = x0 + (np.arange(self.shape[0]) + 0.5) * self.cell
        cy = y0 + (np.arange(self.shape[1]) + 0.5) * self.cell
        r = task.robot_radius
        self.outside = ~(((cx >= x0 + r) & (cx <= x1 - r))[:, None] & ((cy >= y0 + r) & (cy <= y1 - r))[None, :])
        self.inflation = r + self.cell
        self.blocked = self.outside.copy()
        self.path = None

    def _ij(self, p):
        return (min(max(int((p[0] - self.x0) / self.cell), 0), self.shape[0] - 1),
                min(max(int((p[1] - self.y0) / self.cell), 0), self.shape[1] - 1))

    def _plan(self, p, goal) -> None:
        free = ~self.blocked
        s, g = self._ij(p), self._ij(goal)
        free[s] = free[g] = True
        ny = self.shape[1]
        _, pred = dijkstra(_grid_graph(free, True), directed=False, indices=g[0] * ny + g[1], return_predecessors=True)
        node, cells = s[0] * ny + s[1], []
        while node >= 0:
            cells.append(node)
            node = pred[node]
        ci, cj = np.divmod(np.array(cells), ny)
        self.path = np.column_stack((self.x0 + (ci + 0.5) * self.cell, self.y0 + (cj + 0.5) * self.cell))
        self.path_cells = (ci, cj)

    def _clear(self, a, b) -> bool:
        n = int(math.dist(a, b) / (0.5 * self.cell)) + 2
        t = np.linspace(0, 1, n)[:, None]
        q = a + t * (b - a)
        i = np.clip(((q[:, 0] - self.x0) / self.cell).astype(int), 0, self.shape[0] - 1)
        j = np.clip(((q[:, 1] - self.y0) / self.cell).astype(int), 0, self.shape[1] - 1)
        return not self.blocked[i, j].any()

    def plan(self, obs):
        """Mark the scan, replan when the path is blocked, aim at the farthest visible path point."""
        p = obs.position
        pts = obs.points() if callable(getattr(obs, "points", None)) else obs.points
        changed = False
        if len(pts):
            i = np.clip(((pts[:, 0] - self.x0) / self.cell).astype(int), 0, self.shape[0] - 1)
            j = np.clip(((pts[:, 1] - self.y0) / self.cell).astype(int), 0, self.shape[1] - 1)
            new = ~self.marked[i, j]
            if new.any():
                self.marked[i[new], j[new]] = True
                changed = True
        if changed:
            self.blocked = (ndimage.distance_transform_edt(~self.marked) * self.cell < self.inflation) | self.outside
        if self.path is None or (changed and self.blocked[self.path_cells].any()):
            self._plan(p, obs.target)
        d = np.hypot(*(self.path - p).T)
        k = int(d.argmin())
        far = k + int(np.searchsorted(np.cumsum(np.hypot(*np.diff(self.path[k:], axis=0).T)), LOOKAHEAD))
        far = min(far, len(self.path) - 1)
        while far > k + 1 and not self._clear(p, self.path[far]):
            far -= 1
        aim = obs.target if far == len(self.path) - 1 and self._clear(p, obs.target) else self.path[far]
        if np.hypot(*(aim - p)) < 1e-9:
            aim = self.path[min(k + 1, len(self.path) - 1)]
        return Command(heading=math.atan2(aim[1] - p[1], aim[0] - p[0]))


def straight_bound(scene: dict) -> float:
    """utrap: start -> first point in range of the back wall (straight), then the true shortest path; / reference."""
    s, g = np.asarray(scene["robot"]["start"], float), np.asarray(scene["target"]["position"], float)
    back = scene["obstacles"][2]  # utrap.build: the two arms, then the back wall
    face = LineString([back["from"], back["to"]]).buffer(back["thickness"] / 2, cap_style="flat")
    line = s + np.linspace(0.0, 1.0, 4001)[:, None] * (g - s)
    first = next(q for q in line if face.distance(Point(q)) <= scene["sensor"]["range"])
    moved = {**scene, "robot": {**scene["robot"], "start": [float(first[0]), float(first[1])]}}
    return (float(np.hypot(*(first - s))) + reference(moved)) / reference(scene)


def main(argv=None) -> int:
    """Print both measures per scene and their means."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--families", default="utrap,maze")
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--gen-seed", type=int, default=7)
    args = ap.parse_args(argv)
    for fam in args.families.split(","):
        print(f"\n{fam}, generation seed {args.gen_seed}, {args.scenes} scenes: path / reference length")
        print("| scene | reference (m) | ideal (outcome) | straight |\n|---|---|---|---|")
        ideal, straight = [], []
        for i, sc in enumerate(generate(fam, args.scenes, args.gen_seed)):
            ref = reference(sc)
            ep = simulate(load_scenario(sc), FreeSpaceIdeal(), 0, record_infos=False)
            r = path_length(ep.trajectory) / ref
            if ep.outcome == "reached":
                ideal.append(r)
            b = straight_bound(sc) if fam == "utrap" else math.nan
            straight.append(b)
            print(f"| {i} | {ref:.1f} | {r:.2f} ({ep.outcome}) | {b:.2f} |", flush=True)
        print(f"| mean | | {statistics.fmean(ideal):.2f} ({len(ideal)} reached) | {statistics.fmean(straight):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
