"""Vectorised 2-D geometry: distances, ray casts and swept-disc contact for circles and segments.

Obstacles reach this module as arrays: circles as rows ``(x, y, r)``, polygons and walls as
their edges ``(x0, y0, x1, y1)`` with the index of the polygon each edge belongs to (for the
inside test). Every query takes arrays of points or rays; there is no loop over obstacles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

_EPS = 1e-12


@dataclass(frozen=True)
class Shapes:
    """Obstacle outlines as arrays: circles (k, 3) and polygon edges (s, 4) with owners (s,)."""

    circles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    owner: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))  # polygon id per edge
    n_polygons: int = 0
    _edges: tuple | None = field(default=None, compare=False, repr=False)  # (ax, ay, ex, ey, ee) per edge
    grid: Any = field(default=None, compare=False, repr=False)  # a gridmap.OccupancyGrid of square cells, or None

    def __post_init__(self):
        if self._edges is None and len(self.segments):
            s = self.segments
            ex, ey = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
            object.__setattr__(self, "_edges", (s[:, 0], s[:, 1], ex, ey, np.maximum(ex * ex + ey * ey, _EPS)))

    @classmethod
    def from_parts(cls, circles=(), polygons=(), grid=None) -> "Shapes":
        """Build from (x, y, r) circles, (m, 2) vertex arrays (closed implicitly) and an optional occupancy grid."""
        circ = np.asarray(circles, dtype=float).reshape(-1, 3)
        polygons = list(polygons)
        segs, owner = outline_edges(polygons)
        return cls(circ, segs, owner, len(polygons), grid=grid)

    def with_circles(self, circles: np.ndarray) -> "Shapes":
        """The same polygons with another set of circles."""
        circles = np.asarray(circles, dtype=float).reshape(-1, 3)
        return Shapes(circles, self.segments, self.owner, self.n_polygons, self._edges, self.grid)

    def edge_distance(self, point) -> np.ndarray:
        """Distance (s,) from one point to each polygon edge (the per-step query, on cached edge data)."""
        if self._edges is None:
            return np.zeros(0)
        ax, ay, ex, ey, ee = self._edges
        wx, wy = point[0] - ax, point[1] - ay
        lam = np.minimum(np.maximum((wx * ex + wy * ey) / ee, 0.0), 1.0)
        return np.hypot(wx - lam * ex, wy - lam * ey)


def polygon_edges(polygon: np.ndarray) -> np.ndarray:
    """The closed outline's edges as rows (x0, y0, x1, y1)."""
    return outline_edges([polygon])[0]


def outline_edges(polygons) -> tuple[np.ndarray, np.ndarray]:
    """The edges (s, 4) of many closed outlines, each given as (m, 2) vertices, and the outline index (s,) of each.

    One vectorised pass over all vertices (10,000 walls in milliseconds, not one numpy call per outline).
    """
    parts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in polygons]
    if not parts:
        return np.zeros((0, 4)), np.zeros(0, dtype=int)
    vertices = np.concatenate(parts)
    sizes = np.fromiter((len(p) for p in parts), dtype=int, count=len(parts))
    ends = np.cumsum(sizes)
    following = np.arange(1, len(vertices) + 1)
    following[ends[sizes > 0] - 1] = (ends - sizes)[sizes > 0]  # each outline's last vertex closes on its first
    owner = np.repeat(np.arange(len(parts)), sizes)
    return np.hstack((vertices, vertices[following])), owner


def wall_polygon(start, end, thickness: float) -> np.ndarray:
    """The rectangle (4, 2) of a wall of ``thickness`` centred on the segment start→end."""
    return wall_polygons([start], [end], [thickness])[0]


def wall_polygons(starts, ends, thickness) -> np.ndarray:
    """The rectangles (k, 4, 2) of k walls (``wall_polygon`` of each, in one vectorised pass)."""
    a, b = np.asarray(starts, dtype=float).reshape(-1, 2), np.asarray(ends, dtype=float).reshape(-1, 2)
    d = b - a
    n = np.column_stack((-d[:, 1], d[:, 0])) / np.maximum(np.hypot(d[:, 0], d[:, 1]), _EPS)[:, None]
    n = n * (np.asarray(thickness, dtype=float).reshape(-1, 1) / 2.0)
    return np.stack((a + n, b + n, b - n, a - n), axis=1)


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances (n, s) from each point to each segment."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    ax, ay = s[:, 0], s[:, 1]
    ex, ey = s[:, 2] - ax, s[:, 3] - ay
    wx = p[:, 0:1] - ax
    wy = p[:, 1:2] - ay
    ee = ex * ex + ey * ey
    lam = np.minimum(np.maximum((wx * ex + wy * ey) / np.maximum(ee, _EPS), 0.0), 1.0)
    return np.hypot(wx - lam * ex, wy - lam * ey)


