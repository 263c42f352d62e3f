"""Local minima: a progress monitor and an escape mode that makes the planner complete in static scenes.

A one-step greedy cost (Eq. 5 of the seed paper) cannot leave a U-trap deeper than the sensor
range, whatever optimizer minimises it. The escape used here is the classical *free-space
assumption* navigation (as in D*-style planning in unknown terrain):

* :class:`ProgressMonitor` watches the best distance to the target; when it has not improved by
  ``min_gain`` for ``window`` steps the robot is trapped (the planner sets the window from a length
  of travel, option ``stall_travel``, so it means the same motion at every speed and time step).
* :class:`EscapeMode` enters the escape on that stall, and (``enter="blocked"``) as soon as the
  remembered map blocks the straight line to the target (:func:`line_blocked`), so the robot
  turns back when its lidar shows a U's back wall, not when it stalls at it.
* :class:`MapGuidance` then plans a shortest path on a grid (``plan_cell``: the memory's own cells,
  or those pooled) built from the planner's own memory of static obstacle points, treating unseen
  cells as free. The planner keeps minimising Eq. 5, but towards a sub-goal on that path instead
  of the target (so obstacle avoidance stays the paper's). It replans as the memory grows.
* A path found only below the inflation r + margin leads through a passage narrower than
  2 (r + margin), which the local test would never let the robot enter: on it the planner keeps
  ``NARROW_SHARE`` of the margin (:meth:`EscapeMode.margin`).
* An escape entered on a blocked line ends when the line is clear again. One entered on a stall
  ends with a Bug-style leave condition (the robot is closer to the target than it was when it
  got trapped, by at least ``leave_gain``), or never (follow the path to the target).
* Unreachability is established when even the *strict* grid (only the cells that contain a
  remembered point are blocked, 4-connected, so no wall seen as a chain of points can be
  crossed) has no path: then the target is enclosed and the planner gives up.

Completeness (static scenes, noise-free memory): every escape either ends in strict progress of
the best distance, or discovers new obstacle cells, or proves unreachability; both the cells and
the progress steps are finite in number. Entering and leaving on a blocked line does not reset
the progress monitor, so a lack of progress across such escapes still ends in a stall's escape.
"""

from __future__ import annotations

import math
import numba
import numpy as np

from vulturenav.planners.metaheuristic import commit, gridsearch
from vulturenav.planners.metaheuristic.feasibility import SQUEEZE_SHARE
from vulturenav.planners.metaheuristic.gridsearch import ClearanceField, grid_path, work_buffers


class ProgressMonitor:
    """Tells when the best distance to the (possibly moving) target stopped improving."""

    def __init__(self, window: int, min_gain: float):
        self.window, self.min_gain = int(window), float(min_gain)
        self.reset(np.inf)

    def reset(self, distance: float) -> None:
        """Start watching from the current distance."""
        self.best = self.mark = float(distance)
        self.since = 0

    def update(self, distance: float, target_shift: float = 0.0) -> bool:
        """Feed this step's distance (and how far the target moved); True when stalled."""
        self.best = min(self.best + target_shift, distance)  # a moving target may legitimately run away
        self.mark += target_shift
        if self.best < self.mark - self.min_gain:
            self.mark, self.since = self.best, 0
        else:
            self.since += 1
        return self.since >= self.window


_WARM = False


def _warm_up() -> None:
    """Compile (or load) the grid kernels and the path kernels below once per process, with the types MapGuidance passes."""
    global _WARM
    if _WARM:
        return
    _WARM = True
    gridsearch.warm_up()
    px = np.zeros(3)
    nearest_point(px, px, 0.5, 0.5)
    along_index(px, 0, 1.0)
    any_within(px[1:], px[1:], np.zeros((2, 2)), 0.25)
    path = np.zeros((3, 2))
    for points, field in ((_NO_POINTS, _NO_FIELD), (np.zeros((2, 2)), np.ones((2, 2)))):
        follow_path(px, px, px[1:].copy(), path, 0.5, 0.5, points, 3, 0.25, -1, -1, 1.0, field.size > 0, field, 0.5,
                    0.0, 0.0, 1.0)


