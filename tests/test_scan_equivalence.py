"""planners/_scan.py's faster PointMemory and free_travel against the straightforward
versions they replaced: the same bits on random scans (full circle and partial field of view, noise,
memory overflow), the points near the robot as the whole memory has them, and whole episodes (the
planners handed every remembered point, as before PointMemory.near). The compiled free_travel computes a point's "along" as
c*x + s*y where the reference's BLAS product may use a fused multiply-add: it agrees within 1e-12."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.planners import _scan, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

from oracles import PointMemoryOracle as RefMemory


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


def assert_near(got, everything, at, radius):
    """``got`` (PointMemory.near) is every point within ``radius`` of ``at`` in the memory's order: exactly those, or
    (a flat memory) all of them."""
    want = everything[np.hypot(*(everything - at).T) < radius]
    assert_same(got[np.hypot(*(got - at).T) < radius], want)
    if len(got) != len(want):
        assert_same(got, everything)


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


@pytest.mark.parametrize("flat_up_to, flat_in_reach", [(0, math.inf), (40, math.inf), (4096, 0.5), (0, 0.5)])
# bucketed, both in turn, flat, flat or bucketed by the share within reach
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("fov, beams, max_points", [(360.0, 180, 20000), (360.0, 90, 40), (180.0, 61, 20000),
                                                     (120.0, 2, 30), (360.0, 1, 20000)])
def test_point_memory_matches_the_reference(seed, fov, beams, max_points, flat_up_to, flat_in_reach):
    sensor = SensorSpec(range=6.0, fov_deg=fov, beams=beams)
    task = task_with(sensor)
    mem = _scan.PointMemory(max_points=max_points, flat_up_to=flat_up_to, flat_in_reach=flat_in_reach)
    ref = RefMemory(max_points=max_points)
    for obs in random_observations(seed, sensor, 40, 0.05 if seed % 2 else 0.0):
        if len(ref.keys):
            pts = ref.points()
            assert_same(mem._seen_through(pts, obs, task), ref.seen_through(pts, obs, task))
        mem.update(obs, task)
        ref.update(obs, task)
        assert_same(mem.keys, ref.keys)
        assert len(mem) == len(ref.keys)
        assert_same(mem.points(), ref.points())
        assert_same(mem.points(), ref.points())  # the decoded points are reused, not shared
        assert_near(mem.near(obs.position, 3.0), ref.points(), obs.position, 3.0)
        mem.points()[:] = np.nan
        assert_same(mem.points(), ref.points())


@pytest.mark.parametrize("bucket", [1, 4, 32])
@pytest.mark.parametrize("seed", range(3))
def test_points_near_are_those_of_the_whole_memory_in_its_order(seed, bucket):  # bucketed from the first point
    sensor = SensorSpec(range=6.0, fov_deg=360.0, beams=90)
    task = task_with(sensor)
    rng = np.random.default_rng(seed)
    mem, ref = _scan.PointMemory(max_points=60, bucket=bucket, flat_up_to=0, flat_in_reach=math.inf), RefMemory(max_points=60)  # the cap cuts most steps
    for obs in random_observations(seed, sensor, 40, 0.05):
        mem.update(obs, task)
        ref.update(obs, task)
        assert len(mem) == len(ref.keys)
        everything = ref.points()
        for radius in (*rng.uniform(0.2, 12.0, 3), 1e9):  # 1e9: more buckets in the box than stored
            at = obs.position + rng.normal(0.0, 2.0, 2)
            assert_near(mem.near(at, radius), everything, at, radius)
            assert len(mem.near(at, radius)) == np.count_nonzero(np.hypot(*(everything - at).T) < radius)  # bucketed


def test_the_cap_keeps_the_nearest_points_along_a_long_walk():
    """A walk of 60 m leaves a trail of points across many buckets; the far end of it is cut, as the reference cuts."""
    sensor = SensorSpec(range=3.0, fov_deg=360.0, beams=120)
    task = task_with(sensor)
    mem, ref = _scan.PointMemory(max_points=300, bucket=8, flat_up_to=0, flat_in_reach=math.inf), RefMemory(max_points=300)
    angles = sensor.relative_angles
    for t in range(120):
        x = 0.5 * t
        ranges = np.where(np.sin(angles) > 0.4, 1.2 / np.maximum(np.sin(angles), 1e-9), sensor.range)  # a wall y = 1.2
        ranges = np.minimum(ranges, sensor.range)
        obs = Observation(step=t, t=0.5 * t, position=np.array([x, 0.0]), heading=0.0, angles=angles, ranges=ranges,
                          hit=ranges < sensor.range, target=np.array([99.0, 0.0]))
        mem.update(obs, task)
        ref.update(obs, task)
        assert_same(mem.keys, ref.keys)
    assert len(mem) == 300 and mem.points()[:, 0].min() > 20.0  # the start of the trail is forgotten


def test_a_bucket_size_must_be_a_power_of_two():
    with pytest.raises(ValueError, match="bucket"):
        _scan.PointMemory(bucket=24)


# where the memory may go wrong: bucket borders (negative too), next to the keys' limit of 2^30 cells, beyond it
REGIONS = {"origin": 0.0, "border": -32.0, "far": -(2.0**30 - 40), "beyond": 2.0**30 - 3}  # in cells


@st.composite
def memory_walks(draw):
    """A sensor, a memory's configuration and a short walk of scans on a half-cell lattice (ties in distance)."""
    cell = draw(st.sampled_from([0.1, 1.0, 1e-3, 250.0]))
    fov = draw(st.sampled_from([360.0, 120.0]))
    sensor = SensorSpec(range=draw(st.sampled_from([3.0, 12.0])) * max(cell, 0.1) * 10, fov_deg=fov,
                        beams=draw(st.sampled_from([1, 2, 4, 8, 24])))
    base = REGIONS[draw(st.sampled_from(list(REGIONS)))] * cell
    walk = []
    for _ in range(draw(st.integers(1, 8))):
        ij = draw(st.tuples(st.integers(-80, 80), st.integers(-80, 80)))
        position = base + np.array(ij, dtype=float) * cell / 2
        heading = draw(st.sampled_from([0.0, 0.5 * np.pi, 1.0, -2.5]))
        reach = draw(st.lists(st.sampled_from([0, 3, 10, 11, 31]) | st.integers(0, 40), min_size=sensor.beams,
                              max_size=sensor.beams))  # few values: points at equal distances
        ranges = np.minimum(np.array(reach, dtype=float) * sensor.range / 30, sensor.range)  # 31 and above: no hit
        walk.append(Observation(step=len(walk), t=0.5 * len(walk), position=position, heading=heading,
                                angles=heading + sensor.relative_angles, ranges=ranges, hit=ranges < sensor.range,
                                target=np.zeros(2)))
    config = {"cell": cell, "max_points": draw(st.integers(1, 60)), "bucket": draw(st.sampled_from([1, 2, 4, 32])),
              "flat_up_to": draw(st.sampled_from([0, 3, 16, 4096])), "flat_in_reach": draw(st.sampled_from([math.inf, 0.5, 0.1]))}
    radius = draw((st.integers(0, 8) | st.integers(0, 400)).map(lambda k: k * cell / 2)
                  | st.floats(0.0, 3.0).map(lambda f: f * sensor.range))
    return sensor, config, walk, radius


