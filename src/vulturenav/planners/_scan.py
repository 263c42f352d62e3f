"""Scan helpers shared by the baseline planners: obstacle points, sector distances, free travel.

Everything here works on what a planner may know: the Observation (pose, beams, hit points)
and the Task (bounds, robot radius, sensor). The world's bounds are not seen by the lidar, so
they are turned into virtual wall points here and treated as known walls.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from vulturenav.angles import TWO_PI, wrap_angle
from vulturenav.angles import wrap_angle as wrap  # noqa: F401  (the old name, re-exported)
from vulturenav.core import Observation, Task



@lru_cache(maxsize=1)
def kernels():
    """The compiled scan kernels (planners/_scan_kernels.py), imported on first use (numba is slow to import)."""
    from vulturenav.planners import _scan_kernels

    return _scan_kernels


def unit(angle) -> np.ndarray:
    """Unit vectors of the angles, shape (..., 2)."""
    angle = np.asarray(angle, dtype=float)
    return np.stack((np.cos(angle), np.sin(angle)), axis=-1)


MAX_WALL_POINTS = 20_000  # per side: beyond 2 km of bound within reach the spacing grows (a 1e9 m lidar asked for 82 GB)
                          # away from the robot only: within a quarter of it (500 m) it stays ``spacing`` (review15)


def wall_points(bounds, position: np.ndarray, reach: float, spacing: float = 0.1) -> np.ndarray:
    """Points every ``spacing`` (beyond ``MAX_WALL_POINTS`` a side, coarser far from the robot) on the bounds within ``reach``, (n, 2)."""
    xmin, ymin, xmax, ymax = bounds
    x, y = float(position[0]), float(position[1])
    parts = []
    for fixed, lo, hi, centre, is_x in (
        (xmin, ymin, ymax, y, True),
        (xmax, ymin, ymax, y, True),
        (ymin, xmin, xmax, x, False),
        (ymax, xmin, xmax, x, False),
    ):
        off = abs((x if is_x else y) - fixed)
        if off > reach:
            continue
        half = np.sqrt(reach**2 - off**2)
        a, b = max(lo, centre - half), min(hi, centre + half)
        if b < a:
            continue
        s = _wall_coordinates(a, b, centre, spacing)
        s = s[(s >= lo) & (s <= hi)]
        f = np.full_like(s, fixed)
        parts.append(np.column_stack((f, s)) if is_x else np.column_stack((s, f)))
    return np.concatenate(parts) if parts else np.empty((0, 2))


def _wall_coordinates(a: float, b: float, centre: float, spacing: float) -> np.ndarray:
    """Coordinates along a wall from ``a`` to ``b``, every ``spacing``; beyond MAX_WALL_POINTS of them, every
    ``spacing`` within MAX_WALL_POINTS x spacing / 4 of ``centre`` (the robot's) and MAX_WALL_POINTS / 2 evenly
    beyond (a coarse grid next to the robot left gaps a disc fitted through; review15)."""
    if (b - a) / MAX_WALL_POINTS <= spacing:
        return np.arange(np.floor(a / spacing), np.ceil(b / spacing) + 1) * spacing
    w = MAX_WALL_POINTS * spacing / 4
    fa, fb = max(a, centre - w), min(b, centre + w)
    coarse = (b - a) / (MAX_WALL_POINTS // 2)
    s = np.arange(np.floor(a / coarse), np.ceil(b / coarse) + 1) * coarse
    if fb < fa:
        return s
    fine = np.arange(np.floor(fa / spacing), np.ceil(fb / spacing) + 1) * spacing
    return np.concatenate((s[s < fine[0]], fine, s[s > fine[-1]]))


def obstacle_points(obs: Observation, task: Task, extra: np.ndarray | None = None) -> np.ndarray:
    """The scan's hit points, the nearby bound walls and any ``extra`` (remembered) points."""
    parts = [obs.points, wall_points(task.bounds, obs.position, task.sensor.range)]
    if extra is not None and len(extra):
        parts.append(extra)
    return np.concatenate(parts)


def virtual_scan(obs: Observation, task: Task) -> tuple[np.ndarray, np.ndarray]:
    """The scan with the world's bounds added as walls: (ranges, hit), one entry per beam."""
    u = unit(obs.angles)
    xmin, ymin, xmax, ymax = task.bounds
    lo = np.array([xmin, ymin]) - obs.position
    hi = np.array([xmax, ymax]) - obs.position
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(u > 0, hi / u, np.where(u < 0, lo / u, np.inf))
    wall = np.clip(t.min(axis=1), 0.0, None)
    ranges = np.minimum(obs.ranges, wall)
    hit = obs.hit | (wall <= obs.ranges)
    return ranges, hit & (ranges < task.sensor.range + 1e-9)


def sector_distances(
    points: np.ndarray, position: np.ndarray, heading: float, edges: np.ndarray, far: float
) -> np.ndarray:
    """Nearest point distance in each sector of robot-relative bearing [edges[i], edges[i+1]); ``far`` if empty."""
    out = np.full(len(edges) - 1, float(far))
    if len(points) == 0:
        return out
    d = points - position
    dist = np.hypot(d[:, 0], d[:, 1])
    rel = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - heading)
    idx = np.searchsorted(edges, rel, side="right") - 1
    ok = (idx >= 0) & (idx < len(out)) & (dist < far)
    np.minimum.at(out, idx[ok], dist[ok])
    return out


