"""The compiled sensing phase (planners/_sense_kernels.py) against the numpy one: the same bits.

Hit points, the tracker (history grid, clusters, velocities), the static memory (add, query, clear)
and carving on random inputs; then whole episodes with either engine."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vulturenav.planners import make_planner
from vulturenav.planners._memory import StaticMemory, carve
from vulturenav.planners.metaheuristic import MetaheuristicPlanner
from vulturenav.planners.tracking import Tracker
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

pytest.importorskip("numba")
from vulturenav.planners import _sense_kernels as K


def assert_same(a, b, what=""):
    """Equal arrays of the same dtype and shape."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, (what, a.dtype, b.dtype, a.shape, b.shape)
    np.testing.assert_array_equal(a, b, err_msg=what)


def beam_angles(nb: int, heading: float, fov_deg: float) -> np.ndarray:
    """World-frame beam angles as the lidar spreads them (a full circle, or the field of view)."""
    if fov_deg >= 360.0:
        return heading + np.arange(nb) * (2 * np.pi / nb)
    half = np.radians(fov_deg) / 2
    return heading + np.linspace(-half, half, nb)


def random_scans(seed: int, nb: int, steps: int, noise: float, fov_deg: float):
    """A few objects (runs of beams) drifting in range and bearing, plus stray hits; in beam order."""
    rng = np.random.default_rng(seed)
    n_obj = int(rng.integers(1, 6))
    start = rng.integers(0, nb, n_obj)
    width = rng.integers(1, 20, n_obj)
    r0, dr = rng.uniform(1.0, 8.0, n_obj), rng.uniform(-0.6, 0.6, n_obj)
    db = rng.integers(-3, 4, n_obj)
    p, heading = rng.uniform(-5, 5, 2), float(rng.uniform(-np.pi, np.pi))
    for t in range(steps):
        hit = rng.random(nb) < 0.03
        ranges = np.where(hit, rng.uniform(0.5, 9.0, nb), 10.0)
        for o in range(n_obj):
            idx = (start[o] + db[o] * t + np.arange(width[o])) % nb
            hit[idx] = True
            ranges[idx] = np.clip(r0[o] + dr[o] * t + rng.normal(0.0, noise + 1e-9, len(idx)), 0.3, 9.9)
        angles = beam_angles(nb, heading, fov_deg)
        beams = np.flatnonzero(hit)
        a, r = angles[beams], ranges[beams]
        pts = np.column_stack((p[0] + r * np.cos(a), p[1] + r * np.sin(a)))
        yield p.copy(), angles, ranges, hit, beams, pts
        p = p + rng.uniform(-0.3, 0.3, 2)
        heading += float(rng.uniform(-0.2, 0.2))


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.integers(1, 400), fov=st.sampled_from([360.0, 180.0, 90.0]))
def test_hit_points_are_the_numpy_ones(seed, nb, fov):
    for p, angles, ranges, hit, beams, pts in random_scans(seed, nb, 3, 0.05, fov):
        b, q = K.hit_points(hit, angles, ranges, p[0], p[1])
        assert_same(b, beams, "beams")
        assert_same(q, pts, "points")


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.sampled_from([8, 90, 180, 360]), noise=st.sampled_from([0.0, 0.05, 0.3]),
       full=st.booleans(), gate=st.sampled_from([0.5, 1.5, 5.0]), threshold=st.sampled_from([0.0, 0.25, 1.0]))
def test_tracker_engines_identical(seed, nb, noise, full, gate, threshold):
    kw = {"dt": 0.5, "gap": max(0.6, 4 * noise), "history_cell": max(0.15, 1.5 * noise), "gate": gate,
          "speed_threshold": threshold, "pad": 1.0}
    slow = Tracker((-20, -20, 20, 20), **kw)
    fast = Tracker((-20, -20, 20, 20), **kw, compiled=True)
    for t, (_, _, _, _, beams, pts) in enumerate(random_scans(seed, nb, 12, noise, 360.0 if full else 180.0)):
        if t % 5 == 4:  # an empty scan now and then
            beams, pts = beams[:0], pts[:0]
        a = slow.update(pts, beams, nb, full)
        b = fast.update(pts, beams, nb, full)
        for name in ("labels", "centroids", "velocity", "moving", "point_moving"):
            assert_same(getattr(b, name), getattr(a, name), f"step {t}: {name}")
        for name in ("prev_c", "prev_v"):
            assert_same(getattr(fast, name), getattr(slow, name), f"step {t}: {name}")
        assert_same(fast.history.grid, slow.history.grid, "grid")
        assert_same(fast.history.hit, slow.history.hit, "hit")


def test_tracker_engines_identical_on_moving_bodies_and_across_the_seam():
    trackers = [Tracker((-30, -30, 30, 30), dt=0.5, gap=0.6, history_cell=0.15, gate=1.5, speed_threshold=0.25,
                        compiled=c) for c in (False, True)]
    wall = np.column_stack((np.full(30, 4.0), np.linspace(-3, 3, 30)))
    rng = np.random.default_rng(0)
    y = 5.0
    for k in range(8):
        ang = rng.uniform(-0.3, 0.3) + np.linspace(2.2, 4.0, 12)
        disc = np.array([-4.0 + 0.5 * k, 0.0]) + 0.8 * np.column_stack((np.cos(ang), np.sin(ang)))
        # a short segment moving along y at a varying speed: its velocity's x is exactly 0
        y += 0.7 + 0.1 * (k % 3)
        seg = np.column_stack((np.full(5, -10.0), y + 0.1 * np.arange(5)))
        pts = np.concatenate((np.sort(wall[rng.permutation(30)[:25]], axis=0), seg, disc))
        beams = np.concatenate((np.arange(25), 60 + np.arange(5), 168 + np.arange(12)))  # the disc ends on the last beam
        pts[-1] = pts[0] + 0.1  # and its last point is next to the first: one cluster across the seam
        a, b = (tr.update(pts, beams, 180, full_circle=True) for tr in trackers)
        for name in ("labels", "centroids", "velocity", "moving", "point_moving"):
            assert_same(getattr(b, name), getattr(a, name), f"step {k}: {name}")
    assert b.labels[0] == b.labels[-1] and b.point_moving[25:30].all() and b.point_moving[30:-1].all()
    assert b.velocity[b.labels[25], 0] == 0.0


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), cell=st.sampled_from([0.05, 0.1, 0.3, 1.0]), recent=st.integers(0, 4),
       n=st.integers(0, 120))