@settings(max_examples=300, deadline=None)
@given(memory_walks())
def test_the_memory_flat_or_bucketed_is_the_plain_reference_property(case):
    """Any configuration (bucket sizes, switching flat <-> bucketed, the cap with ties, tiny and huge cells, near the
    keys' limit and beyond it): the keys, points and near() of the plain reference (tests/oracles.py), step by step."""
    sensor, config, walk, radius = case
    task = task_with(sensor)
    mem, ref = _scan.PointMemory(**config), RefMemory(cell=config["cell"], max_points=config["max_points"])
    for obs in walk:
        mem.update(obs, task)
        ref.update(obs, task)
        assert_same(mem.keys, ref.keys)
        assert_same(mem.points(), ref.points())
        assert len(mem) == len(ref)
        edges = [p + radius * np.array(u) * 0.999 for p in ref.points()[:1] for u in ((1, 0), (-1, 0), (0, 1), (0, -1))]
        for at in (obs.position, obs.position + radius / 2, obs.position + np.array([0.5, -1.5]) * config["cell"],
                   *edges):  # edges: a remembered point just inside the disc's left, right, bottom and top
            assert_near(mem.near(at, radius), ref.points(), at, radius)
    assert np.all(np.abs(ref.points()) < 2**30 * config["cell"])  # beyond the keys' limit nothing is remembered


