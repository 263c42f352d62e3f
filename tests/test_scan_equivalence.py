"""planners/_scan.py's faster PointMemory and free_travel against the straightforward
versions they replaced: the same bits on random scans (full circle and partial field of view, noise,
memory overflow) and on whole episodes. The compiled free_travel computes a point's "along" as
c*x + s*y where the reference's BLAS product may use a fused multiply-add: it agrees within 1e-12."""

from __future__ import annotations

import numpy as np
import pytest

from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.planners import _scan, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate


class RefMemory:
    """PointMemory as first written: decode, filter, re-encode and np.unique every step."""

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
        pts = self.points()
        return pts[np.hypot(*(pts - position).T) < radius]

    def __len__(self):
        return len(self.keys)

    def points(self):
        ix = (self.keys >> 32) - (1 << 30)
        iy = (self.keys & 0xFFFFFFFF) - (1 << 30)
        return np.column_stack((ix, iy)).astype(float) * self.cell

    def key(self, pts):
        ij = np.round(pts / self.cell).astype(np.int64) + (1 << 30)
        return (ij[:, 0] << 32) | ij[:, 1]

    def seen_through(self, pts, obs, task):
        d = pts - obs.position
        dist = np.hypot(d[:, 0], d[:, 1])
        rel = _scan.wrap(np.arctan2(d[:, 1], d[:, 0]) - obs.heading)
        beams = task.sensor.relative_angles
        if len(beams) < 2:
            return np.zeros(len(pts), bool)
        step = beams[1] - beams[0]
        if task.sensor.fov_deg >= 360:
            idx = np.round(_scan.wrap(rel - beams[0]) / step).astype(int) % len(beams)
        else:
            idx = np.round((rel - beams[0]) / step).astype(int)
        ci = np.clip(idx, 0, len(beams) - 1)
        valid = (idx >= 0) & (idx < len(beams)) & (np.abs(_scan.wrap(beams[ci] - rel)) < step)
        return valid & (dist < obs.ranges[ci] - 2 * self.cell) & (dist < task.sensor.range)


def ref_free_travel(points, position, headings, radius, cap):
    """free_travel as first written: every (heading, point) pair's reach."""
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    out = np.full(headings.shape, float(cap))
    if len(points) == 0:
        return out
    d = points - position
    d = d[(d[:, 0] ** 2 + d[:, 1] ** 2) < (cap + radius) ** 2]
    if len(d) == 0:
        return out
    u = _scan.unit(headings)
    along = u @ d.T
    across = u[:, 0:1] * d[None, :, 1] - u[:, 1:2] * d[None, :, 0]
    inside = (np.abs(across) < radius) & (along > 0)
    reach = np.maximum(along - np.sqrt(np.clip(radius**2 - across**2, 0.0, None)), 0.0)
    return np.clip(np.where(inside, reach, np.inf).min(axis=1), 0.0, cap)


def assert_same(a, b):
    """Equal arrays of the same dtype and shape."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, (a.dtype, b.dtype, a.shape, b.shape)
    np.testing.assert_array_equal(a, b)


def assert_close(a, b, atol=1e-12):
    """Arrays of the same dtype and shape, equal within ``atol``."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, (a.dtype, b.dtype, a.shape, b.shape)
    np.testing.assert_allclose(a, b, rtol=0, atol=atol)


def task_with(sensor: SensorSpec) -> Task:
    return Task(start=np.zeros(2), heading=0.0, target=np.array([9.0, 0.0]), target_tolerance=0.5, robot_radius=0.3,
                speed=1.0, dt=0.5, max_turn_rate=None, bounds=(-20.0, -20.0, 20.0, 20.0), sensor=sensor, max_steps=10)


