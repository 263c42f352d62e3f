"""Independent oracles shared by the tests: shapely geometry of a scenario, brute-force ray casts, and readable
numpy versions of the seed-paper planner's compiled kernels (clarity, not speed).

Nothing here imports vulturenav.geometry: these are the references the library is checked against. The planner's
oracles are written from the definitions (docs/planner.md), array by array: the tracker (clusters, persistence,
association, velocities), the static memory (add, query, clear), the baselines' point memory, carving, and Eq. 5 with the feasibility test for
one heading. AVOA's moves have theirs in tests/test_optim_avoa.py (``reference_moves``: the authors' formulas
vulture by vulture).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from shapely.geometry import LineString, Point, Polygon

from vulturenav.angles import wrap_angle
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


# ----------------------------------------------------------------------------- tracker
def cluster_scan(points, beam_index, n_beams, gap, full_circle):
    """Runs of consecutive hit beams whose points are within ``gap``; a run across the seam is one."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.intp), 0
    brk = np.hypot(*(points[1:] - points[:-1]).T) > gap
    brk |= np.diff(beam_index) != 1
    labels = np.concatenate(([0], np.cumsum(brk))).astype(np.intp)
    k = int(labels[-1]) + 1
    seam = full_circle and k > 1 and beam_index[0] == 0 and beam_index[-1] == n_beams - 1
    if seam and math.dist(points[0], points[-1]) <= gap:
        labels[labels == k - 1] = 0
        k -= 1
    return labels, k


class TrackResult(NamedTuple):
    """One scan through :class:`TrackerOracle`."""

    labels: np.ndarray  # (n,) cluster of each point
    centroids: np.ndarray  # (k, 2)
    velocity: np.ndarray  # (k, 2)
    moving: np.ndarray  # (k,) bool
    point_moving: np.ndarray  # (n,) bool
    all_seen: bool  # every point lies within a cell of an earlier hit
    any_candidate: bool  # some cluster is not persistent


class TrackerOracle:
    """The tracker of docs/planner.md from its definitions, with a set of hit cells.

    * a point is *seen* when its cell (side ``history_cell``, from the bounds' corner less ``pad``) or
      one of the 8 around it holds a hit of an earlier scan;
    * a cluster is a *candidate* (may be moving) when less than ``persistence`` of its points are seen;
    * with association, a cluster takes the nearest previous centroid within ``gate``; its velocity is
      the displacement over dt, smoothed with the previous velocity unless that was zero; a candidate
      is moving when its speed exceeds ``speed_threshold``; without association every candidate is moving;
    * the previous scan's clusters are remembered only when that scan had a candidate.
    """

    def __init__(self, bounds, dt, gap, history_cell, gate, speed_threshold, persistence=0.5, smoothing=0.5,
                 pad=6.0, associate=True):
        self.x0, self.y0 = float(bounds[0]) - pad, float(bounds[1]) - pad
        self.cell = float(history_cell)
        self.hit_cells: set[tuple[int, int]] = set()
        self.dt, self.gap, self.gate, self.threshold = dt, gap, gate, speed_threshold
        self.persistence, self.smoothing, self.associate = persistence, smoothing, associate
        self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))

    def _cell(self, q):
        return math.floor((q[0] - self.x0) / self.cell), math.floor((q[1] - self.y0) / self.cell)

    def update(self, points, beams, n_beams, full_circle) -> TrackResult:
        """Classify one scan and remember its hits."""
        n = len(points)
        cells = [self._cell(q) for q in points]
        seen = np.array([any((a + da, b + db) in self.hit_cells for da in (-1, 0, 1) for db in (-1, 0, 1))
                         for a, b in cells], dtype=bool)
        self.hit_cells.update(cells)
        labels, k = cluster_scan(points, beams, n_beams, self.gap, full_circle)
        candidate = np.array([seen[labels == c].mean() < self.persistence for c in range(k)], dtype=bool)
        cent = np.array([points[labels == c].mean(axis=0) for c in range(k)]).reshape(-1, 2)
        vel, moving = np.zeros((k, 2)), np.zeros(k, bool)
        if not self.associate:
            moving = candidate.copy()
        else:
            for c in range(k):
                if not len(self.prev_c) or not candidate[c]:
                    continue
                d = np.hypot(*(cent[c] - self.prev_c).T)
                q = int(np.argmin(d))
                if d[q] <= self.gate:
                    raw = (cent[c] - self.prev_c[q]) / self.dt
                    pv = self.prev_v[q]
                    vel[c] = raw if not pv.any() else self.smoothing * raw + (1 - self.smoothing) * pv
                    moving[c] = np.hypot(*vel[c]) > self.threshold
        if self.associate and candidate.any():
            self.prev_c, self.prev_v = cent, vel
        else:
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
        return TrackResult(labels, cent, vel, moving, moving[labels], bool(n and seen.all()), bool(candidate.any()))


