"""``crowd``: discs crossing the robot's way, up to 1.5 times the robot's speed, in an open field.

The robot drives along +x from ``(0, 0)`` to ``(length, 0)``; the world reaches ``lateral`` metres
to either side. Each disc crosses the straight route at a point drawn in the middle 60 % of it,
timed to meet a robot that drives straight at full speed there (within ``jitter`` seconds), at an
angle to the route drawn in [45, 135] degrees, from either side, at ``speed_range`` times the
robot's speed. A share ``shuttle_share`` of them shuttles across the route on a ``waypoints``
motion (between two points ``lateral / 2`` either side of the crossing, starting at a random
place on that segment); the others move on a ``linear`` motion that bounces off the world's
bounds, started where the bounces bring them to the crossing point at the meeting time. No disc
starts within ``start_clear`` metres (surface to surface) of the robot or of the goal.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, field_validator

from vulturenav.generate.base import Fraction, NonNegative, Params, Positive, Range, Rejected, check_range, circle, pt, rnd, sections, uniform_int


class CrowdParams(Params):
    """Parameters of the ``crowd`` family."""

    length_range: Range = (8.0, 12.0)  # start to goal (m)
    lateral: Annotated[float, Field(ge=1)] = 5.0  # the world's half-width across the route (m)
    count_range: tuple[Annotated[int, Field(ge=0)], Annotated[int, Field(ge=0)]] = (5, 8)
    radius_range: Range = (0.2, 0.4)
    speed_range: Range = (0.3, 1.5)  # in robot speeds
    shuttle_share: Fraction = 0.3
    jitter: NonNegative = 2.0  # s
    start_clear: Positive = 1.5  # m, surface to surface at t = 0

    @field_validator("length_range", "radius_range", "speed_range", "count_range")
    @classmethod
    def _ranges(cls, v):
        return check_range(v)


def fold(u: float, lo: float, hi: float) -> tuple[float, float]:
    """Where a point bouncing in [lo, hi] is after unbounded travel to ``u``, and its direction (+1/-1)."""
    span = hi - lo
    m = (u - lo) % (2 * span)
    return (lo + m, 1.0) if m <= span else (lo + 2 * span - m, -1.0)


def build(rng: np.random.Generator, p: CrowdParams) -> dict:
    """One crowd scene as scenario data (without name, description and tags)."""
    length = rng.uniform(*p.length_range)
    bounds = (-2.0, -p.lateral, length + 2.0, p.lateral)
    start, goal = np.array([0.0, 0.0]), np.array([length, 0.0])
    obstacles = []
    for _ in range(uniform_int(rng, p.count_range)):
        for _attempt in range(50):
            r = rng.uniform(*p.radius_range)
            xc = rng.uniform(0.2, 0.8) * length
            t_meet = max(0.0, xc / p.speed + rng.uniform(-p.jitter, p.jitter))
            angle = rng.uniform(math.pi / 4, 3 * math.pi / 4) * (1 if rng.random() < 0.5 else -1)
            speed = rng.uniform(*p.speed_range) * p.speed
            vel = speed * np.array([math.cos(angle), math.sin(angle)])
            if rng.random() < p.shuttle_share:
                half = p.lateral / 2
                d = vel / speed
                a, b = np.array([xc, 0.0]) - half * d, np.array([xc, 0.0]) + half * d
                lo, hi = np.array(bounds[:2]) + r, np.array(bounds[2:]) - r
                a, b = np.clip(a, lo, hi), np.clip(b, lo, hi)
                pos = a + rng.random() * (b - a)
                motion = {"type": "waypoints", "points": [pt(*b), pt(*a)], "speed": rnd(speed), "loop": True}
            else:
                u = np.array([xc, 0.0]) - vel * t_meet  # the unbounded start; bounces fold it back in
                (x0, sx), (y0, sy) = fold(u[0], bounds[0] + r, bounds[2] - r), fold(u[1], bounds[1] + r, bounds[3] - r)
                pos = np.array([x0, y0])
                motion = {"type": "linear", "velocity": pt(vel[0] * sx, vel[1] * sy), "bounce": True}
            if min(np.hypot(*(pos - start)), np.hypot(*(pos - goal))) - r - p.robot_radius > p.start_clear:
                obstacles.append(circle(pos[0], pos[1], r, motion))
                break
        else:
            raise Rejected("no room for a disc away from the start and the goal")
    data = sections(p, bounds, start, goal)
    data["obstacles"] = obstacles
    return data
