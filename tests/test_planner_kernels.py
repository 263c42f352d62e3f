"""The planner's compiled kernels against the readable oracles of tests/oracles.py.

Hit points, the tracker, the static memory and carving (sensing.py), Eq. 5 with the feasibility
test (cost.py, feasibility.py), and AVOA with a compiled objective against AVOA with a Python one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracles import MemoryOracle, MotionTrackerOracle, TrackerOracle, carve_oracle, eq5_contenders_oracle, eq5_oracle
from vulturenav.optim import minimize
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic import PENALTY, MetaheuristicPlanner
from vulturenav.planners.metaheuristic import feasibility as feas
from vulturenav.planners.metaheuristic.sensing import (Percept, Sensing, StaticMemory, Tracker, TrackState, carve,
                                                       hit_points, pack_state, unpack_state)
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate
from vulturenav.world import World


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


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.integers(1, 400), fov=st.sampled_from([360.0, 180.0]))
def test_hit_points_are_the_beams_end_points(seed, nb, fov):
    for p, angles, ranges, hit, beams, pts in random_scans(seed, nb, 2, 0.05, fov):
        b, q = hit_points(hit, angles, ranges, p[0], p[1], 0.0, np.zeros(0), np.zeros(0), np.zeros(0))
        np.testing.assert_array_equal(b, beams)
        np.testing.assert_allclose(q, pts, rtol=0, atol=1e-12)
        heading = float(angles[0])  # the cached cos/sin of the beams' angles to the heading (the lidar's way)
        rel = angles - heading
        b, q = hit_points(hit, heading + rel, ranges, p[0], p[1], heading, rel, np.cos(rel), np.sin(rel))
        np.testing.assert_array_equal(b, beams)
        np.testing.assert_allclose(q, pts, rtol=0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.sampled_from([8, 90, 180, 360]), noise=st.sampled_from([0.0, 0.05, 0.3]),
       full=st.booleans(), gate=st.sampled_from([0.5, 1.5, 5.0]), threshold=st.sampled_from([0.0, 0.25, 1.0]),
       associate=st.booleans())
def test_tracker_kernel_matches_the_oracle(seed, nb, noise, full, gate, threshold, associate):
    kw = {"dt": 0.5, "gap": max(0.6, 4 * noise), "gate": gate, "speed_threshold": threshold}
    tracker = Tracker((-20, -20, 20, 20), history_cell=max(0.15, 1.5 * noise), pad=1.0, associate=associate,
                      fit_tolerance=max(0.05, 3 * noise), coast_steps=2, noise=noise, **kw)
    if associate:  # layer tracking: shifts fitted to the previous surfaces
        oracle = MotionTrackerOracle(fit_tolerance=max(0.05, 3 * noise), coast_steps=2, noise=noise, **kw)
    else:  # the paper's persistence test
        oracle = TrackerOracle((-20, -20, 20, 20), history_cell=max(0.15, 1.5 * noise), pad=1.0, associate=False, **kw)
    last = None
    for t, (_, _, _, _, beams, pts) in enumerate(random_scans(seed, nb, 10, noise, 360.0 if full else 180.0)):
        if t % 5 == 4:  # an empty scan now and then
            beams, pts = beams[:0], pts[:0]
        if t % 5 == 2 and last is not None:  # the previous scan again, exactly: every point seen before
            beams, pts = last
        last = beams, pts
        same_as_oracle(oracle.update(pts, beams, nb, full), tracker.update(pts, beams, nb, full), t)


def same_as_oracle(want, got, t):
    """The tracker's answer is the oracle's: the clusters when one may move, else only that nothing moves."""
    np.testing.assert_array_equal(got.point_moving, want.point_moving, err_msg=f"step {t}")
    if not want.any_candidate:  # every cluster persistent: the kernel stops early, without centroids
        assert not got.moving.any()
        return
    np.testing.assert_array_equal(got.labels, want.labels, err_msg=f"step {t}")
    np.testing.assert_allclose(got.centroids, want.centroids, atol=1e-9)
    np.testing.assert_allclose(got.velocity, want.velocity, atol=1e-7)
    np.testing.assert_array_equal(got.moving, want.moving)


def test_tracker_early_exits_match_the_oracle():
    """The paper's test: a static scan repeated exactly (every point seen), then with only persistent clusters,
    then a mover again."""
    kw = {"dt": 0.5, "gap": 0.6, "history_cell": 0.15, "gate": 1.5, "speed_threshold": 0.25, "pad": 1.0,
          "associate": False}
    oracle, tracker = TrackerOracle((-20, -20, 20, 20), **kw), Tracker((-20, -20, 20, 20), **kw)
    wall = np.column_stack((np.full(20, 4.0), np.linspace(-2.0, 2.0, 20)))  # beams 0..19
    post = np.column_stack((np.full(6, -3.0), np.linspace(1.0, 2.0, 6)))  # beams 100..105
    beams = np.concatenate((np.arange(20), 100 + np.arange(6)))
    both = np.concatenate((wall, post))
    longer = np.concatenate((wall, [[4.0, 2.45]], post))  # one new point beyond the wall's end: 20/21 seen
    disc = np.array([[0.0, -6.0], [0.2, -6.1], [0.4, -6.0]])
    scans = [(both, beams), (both, beams), (longer, np.concatenate((np.arange(21), 100 + np.arange(6)))),
             (np.concatenate((both, disc)), np.concatenate((beams, 150 + np.arange(3)))),
             (np.concatenate((both, disc + [1.0, 0.0])), np.concatenate((beams, 150 + np.arange(3))))]
    outcomes = []
    for t, (pts, b) in enumerate(scans):
        want = oracle.update(pts, b, 180, True)
        same_as_oracle(want, tracker.update(pts, b, 180, True), t)
        outcomes.append((want.all_seen, want.any_candidate, bool(want.point_moving.any())))
    assert outcomes[1] == (True, False, False) and outcomes[2] == (False, False, False)  # ALL_SEEN, NO_CANDIDATE
    assert outcomes[4] == (False, True, True)  # the disc moved 1 m in one step


def test_tracker_tells_moving_bodies_and_joins_a_cluster_across_the_seam():
    tracker = Tracker((-30, -30, 30, 30), dt=0.5, gap=0.6, history_cell=0.15, gate=1.5, speed_threshold=0.25)
    wall = np.column_stack((np.full(30, 4.0), np.linspace(-3, 3, 30)))
    rng = np.random.default_rng(0)
    y = 5.0
    for k in range(8):
        ang = rng.uniform(-0.3, 0.3) + np.linspace(2.2, 4.0, 12)
        disc = np.array([-4.0 + 0.5 * k, 0.0]) + 0.8 * np.column_stack((np.cos(ang), np.sin(ang)))
        y += 0.3 + 0.1 * (k % 3)  # a short segment (along y) moving across itself: its velocity's y is exactly 0
        seg = np.column_stack((np.full(5, y - 15.0), 5.0 + 0.1 * np.arange(5)))
        pts = np.concatenate((np.sort(wall[rng.permutation(30)[:25]], axis=0), seg, disc))
        beams = np.concatenate((np.arange(25), 60 + np.arange(5), 168 + np.arange(12)))
        pts[-1] = pts[0] + 0.1  # the disc's last point next to the first: one cluster across the seam
        b = tracker.update(pts, beams, 180, full_circle=True)
    assert b.labels[0] == b.labels[-1] and b.point_moving[25:30].all() and b.point_moving[30:-1].all()
    assert b.velocity[b.labels[25], 1] == 0.0  # motion along a straight surface is not observed (aperture)


@pytest.mark.parametrize(("n", "k"), [(0, 0), (1, 1), (7, 3), (40, 12)])
def test_a_packed_track_state_unpacks_to_the_same_arrays_bit_for_bit(n, k):
    """pack_state / unpack_state (the TrackState as sense_tracked passes it on): the same values and dtypes."""
    rng = np.random.default_rng(n + k)
    start = np.sort(rng.integers(0, n + 1, k + 1)).astype(np.intp)
    state = TrackState(rng.normal(size=(n, 2)) * 1e3, start, rng.normal(size=(k, 2)), rng.normal(size=(k, 2)) / 3,
                       rng.integers(0, 10**9, k).astype(np.intp), rng.integers(0, 20, k).astype(np.intp),
                       rng.integers(0, 3, k).astype(np.intp))
    back = TrackState(*unpack_state(pack_state(*state)))
    for name, want, got in zip(TrackState._fields, state, back):
        assert got.dtype == want.dtype and got.shape == want.shape, name
        np.testing.assert_array_equal(got, want, err_msg=name)
    tracker = Tracker((-5, -5, 5, 5), dt=0.1, gap=0.6, history_cell=0.15, gate=1.5, speed_threshold=0.25)
    tracker.state = state  # Tracker.state reads and writes the packed array
    assert all(np.array_equal(a, b) for a, b in zip(tracker.state, state))
    for field, short in (("start", start[:-1]), ("age", state.age[:-1]), ("velocity", state.velocity[:0])):
        if k or field == "start":  # a track state of mismatched lengths was packed reading past an array's end
            with pytest.raises(ValueError, match="pack_state"):
                tracker.state = state._replace(**{field: short})


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), cell=st.sampled_from([0.05, 0.1, 0.3, 1.0]), recent=st.integers(0, 4),
       n=st.integers(0, 120))
def test_memory_kernels_match_the_oracle(seed, cell, recent, n):
    rng = np.random.default_rng(seed)
    bounds = (-10.0, -5.0, 10.0, 15.0)
    oracle, memory = MemoryOracle(bounds, cell, pad=1.0, recent=recent), StaticMemory(bounds, cell, pad=1.0, recent=recent)
    for step in range(6):
        pts = rng.uniform(-12, 17, (int(rng.integers(0, n + 1)), 2))  # some beyond the bounds: clipped
        pts[: len(pts) // 3] = np.round(pts[: len(pts) // 3], 1)  # several points per cell
        oracle.add(pts, step)
        memory.add(pts, step)
        assert not memory.grid.visited.any()
        for _ in range(3):
            c, radius = rng.uniform(-12, 17, 2), float(rng.uniform(0.0, 8.0))
            (p, k), (q, j) = oracle.query(c, radius, step), memory.query(c, radius, step)
            np.testing.assert_array_equal(j, k)
            np.testing.assert_allclose(q, p, rtol=1e-12)
        if len(k):
            cut = k[rng.random(len(k)) < 0.3]
            oracle.clear(cut)
            memory.clear(cut)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31), fov=st.sampled_from([360.0, 120.0]), noise=st.sampled_from([0.0, 0.05]))
def test_the_planners_memory_path_matches_the_oracle(seed, fov, noise):
    """Sensing._remembered_points: add the scan's static points -> query within reach -> carve -> clear the carved
    cells (remember_query_carve)."""
    scen = load_scenario("paper-dynamic-obstacles").model_dump(mode="json", by_alias=True)
    scen["sensor"] = {**scen["sensor"], "fov_deg": fov, "noise_std": noise}
    task = World(load_scenario(scen), seed=0).task()
    reach = 3.0
    sensing = Sensing(task, 0.2, memory=True, tracking=True, keep_memory=True, reach=reach, horizon=2)
    oracle = MemoryOracle(task.bounds, 0.2, pad=1.0)
    max_range, margin, full = task.sensor.range, sensing.carve_margin, fov >= 360.0
    centre = np.array([(task.bounds[0] + task.bounds[2]) / 2, (task.bounds[1] + task.bounds[3]) / 2])
    for step, (p, angles, ranges, hit, _, pts) in enumerate(random_scans(seed, 90, 8, noise, fov)):
        p, pts = p + centre, pts + centre  # the scan around the middle of the map
        ranges = np.minimum(ranges * (max_range / 10.0), max_range)  # the sensor's range
        obs = type("Obs", (), {"position": p, "step": step, "angles": angles, "ranges": ranges, "hit": hit})()
        seen = pts[rng_keep(seed, step, len(pts))]
        oracle.add(seen, step)
        static, rel, rho2 = sensing._remembered_points(obs, seen)
        mem, cells = oracle.query(p, reach, step)
        cut = carve_oracle(mem, p, angles, ranges, max_range, margin, full)
        oracle.clear(cells[cut])
        dist = np.hypot(*(mem - p).T).reshape(-1)
        keep = ~cut & (dist < reach)
        np.testing.assert_allclose(static, mem[keep].reshape(-1, 2), rtol=1e-12, err_msg=f"step {step}")
        np.testing.assert_allclose(rel, (mem[keep] - p).reshape(-1, 2), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(rho2, dist[keep] ** 2, rtol=1e-9)
        got, _ = sensing.memory.query(p, 1e3, step)  # the whole memory after the clear
        np.testing.assert_allclose(got, oracle.query(p, 1e3, step)[0], rtol=1e-12)


def rng_keep(seed: int, step: int, n: int) -> np.ndarray:
    """Most of a scan's points (a random subset), as static."""
    return np.random.default_rng([seed, step]).random(n) < 0.8


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), nb=st.integers(2, 400), fov=st.sampled_from([360.0, 270.0, 120.0]),
       m=st.integers(0, 80), margin=st.sampled_from([0.0, 0.2, 0.35]))
