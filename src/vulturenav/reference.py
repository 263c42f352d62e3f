"""Reference optimum: the shortest collision-free path in the fully known static map (visibility graph).

The robot is a disc of radius r, so its centre must stay out of the obstacles grown by r and
inside the bounds shrunk by r (leaving the bounds is a collision). Grown polygons and walls have
straight edges and round corners, grown circles are round: every arc is replaced by a polygon
*circumscribed* about it, so the path never enters the true grown obstacle and is longer than
the true optimum only on the arcs it wraps, by at most 1/cos(π/(4·quad_segs)) − 1 (0.05 % at
the default 16 segments per quarter circle). The visibility graph joins the start, the target
and the reflex corners of the free space, by the segments tangent to the boundary at both ends
(the reduced visibility graph: a shortest path bends only along those); networkx finds the
shortest route. Results are cached per static map (bounds, radius, start, target, static
obstacles). A scenario with an occupancy grid is searched on its cells instead
(gridmap.grid_reference; docs/scenarios.md says how close).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np

from vulturenav import scenario as sc

QUAD_SEGS = 16  # polygon segments per quarter circle for the grown corners and circles
_MARGIN = 1e-6  # grow a little more than the circumscribed radius, so rounding never cuts a corner
_TOL = 1e-7  # how far a visibility edge may touch the free space's boundary
# Bounds on the visibility graph (the reference is a metric, not worth minutes or gigabytes): beyond either,
# no reference is computed (length NaN: path ratio and score n/a). A disc is 4 * QUAD_SEGS corners, so
# MAX_CORNERS is about 150 static discs, far more than any built-in map (281 corners at most) or the families
# suite (3,328); 300 discs (19,200 corners) took 2 min at load 2, 100 discs 16 s.
MAX_CORNERS = 10_000  # reflex corners of the free space: 5e7 pairs tested for tangency, blockwise
MAX_TANGENT_PAIRS = 2_000_000  # tangent segments whose freedom shapely checks
PAIR_BLOCK = 1 << 20  # pairs tested at once: about 100 MB of temporaries


@dataclass(frozen=True)
class ReferencePath:
    """The shortest collision-free path of the robot's centre: its length and its corners."""

    length: float  # math.inf when the target cannot be reached in the static map; NaN when the map is too large
    # for the graph (MAX_CORNERS, MAX_TANGENT_PAIRS): not computed
    points: np.ndarray  # (m, 2) from the start to the target; empty when unreachable

    @property
    def reachable(self) -> bool:
        """True when a collision-free path was found (False when there is none, or the map was too large to search)."""
        return math.isfinite(self.length)


def static_map_key(scenario: sc.Scenario, seed: int = 0) -> str:
    """A hash of what the reference path depends on: bounds, radius, start, target, static obstacles."""
    data = {
        "bounds": list(scenario.world.bounds),
        "radius": scenario.robot.radius,
        "start": list(scenario.robot.start),
        "target": list(scenario.target.position),
        "obstacles": [o.model_dump(mode="json", by_alias=True) for o in scenario.static_obstacles],
        "random": [o.model_dump(mode="json") for o in scenario.random_obstacles],
        "seed": int(seed) if scenario.random_obstacles else None,  # random circles depend on the seed
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


_CACHE: dict[tuple[str, int], ReferencePath] = {}


def reference_path(scenario: sc.Scenario | str, seed: int = 0, quad_segs: int = QUAD_SEGS) -> ReferencePath:
    """The shortest path from the start to the (initial) target around the static obstacles; cached."""
    scenario = sc.load_scenario(scenario)
    key = (static_map_key(scenario, seed), quad_segs)
    if key not in _CACHE:
        _CACHE[key] = _compute(scenario, seed, quad_segs)
    return _CACHE[key]


def reference_length(scenario: sc.Scenario | str, seed: int = 0) -> float:
    """The length of :func:`reference_path` (inf when unreachable, NaN when the map is too large to search)."""
    return reference_path(scenario, seed).length


def free_space(scenario: sc.Scenario, seed: int = 0, quad_segs: int = QUAD_SEGS):
    """The shapely region where the robot's centre may be: shrunk bounds minus grown static obstacles."""
    import shapely
    from shapely.geometry import Point, Polygon, box

    from vulturenav.world import World

    world = World(scenario, seed)  # static circles (random ones drawn from the seed) and polygons
    r = world.radius
    out = 1.0 / math.cos(math.pi / (4 * quad_segs))  # an inscribed polygon of radius R·out circumscribes R
    x0, y0, x1, y1 = world.bounds
    inner = box(x0 + r, y0 + r, x1 - r, y1 - r)
    grown = [Point(x, y).buffer((rad + r) * out + _MARGIN, quad_segs=quad_segs) for x, y, rad in world.static.circles]
    grown += [Polygon(p).buffer(r * out + _MARGIN, quad_segs=quad_segs) for p in world.polygons]
    return inner.difference(shapely.union_all(grown)) if grown else inner


def _reflex_corners(poly) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corners of a free-space polygon where a shortest path may bend (the free side is reflex there).

    Returns the corners (k, 2) and, for each, the previous and the next vertex of its ring.
    """
    from shapely.geometry.polygon import orient

    poly = orient(poly, 1.0)  # exterior counter-clockwise, holes clockwise: free space on the left
    corners, before, after = [], [], []
    for ring in (poly.exterior, *poly.interiors):
        p = np.asarray(ring.coords)[:-1]
        prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
        a, b = p - prev, nxt - p
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        keep = cross < 0  # a right turn: the obstacle's convex corner
        corners.append(p[keep])
        before.append(prev[keep])
        after.append(nxt[keep])
    return np.concatenate(corners), np.concatenate(before), np.concatenate(after)


def _tangent(p: np.ndarray, q: np.ndarray, before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Whether each segment p→q is tangent to the boundary at corner p: both ring neighbours on one side.

    A shortest path bends at a corner only along such segments (bitangents and boundary edges), so
    the others can be left out of the visibility graph without changing its shortest path. The
    tolerance keeps collinear and nearly collinear segments (keeping one too many only costs time).
    """
    d = q - p
    u, v = before - p, after - p
    c1 = d[:, 0] * u[:, 1] - d[:, 1] * u[:, 0]
    c2 = d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]
    scale = np.hypot(*d.T) ** 2 * np.hypot(*u.T) * np.hypot(*v.T)
    return c1 * c2 >= -1e-9 * scale