def test_memory_engines_identical(seed, cell, recent, n):
    rng = np.random.default_rng(seed)
    bounds = (-10.0, -5.0, 10.0, 15.0)
    slow = StaticMemory(bounds, cell, pad=1.0, recent=recent)
    fast = StaticMemory(bounds, cell, pad=1.0, recent=recent, compiled=True)
    for step in range(8):
        pts = rng.uniform(-12, 17, (int(rng.integers(0, n + 1)), 2))  # some beyond the bounds: clipped
        pts[: len(pts) // 3] = np.round(pts[: len(pts) // 3], 1)  # several points per cell
        for mem in (slow, fast):
            mem.add(pts, step)
        for name in ("count", "last", "sx", "sy", "occ"):
            assert_same(getattr(fast, name), getattr(slow, name), f"step {step}: {name}")
        assert fast.version == slow.version
        assert not fast._visited.any()
        for _ in range(3):
            c, radius = rng.uniform(-12, 17, 2), float(rng.uniform(0.0, 8.0))
            (p, k), (q, j) = slow.query(c, radius, step), fast.query(c, radius, step)
            assert_same(q, p, "points")
            assert_same(j, k, "cells")
        if len(k):
            cut = k[rng.random(len(k)) < 0.3]
            slow.clear(cut)
            fast.clear(cut)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.integers(2, 400), fov=st.sampled_from([360.0, 270.0, 120.0]),
       m=st.integers(0, 80), margin=st.sampled_from([0.0, 0.2, 0.35]))
def test_carve_engines_identical(seed, nb, fov, m, margin):
    rng = np.random.default_rng(seed)
    p, max_range = rng.uniform(-5, 5, 2), 10.0
    angles = beam_angles(nb, float(rng.uniform(-4, 4)), fov)
    ranges = np.where(rng.random(nb) < 0.5, max_range, rng.uniform(0.0, max_range, nb))
    pts = p + rng.uniform(-11, 11, (m, 2))
    pts[: m // 4] = p  # at the robot: arctan2(0, 0)
    # between the last beam and the next (the first, in a full circle), and on beams
    j = np.arange(m // 4, m // 2)
    bearing = angles[-1] + rng.uniform(0, 2 * np.pi / nb, len(j)) if fov >= 360 else angles[rng.integers(0, nb, len(j))]
    pts[j] = p + rng.uniform(0, 11, (len(j), 1)) * np.column_stack((np.cos(bearing), np.sin(bearing)))
    full = fov >= 360.0
    a = carve(pts, p, angles, ranges, max_range, margin, full)
    b = carve(pts, p, angles, ranges, max_range, margin, full, compiled=True)
    for name, x, y in zip(("mask", "offsets", "distances"), a, b):
        assert_same(y, x, name)
    # what _sense keeps of them, in one compiled call
    cut, rel, dist = a
    cells = rng.permutation(10 * m + 1)[:m].astype(np.intp)
    reach = float(rng.uniform(0.5, 12.0))
    keep = (dist < reach) & ~cut
    got = K.carve_keep(pts, cells, pts - p, np.arctan2(rel[:, 1], rel[:, 0]), angles[0], angles[-1], ranges,
                       max_range, margin, full, reach)
    for name, x, y in zip(("cut cells", "points", "offsets", "rho2"),
                          (cells[cut], pts[keep], rel[keep], dist[keep] * dist[keep]), got):
        assert_same(y, x, name)


def with_sensor(name: str, **kw):
    sc = load_scenario(name)
    return sc.model_copy(update={"sensor": sc.sensor.model_copy(update=kw)})


@pytest.mark.parametrize("scene, sensor", [
    ("paper-map3", {}), ("paper-dynamic-obstacles", {}), ("paper-map2", {"noise_std": 0.05}),
    ("paper-dynamic-obstacles", {"noise_std": 0.05}), ("paper-dynamic-target", {"fov_deg": 180.0, "noise_std": 0.05}),
    ("paper-map4", {"fov_deg": 120.0})])
def test_engines_give_the_same_episode_with_sensor_variants(scene, sensor):
    sc = with_sensor(scene, **sensor)
    a = simulate(sc, make_planner("avoa", {"engine": "numpy"}), seed=2)
    b = simulate(sc, make_planner("avoa", {"engine": "numba"}), seed=2)
    assert a.outcome == b.outcome
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.commands, b.commands)


def test_the_compiled_planner_senses_through_the_kernels():
    planner = make_planner("avoa", {"engine": "numba"})
    simulate(load_scenario("paper-map3"), planner, seed=0)
    assert isinstance(planner, MetaheuristicPlanner) and planner.compiled
    assert planner.memory._kernels is K and planner.tracker._kernels is K
    numpy_planner = make_planner("avoa", {"engine": "numpy"})
    simulate(load_scenario("paper-map3"), numpy_planner, seed=0)
    assert numpy_planner.memory._kernels is None and numpy_planner.tracker._kernels is None
