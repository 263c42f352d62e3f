"""Scenes beyond the generator's defaults (issue 12, benchmarks/variants.py): each test is a failure found
there, rebuilt as a small scene, that the escape layer must not repeat."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from oracles import static_shapes, step_is_contact_free

from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic.escape import MapGuidance
from vulturenav.planners.metaheuristic.planner import FINE_PLAN_CELLS
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate


@pytest.mark.parametrize("offset", [0.0, 0.013, 0.025, 0.037])  # the gap's place against the cells
def test_the_memorys_own_grid_keeps_a_gap_of_1_5_diameters_that_the_pooled_grid_closes(offset):
    """Why the escape plans at the memory's own cell (up to planner.FINE_PLAN_CELLS cells): block-max
    pooling to cells of r closes the 1.1-2 diameter gaps of a clutter field at the clearance the local
    test keeps, so the plan went round the field."""
    r, margin, cell, cylinder, gap = 0.1, 0.02, 0.05, 0.075, 0.3
    n = 120  # a 6 x 6 m memory
    xs = (np.arange(n) + 0.5) * cell
    occ = np.zeros((n, n), bool)
    half = gap / 2 + cylinder
    for cy in (3.0 + offset - half, 3.0 + offset + half):  # two cylinders' rims, 0.3 m apart at x = 3 ...
        occ |= np.abs(np.hypot(xs[:, None] - 3.0, xs[None, :] - cy) - cylinder) < 0.5 * cell
    wall = np.abs(xs - 3.0) < 0.5 * cell  # ... in a fence with no other gap
    occ[np.ix_(wall, (xs < 3.0 + offset - half) | (xs > 3.0 + offset + half))] = True
    start, goal = np.array([1.0, 3.0]), np.array([5.0, 3.0])
    fine = MapGuidance((0, 0, 6, 6), cell, (0.0, 0.0), cell, r, margin)
    pooled = MapGuidance((0, 0, 6, 6), cell, (0.0, 0.0), 2 * cell, r, margin)
    assert fine.plan(occ, start, goal) and pooled.plan(occ, start, goal)
    assert fine.inflation_used == pytest.approx(r + margin)  # with the clearance the local test keeps
    assert pooled.inflation_used < r + margin - 1e-9  # the pooled grid needed less
    assert LineString(fine.path).distance(Point(3.0, 3.0 + offset)) < 0.1  # through the gap


def fence_scene(robot_radius=0.1, gap=0.3, cylinder=0.075):
    """A 12 x 8 m world split by a fence of small cylinders at x ~ 6 (surface gaps of ``gap``: 1.5
    diameters of a 0.1 m robot), with a way round its ends."""
    ys = np.arange(1.0, 7.0 + 1e-9, 2 * cylinder + gap)
    obstacles = [{"type": "circle", "center": [6.0 + (0.2 if k % 2 else 0.0), float(y)], "radius": cylinder}
                 for k, y in enumerate(ys)]
    return load_scenario({
        "name": "fence", "world": {"bounds": [0, 0, 12, 8], "dt": 0.1, "max_steps": 1500},
        "robot": {"start": [1, 4.1], "radius": robot_radius, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [11, 4.1], "tolerance": 0.25}, "obstacles": obstacles})


def test_a_small_robot_goes_through_a_fence_of_cylinders_not_round_it():
    """Found on clutter with robot_radius 0.1 (path 2.6x the reference): its memory (0.05 m cells) had
    more cells than the fine plan grid's limit of 128 x 128, so the escape planned on the pooled grid,
    which closed every 1.1-2 diameter gap, and went round whole thickets."""
    scenario = fence_scene()
    planner = make_planner("avoa")
    ep = simulate(scenario, planner, seed=0)
    assert 128 * 128 < planner.memory.nx * planner.memory.ny <= FINE_PLAN_CELLS
    assert planner.plan_cell == planner.memory.cell
    assert ep.outcome == "reached"
    length = LineString(ep.trajectory).length
    assert length < 1.15 * 10.0  # the straight line is 10 m; round the fence's end is >= 12.5 m
    crossing = ep.trajectory[np.argmax(ep.trajectory[:, 0] > 6.3)]
    assert abs(crossing[1] - 4.1) < 1.5  # through a gap near the line, not past the fence's ends (y 1, 7)
    for ob in scenario.obstacles:  # and without touching a cylinder (shapely as the oracle)
        assert LineString(ep.trajectory).distance(Point(ob.center)) > ob.radius + scenario.robot.radius


def corridor_scene(width: float, length: float = 1.0):
    """A wall across a 6 x 4 m world with one corridor of ``width`` x ``length`` through it (walls 0.1 m thick)."""
    lo, hi, a, b = 2.0 - width / 2 - 0.05, 2.0 + width / 2 + 0.05, 3.0 - length / 2, 3.0 + length / 2
    walls = [([a, lo], [b, lo]), ([a, hi], [b, hi]), ([a, -0.5], [a, lo]), ([a, hi], [a, 4.5])]
    return load_scenario({
        "name": "corridor", "world": {"bounds": [0, 0, 6, 4], "dt": 0.1, "max_steps": 600},
        "robot": {"start": [1, 2.3], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [5, 1.8], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": p, "to": q, "thickness": 0.1} for p, q in walls]})


def test_the_escape_takes_a_corridor_of_1_15_diameters_with_a_smaller_margin():
    """Found on mazes of 0.55 m cells (corridors 0.45 m for a 0.4 m robot): every episode timed out,
    as the local test keeps r + margin (0.24 m) from every point and a corridor narrower than
    2 (r + margin) can then never be entered. On a path that the plan found only below that
    inflation the escape keeps a quarter of the margin (and scales its α2 with it)."""
    scenario = corridor_scene(0.46)
    planner = make_planner("avoa")
    ep = simulate(scenario, planner, seed=0)
    assert ep.outcome == "reached"
    track = LineString(ep.trajectory)
    for shape in static_shapes(scenario):  # shapely as the oracle: the robot never touched a wall
        assert track.distance(shape) > scenario.robot.radius
    assert ep.steps < 200  # 4 m as the crow flies at 5 cm a step


def test_a_corridor_wide_enough_for_the_full_margin_keeps_it():
    scenario = corridor_scene(0.7)
    planner = make_planner("avoa")
    margins = []
    inner = planner.plan
    planner.plan = lambda obs: (lambda c: (margins.append(planner.step_margin), c)[1])(inner(obs))
    ep = simulate(scenario, planner, seed=0)
    assert ep.outcome == "reached" and set(margins) == {planner.margin}


def chamber_scene(short_steps_room=0.4, door=0.27):
    """A fast robot (1.5 m/s, dt 0.2 s: 0.3 m steps, r 0.1 m) in a closed square room of side
    ``short_steps_room`` whose only way out is a ``door`` at the top of its right wall: from its start no
    0.3 m step stays in the room or goes straight through the door."""
    x0, y0, L = 1.0, 1.8, short_steps_room
    x1, y1 = x0 + L, y0 + L
    walls = [([x0, y0], [x1, y0]), ([x0, y1], [x1, y1]), ([x0, y0], [x0, y1]), ([x1, y0], [x1, y1 - door])]
    return load_scenario({
        "name": "chamber", "world": {"bounds": [0, 0, 4, 4], "dt": 0.2, "max_steps": 100},
        "robot": {"start": [x0 + 0.2, y0 + 0.15], "radius": 0.1, "speed": 1.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [3.5, y1 - door / 2], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": p, "to": q, "thickness": 0.0} for p, q in walls]})


def test_a_fast_robot_leaves_a_small_room_by_shorter_steps_where_no_full_step_is_feasible():
    """The fallback's shorter steps (option short_steps, issue 12): where every full-speed heading is
    infeasible, the fan at half or a quarter of the speed takes the robot out through the door; without
    them it stops until the escape's narrower margin lets a full step through."""
    scenario = chamber_scene()
    shapes = static_shapes(scenario)
    steps = {}
    for short in (True, False):
        ep = simulate(scenario, make_planner("avoa", {"short_steps": short}), seed=0)
        assert ep.outcome == "reached"
        tr = ep.trajectory
        assert all(step_is_contact_free(tr[i], tr[i + 1], scenario.robot.radius, shapes)  # shapely as the oracle
                   for i in range(len(tr) - 1))
        speeds = ep.commands[:, 1]
        slow = (speeds > 0) & (speeds < scenario.robot.speed)
        assert slow.any() == short  # a shorter step is taken only with the option
        assert set(np.round(speeds[slow] / scenario.robot.speed, 9)) <= {0.5, 0.25}  # feasibility.SHORT
        steps[short] = ep.steps
    assert steps[True] < 15 < 18 < steps[False]  # without: the stall window (6 steps of 0.3 m; 16 before), then the escape