def points_in_polygons(points: np.ndarray, segments: np.ndarray, owner: np.ndarray, n_polygons: int) -> np.ndarray:
    """Inside test (n, n_polygons) by the crossing-number rule; ``owner`` must be sorted (as built)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if n_polygons == 0 or len(segments) == 0:
        return np.zeros((len(p), n_polygons), dtype=bool)
    x0, y0, x1, y1 = segments.T
    py = p[:, 1:2]
    straddle = (y0 > py) != (y1 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
    crossing = (straddle & (p[:, 0:1] < x_cross)).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    counts = np.zeros((len(p), n_polygons), dtype=np.int64)
    counts[:, owner[starts]] = np.add.reduceat(crossing, starts, axis=1)
    return (counts % 2).astype(bool)


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Inside test (n,) of points against one simple polygon (m, 2)."""
    edges = polygon_edges(polygon)
    return points_in_polygons(points, edges, np.zeros(len(edges), dtype=int), 1)[:, 0]


def segments_intersect(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether segments a (n, 4) and b (m, 4) properly or touchingly intersect, shape (n, m)."""
    a = np.asarray(a, dtype=float).reshape(-1, 4)[:, None, :]
    b = np.asarray(b, dtype=float).reshape(-1, 4)[None, :, :]

    def orient(px, py, qx, qy, rx, ry):
        return np.sign(_cross(qx - px, qy - py, rx - px, ry - py))

    o1 = orient(a[..., 0], a[..., 1], a[..., 2], a[..., 3], b[..., 0], b[..., 1])
    o2 = orient(a[..., 0], a[..., 1], a[..., 2], a[..., 3], b[..., 2], b[..., 3])
    o3 = orient(b[..., 0], b[..., 1], b[..., 2], b[..., 3], a[..., 0], a[..., 1])
    o4 = orient(b[..., 0], b[..., 1], b[..., 2], b[..., 3], a[..., 2], a[..., 3])
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    # collinear or touching cases: an endpoint lies on the other segment
    touch = np.zeros_like(proper)
    for o, (sx, sy, ex, ey), (qx, qy) in (
        (o1, (a[..., 0], a[..., 1], a[..., 2], a[..., 3]), (b[..., 0], b[..., 1])),
        (o2, (a[..., 0], a[..., 1], a[..., 2], a[..., 3]), (b[..., 2], b[..., 3])),
        (o3, (b[..., 0], b[..., 1], b[..., 2], b[..., 3]), (a[..., 0], a[..., 1])),
        (o4, (b[..., 0], b[..., 1], b[..., 2], b[..., 3]), (a[..., 2], a[..., 3])),
    ):
        on = (
            (o == 0)
            & (np.minimum(sx, ex) <= qx) & (qx <= np.maximum(sx, ex))
            & (np.minimum(sy, ey) <= qy) & (qy <= np.maximum(sy, ey))
        )
        touch |= on
    return proper | touch


def self_crossing(points: np.ndarray) -> tuple[int, int] | None:
    """The first pair (i, j), i < j, of non-adjacent edges of the closed polygon that meet, None if none.

    O(n log n) for a simple polygon (GEOS's validity check); otherwise an STR tree of the edges is
    queried in growing chunks of edges, in order, for the later edges that touch them (GEOS
    ``intersects``). The brute-force O(n^2) version is the oracle in tests/oracles.py.
    """
    import shapely

    p = np.asarray(points, dtype=float).reshape(-1, 2)
    m = len(p)
    if m < 4:
        return None  # every two edges of a triangle are adjacent
    if shapely.is_valid(shapely.Polygon(p)):
        return None
    lines = shapely.linestrings(polygon_edges(p).reshape(-1, 2, 2))
    tree = shapely.STRtree(lines)
    first, size = 0, 8
    while first < m:  # growing chunks: the cost stays near that of the first crossing, however many there are
        i, j = tree.query(lines[first : first + size], predicate="intersects")
        i = i + first
        keep = (j > i + 1) & ~((i == 0) & (j == m - 1))  # later, not adjacent
        if keep.any():
            k = np.lexsort((j[keep], i[keep]))[0]
            return int(i[keep][k]), int(j[keep][k])
        first, size = first + size, min(2 * size, 1024)
    return None


def polygon_is_simple(points: np.ndarray) -> bool:
    """True when the closed polygon has ≥ 3 distinct vertices, no two non-adjacent edges meet, and an area."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    m = len(p)
    if m < 3 or len(np.unique(p, axis=0)) < m or self_crossing(p) is not None:
        return False
    area2 = np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    return abs(area2) > _EPS


def distance_to_shapes(points: np.ndarray, shapes: Shapes) -> np.ndarray:
    """Signed distance (n,) to the nearest obstacle: min over obstacles of their signed distances (negative inside)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.full(len(p), np.inf)
    if len(shapes.circles):
        c = shapes.circles
        d = np.hypot(p[:, 0:1] - c[:, 0], p[:, 1:2] - c[:, 1]) - c[:, 2]
        best = np.minimum(best, d.min(axis=1))
    if len(shapes.segments):
        owner = shapes.owner
        starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        d = np.minimum.reduceat(point_segment_distance(p, shapes.segments), starts, axis=1)  # per polygon
        inside = points_in_polygons(p, shapes.segments, owner, shapes.n_polygons)[:, owner[starts]]
        best = np.minimum(best, np.where(inside, -d, d).min(axis=1))
    if shapes.grid is not None:  # occupied cells as squares (gridmap.py)
        best = np.minimum(best, shapes.grid.signed_distance(p))
    return best


def ray_cast(origin: np.ndarray, angles: np.ndarray, max_range: float, shapes: Shapes,
             edge_dist: np.ndarray | None = None) -> np.ndarray:
    """Range (m,) along each ray from ``origin`` to the first obstacle surface, ``max_range`` if none.

    ``edge_dist`` may pass ``shapes.edge_distance(origin)`` when the caller has it already.
    """
    ox, oy = float(origin[0]), float(origin[1])
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    best = np.full(len(angles), float(max_range))
    c = shapes.circles
    if len(c):
        wx, wy = ox - c[:, 0], oy - c[:, 1]
        cc = wx * wx + wy * wy - c[:, 2] ** 2
        near = cc < (max_range + c[:, 2]) ** 2 - c[:, 2] ** 2  # centre within range + r: may be hit
        if near.any():
            wx, wy, cc = wx[near], wy[near], cc[near]
            b = ux * wx + uy * wy  # (m, k)
            disc = b * b - cc
            miss = disc < 0
            t = -b - np.sqrt(np.maximum(disc, 0.0))
            t = np.where(cc < 0, 0.0, t)  # origin inside a circle: range 0
            t[miss | (t < 0)] = np.inf
            best = np.minimum(best, t.min(axis=1))
    s = shapes.segments
    if len(s):
        near = (shapes.edge_distance((ox, oy)) if edge_dist is None else edge_dist) < max_range
        if near.any():
            s = s[near]
            ax, ay = s[:, 0] - ox, s[:, 1] - oy
            ex, ey = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
            denom = ux * ey - uy * ex  # (m, s)
            parallel = np.abs(denom) <= _EPS
            denom[parallel] = 1.0  # parallel rays never hit (masked below)
            t = (ax * ey - ay * ex) / denom
            lam = (ax * uy - ay * ux) / denom
            ok = (t >= 0) & (lam >= 0) & (lam <= 1) & ~parallel
            best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if shapes.grid is not None:  # an exact traversal of the occupied cells (gridmap.py)
        best = np.minimum(best, shapes.grid.ray_cast(origin, angles, max_range))
    return best


def _first_root(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Smallest root in [0, 1] of a·s² + b·s + c = 0 where c > 0 (approaching contact), else inf."""
    disc = b * b - 4 * a * c
    moving = a > _EPS
    s = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2 * np.where(moving, a, 1.0))
    ok = (disc >= 0) & moving & (s >= 0) & (s <= 1)
    return np.where(ok, s, np.inf)


def swept_disc_contact(
    p0: np.ndarray,
    p1: np.ndarray,
    radius: float,
    shapes: Shapes,
    circles_end: np.ndarray | None = None,
    edge_dist0: np.ndarray | None = None,
) -> float:
    """Fraction s in [0, 1] of the step p0→p1 at which the disc first touches an obstacle, inf if never.

    Circles move linearly from ``shapes.circles`` to ``circles_end`` (same rows) during the step;
    segments are static. Already touching at the start gives 0. ``edge_dist0`` may pass
    ``shapes.edge_distance(p0)`` when the caller has it already.
    """
    p0 = np.asarray(p0, dtype=float)
    d = np.asarray(p1, dtype=float) - p0
    best = np.inf
    if len(shapes.circles):
        best = swept_circles_contact(p0, d, radius, shapes.circles, circles_end)
    if len(shapes.segments) and best > 0:
        best = min(best, _swept_segments(p0, d, radius, shapes, edge_dist0))
    if shapes.grid is not None and best > 0:  # the disc against each occupied square (gridmap.py)
        best = min(best, shapes.grid.swept_contact(p0, p1, radius))
    return best


def swept_circles_contact(p0: np.ndarray, d: np.ndarray, radius: float, c0: np.ndarray, c1=None) -> float:
    """First contact fraction of a disc moving p0 → p0 + d with circles moving c0 → c1 (rows x, y, r)."""
    qx, qy = p0[0] - c0[:, 0], p0[1] - c0[:, 1]
    if c1 is None:
        vx, vy = np.full(len(c0), d[0]), np.full(len(c0), d[1])
    else:
        vx, vy = d[0] - (c1[:, 0] - c0[:, 0]), d[1] - (c1[:, 1] - c0[:, 1])
    c = qx * qx + qy * qy - (radius + c0[:, 2]) ** 2  # relative motion: |q + s·v| = r + R  (a quadratic)
    if c.min() <= 0:
        return 0.0
    return float(_first_root(vx * vx + vy * vy, 2 * (qx * vx + qy * vy), c).min())


def surface_distance(point: np.ndarray, shapes: Shapes, edge_dist: np.ndarray | None = None) -> float:
    """Distance from one point outside every obstacle to the nearest obstacle surface (inf if none)."""
    best = np.inf
    c = shapes.circles
    if len(c):
        best = float((np.hypot(point[0] - c[:, 0], point[1] - c[:, 1]) - c[:, 2]).min())
    if len(shapes.segments):
        best = min(best, float((shapes.edge_distance(point) if edge_dist is None else edge_dist).min()))
    if shapes.grid is not None:
        best = min(best, shapes.grid.clearance(point))
    return best


def _swept_segments(p0: np.ndarray, d: np.ndarray, r: float, shapes: Shapes, dist0=None) -> float:
    """First contact fraction of a disc moving p0 → p0 + d with static polygon edges.

    A disc cannot get inside a polygon without first touching an edge, so edges suffice once the
    start has been validated (scenario loading checks that the start is clear).
    """
    s = shapes.segments
    dist0 = shapes.edge_distance(p0) if dist0 is None else dist0
    if dist0.min() <= r:
        return 0.0
    s = s[dist0 <= r + math.hypot(d[0], d[1])]  # only edges within reach of this step
    if not len(s):
        return np.inf
    # the disc against each endpoint (a quadratic in s)
    qx, qy = p0[0] - s[:, 0], p0[1] - s[:, 1]
    t_end = _first_root(np.full(len(s), d @ d), 2 * (qx * d[0] + qy * d[1]), qx * qx + qy * qy - r * r)
    # the disc against each edge's interior: |signed line distance| = r with the foot inside the edge
    ex, ey = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
    le = np.maximum(np.hypot(ex, ey), _EPS)
    nx, ny = -ey / le, ex / le
    h0 = (p0[0] - s[:, 0]) * nx + (p0[1] - s[:, 1]) * ny
    dh = d[0] * nx + d[1] * ny
    approaching = np.abs(dh) > _EPS
    t_line = (np.sign(h0) * r - h0) / np.where(approaching, dh, 1.0)
    cx, cy = p0[0] + t_line * d[0] - s[:, 0], p0[1] + t_line * d[1] - s[:, 1]
    lam = (cx * ex + cy * ey) / (le * le)
    ok = approaching & (t_line >= 0) & (t_line <= 1) & (lam >= 0) & (lam <= 1)
    t_edge = np.where(ok, t_line, np.inf)
    return float(min(t_end.min(), t_edge.min()))


def bounds_contact(p0, p1, radius: float, bounds) -> float:
    """Fraction of the step p0→p1 at which the disc first leaves the bounds (0 if already out), inf if never."""
    best = math.inf
    for axis in (0, 1):
        lo, hi = bounds[axis] + radius, bounds[axis + 2] - radius
        a, b = float(p0[axis]), float(p1[axis])
        if a < lo or a > hi:
            return 0.0
        if b > hi:  # landing exactly on the bound is still inside
            best = min(best, (hi - a) / (b - a))
        elif b < lo:
            best = min(best, (lo - a) / (b - a))
    return best
