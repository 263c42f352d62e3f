"""``utrap``: a deep U of three walls on the way to the goal, its opening towards the robot.

In the scene's own frame the robot drives along +x: the U's mouth spans ``y in [-w/2, w/2]`` at
``x = 0``, its arms run to the back wall at ``x = depth``, the robot starts ``approach`` metres
before the mouth (offset sideways by at most a quarter of the width, so the straight line enters
the U) and the goal lies ``beyond`` metres behind the back wall. The depth is ``depth_factor x
sensor_range`` with ``depth_factor`` drawn in ``depth_range``: deeper than the lidar sees, so a
greedy planner drives in and meets walls on three sides. The frame is turned by a random angle.

Beyond that shape (every default leaves it, and the scenes of a seed, unchanged): the start and the
goal moved sideways off the U's axis (``start_offset_range``, ``goal_offset_range``), the U turned
about its mouth's centre against the start-goal frame (``turn_range``), and static cylinders strewn
round it (``cylinders_range``). These are drawn after the draws above, so they change nothing else.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, field_validator

from vulturenav.generate.base import Params, Positive, Range, Rejected, check_range, circle, sections, uniform_int, wall

class UTrapParams(Params):
    """Parameters of the ``utrap`` family."""

    depth_range: Range = (1.5, 3.0)  # depth of the U in sensor ranges
    width_range: Range = (2.0, 4.0)  # inner width of the U (m)
    approach_range: Range = (2.0, 4.0)  # start to mouth (m)
    beyond_range: Range = (2.0, 4.0)  # back wall to goal (m)
    lane: Annotated[float, Field(gt=0)] = 3.0  # free lane between an arm and the world's edge (m)
    thickness: Positive = 0.2
    rotate: bool = True
    start_offset_range: Range | None = None  # start off the U's axis (m, either side); None = within a quarter of the width
    goal_offset_range: Range = (0.0, 0.0)  # goal off the U's axis (m, either side)
    turn_range: Range = (0.0, 0.0)  # the U turned about its mouth's centre (degrees, either way)
    cylinders_range: tuple[int, int] = (0, 0)  # static cylinders strewn in the free space round the U
    cylinder_radius: Positive = 0.3

    @field_validator("depth_range", "width_range", "approach_range", "beyond_range", "start_offset_range",
                     "goal_offset_range", "turn_range", "cylinders_range")
    @classmethod
    def _ranges(cls, v):
        return v if v is None else check_range(v)


def _signed(rng: np.random.Generator, pair: Range) -> float:
    """A value uniform in ``pair`` with a random sign (no draw when the pair is (0, 0))."""
    if pair[1] == 0:
        return 0.0
    return float(rng.uniform(*pair)) * (1.0 if rng.random() < 0.5 else -1.0)


def build(rng: np.random.Generator, p: UTrapParams) -> dict:
    """One U-trap scene as scenario data (without name, description and tags)."""
    depth = rng.uniform(*p.depth_range) * p.sensor_range
    width = rng.uniform(*p.width_range)
    approach, beyond = rng.uniform(*p.approach_range), rng.uniform(*p.beyond_range)
    offset = rng.uniform(-width / 4, width / 4)
    angle = rng.uniform(-math.pi, math.pi) if p.rotate else 0.0
    if p.start_offset_range is not None:
        offset = _signed(rng, p.start_offset_range)
    goal_offset = _signed(rng, p.goal_offset_range)
    turn = math.radians(_signed(rng, p.turn_range))
    y = width / 2 + p.thickness / 2  # the arms' centre lines
    walls = [((0.0, y), (depth, y)), ((0.0, -y), (depth, -y)), ((depth, -y - p.thickness / 2), (depth, y + p.thickness / 2))]
    start, goal = (-approach, offset), (depth + beyond, goal_offset)
    extent = y + p.thickness / 2 + p.lane
    frame = [(-approach - p.lane, -extent), (-approach - p.lane, extent),
             (depth + beyond + p.lane, -extent), (depth + beyond + p.lane, extent)]
    if turn or goal_offset or p.start_offset_range is not None:
        ct, st = math.cos(turn), math.sin(turn)
        walls = [tuple((ct * q[0] - st * q[1], st * q[0] + ct * q[1]) for q in w) for w in walls]
        ends = [q for w in walls for q in w]
        lo_x, hi_x = min(q[0] for q in ends) - p.thickness, max(q[0] for q in ends) + p.thickness
        start, goal = (min(-approach, lo_x - approach), offset), (max(depth + beyond, hi_x + beyond), goal_offset)
        ys = [q[1] for q in ends] + [start[1], goal[1]]
        frame = [(start[0] - p.lane, min(ys) - p.lane), (goal[0] + p.lane, max(ys) + p.lane)]
    c, s = math.cos(angle), math.sin(angle)

    def turned(q):
        return (c * q[0] - s * q[1], s * q[0] + c * q[1])

    corners = [turned((qx, qy)) for qx in (min(q[0] for q in frame), max(q[0] for q in frame))
               for qy in (min(q[1] for q in frame), max(q[1] for q in frame))]
    start, goal = turned(start), turned(goal)
    walls = [(turned(a), turned(b)) for a, b in walls]
    xs, ys = [q[0] for q in corners], [q[1] for q in corners]
    bounds = (min(xs), min(ys), max(xs), max(ys))
    data = sections(p, bounds, start, goal)
    data["obstacles"] = [wall(a, b, p.thickness) for a, b in walls]
    data["obstacles"] += _cylinders(rng, p, bounds, walls, start, goal)
    return data


def _cylinders(rng: np.random.Generator, p: UTrapParams, bounds, walls, start, goal) -> list[dict]:
    """``cylinders_range`` static cylinders, clear of the walls, of each other and of the start and the goal
    by a robot diameter (no draw when the range is (0, 0))."""
    if p.cylinders_range[1] == 0:
        return []
    count, placed = uniform_int(rng, p.cylinders_range), []
    clear = p.cylinder_radius + 2 * p.robot_radius
    if bounds[2] - bounds[0] <= 2 * clear or bounds[3] - bounds[1] <= 2 * clear:
        raise Rejected(f"utrap: no room for a cylinder of radius {p.cylinder_radius:g} in the world")
    for _ in range(50 * max(count, 1)):
        if len(placed) == count:
            break
        q = (rng.uniform(bounds[0] + clear, bounds[2] - clear), rng.uniform(bounds[1] + clear, bounds[3] - clear))
        if min(math.dist(q, start), math.dist(q, goal)) < clear + p.robot_radius:
            continue
        if any(_to_segment(q, a, b) < clear + p.thickness / 2 for a, b in walls):
            continue
        if any(math.dist(q, o) < 2 * p.cylinder_radius + 2 * p.robot_radius for o in placed):
            continue
        placed.append(q)
    if len(placed) < count:
        raise Rejected("utrap: no room for the cylinders")
    return [circle(q[0], q[1], p.cylinder_radius) for q in placed]


def _to_segment(q, a, b) -> float:
    """Distance from point q to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = ((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / max(dx * dx + dy * dy, 1e-18)
    t = min(max(t, 0.0), 1.0)
    return math.hypot(q[0] - a[0] - t * dx, q[1] - a[1] - t * dy)