def test_carve_kernel_matches_the_oracle(seed, nb, fov, m, margin):
    rng = np.random.default_rng(seed)
    p, max_range = rng.uniform(-5, 5, 2), 10.0
    angles = beam_angles(nb, float(rng.uniform(-4, 4)), fov)
    ranges = np.where(rng.random(nb) < 0.5, max_range, rng.uniform(0.0, max_range, nb))
    pts = p + rng.uniform(-11, 11, (m, 2))
    full = fov >= 360.0
    mask, rel, dist = carve(pts, p, angles, ranges, max_range, margin, full)
    np.testing.assert_array_equal(mask, carve_oracle(pts, p, angles, ranges, max_range, margin, full))
    np.testing.assert_allclose(dist, np.hypot(*(pts - p).T).reshape(-1), rtol=1e-12)


def planner_at(preset: str = "default", **options) -> MetaheuristicPlanner:
    """An avoa planner reset for paper-dynamic-obstacles."""
    planner = make_planner("avoa", {"preset": preset, **options})
    planner.reset(World(load_scenario("paper-dynamic-obstacles"), seed=0).task())
    return planner


@pytest.mark.parametrize("seed", range(12))
def test_population_cost_matches_the_eq5_oracle(seed):
    rng = np.random.default_rng(seed)
    feasible = seed % 4 != 3
    planner = planner_at(("default", "paper")[seed % 2], heading_term=("turn", "bearing")[seed // 2 % 2],
                         feasibility=feasible)
    xmin, ymin, xmax, ymax = planner.task.bounds
    near_bounds = seed % 3 == 0
    p = np.array([xmin + 0.8, rng.uniform(ymin + 1, ymax - 1)]) if near_bounds else rng.uniform(0, 20, 2)
    static = p + rng.uniform(-2.5, 2.5, (int(rng.integers(0, 40)), 2))
    moving = p + rng.uniform(-3, 3, (int(rng.integers(0, 4)), 2))
    velocity = rng.uniform(-1, 1, (len(moving), 2))
    goal = p + rng.uniform(-20, 20, 2)
    heading = float(rng.uniform(-np.pi, np.pi))
    obs = type("Obs", (), {"heading": heading, "position": p})()
    rel = static - p
    fun = planner.cost_function(obs, goal, Percept(static, rel, (rel * rel).sum(axis=1), moving, velocity, static),
                                near_bounds)
    o = planner.options
    X = rng.uniform(-6, 6, (200, 1))
    costs = fun(X)
    ref_heading = heading if o.heading_term == "turn" else math.atan2(*(goal - p)[::-1])
    for x, c in zip(X[:, 0], costs):
        theta = x + fun.context.search_origin
        ref, ok = eq5_oracle(theta, p, goal, ref_heading, static, moving, velocity, dt=planner.task.dt,
                             step=planner.step_len, r=planner.r, margin=planner.margin,
                             alpha=(o.alpha1, o.alpha2, planner.alpha3), cap=o.clearance_cap, horizon=planner.horizon,
                             bounds=planner.task.bounds if near_bounds else None, feasibility=feasible,
                             lookahead=planner.lookahead, lookahead_weight=planner.lookahead_weight)
        assert (c >= PENALTY) == (not ok)
        assert c - (0 if ok else PENALTY) == pytest.approx(ref, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_the_population_test_is_the_per_heading_test_bit_for_bit(seed):
    """feasibility.add_layer_costs over a population (as cost.population_cost calls it) adds to each heading what
    step_cost of that heading alone returns, bit for bit; infeasible and static_infeasible agree with it."""
    rng = np.random.default_rng(100 + seed)
    p = rng.uniform(-3, 3, 2)
    k, m = (0, 3, 5, 2)[seed], (6, 0, 8, 3)[seed]
    mx, my = rng.uniform(-1.5, 1.5, (2, k))
    mdx, mdy = rng.uniform(-0.1, 0.1, (2, k))
    near = rng.uniform(-0.3, 0.3, (2, m))
    K = np.hypot(*near) * rng.uniform(0.85, 1.0, m)  # each near point forbids a cone of headings
    f = feas.Feasibility(True, near, K, mx, my, mdx, mdy, np.full(k, 0.3 ** 2),
                         10.0, 0.2, float(p[0]), float(p[1]), seed != 1, -3.1, -3.1, 3.1, 3.1, 40.0, 0.2)
    th = rng.uniform(-np.pi, np.pi, 300)
    U = np.column_stack((np.cos(th), np.sin(th)))
    base = rng.uniform(0, 5, len(th))
    out = base.copy()
    feas.add_layer_costs.py_func(U, f, out, True, True)
    one = np.array([feas.step_cost(u0, u1, f) for u0, u1 in U])
    assert (out == base + one).all()
    bad = np.array([feas.infeasible(u0, u1, f) for u0, u1 in U])
    static = np.array([feas.static_infeasible(u0, u1, f) for u0, u1 in U])
    assert ((one >= PENALTY) == bad).all() and (bad | ~static).all() and 0 < bad.sum() < len(th)
    if k == 0:
        assert (static == bad).all()


@pytest.mark.parametrize(("seed", "noise"), [(0, 0.0), (1, 0.0), (2, 0.02), (3, 0.05)])
def test_the_shift_fits_box_search_is_the_full_scan_bit_for_bit(seed, noise):
    """sensing._nearest_in_boxes (runs of points passed over by their bounding boxes) returns what the full
    scan of every point and segment returns, on scans' surfaces (rounded to a grid in some: ties)."""
    from oracles import nearest_on_polyline_scan
    from vulturenav.planners.metaheuristic.sensing import _nearest_in_boxes, _polyline_boxes

    rng = np.random.default_rng(seed)
    for step, (*_, pts) in enumerate(random_scans(seed, 360, 12, noise, 360.0)):
        P = np.round(pts, 1) if step % 3 == 0 else pts
        if len(P) < 2:
            continue
        a = int(rng.integers(0, len(P) - 1))
        boxes = _polyline_boxes(P, a, len(P))
        for k in rng.integers(a, len(P), 20):
            q = P[k] + rng.normal(0.0, float(rng.choice([0.0, 0.03, 0.4, 4.0])), 2)
            hint = int(rng.integers(a, len(P)))
            got = _nearest_in_boxes(float(q[0]), float(q[1]), P, a, len(P), 0.36, boxes, hint)
            assert got == nearest_on_polyline_scan(float(q[0]), float(q[1]), P, a, len(P), 0.36)


@pytest.mark.parametrize("seed", range(6))
def test_clusters_grouped_run_by_run_are_the_stable_grouping_and_their_means_the_same_floats(seed):
    """sensing._group_by_cluster (counted and copied run by run, the means summed over the grouped points) gives
    the stable grouping by label and, bit for bit, the means of sensing._centroids (summed in beam order), with
    and without the seam joining the last run to cluster 0."""
    from vulturenav.planners.metaheuristic.sensing import _centroids, _group_by_cluster, _linked_labels

    rng = np.random.default_rng(seed)
    for _ in range(20):
        n = int(rng.integers(1, 300))
        pts = rng.normal(0.0, 3.0, (n, 2)) * rng.choice([1.0, 1e-3, 1e3])
        beams = np.cumsum(rng.choice([1, 1, 1, 1, 2], n))
        link = np.full(n, float(rng.choice([0.5, 2.0, 8.0])))
        labels, k = _linked_labels(pts, beams, bool(rng.random() < 0.5), link)
        grouped, start, cent = _group_by_cluster(pts, labels, k)
        order = np.argsort(labels, kind="stable")
        np.testing.assert_array_equal(grouped, pts[order])
        np.testing.assert_array_equal(start, np.concatenate(([0], np.cumsum(np.bincount(labels, minlength=k)))))
        np.testing.assert_array_equal(cent, _centroids(pts, labels, k))


@pytest.mark.parametrize("seed", range(8))
def test_eq5_reads_only_the_points_that_can_be_nearest_and_finds_the_same_minimum(seed):
    """cost.contenders drops the columns that are never the nearest point (the oracle's triangle inequality)
    and leaves the minimum over the columns the same float for every heading."""
    from vulturenav.planners.metaheuristic.cost import columns

    rng = np.random.default_rng(seed)
    s = (0.05, 0.5, 1.0, 3.0)[seed % 4]
    d = rng.uniform(-3, 3, (int(rng.integers(1, 300)), 2))
    if seed % 3 == 0:  # ties and duplicates: the same point twice, and two at the same distance
        d = np.concatenate((d, d[:5], -d[:5]))
    rho2 = (d * d).sum(axis=1)
    B, R, C, CR = columns(d, rho2, 0.0, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(2), np.array([4.0, -1.0]),
                          0.1, s)
    kept = np.isin(R[:-1], CR[:-1])
    assert kept.sum() == len(CR) - 1 and (C[:, -1] == B[:, -1]).all() and CR[-1] == R[-1]
    oracle = eq5_contenders_oracle(d, s)
    assert (oracle <= kept).all()  # every point the oracle says can be nearest is kept
    assert kept.sum() <= oracle.sum() + 2 * (seed % 3 == 0) * 5  # and (up to the ties) no other
    for th in np.linspace(-math.pi, math.pi, 721):
        u0, u1 = math.cos(th), math.sin(th)
        assert (CR[:-1] - (u0 * C[0, :-1] + u1 * C[1, :-1])).min() == (R[:-1] - (u0 * B[0, :-1] + u1 * B[1, :-1])).min()


def test_avoa_on_the_compiled_cost_equals_avoa_on_the_same_cost_as_a_python_callable():
    """The fused run (every iteration in one compiled call) is the iteration loop, to the bit."""
    seen = 0

    class Probe(MetaheuristicPlanner):
        name = "avoa-probe"
        method = "avoa"

        def cost_function(self, *args, **kw):
            nonlocal seen
            fun = super().cost_function(*args, **kw)
            a = minimize(fun, self.search_bounds, "avoa", pop_size=10, iterations=10, seed=7)
            b = minimize(lambda X: fun(X), self.search_bounds, "avoa", pop_size=10, iterations=10, seed=7)
            assert a.fun == b.fun and np.array_equal(a.history, b.history) and np.array_equal(a.x, b.x)
            seen += 1
            return fun

    simulate(load_scenario("paper-dynamic-obstacles"), Probe(), seed=0)
    assert seen > 10


def test_a_nan_cost_in_the_fused_run_names_the_point_the_iteration_loop_names():
    """The fused run hands back the population of the iteration whose costs hold a NaN (in X0): the same error,
    the same point, as the same cost called per iteration."""
    from vulturenav.planners.metaheuristic.cost import PopulationCost

    captured = []

    class Probe(MetaheuristicPlanner):
        name = "avoa-nan-probe"
        method = "avoa"

        def cost_function(self, *args, **kw):
            captured.append(super().cost_function(*args, **kw))
            return captured[-1]

    from vulturenav.generate import generate

    simulate(load_scenario(generate("clutter", 1, 0)[0]), Probe(), seed=0, max_steps=40)
    fun = captured[-1]
    messages = []
    for fused in (True, False):
        ctx = fun._context._replace(alpha3=math.nan)  # every heading's cost is NaN
        bad = PopulationCost(fun.inputs, ctx, fun._feasibility, None)
        with pytest.raises(ValueError, match=r"^fun returned NaN at point \[") as err:
            minimize(bad if fused else (lambda X, bad=bad: bad(X)), [(-math.pi, math.pi)], "avoa", pop_size=10,
                     iterations=10, seed=3)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def planner_dispatchers() -> dict[str, int]:
    """Every numba dispatcher of the planner's and the optimizers' modules, with its number of compiled signatures."""
    import sys

    from numba.core.registry import CPUDispatcher

    out = {}
    for name, mod in list(sys.modules.items()):
        if mod is not None and name.startswith(("vulturenav.planners", "vulturenav.optim")):
            for attr, obj in vars(mod).items():
                if isinstance(obj, CPUDispatcher):
                    out[f"{name}.{attr}"] = len(obj.signatures)
    return out


@pytest.mark.parametrize("scene", ("paper-map2", "paper-dynamic-obstacles"))
def test_no_kernel_compiles_during_an_episode_after_reset(scene):
    """reset() loads or compiles every kernel plan() needs: no dispatcher gains a signature while planning."""
    planner = make_planner("avoa")
    planner.reset(World(load_scenario(scene), seed=0).task())
    before = planner_dispatchers()
    assert before, "no numba dispatcher found"
    simulate(scene, planner, seed=0, max_steps=40)
    after = planner_dispatchers()
    assert {k: v for k, v in after.items() if v != before.get(k, 0)} == {}


@pytest.mark.parametrize(("tracking", "fov", "beams"), [(True, 360, 180), (False, 360, 180), (True, 180, 2),
                                                        (True, 360, 1), (False, 120, 31)])
def test_without_the_memory_the_static_points_are_this_scans_hits_within_reach(tracking, fov, beams):
    """Sensing with memory off (static_within_reach, compiled, in sense_tracked or after the paper's test): this
    scan's hits within reach, in beam order, and the memory kept for the escape bumps its version when it grows."""
    scen = load_scenario("paper-map3").model_dump(mode="json", by_alias=True)
    scen["sensor"] = {**scen["sensor"], "fov_deg": fov, "beams": beams}
    world = World(load_scenario(scen), seed=0)
    task, reach = world.task(), 4.0
    sensing = Sensing(task, 0.25, memory=False, tracking=tracking, keep_memory=True, reach=reach, horizon=2)
    for step, (x, y) in enumerate([(32.0, 26.0), (29.0, 32.0), (32.0, 26.0), (0.0, 0.0)]):  # near walls, and in the open
        world.position = np.array([x, y])
        obs = world.observe()
        obs = type(obs)(**{**obs.__dict__, "step": step})
        version = sensing.memory.version
        percept = sensing.sense(obs)
        seen = percept.seen_static  # the classifier's static hits (the paper's test: those seen the scan before)
        if tracking:  # nothing moves on this map: the tracker calls every hit static
            np.testing.assert_allclose(seen, obs.points.reshape(-1, 2), rtol=0, atol=1e-9)
        d = seen - obs.position
        keep = (d * d).sum(axis=1) < reach * reach
        np.testing.assert_allclose(percept.static, seen[keep].reshape(-1, 2), rtol=0, atol=0)
        np.testing.assert_allclose(percept.static_offsets, d[keep].reshape(-1, 2), rtol=0, atol=0)
        np.testing.assert_allclose(percept.static_dist_sq, (d[keep] ** 2).sum(axis=1), rtol=1e-12, atol=0)
        assert len(percept.static) or not (tracking and beams == 180 and step < 3)  # not vacuous: walls in reach
        bumped = sensing.memory.version > version
        assert bumped == bool(len(seen)) if step == 0 else not (step == 2 and tracking and bumped)  # step 2 = step 0


@pytest.mark.parametrize("case", ["all", "static only", "movers only", "bounds only", "empty", "no look-ahead"])
def test_the_layer_kernels_are_the_per_heading_oracle_bit_for_bit(case):
    """feasibility.add_layer_costs (compiled, over a population with NaN headings), step_cost, infeasible,
    static_infeasible and escape_order's static column equal oracles.layer_cost_oracle (the per-heading tests as
    they read before speed12) bit for bit, in each case the population test runs in (cost.population_cost);
    the test above compares the kernels with one another only (review15)."""
    from oracles import layer_cost_oracle

    rng = np.random.default_rng(7)
    k = 0 if case in ("static only", "bounds only", "empty") else 4
    m = 0 if case in ("movers only", "bounds only", "empty") else 7
    far = rng.uniform(4.0, 6.0, k) * (np.arange(k) % 2)  # every other mover beyond the horizon, within look-ahead
    ang = rng.uniform(-np.pi, np.pi, k)
    mx, my = rng.uniform(-1.2, 1.2, (2, k)) + far * np.array([np.cos(ang), np.sin(ang)])
    mdx, mdy = rng.uniform(-0.1, 0.1, (2, k))
    contact = np.minimum(0.3 ** 2, (mx * mx + my * my) * (1 - 1e-9))  # as feasibility() makes them
    near = rng.uniform(-0.3, 0.3, (2, m))
    K = np.hypot(*near) * rng.uniform(0.85, 1.0, m)
    bounds = case in ("all", "bounds only")
    lookahead = 0.0 if case == "no look-ahead" else 40.0
    f = feas.Feasibility(True, near, K, mx, my, mdx, mdy, contact, 10.0, 0.2, 0.1, 0.1, bounds, 0.0, 0.0, 3.0, 3.0,
                         lookahead, 0.2)
    th = np.concatenate((rng.uniform(-np.pi, np.pi, 400), [np.nan, np.inf]))
    with np.errstate(invalid="ignore"):
        U = np.column_stack((np.cos(th), np.sin(th)))
    base = rng.uniform(0, 5, len(th))
    out = base.copy()
    feas.add_layer_costs(U, f, out, True, True)
    ref = np.array([layer_cost_oracle(u0, u1, f) for u0, u1 in U])
    assert (out == base + ref).all()
    assert (np.array([feas.step_cost(u0, u1, f) for u0, u1 in U]) == ref).all()
    assert (np.array([feas.infeasible(u0, u1, f) for u0, u1 in U]) == (ref >= PENALTY)).all()
    static = np.array([layer_cost_oracle(u0, u1, f, moving=False) >= PENALTY for u0, u1 in U])
    assert (np.array([feas.static_infeasible(u0, u1, f) for u0, u1 in U]) == static).all()
    assert (feas.escape_order(th[:400], f, 0.2)[:400, 0] == ~static[:400]).all()
    if case != "empty":
        assert 0 < static.sum() + (ref >= PENALTY).sum() and (ref < PENALTY).any()
    if k and lookahead:
        assert ((ref > 0) & (ref < PENALTY)).any()  # the look-ahead term is met
