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
    if ob.type == "occupancy_grid":  # the cells as read by the loader (tested on its own), as squares
        from vulturenav.gridmap import load_obstacle

        g = load_obstacle(ob)
        return grid_cells_shape(g.occupied, g.resolution, g.origin)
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


def step_is_contact_free(p0, p1, radius: float, static=(), movers=()) -> bool:
    """Whether a disc moving linearly p0 → p1 over one step keeps clear of every obstacle (shapely).

    ``static`` are shapely geometries; ``movers`` are ``(c0, c1, R)``: discs of radius R moving
    linearly c0 → c1 over the same step. Against a mover the relative motion is the segment
    (p0 - c0) → (p1 - c1), so contact is that segment coming within radius + R of the origin.
    """
    path = LineString([p0, p1]) if tuple(p0) != tuple(p1) else Point(p0)
    if any(path.distance(shape) <= radius for shape in static):
        return False
    for c0, c1, rad in movers:
        q0, q1 = (p0[0] - c0[0], p0[1] - c0[1]), (p1[0] - c1[0], p1[1] - c1[1])
        rel = LineString([q0, q1]) if q0 != q1 else Point(q0)
        if rel.distance(Point(0.0, 0.0)) <= radius + rad:
            return False
    return True


def grid_cells_shape(occupied, resolution: float, origin):
    """Occupied cells ``occupied[row, col]`` (row 0 at the bottom) as one shapely geometry: a union of squares."""
    import numpy as np
    import shapely
    from shapely.geometry import box

    x0, y0 = origin
    cells = np.argwhere(np.asarray(occupied, dtype=bool))
    return shapely.union_all([box(x0 + j * resolution, y0 + i * resolution, x0 + (j + 1) * resolution,
                                  y0 + (i + 1) * resolution) for i, j in cells])


def full_visibility_length(free, start, goal, tol: float = 1e-7) -> float:
    """Shortest start→goal length in the *full* visibility graph of a shapely free space (every vertex pair).

    The readable, slow reference for ``vulturenav.reference``, which keeps only the segments tangent
    at both corners: Dijkstra over every pair of boundary vertices that sees the other.
    """
    import heapq

    region = free.buffer(tol, join_style="mitre")
    rings = [g for part in getattr(free, "geoms", [free]) for g in (part.exterior, *part.interiors)]
    nodes = [tuple(start), tuple(goal)] + [tuple(c) for ring in rings for c in list(ring.coords)[:-1]]
    dist, todo = {0: 0.0}, [(0.0, 0)]
    while todo:
        d, k = heapq.heappop(todo)
        if k == 1:
            return d
        if d > dist.get(k, math.inf):
            continue
        for m, q in enumerate(nodes):
            step = math.dist(nodes[k], q)
            if m != k and d + step < dist.get(m, math.inf) and region.covers(LineString([nodes[k], q])):
                dist[m] = d + step
                heapq.heappush(todo, (d + step, m))
    return math.inf


def first_crossing(points) -> tuple[int, int] | None:
    """Brute force O(n^2): the first pair (i, j), i < j, of non-adjacent edges of the closed polygon that meet."""
    m = len(points)
    edges = [LineString([points[i], points[(i + 1) % m]]) for i in range(m)]
    for i in range(m):
        for j in range(i + 2, m):
            if not (i == 0 and j == m - 1) and edges[i].intersects(edges[j]):
                return i, j
    return None