# ----------------------------------------------------------------------------- memory
class MemoryOracle:
    """The static memory of docs/planner.md as dictionaries: per cell count, last step, sums."""

    def __init__(self, bounds, cell, pad, recent=3):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        self.cell = max(float(cell), span / 2000.0)
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) / self.cell)) + 1
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) / self.cell)) + 1
        self.recent = recent
        self.inv = 1.0 / self.cell  # the cell of x is int((x - x0) * inv), as a grid index is computed
        self.cells: dict[int, list] = {}  # flat index -> [count, last, sum_x, sum_y]

    def flat(self, p):
        i = min(max(int((p[0] - self.x0) * self.inv), 0), self.nx - 1)
        j = min(max(int((p[1] - self.y0) * self.inv), 0), self.ny - 1)
        return i * self.ny + j

    def add(self, points, step):
        """One count per cell and step; a cell hit by several points adds the last of them."""
        last_point = {self.flat(p): p for p in points}
        for f, p in last_point.items():
            c = self.cells.setdefault(f, [0, -(10**6), 0.0, 0.0])
            c[0] += 1
            c[1] = step
            c[2] += p[0]
            c[3] += p[1]

    def query(self, center, radius, step):
        """Mean points of the live cells (confirmed, or hit within ``recent`` steps) in the square, row-major."""
        x, y = float(center[0]), float(center[1])
        i0, j0 = divmod(self.flat((x - radius, y - radius)), self.ny)
        i1, j1 = divmod(self.flat((x + radius, y + radius)), self.ny)
        out, cells = [], []
        for f in sorted(self.cells):
            i, j = divmod(f, self.ny)
            n, last, sx, sy = self.cells[f]
            if i0 <= i <= i1 and j0 <= j <= j1 and n > 0 and (n >= 2 or last >= step - self.recent):
                out.append((sx / n, sy / n))
                cells.append(f)
        return np.array(out).reshape(-1, 2), np.array(cells, dtype=np.intp)

    def clear(self, cells):
        for f in cells:
            self.cells.pop(int(f), None)


