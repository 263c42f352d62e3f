"""Scenes beyond the generator's defaults (issue 12, benchmarks/variants.py): each test is a failure found
there, rebuilt as a small scene, that the escape layer must not repeat."""

from __future__ import annotations

import numpy as np
from shapely.geometry import LineString, Point

from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic.escape import MapGuidance, pool_all
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate


def test_pool_all_blocks_a_plan_cell_only_when_every_memory_cell_in_it_is_blocked():
    fine = np.ones((5, 4), bool)
    fine[0, 1] = fine[4, 3] = False
    assert pool_all(fine, 2).tolist() == [[False, True], [True, True], [True, False]]


def test_the_pooled_plan_keeps_every_passage_of_the_memorys_own_grid():
    """Random memories: wherever the plan at the memory's cell finds a path at some inflation, the
    plan on cells twice as large finds one at that inflation or a larger one (never a smaller one)."""
    rng = np.random.default_rng(5)
    cell, r, margin = 0.1, 0.2, 0.04
    for _ in range(30):
        occ = rng.random((60, 40)) < rng.uniform(0.02, 0.12)
        start, goal = np.array([0.35, 0.35]), np.array([5.65, 3.65])
        occ[:6, :6] = occ[-6:, -6:] = False
        fine = MapGuidance((0, 0, 6, 4), cell, (0.0, 0.0), cell, r, margin)
        coarse = MapGuidance((0, 0, 6, 4), cell, (0.0, 0.0), 2 * cell, r, margin)
        assert coarse.factor == 2
        if fine.plan(occ, start, goal) and fine.inflation_used > 0:
            assert coarse.plan(occ, start, goal)
            assert coarse.inflation_used >= fine.inflation_used - 1e-12


def fence_scene(robot_radius=0.1, gap=0.3, cylinder=0.075):
    """A 12 x 8 m world (larger than the fine plan grid's limit for a 0.1 m robot) split by a fence of
    small cylinders at x ~ 6, surface gaps of ``gap`` (1.5 robot diameters), a way round its ends."""
    ys = np.arange(1.0, 7.0 + 1e-9, 2 * cylinder + gap)
    obstacles = [{"type": "circle", "center": [6.0 + (0.2 if k % 2 else 0.0), float(y)], "radius": cylinder}
                 for k, y in enumerate(ys)]
    return load_scenario({
        "name": "fence", "world": {"bounds": [0, 0, 12, 8], "dt": 0.1, "max_steps": 1500},
        "robot": {"start": [1, 4.1], "radius": robot_radius, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [11, 4.1], "tolerance": 0.25}, "obstacles": obstacles})


def test_a_small_robot_goes_through_a_fence_of_cylinders_not_round_it():
    """Found on clutter with robot_radius 0.1 (path 2.6x the reference): the coarse plan grid closed
    every 1.1-2 diameter gap, so the escape went round whole thickets."""
    scenario = fence_scene()
    planner = make_planner("avoa")
    ep = simulate(scenario, planner, seed=0)
    assert planner.plan_cell > planner.memory.cell  # the pooled plan grid is the one under test
    assert ep.outcome == "reached"
    length = LineString(ep.trajectory).length
    assert length < 1.15 * 10.0  # the straight line is 10 m; round the fence's end is >= 12.5 m
    crossing = ep.trajectory[np.argmax(ep.trajectory[:, 0] > 6.3)]
    assert abs(crossing[1] - 4.1) < 1.5  # through a gap near the line, not past the fence's ends (y 1, 7)
    for ob in scenario.obstacles:  # and without touching a cylinder (shapely as the oracle)
        assert LineString(ep.trajectory).distance(Point(ob.center)) > ob.radius + scenario.robot.radius