class MapGuidance:
    """Shortest paths on the remembered map under the free-space assumption."""

    def __init__(self, bounds, memory_cell: float, origin: tuple[float, float], cell: float, radius: float,
                 margin: float = 0.0):
        self.factor = max(1, round(cell / memory_cell))
        self.margin = float(margin)
        self.closed_cells: set[tuple[int, int]] = set()  # memory cells of passages the robot failed to pass
        self.memory_cell = float(memory_cell)
        self.cell = self.factor * memory_cell
        self.x0, self.y0 = origin
        self.radius = float(radius)
        self.bounds = tuple(float(b) for b in bounds)
        self.path: np.ndarray | None = None
        self.inflation_used: float | None = None
        self._clearance = None  # (clearance field at the memory's cells, the clearance a sub-goal's sight line needs)
        self._geom = None  # (path, x, y, segment lengths) of the path they were computed for
        self._near = None  # (path, x, y, nearest index, its distance) of the last position asked about
        self._ahead = None  # (path, nearest index, lookahead, sub-goal index) of the last sub-goal
        self._left = None  # (path, nearest index, the path's length beyond that point) of the last length_left
        self._field = ClearanceField(self.memory_cell, self.radius + max(self.margin, 0.0))  # refilled by every plan
        self._outside = {}  # (shape, shrink, cell) -> the cells outside the shrunk bounds
        _warm_up()  # compile or load the kernels here (in the planner's reset), not in a timed plan()

    def _cell_of(self, p: np.ndarray, shape, cell: float) -> tuple[int, int]:
        i = int(min(max((p[0] - self.x0) / cell, 0), shape[0] - 1))
        j = int(min(max((p[1] - self.y0) / cell, 0), shape[1] - 1))
        return i, j

    def _path_geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The current path's x and y (contiguous) and its segment lengths, computed once per path."""
        g = self._geom
        if g is None or g[0] is not self.path:
            px, py = self.path[:, 0].copy(), self.path[:, 1].copy()
            g = self._geom = (self.path, px, py, np.hypot(np.diff(px), np.diff(py)))
        return g[1], g[2], g[3]

    def _nearest(self, position: np.ndarray) -> tuple[int, float]:
        """Index of the current path's point nearest to ``position`` and its distance.

        distance_to_path, blocked and subgoal all ask this for the same position in one step, so
        the answer for the last (path, position) is kept.
        """
        x, y = float(position[0]), float(position[1])
        c = self._near
        if c is not None and c[0] is self.path and c[1] == x and c[2] == y:
            return c[3], c[4]
        px, py, _ = self._path_geometry()
        i, d = nearest_point(px, py, x, y)
        self._near = (self.path, x, y, i, d)
        return i, d

    def _outside_of(self, shape, shrink: float, cell: float) -> np.ndarray:
        """Cells whose centre lies outside the bounds shrunk by ``shrink`` (kept: the same few are asked for every plan)."""
        key = (shape, shrink, cell)
        out = self._outside.get(key)
        if out is None:
            xmin, ymin, xmax, ymax = self.bounds
            cx = self.x0 + (np.arange(shape[0]) + 0.5) * cell
            cy = self.y0 + (np.arange(shape[1]) + 0.5) * cell
            okx = (cx >= xmin + shrink) & (cx <= xmax - shrink)
            oky = (cy >= ymin + shrink) & (cy <= ymax - shrink)
            out = self._outside[key] = ~(okx[:, None] & oky[None, :])
        return out

    def _search(self, blocked: np.ndarray, start, goal, diagonal: bool, cell: float) -> np.ndarray | None:
        """Cell path start → goal (k, 2) in world coordinates, or None when disconnected (gridsearch.grid_path)."""
        cells = grid_path(blocked, start[0], start[1], goal[0], goal[1], diagonal, work_buffers(blocked.size))
        if not len(cells):
            return None
        return np.column_stack((self.x0 + (cells[:, 0] + 0.5) * cell, self.y0 + (cells[:, 1] + 0.5) * cell))

    def plan(self, occupied: np.ndarray, position: np.ndarray, goal: np.ndarray) -> bool:
        """Plan from ``position`` to ``goal`` on the memory's occupancy; False = provably unreachable.

        A plan cell is blocked when a memory cell in it lies closer than the inflation to a remembered
        cell (centre to centre, Euclidean distance), or to a passage the robot failed to pass
        (``closed_cells``), or outside the bounds shrunk by the inflation; inflations r + margin (what
        the local feasibility test keeps), r, r/2. The first inflation with a path is kept.
        """
        occ_m = occupied
        if self.closed_cells:
            occ_m = occupied.copy()
            for i, j in self.closed_cells:
                occ_m[min(i, occ_m.shape[0] - 1), min(j, occ_m.shape[1] - 1)] = True
        inflations = (self.radius + self.margin, self.radius, 0.5 * self.radius)
        if self._field.reach != max(inflations) or self._field.cell != self.memory_cell:
            self._field = ClearanceField(self.memory_cell, max(inflations))
        field = self._field
        clearance = field.update(occ_m) if occ_m.any() else None  # exact below the largest inflation, inf beyond
        shape = tuple(-(-k // self.factor) for k in occupied.shape)  # the memory grid pooled by factor
        start, gcell = self._cell_of(position, shape, self.cell), self._cell_of(goal, shape, self.cell)
        for inflation in inflations:
            outside = self._outside_of(shape, inflation, self.cell)
            blocked = outside.copy() if clearance is None else field.blocked(self.factor, inflation, outside)
            path = self._search(blocked, start, gcell, diagonal=True, cell=self.cell)
            if path is not None:
                self.path, self.inflation_used = path, inflation
                self._clearance = None if clearance is None else (clearance, inflation)
                return True
        # strict grid, at the memory's own resolution: only cells holding a remembered point are
        # blocked and moves are 4-connected, so no wall seen as a chain of points can be crossed,
        # while any gap the robot's disc fits through keeps a free column of cells
        c = self.memory_cell
        blocked = occupied | self._outside_of(occupied.shape, 0.0, c)
        path = self._search(blocked, self._cell_of(position, occupied.shape, c),
                            self._cell_of(goal, occupied.shape, c), diagonal=False, cell=c)
        self.path, self.inflation_used = path, (0.0 if path is not None else None)
        self._clearance = None
        return path is not None

    def length_left(self, position: np.ndarray) -> float:
        """Length of the current path from its point nearest to ``position`` to its end."""
        if self.path is None or not len(self.path):
            return np.inf
        i, d = self._nearest(position)
        c = self._left
        if c is None or c[0] is not self.path or c[1] != i:  # the sum beyond the nearest point, once per (path, index)
            c = self._left = (self.path, i, float(np.add.reduce(self._path_geometry()[2][i:])))  # as numpy_sum
        return c[2] + d

    def follow(self, position: np.ndarray, seen: np.ndarray, test_blocked: bool, ahead: float,
               lookahead: float) -> tuple[float, bool, float, int]:
        """distance_to_path, (when ``test_blocked``) blocked(seen, position, ahead), length_left and the index of
        subgoal(position, lookahead) in the current path, in one compiled call that also fills what length_left and
        subgoal read (a step that does not replan)."""
        x, y = float(position[0]), float(position[1])
        px, py, seg = self._path_geometry()
        path = self.path
        lc, ac = self._left, self._ahead
        left_from = lc[1] if lc is not None and lc[0] is path else -1
        ahead_from = ac[1] if ac is not None and ac[0] is path and ac[2] == lookahead else -1
        points = np.ascontiguousarray(seen, dtype=float) if test_blocked and len(seen) else _NO_POINTS
        tol = self._blocked_tol()
        field, need = self._clearance if self._clearance is not None else (_NO_FIELD, 0.0)
        i, d, hit, left, k = follow_path(px, py, seg, path, x, y, points, int(ahead / self.cell) + 2, tol * tol,
                                         left_from, ahead_from, lookahead, self._clearance is not None, field,
                                         float(need), self.x0, self.y0, self.memory_cell)
        self._near = (path, x, y, i, d)
        if i != left_from:
            self._left = (path, i, left)
        if i != ahead_from:
            self._ahead = (path, i, lookahead, k)
        return d, hit, self._left[2] + d, self._ahead[3]  # as length_left and subgoal compute them

    def subgoal(self, position: np.ndarray, lookahead: float) -> np.ndarray | None:
        """The farthest point of the current path within ``lookahead`` ahead of its point nearest to
        ``position`` that the robot sees in a straight line with the plan's clearance (pure pursuit)."""
        if self.path is None or not len(self.path):
            return None
        i, _ = self._nearest(position)
        c = self._ahead
        if c is None or c[0] is not self.path or c[1] != i or c[2] != lookahead:
            k = self._along(i, lookahead)
            if self._clearance is not None:
                field, need = self._clearance
                k = farthest_in_sight(field, float(need), self.x0, self.y0, self.memory_cell, float(position[0]),
                                      float(position[1]), np.ascontiguousarray(self.path, dtype=float), i, k)
            c = self._ahead = (self.path, i, lookahead, k)
        return self.path[c[3]]

    def _along(self, i: int, length: float) -> int:
        """Index of the current path's point ``length`` along it beyond its point ``i`` (at most the last)."""
        return min(i + along_index(self._path_geometry()[2], i, length) + 1, len(self.path) - 1)

    def point_ahead(self, position: np.ndarray, length: float) -> int:
        """Index of the current path's point ``length`` along it beyond its point nearest to ``position``."""
        return self._along(self._nearest(position)[0], length)

    def saved_plan(self) -> tuple:
        """The current plan, to put back with :meth:`restore_plan` (the sight field copied: the next plan refills it)."""
        sight = self._clearance
        return self.path, self.inflation_used, None if sight is None else (sight[0].copy(), sight[1])

    def restore_plan(self, saved: tuple) -> None:
        """Put back a plan kept by :meth:`saved_plan`."""
        self.path, self.inflation_used, self._clearance = saved

    def in_sight(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the segment a -> b keeps the plan's inflation from the remembered cells (sampled per memory cell)."""
        if self._clearance is None:
            return True
        field, need = self._clearance
        return segment_clear(field, float(need), self.x0, self.y0, self.memory_cell,
                             float(a[0]), float(a[1]), float(b[0]), float(b[1]))

    def blocked(self, points: np.ndarray, position: np.ndarray, ahead: float) -> bool:
        """True when a point lies on the next ``ahead`` metres of the path (closer than its inflation)."""
        if self.path is None or not len(points):
            return False
        i, _ = self._nearest(position)
        px, py, _ = self._path_geometry()
        stop = i + int(ahead / self.cell) + 2
        tol = self._blocked_tol()
        return any_within(px[i:stop], py[i:stop], np.ascontiguousarray(points, dtype=float), tol * tol)

    def _blocked_tol(self) -> float:
        """How close to the path a point blocks it (blocked, follow): its inflation less the rounding to cells."""
        return max((self.inflation_used or 0.0) - 1.5 * self.cell, 0.25 * self.radius)

    def close_ahead(self, position: np.ndarray) -> None:
        """Close the passage just ahead on the path (one radius along it) for later plans: the robot could not enter it.

        Every memory cell within half a radius of that path point is closed (``closed_cells``).
        """
        if self.path is None or len(self.path) < 2:
            return
        i, _ = self._nearest(position)
        px, py, seg = self._path_geometry()
        k = min(i + int(np.cumsum(seg[i:]).searchsorted(self.radius)) + 1, len(px) - 1)
        c, h = self.memory_cell, 0.5 * self.radius
        n = int(np.ceil(h / c))
        ci, cj = int((px[k] - self.x0) / c), int((py[k] - self.y0) / c)
        for di in range(-n, n + 1):
            for dj in range(-n, n + 1):
                if (di * c) ** 2 + (dj * c) ** 2 <= h * h:
                    self.closed_cells.add((max(ci + di, 0), max(cj + dj, 0)))

    def distance_to_path(self, position: np.ndarray) -> float:
        """Distance from ``position`` to the current path (inf without a path)."""
        if self.path is None or not len(self.path):
            return np.inf
        return self._nearest(position)[1]


# share of the safety margin kept on an escape path through a narrow passage (docs/planner.md): the squeeze's
# share, so one least margin bounds the static guarantee's noise
NARROW_SHARE = SQUEEZE_SHARE


class EscapeMode:
    """The state machine: normal → escape (map path blocked or stalled) → normal, or give up.

    ``enter``: ``blocked`` (as soon as the remembered map blocks the straight line to the target,
    and on a stall) or ``stall`` (only on a stall). An escape entered because the line was blocked
    (``cause == "blocked"``) ends when the line is clear again with the plan's first inflation; a
    stall of the progress monitor (which keeps counting) or a closed plan turns it into a stall's
    escape. One entered on a stall (``cause == "stall"``) ends as ``leave`` says.
    """

    def __init__(self, guidance: MapGuidance, monitor: ProgressMonitor, leave_gain: float,
                 lookahead: float, replan_every: int, *, leave: str, enter: str, commit: float = 1.0,
                 stuck_window: int | None = None):
        self.guidance, self.monitor = guidance, monitor
        self.commit = float(commit)  # commit.py: a replan that turns back must be this much shorter (1 = off)
        self.stuck_window = 2 * monitor.window if stuck_window is None else int(stuck_window)  # steps (_stuck)
        self.leave_gain, self.lookahead, self.replan_every = float(leave_gain), float(lookahead), int(replan_every)
        self.leave, self.enter = leave, enter
        self.reset(np.inf)

    def reset(self, distance: float) -> None:
        """Start an episode."""
        self.monitor.reset(distance)
        self.active = False
        self.cause = ""  # why the escape is active: "blocked" (map line) or "stall" (progress monitor)
        self.entered_at = np.inf
        self.planned_version, self.planned_step = -1, -10**9
        self.escapes = 0
        self.plans = 0  # MapGuidance.plan calls this episode
        self.closed = False  # the last plan found the target enclosed
        self._along = (np.inf, 0)  # (least length left along the path (m), steps since)
        self.guidance.closed_cells.clear()

    def margin(self, margin: float) -> float:
        """The safety margin the local test keeps on the escape path: ``margin``, or NARROW_SHARE x
        ``margin`` while the current plan was found only below the inflation r + margin: its path leads
        through a passage narrower than 2 (r + margin), which the full margin never lets the robot enter."""
        used = self.guidance.inflation_used
        if self.active and used is not None and used < self.guidance.radius + self.guidance.margin - 1e-12:
            return NARROW_SHARE * margin
        return margin

    def update(self, distance: float, target_shift: float, position: np.ndarray | None = None,
               target: np.ndarray | None = None, line_blocked=None) -> None:
        """Feed the progress monitor; enter or leave escape.

        ``line_blocked(radius)``: whether the remembered map has a point within ``radius`` of the
        straight line from the robot to the target (with ``enter="blocked"``; asked with the
        robot's radius to enter, with the plan's first inflation, r + margin, to leave: hysteresis).
        ``leave``: ``never`` (follow the map path to the target: leaving in front of the next thicket
        only traps the robot again), ``sight`` (the Bug-style gain and the target in straight sight
        on the map with the plan's clearance) or ``gain`` (the Bug-style gain alone).
        """
        g = self.guidance
        stalled = self.monitor.update(distance, target_shift)
        if self.active and self.cause == "blocked":
            if stalled:  # the stall's escape from here on (leave as ``leave`` says)
                self.cause, self.entered_at = "stall", min(self.monitor.best, distance)
                self.escapes += 1
            elif not line_blocked(g.radius + g.margin):
                self.active, self.cause = False, ""
            return
        if self.active:
            self.entered_at += target_shift
            # the sight test only when it can decide (with leave="never" it never does: no segment test a step)
            if (self.leave != "never" and distance < self.entered_at - self.leave_gain
                    and (self.leave == "gain" or position is None or g.path is None or g.in_sight(position, target))):
                self.active, self.cause = False, ""
                self.monitor.reset(distance)
        elif stalled:
            self.active, self.cause = True, "stall"
            self.entered_at = min(self.monitor.best, distance)
            self.planned_version = -1
            self.escapes += 1
        elif self.enter == "blocked" and line_blocked is not None and line_blocked(g.radius):
            self.active, self.cause = True, "blocked"
            self.planned_version = -1
            self._along = (np.inf, 0)

    def goal(self, occupied_fn, version: int, step: int, position: np.ndarray, target: np.ndarray,
             seen: np.ndarray, dynamic: bool = False):
        """The sub-goal to aim at while escaping; None = the target is provably unreachable.

        Replans (D*-style) when there is no path yet, when the robot strayed from it, when newly
        ``seen`` points block its next stretch, or every ``replan_every`` steps if the map changed.
        An enclosure may be made of moving obstacles' trails (a disc moving less than a cell per
        step is classified static and remembered until carved), so the first closed plan does not
        give up: the target is aimed at, the plan retried after ``replan_every`` steps (carving has
        seen through the trails by then), and only a second closed plan gives up; never while
        ``dynamic`` (moving obstacles sensed recently). An escape entered on a blocked line becomes a
        stall's escape at its first closed plan (the give-up rule is the stall's).
        """
        g = self.guidance
        if g.path is None and self.planned_version >= 0 and step - self.planned_step < self.replan_every:
            return target  # found closed: aim at the target until the retry
        need = g.path is None or self.planned_version < 0 or not len(g.path)
        left = sub = None  # the length left along the path and the sub-goal's index, while the path stays
        if not need:  # the tests below, and what _stuck and subgoal read, in one compiled call (MapGuidance.follow)
            changed = version != self.planned_version
            due = changed and step - self.planned_step >= self.replan_every
            away, hit, left, sub = g.follow(position, seen, changed and not due, 8.0, self.lookahead)
            need = away > 2 * self.lookahead or due or hit
        if need:
            left = sub = None
            # the previous path's direction only when the commitment rule reads it (commit > 1; 1 = off)
            before = commit.direction(g, position) if self.planned_version >= 0 and self.commit > 1.0 else None
            ok = commit.committed_plan(g, occupied_fn(), position, target, before, self.commit)
            self.plans += 1
            self.planned_version, self.planned_step = version, step
            if ok:
                self._replanned(position)
            else:
                if self.cause == "blocked":
                    self.cause, self.entered_at = "stall", math.hypot(*(target - position))
                    self.escapes += 1
                closed_before, self.closed = self.closed, True
                return None if closed_before and not dynamic else target
            self.closed = False
        if g.path is not None and self._stuck(position, left):
            g.close_ahead(position)  # the local test does not let the robot through here
            self.plans += 1
            if not g.plan(occupied_fn(), position, target):
                return None if not dynamic else target
            self.planned_version, self.planned_step = version, step
            sub = None
        sub = g.subgoal(position, self.lookahead) if sub is None else g.path[sub]
        return target if sub is None else sub

    def _replanned(self, position: np.ndarray) -> None:
        """A new path longer than the least length left so far is new knowledge, not a lack of
        progress: the stuck count (``_stuck``) restarts from it."""
        left = self.guidance.length_left(position)
        if left > self._along[0] + self.monitor.min_gain:
            self._along = (left, 0)

    def _stuck(self, position: np.ndarray, left: float | None = None) -> bool:
        """Whether the length left along the path (``left``, if MapGuidance.follow gave it) did not shrink by
        ``min_gain`` for ``stuck_window`` steps (the planner's option ``stuck_travel``; 2 x the monitor's window
        when not given)."""
        if left is None:
            left = self.guidance.length_left(position)
        best, since = self._along
        if left < best - self.monitor.min_gain:
            self._along = (left, 0)
            return False
        self._along = (best, since + 1)
        if since + 1 >= self.stuck_window:
            self._along = (np.inf, 0)
            return True
        return False


_NO_POINTS = np.empty((0, 2))  # follow_path's points when the blocked test is not asked
_NO_FIELD = np.empty((0, 0))  # and its field without a sight field


@numba.njit(cache=True, nogil=True)
def numpy_sum(a, lo, n):
    """``np.add.reduce(a[lo:lo + n])`` of a float64 array, bit for bit: numpy's pairwise summation (blocks of up to
    128 summed in 8 interleaved partial sums, longer runs halved at a multiple of 8)."""
    if n < 8:
        res = 0.0
        for q in range(lo, lo + n):
            res += a[q]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
        r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
        q = lo + 8
        while q < lo + n - n % 8:
            r0, r1, r2, r3 = r0 + a[q], r1 + a[q + 1], r2 + a[q + 2], r3 + a[q + 3]
            r4, r5, r6, r7 = r4 + a[q + 4], r5 + a[q + 5], r6 + a[q + 6], r7 + a[q + 7]
            q += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while q < lo + n:
            res += a[q]
            q += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return numpy_sum(a, lo, n2) + numpy_sum(a, lo + n2, n - n2)


@numba.njit(cache=True, nogil=True)
def follow_path(px, py, seg, path, x, y, points, ahead_points, tol_sq, left_from, ahead_from, lookahead, sight,
                field, need, x0, y0, cell):
    """What an escaping step asks of its path in one call: the nearest point i and its distance, whether a point
    lies on the path's next ``ahead_points`` points (MapGuidance.blocked), the length beyond i (if i != left_from)
    and the sub-goal's index (if i != ahead_from; MapGuidance.subgoal), each from the kernel MapGuidance uses."""
    i, d = nearest_point(px, py, x, y)
    hit = points.shape[0] > 0 and any_within(px[i:i + ahead_points], py[i:i + ahead_points], points, tol_sq)
    left = numpy_sum(seg, i, seg.shape[0] - i) if i != left_from else 0.0
    k = -1
    if i != ahead_from:
        k = min(i + along_index(seg, i, lookahead) + 1, px.shape[0] - 1)
        if sight:
            k = farthest_in_sight(field, need, x0, y0, cell, x, y, path, i, k)
    return i, d, hit, left, k


ANY_WITHIN_RUN = 8  # path points per bounding box in any_within


@numba.njit(cache=True, nogil=True)
def line_blocked(count, last, sum_x, sum_y, oldest, x0, y0, cell, ny, ax, ay, bx, by, radius):
    """Whether a live cell of the static memory (the flat arrays of sensing.MemoryGrid; live = hit in
    >= 2 steps, or once at or after step ``oldest``) has its mean hit point within ``radius`` of the
    segment a -> b.

    Visits each cell that can hold such a point once: the columns along the segment's longer axis
    within ``radius`` of it, and in each the rows of the segment's part within ``radius`` of that
    column, widened by ``radius`` (the band, not squares around samples: those overlapped, and a
    427 m line cost 150 us). The grid's edge columns and rows also hold the points beyond it.
    """
    nx = count.shape[0] // ny
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    r2 = radius * radius
    steep = abs(dy) > abs(dx)  # u: the longer axis, v: the other
    au, av, du, dv = (ay, ax, dy, dx) if steep else (ax, ay, dx, dy)
    u0, v0, nu, nv = (y0, x0, ny, nx) if steep else (x0, y0, nx, ny)
    eps = 1e-9 * cell  # index ranges a hair wider than exact, against rounding
    i0 = min(max(int(math.floor((min(au, au + du) - radius - eps - u0) / cell)), 0), nu - 1)
    i1 = min(max(int(math.floor((max(au, au + du) + radius + eps - u0) / cell)), 0), nu - 1)
    for i in range(i0, i1 + 1):
        lo = -math.inf if i == 0 else u0 + i * cell - radius - eps  # the column, widened by the radius
        hi = math.inf if i == nu - 1 else u0 + (i + 1) * cell + radius + eps
        if du == 0.0:
            va, vb = av, av + dv
        else:
            t0, t1 = (lo - au) / du, (hi - au) / du
            if t0 > t1:
                t0, t1 = t1, t0
            t0, t1 = max(t0, 0.0), min(t1, 1.0)
            if t0 > t1:
                continue
            va, vb = av + t0 * dv, av + t1 * dv
        j0 = min(max(int(math.floor((min(va, vb) - radius - eps - v0) / cell)), 0), nv - 1)
        j1 = min(max(int(math.floor((max(va, vb) + radius + eps - v0) / cell)), 0), nv - 1)
        for j in range(j0, j1 + 1):
            f = j * ny + i if steep else i * ny + j
            c = count[f]
            if c == 0 or (c < 2 and last[f] < oldest):
                continue
            qx, qy = sum_x[f] / c - ax, sum_y[f] / c - ay
            t = 0.0 if length_sq == 0.0 else min(max((qx * dx + qy * dy) / length_sq, 0.0), 1.0)
            ex, ey = qx - t * dx, qy - t * dy
            if ex * ex + ey * ey < r2:
                return True
    return False


@numba.njit(cache=True, nogil=True)
def segment_clear(field, need, x0, y0, cell, ax, ay, bx, by):
    """Whether the clearance ``field`` is >= ``need`` at every memory cell the segment a -> b passes.

    The segment is sampled at ``int(|b - a| / cell) + 2`` evenly spaced points, ends included (as
    ``np.linspace``), each mapped to its cell and clipped to the grid.
    """
    n = int(math.hypot(bx - ax, by - ay) / cell) + 2
    step = 1.0 / (n - 1)
    nx, ny = field.shape
    for k in range(n):
        t = 1.0 if k == n - 1 else k * step
        i = min(max(int((ax + t * (bx - ax) - x0) / cell), 0), nx - 1)
        j = min(max(int((ay + t * (by - ay) - y0) / cell), 0), ny - 1)
        if field[i, j] < need:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def farthest_in_sight(field, need, x0, y0, cell, ax, ay, path, lo, k):
    """The largest index in (lo + 1, k] of a path point in clear sight of a (lo + 1 if none is)."""
    while k > lo + 1 and not segment_clear(field, need, x0, y0, cell, ax, ay, path[k, 0], path[k, 1]):
        k -= 1
    return k


@numba.njit(cache=True, nogil=True)
def along_index(seg, i, length):
    """How many of the partial sums seg[i], seg[i] + seg[i + 1], ... (lengths >= 0) lie below ``length``:
    ``np.cumsum(seg[i:]).searchsorted(length)``, summed in the same order."""
    acc, j = 0.0, 0
    for q in range(i, seg.shape[0]):
        acc += seg[q]
        if not acc < length:
            break
        j += 1
    return j


@numba.njit(cache=True, nogil=True)
def nearest_point(px, py, x, y):
    """Index of the first of the points (px, py) nearest to (x, y), and its distance (hypot)."""
    best, k = math.inf, 0
    for i in range(px.shape[0]):
        d = math.hypot(px[i] - x, py[i] - y)
        if d < best:
            best, k = d, i
    return k, best


@numba.njit(cache=True, nogil=True)
def any_within(px, py, points, tol_sq):
    """Whether some point (m, 2) lies closer than sqrt(tol_sq) to some (px, py) (squared distances).

    The path is cut into runs of ``ANY_WITHIN_RUN`` points, each with its bounding box grown by the tolerance
    (plus 1e-9 relative, beyond the rounding): a point outside a run's box is passed over without the run's
    distances (a scan's 720 points against an 82-point path: 30 -> 10 us); a point outside their union is passed
    over without looking at the runs."""
    n = px.shape[0]
    if n == 0:
        return False
    tol = math.sqrt(tol_sq) * (1.0 + 1e-9) + 1e-12
    w = ANY_WITHIN_RUN
    runs = (n + w - 1) // w
    box = np.empty((runs, 4))
    for c in range(runs):
        lo, hi = c * w, min(n, c * w + w)
        box[c, 0], box[c, 1] = px[lo:hi].min() - tol, px[lo:hi].max() + tol
        box[c, 2], box[c, 3] = py[lo:hi].min() - tol, py[lo:hi].max() + tol
    x0, x1, y0, y1 = box[:, 0].min(), box[:, 1].max(), box[:, 2].min(), box[:, 3].max()
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        if x < x0 or x > x1 or y < y0 or y > y1:
            continue
        for c in range(runs):
            if x < box[c, 0] or x > box[c, 1] or y < box[c, 2] or y > box[c, 3]:
                continue
            for i in range(c * w, min(n, c * w + w)):
                dx, dy = px[i] - x, py[i] - y
                if dx * dx + dy * dy < tol_sq:
                    return True
    return False