# ----------------------------------------------------------------------------- planners/_scan.py's PointMemory
class PointMemoryOracle:
    """PointMemory (planners/_scan.py) as first written: decode, filter, re-encode and np.unique every step, one
    flat array. A cell (i, j) = round(p / cell) is remembered while |i|, |j| < 2^30 (its key (i + 2^30) << 32 |
    (j + 2^30) then holds it); points() lists the cells by key, after a cut to max_points by distance from where
    it was cut (ties: by key). ``near`` hands on every point, as the planners were handed them before
    PointMemory.near (they ignored the far ones themselves)."""

    OFFSET = 1 << 30

    def __init__(self, cell: float = 0.1, max_points: int = 20000) -> None:
        self.cell = cell
        self.max_points = max_points
        self.keys = np.empty(0, dtype=np.int64)

    def update(self, obs, task):
        pts = self.points()
        if len(pts):
            pts = pts[~self.seen_through(pts, obs, task)]
        keys = np.unique(self.key(np.concatenate((pts, obs.points))))
        if len(keys) > self.max_points:
            self.keys = keys
            d = np.hypot(*(self.points() - obs.position).T)
            keys = keys[np.argsort(d, kind="stable")[: self.max_points]]
        self.keys = keys

    def near(self, position, radius):
        """Every point (see the class)."""
        return self.points()

    def __len__(self):
        return len(self.keys)

    def points(self):
        ix = (self.keys >> 32) - self.OFFSET
        iy = (self.keys & 0xFFFFFFFF) - self.OFFSET
        return np.column_stack((ix, iy)).astype(float) * self.cell

    def key(self, pts):
        ij = np.round(pts / self.cell)
        ij = ij[np.all(np.abs(ij) < self.OFFSET, axis=1)].astype(np.int64) + self.OFFSET
        return (ij[:, 0] << 32) | ij[:, 1]

    def seen_through(self, pts, obs, task):
        """Points nearer than the sensor's range and than their beam's end by more than 2 cells."""
        d = pts - obs.position
        dist = np.hypot(d[:, 0], d[:, 1])
        rel = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - obs.heading)
        beams = task.sensor.relative_angles
        if len(beams) < 2:
            return np.zeros(len(pts), bool)
        step = beams[1] - beams[0]
        if task.sensor.fov_deg >= 360:
            idx = np.round(wrap_angle(rel - beams[0]) / step).astype(int) % len(beams)
        else:
            idx = np.round((rel - beams[0]) / step).astype(int)
        ci = np.clip(idx, 0, len(beams) - 1)
        valid = (idx >= 0) & (idx < len(beams)) & (np.abs(wrap_angle(beams[ci] - rel)) < step)
        return valid & (dist < obs.ranges[ci] - 2 * self.cell) & (dist < task.sensor.range)


def carve_oracle(points, position, angles, ranges, max_range, margin, full_circle):
    """True where both beams on either side of a point reach beyond it by ``margin`` (and it is in range)."""
    out = []
    nb = len(angles)
    for q in points:
        d = q - position
        r = math.hypot(d[0], d[1])
        bearing = math.atan2(d[1], d[0])
        if full_circle:
            k0 = min(int(((bearing - angles[0]) * nb / (2 * math.pi)) % nb), nb - 1)
            k1 = (k0 + 1) % nb
        else:
            step = (angles[-1] - angles[0]) / (nb - 1)
            k = int(((bearing - angles[0]) % (2 * math.pi)) / step)
            if k >= nb - 1:
                out.append(False)
                continue
            k0, k1 = k, k + 1
        out.append(bool(ranges[k0] > r + margin and ranges[k1] > r + margin and r < max_range - margin))
    return np.array(out, dtype=bool)


# ----------------------------------------------------------------------------- Eq. 5
def eq5_oracle(theta, p, goal, heading_ref, static, moving, moving_velocity, *, dt, step, r, margin,
               alpha, cap, horizon, bounds=None, feasibility=True, lookahead=0, lookahead_weight=0.0):
    """Eq. 5 of one heading and whether it is feasible, from the definitions (no matrix tricks).

    cost = α1·|p' − goal| + α2 / clamp(dist(p', obstacles) − r, 0.001, cap) + α3·|wrap(θ − θ_ref)|,
    obstacles = the static points and the moving points one step ahead; a feasible heading adds the
    contact look-ahead ``lookahead_weight · (1 − t / lookahead)²``, t (steps, at most ``lookahead``) the
    first time a moving point comes within its contact distance of the robot driving on along θ.
    """
    u = np.array([math.cos(theta), math.sin(theta)])
    p1 = p + step * u
    obstacles = np.concatenate((static, moving + moving_velocity * dt)) if len(moving) else static
    if len(obstacles):
        clear = min(max(np.hypot(*(obstacles - p1).T).min() - r, 1e-3), cap)
    else:
        clear = cap
    turn = abs((theta - heading_ref + math.pi) % (2 * math.pi) - math.pi)
    cost = alpha[0] * math.dist(p1, goal) + alpha[1] / clear + alpha[2] * turn
    if not feasibility:
        return cost, True
    r_eff = r + margin
    for q in static:  # the swept step p -> p' against each static point (closer still, if already inside)
        rho = math.dist(q, p)
        if rho >= step + r_eff:
            continue
        t = min(max(float((q - p) @ u) / step, 0.0), 1.0)
        if math.dist(q, p + t * step * u) < min(r_eff, rho * (1 - 1e-9) ** 0.5):
            return cost, False
    for q, v in zip(moving, moving_velocity):  # relative motion over the horizon
        rel, w = q - p, horizon * (step * u - v * dt)
        t = min(max(float(rel @ w) / (float(w @ w) + 1e-12), 0.0), 1.0)
        if math.dist(rel, t * w) < min(r_eff, math.hypot(*rel) * (1 - 1e-9) ** 0.5):
            return cost, False
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        if not (xmin + r_eff <= p1[0] <= xmax - r_eff and ymin + r_eff <= p1[1] <= ymax - r_eff):
            return cost, False
    if lookahead > 0:
        first = lookahead
        for q, v in zip(moving, moving_velocity):  # |rel + τ·(v·dt − step·u)| = contact: the smaller real root
            rel, w = q - p, v * dt - step * u
            contact = min(r_eff, math.hypot(*rel) * (1 - 1e-9) ** 0.5)
            roots = np.roots([float(w @ w), 2.0 * float(rel @ w), float(rel @ rel) - contact * contact])
            real = [t.real for t in roots if abs(t.imag) < 1e-12 and t.real >= 0]
            if real:
                first = min(first, min(real))
        cost += lookahead_weight * (1.0 - first / lookahead) ** 2
    return cost, True