def test_a_memory_within_the_sensors_reach_stays_flat_and_one_beyond_it_is_bucketed():
    """Buckets pay only when a step touches few of them: with most points within the sensor's range (a 10 km lidar of
    10,000 beams refiled some 10,000 buckets a step, 150 ms against 5 ms flat) the memory stays one array."""
    sensor = SensorSpec(range=6.0, fov_deg=360.0, beams=90)
    task = task_with(sensor)
    angles = sensor.relative_angles

    def scans(step_m):  # a wavy wall 2.5-3.5 m round the robot, other cells each step; the robot step_m on a step
        for k in range(12):
            ranges = 3.0 + 0.5 * np.sin(7 * angles + k)
            yield Observation(step=k, t=0.5 * k, position=np.array([step_m * k, 0.0]), heading=0.0, angles=angles,
                              ranges=ranges, hit=np.ones(len(angles), bool), target=np.zeros(2))

    near, far = _scan.PointMemory(flat_up_to=100), _scan.PointMemory(flat_up_to=100)
    for obs in scans(0.0):
        near.update(obs, task)
    for obs in scans(20.0):
        far.update(obs, task)
    assert len(near) > 100 and near._flat is not None  # every point within range: one array
    assert len(far) > 100 and far._flat is None  # the points left behind out of range: buckets