def free_travel(points: np.ndarray, position: np.ndarray, headings: np.ndarray, radius: float, cap: float) -> np.ndarray:
    """How far a disc of ``radius`` can move straight along each heading before touching a point (capped).

    A point blocks a heading when the disc moving along it would touch the point; a point the
    disc already overlaps blocks only the headings that approach it. Compiled
    (``_scan_kernels.free_travel``: only the headings a point can block are tested against it).
    """
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    if len(points) == 0:
        return np.full(headings.shape, float(cap))
    d = points - position
    wrapped = wrap(headings)
    order = np.argsort(wrapped, kind="stable")
    return kernels().free_travel(np.ascontiguousarray(d[:, 0]), np.ascontiguousarray(d[:, 1]), np.cos(headings),
                                 np.sin(headings), wrapped[order], order, float(radius), float(cap))


def free_heading(
    desired: float, points: np.ndarray, position: np.ndarray, radius: float, need: float, sweep: int = 0, n: int = 120
) -> tuple[bool, float]:
    """The heading nearest to ``desired`` along which a disc can travel ``need``: (found, heading).

    ``sweep`` = 0 searches both ways alternately; +1 / -1 searches counter-clockwise / clockwise only.
    """
    if sweep == 0:
        offsets = np.concatenate(([0.0], np.repeat(np.arange(1, n // 2 + 1), 2) * np.tile([1, -1], n // 2)))
    else:
        offsets = sweep * np.arange(n)
    cand = desired + offsets * (TWO_PI / n)
    ok = free_travel(points, position, cand, radius, need) >= need - 1e-9
    if not ok.any():
        return False, float(wrap_angle(desired))
    return True, float(wrap_angle(cand[np.argmax(ok)]))


class PointMemory:
    """Obstacle points seen before, on a grid; points the current scan sees through are forgotten.

    A small memory (at most ``flat_up_to`` points) is one array of cell keys, every step looks at all of it.
    A larger one is kept in square buckets of ``bucket`` x ``bucket`` cells (a dict from a bucket's key to the
    sorted keys of its cells), so that a step touches only the buckets near the robot: ``update`` those within
    the sensor's range (no farther point can be seen through), ``near`` those a planner asks for (a flat
    memory hands on every point); it is flat again below half of ``flat_up_to``, and while the buckets within the
    sensor's range hold more than ``flat_in_reach`` of the points (a step looks at them anyway, and refiling many
    buckets costs more than one array). Either way the decisions are those of the flat array
    (tests/test_scan_equivalence.py): ``near`` returns the points in the order ``points()`` has them, and the
    cap keeps the ``max_points`` nearest to the robot, in buckets found without measuring the distance to
    every point.
    """

    # decoding a key: column 0 is the high half (an arithmetic shift, all bits kept), column 1 the low 32 bits
    _SHIFT = np.array([32, 0], dtype=np.int64)
    _MASK = np.array([-1, 0xFFFFFFFF], dtype=np.int64)
    _OFFSET = 1 << 30  # added to a cell's (i, j) so that both halves of a key are >= 0
    #: slack (m) on a bucket's distance bounds: covers the rounding of np.hypot on a cell centre's offset
    _BOUND_SLACK = 1e-6

    def __init__(self, cell: float = 0.1, max_points: int = 20000, bucket: int = 32, flat_up_to: int = 4096,
                 flat_in_reach: float = 0.5) -> None:
        if bucket < 1 or bucket & (bucket - 1):
            raise ValueError(f"bucket: {bucket} is not a power of 2")
        self.cell = cell
        self.max_points = max_points
        self.bucket = bucket
        self.flat_up_to = flat_up_to  # measured: a step over 4096 points flat costs about what the buckets cost
        # flat also while a step's buckets (those within the sensor's range) hold more than this share of the points,
        # bucketed again below half of it: buckets only pay when a step touches few of them (a 10 km lidar of 10,000
        # beams refiled some 10,000 buckets a step: 150 ms against 5 ms flat; review14)
        self.flat_in_reach = flat_in_reach
        self._bucket_shift = bucket.bit_length() - 1
        # flat: every key, sorted (after a cut to max_points: by distance from there, ties by key); None = bucketed
        self._flat: np.ndarray | None = np.empty(0, dtype=np.int64)
        self._decoded = (None, None)  # (the flat keys array, its points): update and the planner both ask for them
        self._buckets: dict[int, np.ndarray] = {}  # bucket key -> sorted cell keys, never empty
        # every stored bucket has a slot: its key and its number of points, read by the cap; emptied slots are reused
        self._slot: dict[int, int] = {}
        self._free_slots: list[int] = []
        self._slot_keys = np.zeros(64, dtype=np.int64)
        self._slot_counts = np.zeros(64, dtype=np.int64)
        self._count = 0
        # bucketed: where the last update cut the memory down to max_points from: points() and near() are then in
        # order of distance from there (ties: by key), as the flat array has them until the next update
        self._trimmed_at: np.ndarray | None = None
        self._beams = (None, None, 0.0)  # (sensor, its relative beam angles, the beam step)

    def __len__(self) -> int:
        """How many points are remembered."""
        return len(self._flat) if self._flat is not None else self._count

    @property
    def keys(self) -> np.ndarray:
        """The cell keys of every remembered point, in the order of ``points()`` (O(points))."""
        if self._flat is not None:
            return self._flat.copy()
        keys = np.sort(np.concatenate(list(self._buckets.values()))) if self._buckets else np.empty(0, np.int64)
        return self._in_memory_order(keys, self._decode(keys))[0]

    def points(self) -> np.ndarray:
        """Every remembered point (cell centres), shape (n, 2), by key (after a cut to max_points: see ``keys``); O(n)."""
        if self._flat is not None:
            return self._flat_points().copy()
        return self._decode(self.keys)

    def near(self, position: np.ndarray, radius: float) -> np.ndarray:
        """The remembered points with np.hypot(*(p - position)) < radius, shape (n, 2), in the order of ``points()``.

        A flat (small) memory hands on all its points instead: as cheap as filtering them, and a caller that must
        not see the farther ones filters them itself, as dwa does.
        """
        if self._flat is not None:
            return self.points()
        keys = self._gather(position, radius)
        if len(keys) == 0:
            return np.empty((0, 2))
        keys.sort()
        pts = self._decode(keys)
        inside = np.hypot(*(pts - position).T) < radius
        return self._in_memory_order(keys[inside], pts[inside])[1]

    def update(self, obs: Observation, task: Task) -> None:
        """Forget points the beams passed through, then add the current hit points; keep at most max_points."""
        if self._flat is not None:
            self._update_flat(obs, task)
            if len(self._flat) > self.flat_up_to and self._in_reach_share(obs, task) < self.flat_in_reach / 2:
                flat, self._flat, self._decoded = self._flat, None, (None, None)  # to buckets
                self._store(np.sort(flat))
                self._count = len(flat)
        else:
            looked = self._update_buckets(obs, task)
            if self._count < self.flat_up_to // 2 or looked > self.flat_in_reach * self._count:  # flat again
                self._flat, self._buckets, self._slot, self._free_slots = self.keys, {}, {}, []
                self._slot_counts[:] = 0
                self._trimmed_at = None

    def _in_reach_share(self, obs: Observation, task: Task) -> float:
        """The share of a flat memory's points in the buckets a bucketed update would look at (those that may hold
        a point within the sensor's range: the measure that sends a bucketed memory back to flat)."""
        if self.flat_in_reach > 2:  # never flat for this reason: nothing to measure
            return 0.0
        box = self._bucket_box(obs.position, task.sensor.range)
        if box is None or not len(self._flat):
            return 1.0
        s, keys = self._bucket_shift, self._flat
        bi, bj = keys >> (32 + s), (keys & 0xFFFFFFFF) >> s
        inside = (bi >= box[0]) & (bi <= box[1]) & (bj >= box[2]) & (bj <= box[3])
        return np.count_nonzero(inside) / len(keys)

    def _update_flat(self, obs: Observation, task: Task) -> None:
        """update() of a flat memory: every point looked at."""
        kept = self._flat
        if len(kept):
            # the keys of the remembered points are the stored keys themselves (decoding and re-encoding a key
            # gives it back), so only the seen-through ones are dropped; sort + dedupe is what np.unique does
            kept = kept[~self._seen_through(self._flat_points(), obs, task)]
        keys = np.concatenate((kept, self._key(obs.points)))
        keys.sort()
        if len(keys) > 1:
            first = np.empty(len(keys), dtype=bool)
            first[0] = True
            np.not_equal(keys[1:], keys[:-1], out=first[1:])
            keys = keys[first]
        self._trimmed_at = None
        if len(keys) > self.max_points:  # keep the points nearest to the robot
            d = np.hypot(*(self._decode(keys) - obs.position).T)
            keys = keys[np.argsort(d, kind="stable")[: self.max_points]]
            self._trimmed_at = np.array(obs.position, dtype=float)  # the order kept if the memory is bucketed now
        self._flat = keys

    def _flat_points(self) -> np.ndarray:
        """The flat memory's points, decoded once per keys array (replaced by update, never edited); read-only."""
        keys, pts = self._decoded
        if keys is not self._flat:
            keys = self._flat
            pts = self._decode(keys)
            self._decoded = (keys, pts)
        return pts

    def _update_buckets(self, obs: Observation, task: Task) -> int:
        """update() of a bucketed memory: only the buckets within the sensor's range (and of the new hits) looked at;
        returns how many remembered points those buckets held."""
        new = self._key(obs.points)
        # only points nearer than the sensor's range can be seen through (_seen_through's limit); the new hits
        # normally lie in those buckets too, any that do not are looked at with them
        touched = [b for b in set(self._bucket_keys(obs.position, task.sensor.range)) | set(self._bucket_of(new).tolist())
                   if b in self._buckets]
        old = np.concatenate([self._buckets[b] for b in touched]) if touched else np.empty(0, np.int64)
        gone = self._seen_through(self._decode(old), obs, task) if len(old) else np.zeros(0, bool)
        keys = np.concatenate((old[~gone], new))
        n_kept = len(keys) - len(new)
        order = np.argsort(keys, kind="stable")  # a remembered key before the same key seen again
        keys = keys[order]
        first = np.ones(len(keys), dtype=bool)
        np.not_equal(keys[1:], keys[:-1], out=first[1:])
        novel = keys[first & (order >= n_kept)]  # keys not remembered before (or forgotten just now and seen again)
        keys = keys[first]
        changed = np.unique(self._bucket_of(np.concatenate((old[gone], novel))))
        if len(changed):  # refile the buckets that lost or gained a point; the others stay as they are
            for b in changed.tolist():
                if b in self._buckets:
                    self._take(b)
            self._store(keys[np.isin(self._bucket_of(keys), changed)])
            for b in changed.tolist():
                if b not in self._buckets and b in self._slot:  # emptied
                    self._free_slots.append(self._slot.pop(b))
        self._count += len(keys) - len(old)
        self._trimmed_at = None
        if self._count > self.max_points:
            self._trim(np.array(obs.position, dtype=float))
        return len(old)

    def _store(self, keys: np.ndarray) -> None:
        """File sorted, distinct cell keys (of buckets not in the dict) into their buckets."""
        if len(keys) == 0:
            return
        b = self._bucket_of(keys)
        order = np.argsort(b, kind="stable")  # within a bucket the keys stay sorted
        b, keys = b[order], keys[order]
        cuts = np.flatnonzero(b[1:] != b[:-1]) + 1
        for bk, part in zip(b[np.concatenate(([0], cuts))].tolist(), np.split(keys, cuts)):
            self._put(bk, part)

    def _take(self, bk: int) -> np.ndarray:
        """Remove bucket ``bk`` and return its keys."""
        self._slot_counts[self._slot[bk]] = 0
        return self._buckets.pop(bk)

    def _put(self, bk: int, part: np.ndarray) -> None:
        """Store the sorted keys ``part`` (not empty) as bucket ``bk``."""
        slot = self._slot.get(bk)
        if slot is None and self._free_slots:
            slot = self._slot[bk] = self._free_slots.pop()
            self._slot_keys[slot] = bk
        elif slot is None:
            slot = self._slot[bk] = len(self._slot)
            if slot == len(self._slot_keys):
                self._slot_keys = np.concatenate((self._slot_keys, np.zeros_like(self._slot_keys)))
                self._slot_counts = np.concatenate((self._slot_counts, np.zeros_like(self._slot_counts)))
            self._slot_keys[slot] = bk
        self._slot_counts[slot] = len(part)
        self._buckets[bk] = part

    def _trim(self, position: np.ndarray) -> None:
        """Keep the max_points points nearest to ``position`` (ties: the lower keys), as a stable argsort would.

        Each bucket's cells lie within [lo, hi] of ``position``: buckets are taken farthest lo first until they hold
        as many points as must go, the least lo among them is T, and every point farther than T is in a bucket whose
        hi >= T: only those buckets' points are measured and ranked.
        """
        excess = self._count - self.max_points
        filled = np.flatnonzero(self._slot_counts[:len(self._slot) + len(self._free_slots)])
        bkeys, counts = self._slot_keys[filled], self._slot_counts[filled]
        lo, hi = self._bucket_bounds(bkeys, position)
        order = np.argsort(-lo, kind="stable")
        enough = int(np.searchsorted(np.cumsum(counts[order]), excess))  # the first prefix holding excess points
        threshold = lo[order[enough]]
        candidates = bkeys[hi >= threshold]
        keys = np.concatenate([self._buckets[b] for b in candidates.tolist()])
        d = np.hypot(*(self._decode(keys) - position).T)
        drop = keys[np.lexsort((keys, d))[len(keys) - excess:]]
        drop.sort()
        for b in candidates.tolist():
            part = self._take(b)
            part = part[~np.isin(part, drop, assume_unique=True)]
            if len(part):
                self._put(b, part)
            else:
                self._free_slots.append(self._slot.pop(b))
        self._count -= excess
        self._trimmed_at = position

    def _in_memory_order(self, keys: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sorted ``keys`` and their points, reordered by distance from where the last update trimmed, if it did."""
        if self._trimmed_at is None or len(keys) < 2:
            return keys, pts
        order = np.lexsort((keys, np.hypot(*(pts - self._trimmed_at).T)))
        return keys[order], pts[order]

    def _bucket_of(self, keys: np.ndarray) -> np.ndarray:
        """The bucket keys of cell keys: (i >> shift) << 32 | (j >> shift)."""
        s = self._bucket_shift
        return ((keys >> (32 + s)) << 32) | ((keys & 0xFFFFFFFF) >> s)

    def _bucket_bounds(self, bkeys: np.ndarray, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Least and greatest distance from ``position`` to the cell centres of each bucket, widened by the slack."""
        size, cell = self.bucket, float(self.cell)
        corner = np.column_stack((bkeys >> 32, bkeys & 0xFFFFFFFF)) * size - self._OFFSET  # the first cell's (i, j)
        near_side = corner * cell - position  # offsets of the bucket's first and last cell centres
        far_side = (corner + (size - 1)) * cell - position
        gap = np.maximum(np.maximum(near_side, -far_side), 0.0)
        span = np.maximum(np.abs(near_side), np.abs(far_side))
        return np.hypot(*gap.T) - self._BOUND_SLACK, np.hypot(*span.T) + self._BOUND_SLACK

    def _bucket_box(self, position: np.ndarray, radius: float) -> tuple[int, int, int, int] | None:
        """The bucket indices (i from, i to, j from, j to) whose cells may lie within ``radius`` of ``position``; None
        when the box is not finite or leaves the keys' range (every bucket may)."""
        x, y = float(position[0]), float(position[1])
        lo_i, hi_i = (x - radius) / self.cell, (x + radius) / self.cell
        lo_j, hi_j = (y - radius) / self.cell, (y + radius) / self.cell
        s, off = self._bucket_shift, self._OFFSET
        if not all(math.isfinite(v) and abs(v) < off for v in (lo_i, hi_i, lo_j, hi_j)):
            return None
        return ((math.floor(lo_i) - 1 + off) >> s, (math.ceil(hi_i) + 1 + off) >> s,
                (math.floor(lo_j) - 1 + off) >> s, (math.ceil(hi_j) + 1 + off) >> s)

    def _bucket_keys(self, position: np.ndarray, radius: float) -> list[int]:
        """Keys of the stored buckets that may hold a cell centre within ``radius`` of ``position``."""
        if not self._buckets:
            return []
        box = self._bucket_box(position, radius)
        if box is not None:
            bi0, bi1, bj0, bj1 = box
            if (bi1 - bi0 + 1) * (bj1 - bj0 + 1) <= len(self._buckets):
                return [b for bi in range(bi0, bi1 + 1) for bj in range(bj0, bj1 + 1)
                        if (b := (bi << 32) | bj) in self._buckets]
        return list(self._buckets)  # the box covers more buckets than there are: look at each (near filters)

    def _gather(self, position: np.ndarray, radius: float) -> np.ndarray:
        """The cell keys of the buckets near ``position`` (a superset of those within ``radius``), unsorted."""
        parts = [self._buckets[b] for b in self._bucket_keys(position, radius)]
        return np.concatenate(parts) if parts else np.empty(0, np.int64)

    def _decode(self, keys: np.ndarray) -> np.ndarray:
        """The cell centres of ``keys``, shape (n, 2)."""
        # int64 * float converts exactly as .astype(float) does
        return (((keys[:, None] >> self._SHIFT) & self._MASK) - self._OFFSET) * float(self.cell)

    def _key(self, pts: np.ndarray) -> np.ndarray:
        """Integer keys of the grid cells containing ``pts``; a point more than 2^30 cells from (0, 0) on an axis
        (107,374 km at 0.1 m) has no key and is not remembered (its key wrapped round: a wall 429,497 km away was
        remembered 2 m from the robot)."""
        ij = np.round(pts / self.cell)
        fits = (np.abs(ij) < self._OFFSET).all(axis=1)  # also False for NaN
        if not fits.all():
            ij = ij[fits]
        ij = ij.astype(np.int64) + self._OFFSET
        return (ij[:, 0] << 32) | ij[:, 1]

    def _seen_through(self, pts: np.ndarray, obs: Observation, task: Task) -> np.ndarray:
        """Mask of points lying in front of where a current beam ended (so no longer there)."""
        sensor = task.sensor
        cached, beams, step = self._beams
        if cached is not sensor:  # SensorSpec is frozen: its beams are computed once
            beams = sensor.relative_angles
            step = beams[1] - beams[0] if len(beams) >= 2 else 0.0
            self._beams = (sensor, beams, step)
        n = len(beams)
        if n < 2:
            return np.zeros(len(pts), bool)
        d = pts - obs.position
        dist = np.hypot(d[:, 0], d[:, 1])
        rel = np.arctan2(d[:, 1], d[:, 0])
        rel -= obs.heading
        wrap_angle(rel, out=rel)
        if sensor.fov_deg >= 360:
            off = rel - beams[0]
            idx = np.rint(wrap_angle(off, out=off) / step).astype(int)
            idx %= n  # in [0, n): no range check, no clipping
            gap = beams[idx] - rel
            valid = np.abs(wrap_angle(gap, out=gap)) < step
        else:
            idx = np.rint((rel - beams[0]) / step).astype(int)
            inside = (idx >= 0) & (idx < n)
            np.clip(idx, 0, n - 1, out=idx)
            gap = beams[idx] - rel
            valid = inside & (np.abs(wrap_angle(gap, out=gap)) < step)
        # dist < r - 2 cell and dist < range  <=>  dist < min(r - 2 cell, range), taken per beam
        limit = np.minimum(obs.ranges - 2 * self.cell, sensor.range, dtype=np.float64)
        return valid & (dist < limit[idx])

