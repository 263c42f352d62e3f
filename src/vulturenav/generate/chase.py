"""``chase``: a target walking along waypoints among static discs, slower than the robot, then waiting.

``count_range`` static discs (radii in ``radius_range``) stand in a ``width`` x ``height`` world,
none within ``clear`` metres of the robot's start (surface to surface). The target starts on the
far side of the world and walks through ``waypoint_range`` waypoints at ``speed_range`` times the
robot's speed, then stops at the last (``loop: false``), so it can always be caught. Every leg of
its walk keeps ``clear`` metres beyond the robot's radius from every disc, so the robot can follow
it anywhere it goes.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, field_validator

from vulturenav import geometry as geo
from vulturenav.generate.base import Params, Positive, Range, Rejected, check_range, circle, pt, rnd, sections, uniform_int

IntRange = tuple[Annotated[int, Field(ge=0)], Annotated[int, Field(ge=0)]]


class ChaseParams(Params):
    """Parameters of the ``chase`` family."""

    width: Annotated[float, Field(ge=4)] = 12.0
    height: Annotated[float, Field(ge=4)] = 10.0
    count_range: IntRange = (6, 12)
    radius_range: Range = (0.3, 0.8)
    speed_range: Range = (0.3, 0.6)  # in robot speeds
    waypoint_range: IntRange = (3, 5)
    clear: Positive = 0.5

    @field_validator("count_range", "radius_range", "speed_range", "waypoint_range")
    @classmethod
    def _ranges(cls, v):
        return check_range(v)


def build(rng: np.random.Generator, p: ChaseParams) -> dict:
    """One chase scene as scenario data (without name, description and tags)."""
    w, h, edge = p.width, p.height, p.robot_radius + p.clear
    start = np.array([rng.uniform(1.0, 2.0), rng.uniform(1.0, h - 1.0)])
    discs = []
    for _ in range(uniform_int(rng, p.count_range)):
        r = rng.uniform(*p.radius_range)
        c = rng.uniform((r, r), (w - r, h - r))
        if np.hypot(*(c - start)) - r - p.robot_radius > p.clear:
            discs.append((c[0], c[1], r))
    d = np.asarray(discs, dtype=float).reshape(-1, 3)
    first = np.array([rng.uniform(0.6 * w, w - edge), rng.uniform(edge, h - edge)])
    if len(d) and np.any(np.hypot(*(d[:, :2] - first).T) - d[:, 2] <= edge):
        raise Rejected("the target starts too close to a disc")
    route = [first]
    for _ in range(uniform_int(rng, p.waypoint_range)):
        for _attempt in range(100):
            q = rng.uniform((edge, edge), (w - edge, h - edge))
            gap = geo.point_segment_distance(d[:, :2], np.concatenate([route[-1], q])) if len(d) else np.zeros((0, 1))
            if np.all(gap[:, 0] - d[:, 2] > edge):
                route.append(q)
                break
        else:
            raise Rejected("no waypoint with a clear leg to it")
    speed = rnd(rng.uniform(*p.speed_range) * p.speed)
    walk = float(sum(np.hypot(*(b - a)) for a, b in zip(route, route[1:])))
    data = sections(p, (0.0, 0.0, w, h), start, first, length=walk + float(np.hypot(*(first - start))))
    data["world"]["max_steps"] = max(data["world"]["max_steps"], math.ceil(1.5 * walk / speed / p.dt))  # outwait its walk
    data["target"]["motion"] = {"type": "waypoints", "points": [pt(*q) for q in route[1:]], "speed": speed, "loop": False}
    data["obstacles"] = [circle(x, y, r) for x, y, r in d]
    return data