def test_a_memory_does_not_switch_between_flat_and_buckets_every_step():
    """The share that sends a flat memory to buckets is the one that sends it back (the points in the buckets an
    update looks at): measured by distance instead, 60 % of the points in the box's corners outside the range sent
    the memory to buckets and back on every step, refiling them all each time."""
    sensor = SensorSpec(range=5.0, fov_deg=360.0, beams=36)
    task = task_with(sensor)
    grid = np.stack(np.meshgrid(np.arange(-50, 51), np.arange(-50, 51)), axis=-1).reshape(-1, 2) * 0.1
    corner = grid[np.hypot(*grid.T) > 5.1]  # the box's corners: beyond the range, in the buckets an update looks at
    far = grid[:len(corner) // 2] + 300.0
    pts = np.concatenate((corner, far))
    origin = np.array([-1000.0, -1000.0])  # remembered from far away: nothing there is seen through
    d = pts - origin
    mem = _scan.PointMemory(flat_up_to=100, bucket=8)
    mem.update(Observation(step=0, t=0.0, position=origin, heading=0.0, angles=np.arctan2(d[:, 1], d[:, 0]),
                           ranges=np.hypot(d[:, 0], d[:, 1]), hit=np.ones(len(d), bool), target=np.zeros(2)), task)
    flat = []
    for k in range(6):
        mem.update(Observation(step=k + 1, t=0.5 * k, position=np.zeros(2), heading=0.0, angles=sensor.relative_angles,
                               ranges=np.full(36, 5.0), hit=np.zeros(36, bool), target=np.zeros(2)), task)
        flat.append(mem._flat is not None)
    assert len(mem) == len(pts) and flat == [flat[0]] * 6


def test_a_point_beyond_the_keys_limit_is_not_remembered_next_to_the_robot():
    """A hit 429,497 km west (2^32 cells of 0.1 m and 2 m): its key wrapped round to a cell 2 m from the robot, a
    phantom obstacle for dwa and tangentbug (1e9 m lidars and worlds are valid scenarios). Not remembered now."""
    sensor = SensorSpec(range=1e9, fov_deg=360.0, beams=8)
    task = task_with(sensor)
    ranges = np.full(8, 1e9)
    ranges[0] = 2**32 * 0.1 + 2.0  # beam 0 looks west
    obs = Observation(step=0, t=0.0, position=np.zeros(2), heading=0.0, angles=sensor.relative_angles, ranges=ranges,
                      hit=ranges < 1e9, target=np.zeros(2))
    assert obs.points[0, 0] < -4e8
    for flat_up_to in (4096, 0):
        mem = _scan.PointMemory(flat_up_to=flat_up_to)
        mem.update(obs, task)
        assert len(mem) == 0 and len(mem.near(np.zeros(2), 10.0)) == 0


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


def narrow_view(name: str, fov: float) -> object:
    """A built-in scenario with its lidar's field of view narrowed to ``fov`` degrees (more is remembered than seen)."""
    data = load_scenario(name).model_dump(mode="json")
    data["sensor"]["fov_deg"] = fov
    return load_scenario(data)


@pytest.mark.parametrize("planner", ["dwa", "tangentbug"])
@pytest.mark.parametrize("scene, steps", [("paper-map3", 150), ("narrow-map3", 250)])
def test_episodes_match_the_reference(planner, scene, steps, monkeypatch):
    import vulturenav.planners.dwa as dwa_mod
    import vulturenav.planners.tangentbug as tb_mod

    scenario = narrow_view("paper-map3", 120.0) if scene == "narrow-map3" else load_scenario(scene)
    for mod in (dwa_mod, tb_mod):  # bucketed from the first point (a memory this small is otherwise flat)
        monkeypatch.setattr(mod, "PointMemory", functools.partial(_scan.PointMemory, flat_up_to=0, bucket=8,
                                                                flat_in_reach=math.inf))
    fast = simulate(scenario, make_planner(planner, {}), seed=1, max_steps=steps)
    for mod in (dwa_mod, tb_mod):
        monkeypatch.setattr(mod, "PointMemory", RefMemory)
        monkeypatch.setattr(mod, "free_travel", ref_free_travel)
    monkeypatch.setattr(_scan, "free_travel", ref_free_travel)  # free_heading's
    slow = simulate(scenario, make_planner(planner, {}), seed=1, max_steps=steps)
    assert_close(fast.poses, slow.poses, atol=1e-9)
    assert_same(fast.commands, slow.commands)
    assert fast.outcome == slow.outcome


def test_tangentbug_follows_a_remembered_point_beyond_its_reach_as_before(monkeypatch):
    """Boundary following with nothing within reach steers by the nearest remembered point, however far (as before)."""
    import vulturenav.planners.tangentbug as tb_mod

    sensor = SensorSpec(range=5.0, fov_deg=360.0, beams=72)
    task = Task(start=np.zeros(2), heading=0.0, target=np.array([0.0, 30.0]), target_tolerance=0.5, robot_radius=0.3,
                speed=1.0, dt=0.5, max_turn_rate=None, bounds=(-50.0, -50.0, 50.0, 50.0), sensor=sensor, max_steps=10)
    angles = sensor.relative_angles
    seen = np.where(np.abs(angles) < 0.3, 4.5, sensor.range)  # a wall piece 4.5 m east of the start
    views = [(np.zeros(2), seen)] + [(np.array([-8.0 - 0.5 * k, 0.0]), np.full(72, sensor.range)) for k in range(3)]

    def commands(bucketed=False):
        planner = make_planner("tangentbug", {})
        planner.reset(task)
        if bucketed:  # a flat memory hands on every point: only a bucketed one leaves the far point out
            planner.memory = _scan.PointMemory(flat_up_to=0, flat_in_reach=math.inf)
        out = []
        for t, (p, ranges) in enumerate(views):
            obs = Observation(step=t, t=0.5 * t, position=p, heading=0.0, angles=angles, ranges=ranges,
                              hit=ranges < sensor.range, target=task.target)
            if t == 1:
                planner.mode, planner.side = "follow", 1  # following, out of sight of everything it remembers
                planner.d_followed = -np.inf  # and never leaving
            out.append(planner.plan(obs))
        far = np.hypot(*(planner.memory.points() - views[1][0]).T)
        assert len(far) and far.min() > planner.point_reach  # out of reach from the first following step on
        return [(c.heading, c.speed, c.info["mode"]) for c in out]

    looked = []
    every_point = tb_mod.TangentBugPlanner.every_point
    monkeypatch.setattr(tb_mod.TangentBugPlanner, "every_point", lambda self, obs: looked.append(1) or every_point(self, obs))
    now = commands(bucketed=True)
    assert looked  # the rule that looks beyond reach was taken
    monkeypatch.setattr(tb_mod, "PointMemory", RefMemory)  # every point handed on, as before near()
    assert now == commands()
    assert [mode for _, _, mode in now[1:]] == ["follow"] * 3
