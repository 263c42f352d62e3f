"""``utrap``: a deep U of three walls on the way to the goal, its opening towards the robot.

In the scene's own frame the robot drives along +x: the U's mouth spans ``y in [-w/2, w/2]`` at
``x = 0``, its arms run to the back wall at ``x = depth``, the robot starts ``approach`` metres
before the mouth (offset sideways by at most a quarter of the width, so the straight line enters
the U) and the goal lies ``beyond`` metres behind the back wall. The depth is ``depth_factor x
sensor_range`` with ``depth_factor`` drawn in ``depth_range``: deeper than the lidar sees, so a
greedy planner drives in and meets walls on three sides. The frame is turned by a random angle.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, field_validator

from vulturenav.generate.base import Params, Positive, Range, check_range, sections, wall

class UTrapParams(Params):
    """Parameters of the ``utrap`` family."""

    depth_range: Range = (1.5, 3.0)  # depth of the U in sensor ranges
    width_range: Range = (2.0, 4.0)  # inner width of the U (m)
    approach_range: Range = (2.0, 4.0)  # start to mouth (m)
    beyond_range: Range = (2.0, 4.0)  # back wall to goal (m)
    lane: Annotated[float, Field(gt=0)] = 3.0  # free lane between an arm and the world's edge (m)
    thickness: Positive = 0.2
    rotate: bool = True

    @field_validator("depth_range", "width_range", "approach_range", "beyond_range")
    @classmethod
    def _ranges(cls, v):
        return check_range(v)


def build(rng: np.random.Generator, p: UTrapParams) -> dict:
    """One U-trap scene as scenario data (without name, description and tags)."""
    depth = rng.uniform(*p.depth_range) * p.sensor_range
    width = rng.uniform(*p.width_range)
    approach, beyond = rng.uniform(*p.approach_range), rng.uniform(*p.beyond_range)
    offset = rng.uniform(-width / 4, width / 4)
    angle = rng.uniform(-math.pi, math.pi) if p.rotate else 0.0
    y = width / 2 + p.thickness / 2  # the arms' centre lines
    local = {
        "start": (-approach, offset), "goal": (depth + beyond, 0.0),
        "walls": [((0.0, y), (depth, y)), ((0.0, -y), (depth, -y)), ((depth, -y - p.thickness / 2), (depth, y + p.thickness / 2))],
    }
    c, s = math.cos(angle), math.sin(angle)

    def turn(q):
        return (c * q[0] - s * q[1], s * q[0] + c * q[1])

    start, goal = turn(local["start"]), turn(local["goal"])
    walls = [(turn(a), turn(b)) for a, b in local["walls"]]
    extent = y + p.thickness / 2 + p.lane
    corners = [turn(q) for q in ((-approach - p.lane, -extent), (-approach - p.lane, extent),
                                 (depth + beyond + p.lane, -extent), (depth + beyond + p.lane, extent))]
    xs, ys = [q[0] for q in corners], [q[1] for q in corners]
    data = sections(p, (min(xs), min(ys), max(xs), max(ys)), start, goal)
    data["obstacles"] = [wall(a, b, p.thickness) for a, b in walls]
    return data
