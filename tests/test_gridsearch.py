"""The escape's compiled grid kernels (planners/metaheuristic/gridsearch.py) against scipy on random grids.

grid_path against scipy.sparse.csgraph.dijkstra on the grid's graph (tests/oracles.py): the same
connectivity, a valid path, and the same length (any shortest path is acceptable); the clearance
field and the pooled blocked grid against scipy's Euclidean distance transform.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracles import clearance_oracle, grid_distance_oracle
from vulturenav.planners.metaheuristic.escape import MapGuidance
from vulturenav.planners.metaheuristic.gridsearch import ClearanceField, grid_path, search_buffers


def random_grid(rng, nx, ny, density):
    """Blobs and walls: random cells, plus a few straight runs (walls with gaps), as a memory sees them."""
    blocked = rng.random((nx, ny)) < density
    for _ in range(int(rng.integers(0, 4))):
        if rng.random() < 0.5:
            i = int(rng.integers(nx))
            blocked[i, int(rng.integers(ny)):int(rng.integers(ny)) + 1] = True
        else:
            j = int(rng.integers(ny))
            blocked[int(rng.integers(nx)):int(rng.integers(nx)) + 1, j] = True
    return blocked


def path_length(cells) -> float:
    """Length (cells) of a cell path, checking that every step joins 8-neighbours."""
    steps = np.abs(np.diff(cells, axis=0))
    assert steps.max(initial=0) <= 1 and (steps.sum(axis=1) > 0).all()
    return float(np.where(steps.sum(axis=1) == 2, math.sqrt(2.0), 1.0).sum())


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**31), nx=st.integers(1, 30), ny=st.integers(1, 30),
       density=st.sampled_from([0.0, 0.1, 0.3, 0.45, 0.6]), diagonal=st.booleans())
def test_grid_path_is_a_shortest_path_as_dijkstra_finds_it(seed, nx, ny, density, diagonal):
    rng = np.random.default_rng(seed)
    blocked = random_grid(rng, nx, ny, density)
    work = search_buffers(nx * ny + int(rng.integers(0, 5)))  # buffers may be larger than the grid, and reused
    for _ in range(3):
        start = (int(rng.integers(nx)), int(rng.integers(ny)))
        goal = (int(rng.integers(nx)), int(rng.integers(ny)))
        want = grid_distance_oracle(blocked, start, goal, diagonal)
        cells = grid_path(blocked, *start, *goal, diagonal, work)
        if math.isinf(want):
            assert cells.shape == (0, 2)
            continue
        assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
        inner = cells[1:-1]
        assert not blocked[inner[:, 0], inner[:, 1]].any()  # start and goal count as free
        if not diagonal:
            assert (np.abs(np.diff(cells, axis=0)).sum(axis=1) == 1).all()
        assert path_length(cells) == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_grid_path_proves_disconnection_whichever_side_is_enclosed():
    work = search_buffers(60 * 60)
    blocked = np.zeros((60, 60), bool)
    blocked[28:33, 28:33] = True
    blocked[29:32, 29:32] = False  # a closed box with a 3 x 3 room
    for a, b in (((30, 30), (5, 50)), ((5, 50), (30, 30))):  # start inside, then goal inside
        assert grid_path(blocked, *a, *b, True, work).shape == (0, 2)
        assert grid_distance_oracle(blocked, a, b, True) == np.inf
    blocked[28, 30] = False  # a door: 4-connected through it, and around the corner diagonally
    for diagonal in (True, False):
        cells = grid_path(blocked, 30, 30, 5, 50, diagonal, work)
        assert path_length(cells) == pytest.approx(grid_distance_oracle(blocked, (30, 30), (5, 50), diagonal))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), nx=st.integers(1, 40), ny=st.integers(1, 40),
       cell=st.sampled_from([0.1, 0.2, 0.25]), reach=st.floats(0.05, 1.5), factor=st.integers(1, 3))
def test_clearance_field_is_the_distance_transform_below_its_reach(seed, nx, ny, cell, reach, factor):
    rng = np.random.default_rng(seed)
    field = ClearanceField(cell, reach)
    for density in (0.05, 0.2, 0.01):  # refilled in place: cells come and go between calls
        occupied = rng.random((nx, ny)) < density
        if not occupied.any():
            continue
        got, want = field.update(occupied), clearance_oracle(occupied, cell)
        near = want < reach
        np.testing.assert_array_equal(got[near], want[near])
        assert np.isinf(got[~near]).all()
        outside = rng.random((-(-nx // factor), -(-ny // factor))) < 0.1
        for inflation in (reach, 0.7 * reach, 0.3 * reach):
            padded = np.pad(want < inflation, ((0, -nx % factor), (0, -ny % factor)))
            pooled = padded.reshape(padded.shape[0] // factor, factor, -1, factor).any(axis=(1, 3))
            np.testing.assert_array_equal(field.blocked(factor, inflation, outside), pooled | outside)


def test_guidance_plans_as_long_a_path_as_dijkstra_on_its_blocked_grid():
    """MapGuidance.plan end to end: its path is a shortest one on the grid the definitions block."""
    rng = np.random.default_rng(3)
    cell, n = 0.2, 80
    g = MapGuidance((0, 0, n * cell, n * cell), cell, (0.0, 0.0), 0.4, radius=0.5, margin=0.1)
    for _ in range(5):
        occupied = random_grid(rng, n, n, 0.01)
        p, q = rng.uniform(1, n * cell - 1, 2), rng.uniform(1, n * cell - 1, 2)
        if not g.plan(occupied, p, q) or g.inflation_used == 0.0:
            continue
        shape = (n // 2, n // 2)
        centres = (np.arange(shape[0]) + 0.5) * 0.4
        inside = (centres >= g.inflation_used) & (centres <= n * cell - g.inflation_used)
        near = (clearance_oracle(occupied, cell) < g.inflation_used).reshape(shape[0], 2, shape[1], 2).any(axis=(1, 3))
        blocked = near | ~(inside[:, None] & inside[None, :])
        start, goal = tuple(int(v) for v in p // 0.4), tuple(int(v) for v in q // 0.4)
        cells = np.floor(g.path / 0.4).astype(int)
        assert path_length(cells) == pytest.approx(grid_distance_oracle(blocked, start, goal, True))


def test_path_kernels_match_their_numpy_definitions():
    """escape.nearest_point and escape.any_within: the first argmin of hypot, and min of squared distances < tol²."""
    from vulturenav.planners.metaheuristic.escape import any_within, nearest_point

    rng = np.random.default_rng(5)
    for _ in range(200):
        path = np.round(rng.uniform(0, 5, (int(rng.integers(1, 30)), 2)), 1)  # rounded: ties happen
        points = rng.uniform(0, 5, (int(rng.integers(1, 20)), 2))
        x, y = (float(v) for v in np.round(rng.uniform(0, 5, 2), 1))
        d = np.hypot(path[:, 0] - x, path[:, 1] - y)
        assert nearest_point(path[:, 0].copy(), path[:, 1].copy(), x, y) == (int(d.argmin()), float(d.min()))
        tol_sq = float(rng.uniform(0, 1))
        d2 = np.subtract.outer(path[:, 0], points[:, 0]) ** 2 + np.subtract.outer(path[:, 1], points[:, 1]) ** 2
        assert any_within(path[:, 0].copy(), path[:, 1].copy(), points, tol_sq) == bool(d2.min() < tol_sq)
    for _ in range(300):  # paths as the escape has them (chains of cells) and scan points near them (its skips)
        path = np.cumsum(rng.choice([-0.1, 0.0, 0.1], (int(rng.integers(1, 60)), 2)), axis=0)
        points = path[rng.integers(0, len(path), 40)] + rng.normal(0, 0.3, (40, 2))
        tol_sq = float(rng.uniform(0, 0.1))
        d2 = np.subtract.outer(path[:, 0], points[:, 0]) ** 2 + np.subtract.outer(path[:, 1], points[:, 1]) ** 2
        tol_sq = float(np.sort(d2.ravel())[0]) * (1 + (-1e-15, 0.0, 1e-15)[_ % 3]) if _ % 2 else tol_sq  # at the edge
        assert any_within(path[:, 0].copy(), path[:, 1].copy(), points, tol_sq) == bool(d2.min() < tol_sq)


def test_along_index_is_cumsum_searchsorted():
    """escape.along_index: np.cumsum(seg[i:]).searchsorted(length), also at ties and beyond the end."""
    from vulturenav.planners.metaheuristic.escape import along_index

    rng = np.random.default_rng(7)
    for _ in range(300):
        seg = np.round(rng.uniform(0, 0.3, int(rng.integers(0, 40))), 1)  # rounded: partial sums hit the length
        i = int(rng.integers(0, len(seg) + 1))
        length = float(rng.choice([0.0, 0.1, 0.2, 1.0, 2.0, float(np.cumsum(seg[i:])[-1]) if len(seg[i:]) else 0.5]))
        assert along_index(seg, i, length) == int(np.cumsum(seg[i:]).searchsorted(length))


def test_numpy_sum_is_numpys_add_reduce_bit_for_bit():
    """escape.numpy_sum(a, lo, n): np.add.reduce(a[lo:lo + n]) to the last bit, at every length regime of numpy's
    pairwise summation (< 8, <= 128, halved beyond) and at every start offset."""
    from vulturenav.planners.metaheuristic.escape import numpy_sum

    rng = np.random.default_rng(11)
    for n in [*range(0, 140), 255, 256, 257, 1000, 9001]:
        a = rng.uniform(0, 1, n + 9) * float(rng.choice([1e-3, 1.0, 1e3]))
        for lo in (0, 1, 5, 8, 9):
            assert numpy_sum(a, lo, n) == np.add.reduce(a[lo:lo + n]), (n, lo)


def test_follow_path_answers_as_the_separate_kernels():
    """escape.follow_path: the nearest point, the blocked test, the length left and the sub-goal's index, each as
    nearest_point, any_within, np.add.reduce and along_index + farthest_in_sight called one by one."""
    from vulturenav.planners.metaheuristic.escape import (along_index, any_within, farthest_in_sight, follow_path,
                                                          nearest_point)

    rng = np.random.default_rng(13)
    for t in range(300):
        path = np.cumsum(rng.choice([-0.1, 0.0, 0.1], (int(rng.integers(1, 60)), 2)), axis=0) + 1.5
        px, py = path[:, 0].copy(), path[:, 1].copy()
        seg = np.hypot(np.diff(px), np.diff(py))
        x, y = (float(v) for v in path[int(rng.integers(len(path)))] + rng.normal(0, 0.2, 2))
        points = path[rng.integers(0, len(path), 10)] + rng.normal(0, 0.3, (10, 2)) if t % 3 else np.empty((0, 2))
        field = rng.uniform(0, 1, (40, 40)) if t % 2 else np.empty((0, 0))
        ahead, tol_sq, lookahead = int(rng.integers(2, 20)), float(rng.uniform(0, 0.05)), float(rng.uniform(0, 2))
        i, d = nearest_point(px, py, x, y)
        left_from, ahead_from = (i, -1) if t % 5 == 0 else (-1, i) if t % 5 == 1 else (-1, -1)
        got = follow_path(px, py, seg, path, x, y, points, ahead, tol_sq, left_from, ahead_from, lookahead,
                          field.size > 0, field, 0.3, 0.0, 0.0, 0.1)
        assert got[:2] == (i, d)
        assert got[2] == (len(points) > 0 and any_within(px[i:i + ahead], py[i:i + ahead], points, tol_sq))
        if i != left_from:
            assert got[3] == np.add.reduce(seg[i:])
        if i != ahead_from:
            k = min(i + along_index(seg, i, lookahead) + 1, len(path) - 1)
            assert got[4] == (farthest_in_sight(field, 0.3, 0.0, 0.0, 0.1, x, y, path, i, k) if field.size else k)


def test_follow_gives_what_the_separate_questions_give():
    """MapGuidance.follow (and length_left and subgoal after it): what distance_to_path, blocked, length_left and
    subgoal answer asked one by one (a twin guidance with the same plans), along a walk that keeps and changes the
    nearest point."""
    rng = np.random.default_rng(17)
    cell, n = 0.2, 60
    twins = [MapGuidance((0, 0, n * cell, n * cell), cell, (0.0, 0.0), 0.4, radius=0.5, margin=0.1) for _ in "ab"]
    walks = 0
    for _ in range(6):
        occupied = random_grid(rng, n, n, 0.01)
        p, q = rng.uniform(1, n * cell - 1, 2), rng.uniform(1, n * cell - 1, 2)
        if not all(g.plan(occupied, p, q) for g in twins):
            continue
        fused, single = twins
        for s in range(40):
            x = fused.path[min(s // 3, len(fused.path) - 1)] + rng.normal(0, 0.05, 2)
            seen = rng.uniform(0, n * cell, (int(rng.integers(0, 30)), 2))
            test_blocked = s % 4 != 0
            distance, hit, left, sub = fused.follow(x, seen, test_blocked, 8.0, 1.5)
            assert (distance, hit) == (single.distance_to_path(x), test_blocked and single.blocked(seen, x, 8.0))
            assert left == fused.length_left(x) == single.length_left(x)
            np.testing.assert_array_equal(fused.path[sub], single.subgoal(x, 1.5))
            np.testing.assert_array_equal(fused.subgoal(x, 1.5), single.subgoal(x, 1.5))
        walks += 1
    assert walks >= 3


def test_work_buffers_grow_for_larger_grids_and_are_not_kept_above_the_limit():
    from vulturenav.planners.metaheuristic import gridsearch

    small = gridsearch.work_buffers(10)
    assert len(small.queue) >= 10 and gridsearch.work_buffers(10) is gridsearch.work_buffers(5)
    assert len(gridsearch.work_buffers(5000).queue) >= 5000
    big = gridsearch._KEEP_CELLS + 1
    assert gridsearch.work_buffers(big) is not gridsearch.work_buffers(big)
    blocked = np.zeros((3, 4), bool)  # a search after a big one still works on the kept arrays
    assert path_length(grid_path(blocked, 0, 0, 2, 3, True, gridsearch.work_buffers(blocked.size))) == pytest.approx(
        2 * math.sqrt(2.0) + 1)
