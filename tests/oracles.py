"""Independent oracles shared by the tests: shapely geometry of a scenario, brute-force ray casts.

Nothing here imports vulturenav.geometry: these are the references the library is checked against.
"""

from __future__ import annotations

import math

from shapely.geometry import LineString, Point, Polygon

from vulturenav.scenario import initial_position


def obstacle_shape(ob):
    """One scenario obstacle at t = 0 as a shapely geometry (a wall of thickness 0 is its segment)."""
    if ob.type == "circle":
        return Point(initial_position(ob.center, ob.motion)).buffer(ob.radius, quad_segs=64)
    if ob.type == "polygon":
        return Polygon(ob.points)
    if ob.type == "wall":
        line = LineString([ob.start, ob.end])
        return line.buffer(ob.thickness / 2, cap_style="flat") if ob.thickness > 0 else line
    raise ValueError(f"no shapely oracle for obstacle type {ob.type!r}")


def static_shapes(scenario) -> list:
    """The scenario's static obstacles as shapely geometries."""
    return [obstacle_shape(ob) for ob in scenario.static_obstacles]


def ray_range(origin, angle: float, max_range: float, shapes) -> float:
    """Distance from ``origin`` to the first boundary of ``shapes`` along the ray (max_range if none)."""
    o = Point(origin)
    end = (origin[0] + max_range * math.cos(angle), origin[1] + max_range * math.sin(angle))
    ray = LineString([origin, end])
    best = max_range
    for shape in shapes:
        x = ray.intersection(shape.boundary if shape.area > 0 else shape)
        if not x.is_empty:
            best = min(best, o.distance(x))
    return best


def first_crossing(points) -> tuple[int, int] | None:
    """Brute force O(n^2): the first pair (i, j), i < j, of non-adjacent edges of the closed polygon that meet."""
    m = len(points)
    edges = [LineString([points[i], points[(i + 1) % m]]) for i in range(m)]
    for i in range(m):
        for j in range(i + 2, m):
            if not (i == 0 and j == m - 1) and edges[i].intersects(edges[j]):
                return i, j
    return None