def random_observations(seed: int, sensor: SensorSpec, steps: int, noise: float):
    """A robot wandering among random blobs; scans with stray hits and range noise."""
    rng = np.random.default_rng(seed)
    blobs = rng.uniform(-8, 8, (6, 2))
    p, heading = rng.uniform(-3, 3, 2), float(rng.uniform(-np.pi, np.pi))
    for t in range(steps):
        angles = heading + sensor.relative_angles
        to = blobs - p
        bearing = np.arctan2(to[:, 1], to[:, 0])
        ranges = np.full(sensor.beams, sensor.range)
        for b, dist in zip(bearing, np.hypot(to[:, 0], to[:, 1])):
            near = np.abs(_scan.wrap(angles - b)) < 0.6 / max(dist, 0.6)
            ranges[near] = np.minimum(ranges[near], dist - 0.3)
        ranges = np.clip(ranges + rng.normal(0.0, noise + 1e-12, sensor.beams), 0.05, sensor.range)
        hit = (ranges < sensor.range) | (rng.random(sensor.beams) < 0.02)
        yield Observation(step=t, t=0.5 * t, position=p.copy(), heading=heading, angles=angles, ranges=ranges,
                          hit=hit, target=np.array([9.0, 0.0]))
        p = p + rng.uniform(-0.4, 0.4, 2)
        heading = float(_scan.wrap(heading + rng.uniform(-0.5, 0.5)))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("fov, beams, max_points", [(360.0, 180, 20000), (360.0, 90, 40), (180.0, 61, 20000),
                                                     (120.0, 2, 30), (360.0, 1, 20000)])
def test_point_memory_matches_the_reference(seed, fov, beams, max_points):
    sensor = SensorSpec(range=6.0, fov_deg=fov, beams=beams)
    task = task_with(sensor)
    mem, ref = _scan.PointMemory(max_points=max_points), RefMemory(max_points=max_points)
    for obs in random_observations(seed, sensor, 40, 0.05 if seed % 2 else 0.0):
        if len(ref.keys):
            pts = ref.points()
            assert_same(mem._seen_through(pts, obs, task), ref.seen_through(pts, obs, task))
        mem.update(obs, task)
        ref.update(obs, task)
        assert_same(mem.keys, ref.keys)
        assert_same(mem.points(), ref.points())
        assert_same(mem.points(), ref.points())  # the decoded points are reused, not shared
        mem.points()[:] = np.nan
        assert_same(mem.points(), ref.points())


@pytest.mark.parametrize("seed", range(6))
def test_free_travel_matches_the_reference(seed):
    rng = np.random.default_rng(seed)
    for _ in range(30):
        m = int(rng.integers(0, 300))
        pts = rng.uniform(-4, 4, (m, 2))
        pts[: m // 10] = rng.uniform(-0.4, 0.4, (m // 10, 2))  # some inside the disc
        pos = rng.uniform(-1, 1, 2)
        headings = rng.uniform(-np.pi, np.pi, int(rng.integers(1, 130)))
        radius, cap = float(rng.uniform(0.1, 0.6)), float(rng.uniform(0.3, 6.0))
        free = _scan.free_travel(pts, pos, headings, radius, cap)
        assert_close(free, ref_free_travel(pts, pos, headings, radius, cap))
        h = float(rng.uniform(-np.pi, np.pi))
        assert_close(_scan.free_travel(pts, pos, h, radius, cap), ref_free_travel(pts, pos, h, radius, cap))
        wide = headings * 7.0  # headings far outside [-pi, pi) block as their wrapped angles do
        assert_close(_scan.free_travel(pts, pos, wide, radius, cap), ref_free_travel(pts, pos, wide, radius, cap))


@pytest.mark.parametrize("planner", ["dwa", "tangentbug"])
def test_episodes_match_the_reference(planner, monkeypatch):
    import vulturenav.planners.dwa as dwa_mod
    import vulturenav.planners.tangentbug as tb_mod

    scenario = load_scenario("paper-map3")
    fast = simulate(scenario, make_planner(planner, {}), seed=1, max_steps=150)
    for mod in (dwa_mod, tb_mod):
        monkeypatch.setattr(mod, "PointMemory", RefMemory)
        monkeypatch.setattr(mod, "free_travel", ref_free_travel)
    monkeypatch.setattr(_scan, "free_travel", ref_free_travel)  # free_heading's
    slow = simulate(scenario, make_planner(planner, {}), seed=1, max_steps=150)
    assert_close(fast.poses, slow.poses, atol=1e-9)
    assert_same(fast.commands, slow.commands)
    assert fast.outcome == slow.outcome