def _tangent_pairs(xy: np.ndarray, before: np.ndarray, after: np.ndarray):
    """The pairs (i < j) of nodes whose segment is tangent at both ends, as two index arrays; None beyond
    MAX_TANGENT_PAIRS.

    Taken PAIR_BLOCK pairs at a time, so memory stays bounded however many corners there are (all pairs at
    once took 4 GB for 1,000 discs, more than 8 GB for 200 at 64 corners each: probe10)."""
    n = len(xy)
    rows = max(1, PAIR_BLOCK // max(n, 1))
    found_i, found_j, total = [], [], 0
    for a in range(0, n - 1, rows):
        b = min(n - 1, a + rows)
        i, j = np.nonzero(np.arange(a, b)[:, None] < np.arange(a + 1, n)[None, :])
        i, j = i + a, j + a + 1
        keep = _tangent(xy[i], xy[j], before[i], after[i]) & _tangent(xy[j], xy[i], before[j], after[j])
        total += int(keep.sum())
        if total > MAX_TANGENT_PAIRS:
            return None
        found_i.append(i[keep])
        found_j.append(j[keep])
    empty = np.zeros(0, dtype=np.intp)
    return (np.concatenate(found_i) if found_i else empty), (np.concatenate(found_j) if found_j else empty)


def _compute(scenario: sc.Scenario, seed: int, quad_segs: int) -> ReferencePath:
    """Build the visibility graph of the free space and search it."""
    import networkx as nx
    import shapely
    from shapely.geometry import LineString, Point

    start, goal = tuple(map(float, scenario.robot.start)), tuple(map(float, scenario.target.position))
    unreachable = ReferencePath(math.inf, np.zeros((0, 2)))
    too_large = ReferencePath(math.nan, np.zeros((0, 2)))  # beyond MAX_CORNERS or MAX_TANGENT_PAIRS: not computed
    if any(o.type == "occupancy_grid" for o in scenario.obstacles):  # A* on the grid (gridmap.py)
        from vulturenav.gridmap import grid_reference

        points = grid_reference(scenario, seed)
        return unreachable if points is None else ReferencePath(float(np.hypot(*np.diff(points, axis=0).T).sum()), points)
    free = free_space(scenario, seed, quad_segs)
    parts = list(getattr(free, "geoms", [free]))
    home = next((p for p in parts if p.covers(Point(start))), None)
    if home is None or not home.covers(Point(goal)):
        return unreachable
    checker = home.buffer(_TOL, join_style="mitre")
    shapely.prepare(checker)
    if checker.covers(LineString([start, goal])):
        return ReferencePath(math.dist(start, goal), np.array([start, goal]))
    corners, before, after = _reflex_corners(home)
    if len(corners) > MAX_CORNERS:  # the graph's pairs grow with the square of the corners
        return too_large
    xy = np.concatenate([np.array([start, goal]), corners])
    ends = np.array([start, goal])  # the start and the target bend nowhere: their neighbours are themselves
    before, after = np.concatenate([ends, before]), np.concatenate([ends, after])
    pairs = _tangent_pairs(xy, before, after)
    if pairs is None:
        return too_large
    i, j = pairs
    lines = shapely.linestrings(np.stack([xy[i], xy[j]], axis=1))
    ok = shapely.covers(checker, lines)
    graph = nx.Graph()
    graph.add_nodes_from(range(len(xy)))
    lengths = np.hypot(*(xy[i] - xy[j]).T)
    graph.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), lengths[ok].tolist()))
    try:
        length, route = nx.single_source_dijkstra(graph, 0, 1)
    except nx.NetworkXNoPath:
        return unreachable
    return ReferencePath(float(length), xy[route])
