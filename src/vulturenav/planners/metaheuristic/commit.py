"""Commitment to the way round (option ``commit``): a replan of the escape that turns the robot back must
be clearly shorter than going on.

Under the free-space assumption the side the robot explores looks longer with every wall it sees there,
while the side it has not seen keeps its optimistic, straight-line estimate. In a U wider than the lidar
sees across, the escape's plan therefore swings from one side to the other and back (measured in
docs/results/utraps.md, "Where tangentbug beats avoa in U-traps"), paying the way back each time. TangentBug does not
swing: it follows the boundary in the direction it chose until a leave condition. This rule gives the map
planner the same commitment without giving up its map:

when a replan's path leaves the robot in a direction more than 90 degrees from the previous path's, the
escape also plans the best path that does *not* turn back (an arc of closed cells behind the robot,
radius ``ARC_RADII`` inflations, at least 1 m) and keeps it unless the turning path is shorter by the
factor ``commit`` (a path ``commit`` times as long as the turning one is still kept). ``commit = 1`` is
the plain replan. The turning path stays available: a dead end (the arc leaves no way on) or a way on
that is much longer turns the robot back as before.
"""

from __future__ import annotations

import math

import numpy as np

ARC_RADII = 4.0  # radius of the arc behind the robot, in plan inflations (r + margin)
AHEAD = 1.0  # m along a path that gives its direction at the robot


def direction(guidance, position: np.ndarray) -> np.ndarray | None:
    """Unit vector from ``position`` to the point AHEAD metres along the current path beyond its point nearest to
    ``position`` (None without a path)."""
    path = guidance.path
    if path is None or len(path) < 2:
        return None
    v = path[guidance.point_ahead(position, AHEAD)] - position
    n = math.hypot(v[0], v[1])
    return None if n < 1e-9 else v / n


def arc_cells(guidance, position: np.ndarray, forward: np.ndarray) -> set[tuple[int, int]]:
    """Memory cells of a half circle behind ``position`` (facing away from ``forward``)."""
    c = guidance.memory_cell
    rho = max(1.0, ARC_RADII * (guidance.radius + guidance.margin))
    back = math.atan2(-forward[1], -forward[0])
    n = max(8, int(math.pi * rho / (0.5 * c)))
    cells = set()
    for phi in np.linspace(back - 0.5 * math.pi, back + 0.5 * math.pi, n):
        x, y = position[0] + rho * math.cos(phi), position[1] + rho * math.sin(phi)
        cells.add((max(int((x - guidance.x0) / c), 0), max(int((y - guidance.y0) / c), 0)))
    return cells


def committed_plan(guidance, occupied: np.ndarray, position: np.ndarray, goal: np.ndarray,
                   before: np.ndarray | None, commit: float) -> bool:
    """``guidance.plan`` with the commitment rule (module docstring); ``before`` = the previous path's direction."""
    ok = guidance.plan(occupied, position, goal)
    if not ok or before is None or commit <= 1.0:
        return ok
    now = direction(guidance, position)
    if now is None or float(now @ before) >= 0.0:
        return ok
    turning = guidance.saved_plan()
    turning_length = guidance.length_left(position)
    extra = arc_cells(guidance, position, before) - guidance.closed_cells
    guidance.closed_cells |= extra
    try:
        on = guidance.plan(occupied, position, goal)
    finally:
        guidance.closed_cells -= extra
    if on and guidance.inflation_used == turning[1] and guidance.length_left(position) <= commit * turning_length:
        return True  # go on: the path that does not turn back
    guidance.restore_plan(turning)
    return True
