"""The escape's commitment to the way round (commit.py): a replan that turns the robot back must be clearly shorter."""

from __future__ import annotations

import numpy as np

from oracles import static_shapes, step_is_contact_free
from vulturenav.generate import generate
from vulturenav.metrics import path_length
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic import commit
from vulturenav.planners.metaheuristic.escape import MapGuidance
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

# a U 4-8 m wide seen with a 2 m lidar (3-6 m deep): wider than the robot sees across
WIDE_U = {"sensor_range": 2.0, "beams": 360, "width_range": [4.0, 8.0]}


def test_committing_to_the_way_round_shortens_the_way_out_of_a_wide_u_without_contact():
    scen = load_scenario(generate("utrap", 1, 100, WIDE_U)[0])
    on = simulate(scen, make_planner("avoa", {"commit": 1.5}), 0)
    off = simulate(scen, make_planner("avoa"), 0)  # commit = 1: the plain replan
    assert on.outcome == off.outcome == "reached"
    assert path_length(on.trajectory) < 0.9 * path_length(off.trajectory)  # 2.09 vs 2.47 x the reference
    shapes, r = static_shapes(scen), scen.robot.radius
    traj = on.trajectory
    assert all(step_is_contact_free(traj[k], traj[k + 1], r, shapes) for k in range(len(traj) - 1))


def test_direction_and_the_arc_behind_the_robot():
    g = MapGuidance((-5.0, -5.0, 5.0, 5.0), 0.1, (-5.0, -5.0), 0.1, 0.2, 0.04)
    g.path = np.column_stack((np.linspace(0.0, 5.0, 51), np.zeros(51)))
    assert np.allclose(commit.direction(g, np.array([1.0, 0.3])), [0.95, -0.3], atol=0.05)
    g.path = g.path[:1]
    assert commit.direction(g, np.zeros(2)) is None
    cells = commit.arc_cells(g, np.array([0.0, 0.0]), np.array([1.0, 0.0]))
    xy = np.array([(-5.0 + (i + 0.5) * 0.1, -5.0 + (j + 0.5) * 0.1) for i, j in cells])
    assert (xy[:, 0] < 0.1).all()  # behind the robot only
    assert np.allclose(np.hypot(xy[:, 0], xy[:, 1]), 1.0, atol=0.1)  # on the 1 m arc


def test_a_dead_end_still_turns_the_robot_back():
    """The arc closes the only way on: the turning path is kept (the rule never strands the robot)."""
    g = MapGuidance((0.0, 0.0, 10.0, 2.0), 0.1, (0.0, 0.0), 0.1, 0.2, 0.04)
    occ = np.zeros((100, 20), dtype=bool)
    occ[80, :] = True  # a wall across the corridor at x = 8 m
    pos, goal = np.array([7.0, 1.0]), np.array([1.0, 1.0])
    assert commit.committed_plan(g, occ, pos, goal, np.array([1.0, 0.0]), 1.5)
    assert commit.direction(g, pos)[0] < -0.9  # back towards the goal


def test_the_turning_path_kept_sees_the_map_without_the_arc():
    """The kept turning path's sight tests (sub-goal, in_sight) use the map it was planned on, not the one with the
    arc the rejected plan closed (the clearance field is one array, refilled by every plan)."""
    g = MapGuidance((0.0, 0.0, 10.0, 2.0), 0.1, (0.0, 0.0), 0.1, 0.2, 0.04)
    occ = np.zeros((100, 20), dtype=bool)
    occ[80, :] = True  # a dead end at x = 8 m: the arc behind the robot closes the only way on
    occ[30, 0] = True  # one cell far off the path, so the plan has a clearance field
    pos, goal = np.array([7.0, 1.0]), np.array([1.0, 1.0])
    assert commit.committed_plan(g, occ, pos, goal, np.array([1.0, 0.0]), 1.5)
    assert g.in_sight(pos, np.array([5.0, 1.0]))  # across where the arc was (1 m behind the robot)
    plain = MapGuidance((0.0, 0.0, 10.0, 2.0), 0.1, (0.0, 0.0), 0.1, 0.2, 0.04)
    assert plain.plan(occ, pos, goal)
    assert np.array_equal(g.path, plain.path) and np.array_equal(g.subgoal(pos, 2.0), plain.subgoal(pos, 2.0))