def eq5_contenders_oracle(offsets, step):
    """Which obstacle points can be the nearest to p' = p + step·u for some unit u: by the triangle inequality
    |q − p'| lies in [ρ − step, ρ + step] (ρ = |q − p|), so a point whose nearest possible distance exceeds
    another's farthest can never be it. Returns the mask of the points that can (ties kept)."""
    rho = np.hypot(offsets[:, 0], offsets[:, 1])
    if not len(rho):
        return np.zeros(0, dtype=bool)
    return np.abs(rho - step) <= (rho + step).min() * (1 + 1e-6)


# ----------------------------------------------------------------------------- the escape's grid search
def grid_graph_oracle(free, diagonal: bool):
    """The graph of a grid's free cells as a scipy sparse matrix: an edge of length 1 between 4-neighbours,
    and sqrt 2 between diagonal neighbours with ``diagonal``, both cells free (corners may be cut)."""
    from scipy.sparse import coo_matrix

    nx, ny = free.shape
    index = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, lengths = [], [], []
    steps = [(1, 0, 1.0), (0, 1, 1.0)] + ([(1, 1, math.sqrt(2.0)), (1, -1, math.sqrt(2.0))] if diagonal else [])
    for di, dj, length in steps:
        for i in range(nx):
            for j in range(ny):
                a, b = i + di, j + dj
                if 0 <= a < nx and 0 <= b < ny and free[i, j] and free[a, b]:
                    rows.append(index[i, j]), cols.append(index[a, b]), lengths.append(length)
    return coo_matrix((lengths, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()


def grid_distance_oracle(blocked, start, goal, diagonal: bool) -> float:
    """Length (cells) of a shortest path start -> goal over the cells not ``blocked`` (start and goal
    count as free), by scipy.sparse.csgraph.dijkstra on :func:`grid_graph_oracle`; inf when disconnected."""
    from scipy.sparse.csgraph import dijkstra

    free = ~np.asarray(blocked, dtype=bool)
    free[start] = free[goal] = True
    ny = free.shape[1]
    dist = dijkstra(grid_graph_oracle(free, diagonal), directed=False, indices=start[0] * ny + start[1])
    return float(dist[goal[0] * ny + goal[1]])


def clearance_oracle(occupied, cell: float):
    """Distance (m) from each cell's centre to the nearest occupied cell's centre (scipy's exact Euclidean distance transform)."""
    from scipy import ndimage

    return ndimage.distance_transform_edt(~np.asarray(occupied, dtype=bool)) * cell


# ----------------------------------------------------------------------------- motion tracker (layer tracking)
def surface_shape(surface, gap):
    """A previous cluster's surface as shapely sees it: its points (in beam order) and the segments between
    consecutive ones closer than ``gap``."""
    from shapely.geometry import MultiLineString, MultiPoint
    from shapely.ops import unary_union

    segs = [(tuple(a), tuple(b)) for a, b in zip(surface[:-1], surface[1:]) if 0 < math.dist(a, b) <= gap]
    return unary_union([MultiPoint([tuple(s) for s in surface])] + ([MultiLineString(segs)] if segs else []))


def nearest_on_polyline_scan(qx, qy, P, a, b, gap_sq):
    """The full scan that sensing._nearest_in_boxes shortens, in order, first nearest kept: (squared distance, nearest
    point x, y, whether it is an end point of P[a:b], index of its point or segment)."""
    best, cx, cy, end, at = math.inf, 0.0, 0.0, False, a
    for i in range(a, b):
        dx, dy = qx - P[i, 0], qy - P[i, 1]
        d = dx * dx + dy * dy
        if d < best:
            best, cx, cy, end, at = d, P[i, 0], P[i, 1], i in (a, b - 1), i
        if i + 1 < b:
            ex, ey = P[i + 1, 0] - P[i, 0], P[i + 1, 1] - P[i, 1]
            ll = ex * ex + ey * ey
            if 0.0 < ll <= gap_sq:
                t = (dx * ex + dy * ey) / ll
                if 0.0 < t < 1.0:
                    fx, fy = dx - t * ex, dy - t * ey
                    d = fx * fx + fy * fy
                    if d < best:
                        best, cx, cy, end, at = d, P[i, 0] + t * ex, P[i, 1] + t * ey, False, i
    return best, cx, cy, end, at


def fit_shift_oracle(Q, surface, gap, t0, tol, iterations=4):
    """The translation laying ``surface`` onto the points Q: Gauss-Newton on the point-to-line residuals, Huber
    weights beyond ``tol``, damping 1e-3 per point, ending after a step below 1e-4 m; a point whose nearest surface point is one of the
    surface's two end points has no correspondence (costs tol², no pull). Returns (t, mean cost at t,
    Σ w n nᵀ at t, the matched residuals' sum of squares and number)."""
    from shapely.ops import nearest_points

    shape = surface_shape(surface, gap)
    ends = [surface[0], surface[-1]]
    t = np.array(t0, dtype=float)
    converged = False
    for it in range(iterations + 1):
        H, b, cost, sse, n_in = np.zeros((2, 2)), np.zeros(2), 0.0, 0.0, 0
        for q in Q:
            x = q - t
            c = np.array(nearest_points(shape, Point(x))[0].coords[0])
            d = float(np.hypot(*(x - c)))
            if any(np.hypot(*(c - e)) < 1e-12 and abs(np.hypot(*(x - e)) - d) < 1e-12 for e in ends):
                cost += tol * tol
                continue
            sse, n_in = sse + d * d, n_in + 1
            w = 1.0 if d <= tol else tol / d
            cost += d * d if d <= tol else tol * (2 * d - tol)
            if d >= 1e-12:
                n = (x - c) / d
                H += w * np.outer(n, n)
                b += w * d * n
        cost /= max(len(Q), 1)
        if it == iterations or converged:
            break
        step = np.linalg.solve(H + 1e-3 * len(Q) * np.eye(2), b)
        t = t + step
        converged = bool(np.hypot(*step) < 1e-4)  # then one more pass for the cost at t
    return t, cost, H, sse, n_in


def normal_shift_oracle(t, H, sse, n_in, Q, noise, aperture=0.1, significance=3.0, keep=False):
    """The observed part of a fitted shift: without its component along a line the points Q follow (spread
    across within ``aperture`` of the spread along, plus 2·noise, and at most half of it) or along H's weak eigenvector (eigenvalue
    below ``aperture`` of the other); zero when within ``significance`` standard deviations of zero, the
    residual variance taken at least 2·noise² (two scans' range noise), unless ``keep`` (a confirmed mover)."""
    w, V = np.linalg.eigh(H)
    if w[1] <= 0:
        return np.zeros(2)
    var = max(sse / max(n_in - 2, 1), 2 * noise ** 2)
    cw, cV = np.linalg.eigh(np.cov(Q.T, bias=True))
    across, along = math.sqrt(max(cw[0], 0)), math.sqrt(max(cw[1], 0))
    line = across <= aperture * along + 2 * noise and along >= 2.0 * across  # sensing.ELONGATION
    if not line and w[0] >= aperture * w[1]:
        return np.zeros(2) if not keep and t @ t <= significance ** 2 * var * (1 / w[0] + 1 / w[1]) else t
    e = cV[:, 1] if line else V[:, 0]  # the line's direction, or H's weak one
    t = t - (t @ e) * e
    return np.zeros(2) if not keep and t @ t <= significance ** 2 * var / w[1] else t


class MotionTrackerOracle:
    """The tracker of layer ``tracking`` (docs/planner.md, sensing.track) from its definitions.

    Clusters as :func:`cluster_scan`; each is associated with the nearest track's centroid within
    ``gate``. When both it and the track's surface have at least ``min_points`` points, its shift is
    fitted (:func:`fit_shift_oracle`, at most ``fit_points`` of its points evenly spread) from the
    track's predicted shift and, for a track not yet measured, also from the centroid's displacement
    when that differs by more than tol / 2: the lower cost wins, a tie (within 0.01·tol²) going to the
    smaller shift; a fit whose cost is at most tol² and whose shift is within the gate is a measurement:
    velocity = its observed part (:func:`normal_shift_oracle`) / dt (a track's first measurement as it
    is, later ones smoothed). Without a measurement the track's velocity carries on. Moving =
    faster than the threshold and, under noise, confirmed: its first measurement, or ``confirm`` consecutive
    measurements faster than it (a slower one ends an unconfirmed streak; a confirmed one lasts while the
    track is faster, and its insignificant shifts are kept, not zeroed). Tracks no cluster took are carried forward at their velocity for
    ``coast_steps`` scans.
    """

    def __init__(self, dt, gap, gate, speed_threshold, smoothing=0.5, fit_tolerance=0.05, fit_points=24,
                 min_points=4, coast_steps=0, noise=0.0, confirm=2):
        self.dt, self.gap, self.gate, self.threshold, self.noise = dt, gap, gate, speed_threshold, noise
        self.smoothing, self.tol, self.fit_points, self.min_points = smoothing, fit_tolerance, fit_points, min_points
        self.coast_steps, self.confirm = coast_steps, confirm
        self.tracks = []  # dicts: surface, centroid, velocity, age (measurements), missed (scans unseen), streak

    def update(self, points, beams, n_beams, full_circle) -> TrackResult:
        """Classify one scan and remember its clusters."""
        labels, k = cluster_scan(points, beams, n_beams, self.gap, full_circle)
        surfaces = [points[labels == c] for c in range(k)]
        cent = np.array([s.mean(axis=0) for s in surfaces]).reshape(-1, 2)
        vel, moving, age, streak = np.zeros((k, 2)), np.zeros(k, bool), np.zeros(k, int), np.zeros(k, int)
        used = np.zeros(len(self.tracks), bool)
        for c in range(k):
            if not self.tracks:
                break
            d = np.array([np.hypot(*(cent[c] - t["centroid"])) for t in self.tracks])
            j = int(np.argmin(d))
            if d[j] > self.gate:
                continue
            used[j] = True
            tr, s = self.tracks[j], surfaces[c]
            vel[c], age[c], streak[c] = tr["velocity"], tr["age"], tr["streak"]
            if len(s) < self.min_points or len(tr["surface"]) < self.min_points:
                continue
            nfit = min(len(s), self.fit_points)
            Q = s[[(i * (len(s) - 1)) // (nfit - 1) for i in range(nfit)]]
            pred = tr["velocity"] * self.dt
            fit = fit_shift_oracle(Q, tr["surface"], self.gap, pred, self.tol)
            shift = cent[c] - tr["centroid"]
            if tr["age"] == 0 and np.hypot(*(shift - pred)) > 0.5 * self.tol:
                other = fit_shift_oracle(Q, tr["surface"], self.gap, shift, self.tol)
                tie = 0.01 * self.tol ** 2
                if other[1] + tie < fit[1] or (abs(other[1] - fit[1]) <= tie and np.hypot(*other[0]) < np.hypot(*fit[0])):
                    fit = other
            t, cost, H, sse, n_in = fit
            if cost <= self.tol ** 2 and np.hypot(*t) <= self.gate:
                keep = self.noise > 0 and streak[c] >= self.confirm  # a confirmed mover's shift is not zeroed
                raw = normal_shift_oracle(t, H, sse, n_in, Q, self.noise, keep=keep) / self.dt
                vel[c] = raw if tr["age"] == 0 else self.smoothing * raw + (1 - self.smoothing) * tr["velocity"]
                age[c] += 1
                if np.hypot(*raw) > self.threshold:  # a first measurement is confirmed at once
                    streak[c] = self.confirm if age[c] == 1 else min(streak[c] + 1, self.confirm)
                elif streak[c] < self.confirm:
                    streak[c] = 0
        for c in range(k):
            moving[c] = np.hypot(*vel[c]) > self.threshold
            streak[c] = streak[c] if moving[c] else 0
            moving[c] &= self.noise == 0 or streak[c] >= self.confirm
        new = [{"surface": surfaces[c], "centroid": cent[c], "velocity": vel[c], "age": age[c], "missed": 0,
                "streak": streak[c]}
               for c in range(k)]
        for j, tr in enumerate(self.tracks):
            if not used[j] and tr["missed"] < self.coast_steps:
                step = tr["velocity"] * self.dt
                new.append({**tr, "surface": tr["surface"] + step, "centroid": tr["centroid"] + step,
                            "missed": tr["missed"] + 1})
        self.tracks = new if len(points) else []
        return TrackResult(labels, cent, vel, moving, moving[labels], False, True)


def layer_cost_oracle(u0, u1, f, moving=True, lookahead=True):
    """What the feasibility layer adds for the unit heading (u0, u1) of the record ``f`` (feasibility.Feasibility),
    test by test as the per-heading kernels read before they became one population loop (speed12): PENALTY if a
    moving point (only if ``moving``) comes within its contact distance over the horizon, or the swept step meets a
    near static point, or its end leaves the shrunk bounds; else (if ``lookahead``) the look-ahead term."""
    from vulturenav.planners.metaheuristic import PENALTY

    h, s = f.horizon, f.step
    bad = False
    for k in range(len(f.moving_x) if moving else 0):
        wx, wy = h * (s * u0 - f.moving_dx[k]), h * (s * u1 - f.moving_dy[k])
        ww = wx * wx + wy * wy + 1e-12
        t = (f.moving_x[k] * wx + f.moving_y[k] * wy) / ww
        t = 0.0 if not t > 0.0 else min(t, 1.0)  # a NaN heading: no contact below (contact_sq < |q|^2)
        dx, dy = f.moving_x[k] - t * wx, f.moving_y[k] - t * wy
        bad = bad or dx * dx + dy * dy < f.moving_contact_sq[k]
    for q in range(len(f.near_thresholds)):
        bad = bad or u0 * f.near_columns[0, q] + u1 * f.near_columns[1, q] > f.near_thresholds[q]
    if f.check_bounds:
        x, y = f.x + s * u0, f.y + s * u1
        bad = bad or x < f.x_lo or x > f.x_hi or y < f.y_lo or y > f.y_hi
    if bad:
        return PENALTY
    L = f.lookahead
    if not lookahead or L <= 0.0 or len(f.moving_x) == 0:
        return 0.0
    first = L
    for k in range(len(f.moving_x)):  # the earliest τ >= 0 with |q − τ·w| = contact, w the relative motion a step
        qx, qy = f.moving_x[k], f.moving_y[k]
        wx, wy = s * u0 - f.moving_dx[k], s * u1 - f.moving_dy[k]
        c = qx * qx + qy * qy - f.moving_contact_sq[k]
        a, b = wx * wx + wy * wy, -2.0 * (qx * wx + qy * wy)
        disc = b * b - 4.0 * a * c
        if c <= 0.0:
            t = 0.0
        elif a > 1e-18 and b < 0.0 and disc >= 0.0:
            t = (-b - math.sqrt(disc)) / (2.0 * a)
        else:
            t = math.inf
        first = min(first, t)
    short = 1.0 - first / L
    return f.lookahead_weight * short * short
