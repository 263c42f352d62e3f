"""The reference shortest path: exact in the open, collision-free, never beaten by a fine-grid A*."""

import heapq
import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, box

from oracles import static_shapes
from vulturenav import geometry as geo
from vulturenav.reference import reference_path
from vulturenav.scenario import load_scenario
from vulturenav.world import World

STATIC = ["paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5"]


def test_open_map_equals_the_straight_distance():
    ref = reference_path("paper-map1")
    assert ref.length == pytest.approx(math.hypot(400, 150), rel=1e-12)
    assert len(ref.points) == 2


@pytest.mark.parametrize("name", STATIC)
def test_never_passes_through_a_grown_obstacle(name):
    scen = load_scenario(name)
    ref = reference_path(scen)
    assert ref.reachable
    line = LineString(ref.points)
    r = scen.robot.radius
    for ob in static_shapes(scen):
        assert line.distance(ob) >= r - 1e-6, f"{name}: the path comes {line.distance(ob):.6f} from an obstacle"
    for c in (o for o in scen.static_obstacles if o.type == "circle"):  # exact: centre distance - radius
        assert line.distance(Point(c.center)) - c.radius >= r - 1e-6
    x0, y0, x1, y1 = scen.world.bounds
    assert box(x0 + r, y0 + r, x1 - r, y1 - r).buffer(1e-6).covers(line)
    assert np.allclose(ref.points[0], scen.robot.start) and np.allclose(ref.points[-1], scen.target.position)


def grid_astar(scenario, h: float) -> float:
    """Length of the shortest 8-connected path on a grid of cells whose centres are free."""
    world = World(scenario, 0)
    r = world.radius
    x0, y0, x1, y1 = world.bounds
    xs, ys = np.arange(x0 + r, x1 - r + 1e-9, h), np.arange(y0 + r, y1 - r + 1e-9, h)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.column_stack((gx.ravel(), gy.ravel()))
    free = (geo.distance_to_shapes(pts, world.static) > r).reshape(gx.shape)
    origin = np.array([x0 + r, y0 + r])
    start = tuple(int(v) for v in np.rint((np.array(scenario.robot.start) - origin) / h))
    goal = tuple(int(v) for v in np.rint((np.array(scenario.target.position) - origin) / h))
    moves = [(dx, dy, math.hypot(dx, dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
    best = {start: 0.0}
    heap = [(0.0, 0.0, start)]
    while heap:
        _, g, cell = heapq.heappop(heap)
        if cell == goal:
            return g * h
        if g > best.get(cell, math.inf):
            continue
        for dx, dy, w in moves:
            n = (cell[0] + dx, cell[1] + dy)
            if 0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1] and free[n] and g + w < best.get(n, math.inf):
                best[n] = g + w
                heapq.heappush(heap, (g + w + math.dist(n, goal), g + w, n))
    return math.inf


@pytest.mark.parametrize("name", ["paper-map2", "paper-map3", "paper-map4", "paper-map5"])
def test_never_longer_than_a_fine_grid_astar(name):
    scen = load_scenario(name)
    grid = grid_astar(scen, h=0.25)
    assert math.isfinite(grid)
    assert reference_path(scen).length <= grid + 0.25 * math.sqrt(2)  # start/goal snap to the grid


def test_unreachable_target_is_inf():
    scen = load_scenario("paper-map3").model_dump(mode="json", by_alias=True)
    scen["name"] = "walled-in"
    scen["obstacles"] = [{"type": "wall", "from": [40, -5], "to": [40, 50], "thickness": 1.0}]  # cuts the world
    ref = reference_path(load_scenario(scen))
    assert not ref.reachable and ref.length == math.inf


def test_the_tangent_graph_keeps_the_shortest_path_of_the_full_visibility_graph():
    """Leaving out the segments not tangent at both corners changes no length (full graph: the oracle)."""
    from oracles import full_visibility_length
    from vulturenav.reference import free_space

    spec = load_scenario("paper-map3").model_dump(mode="json", by_alias=True)
    spec["obstacles"] = spec["obstacles"] + [
        {"type": "random_circles", "count": 3, "radius": [0.5, 1.2], "region": list(spec["world"]["bounds"])}]
    scen = load_scenario(spec)
    for seed in range(2):
        free = free_space(scen, seed, quad_segs=2)  # coarse arcs: a small graph for the slow oracle
        home = next(p for p in getattr(free, "geoms", [free]) if p.covers(Point(scen.robot.start)))
        want = full_visibility_length(home, scen.robot.start, scen.target.position)
        got = reference_path(scen, seed, quad_segs=2).length
        assert math.isfinite(got) and got == pytest.approx(want, rel=1e-9)


def test_the_pairs_are_tested_in_bounded_blocks_with_the_same_result(monkeypatch):
    """All pairs of corners at once took 4 GB for 1,000 discs and more than 8 GB for 200 (probe10): blockwise now,
    and a block of 64 pairs gives the path of one block."""
    from vulturenav import reference as ref

    scen = load_scenario("paper-map4")
    whole = ref._compute(scen, 0, ref.QUAD_SEGS)
    monkeypatch.setattr(ref, "PAIR_BLOCK", 64)
    blocks = ref._compute(scen, 0, ref.QUAD_SEGS)
    assert math.isfinite(whole.length) and blocks.length == whole.length
    np.testing.assert_array_equal(blocks.points, whole.points)


@pytest.mark.parametrize("limit", ["MAX_CORNERS", "MAX_TANGENT_PAIRS"])
def test_a_map_too_large_for_the_graph_has_no_reference_instead_of_minutes(monkeypatch, limit):
    """Beyond the corner or pair bound the reference is not computed (NaN): the bench records no path ratio,
    the report draws no shortest path, and neither runs for minutes or exhausts memory."""
    from vulturenav import reference as ref
    from vulturenav.bench.executors import reference_task

    from vulturenav.scenario import scenario_to_dict

    monkeypatch.setattr(ref, limit, 10)
    monkeypatch.setattr(ref, "_CACHE", {})
    scen = load_scenario("paper-map4")
    got = ref._compute(scen, 0, ref.QUAD_SEGS)
    assert math.isnan(got.length) and not got.reachable and len(got.points) == 0
    task = {"map_key": "k", "scenario_spec": scenario_to_dict(scen), "seed": 0}
    assert reference_task(task) == {"map_key": "k", "length": None, "error": None}
