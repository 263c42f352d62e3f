"""Fuzzy-WDO on moving obstacles and in clutter (issue 14): the approach rate, the speed rules, the local
target, outcomes.

The clutter family (tests/peer_scenes.py) is not among the tuning scenes
(src/vulturenav/data/fuzzy_wdo_training/), nor is paper-dynamic-obstacles, nor are the generated
scenes of generation seed 5 (the training holds generation seed 11's).
"""

from __future__ import annotations

import numpy as np
import pytest

from peer_scenes import clutter
from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.generate import generate
from vulturenav.planners import fuzzy_wdo, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

STALL_STEPS = 100  # 10 s at dt = 0.1 ...
STALL_METRES = 0.25  # ... in which the robot could travel 5 m


def longest_stall(poses: np.ndarray, window: int = STALL_STEPS, metres: float = STALL_METRES) -> int:
    """How many windows of ``window`` steps have a net displacement below ``metres`` (0 = no circling in place)."""
    p = poses[:, :2]
    if len(p) <= window:
        return 0
    return int((np.hypot(*(p[window:] - p[:-window]).T) < metres).sum())


def test_reaches_the_target_among_the_paper_moving_obstacles():
    scene = load_scenario("paper-dynamic-obstacles")
    got = [simulate(scene, make_planner("fuzzy-wdo"), seed=s, record_infos=False).outcome for s in range(10)]
    assert got.count("reached") >= 9, got


def test_no_circling_in_place_in_clutter():
    # 20 cylinders (r 0.075 m) in 6 m x 5.4 m, seeds 0-5: every episode reaches the target without one 10 s
    # stretch of circling; seed 1 takes a detour by a local target (about 810 steps, hence the budget of 1000;
    # before the local target it reached in 500 steps after one 10 s hesitation)
    eps = [simulate(clutter(20, max_steps=1000), make_planner("fuzzy-wdo"), seed=s, record_infos=False) for s in range(6)]
    assert [e.outcome for e in eps] == ["reached"] * 6
    assert [longest_stall(e.poses) for e in eps] == [0] * 6


def test_generated_clutter_is_crossed_without_circling_or_contact():
    # the generator's clutter (robot r 0.2 m at 0.5 m/s, 720 beams, cylinders r 0.075 m in 10 m x 6 m, clumped),
    # generation seed 5, scenes 2-4: before the fix (commit 008a655) scenes 2 and 4 circled (19 and 116 windows
    # of 10 s with < 0.25 m net progress) and scene 3 crept into a cylinder
    scenes = generate("clutter", n=5, seed=5)[2:]
    eps = [simulate(load_scenario(d), make_planner("fuzzy-wdo"), seed=0, record_infos=False) for d in scenes]
    assert [e.outcome for e in eps] == ["reached"] * 3
    assert longest_stall(eps[0].poses) == 0 and longest_stall(eps[2].poses) == 0


def test_local_target_after_a_stall_and_back_on_progress():
    task = _task()  # target 10 m ahead, dt 0.5 s: stall_s = 10 s is 20 steps
    planner = make_planner("fuzzy-wdo", {"stall_s": 10.0, "escape_s": 4.0})
    planner.reset(task)
    wall = np.array([[1.0 + 0.1 * k, y] for k in range(3) for y in np.arange(-3.0, 0.05, 0.1)])  # blocks the right
    goals = []
    for k in range(25):  # standing still: no progress
        obs = _observation(k, (0.0, 0.0), (30.0, 30.0))
        goals.append(planner.steering_target(obs, wall))
    assert np.allclose(goals[0], task.target) and np.allclose(goals[19], task.target)  # t = 9.5 s
    assert np.allclose(goals[20], (0.0, 4.0)) and np.allclose(goals[24], (0.0, 4.0))  # square to the target's bearing, on the freer (left) side, 4 s ahead
    # progress (one robot radius nearer than the best before the switch) gives the target back
    back = planner.steering_target(_observation(26, (0.6, 0.0), (30.0, 30.0)), wall)
    assert np.allclose(back, task.target)


def test_turning_side_is_kept_only_while_avoiding():
    u = np.linspace(-1.0, 1.0, 201)
    agg = np.where(u > 0.3, 0.3, 0.0) + np.where(u < -0.3, 0.5, 0.0)  # left 0.3, right 0.5: the right is stronger
    assert fuzzy_wdo.defuzzify(agg, u, 0.1, prefer=1) > 0  # avoiding and turning left: kept (0.5 < 2 x 0.3)
    assert fuzzy_wdo.defuzzify(agg, u, 0.1, prefer=0) < 0  # not avoiding: the stronger side


def test_parallel_tuning_gives_the_same_result():
    scenes = [s for s in fuzzy_wdo.training_scenes() if s.name == "train-wall-gap"]
    a = fuzzy_wdo.tune(seed=2, pop_size=3, iterations=1, scenes=scenes, write=False)
    b = fuzzy_wdo.tune(seed=2, pop_size=3, iterations=1, scenes=scenes, write=False, workers=2)
    assert a == b


def test_stall_detector_sees_circling():
    t = np.arange(300) * 0.1
    circling = np.column_stack((0.1 * np.cos(t), 0.1 * np.sin(t), t))
    straight = np.column_stack((0.05 * np.arange(300), np.zeros(300), np.zeros(300)))
    assert longest_stall(circling) > 0 and longest_stall(straight) == 0


def _task() -> Task:
    return Task(start=np.zeros(2), heading=0.0, target=np.array([10.0, 0.0]), target_tolerance=0.5, robot_radius=0.5,
                speed=1.0, dt=0.5, max_turn_rate=None, bounds=(-20.0, -20.0, 20.0, 20.0),
                sensor=SensorSpec(range=5.0, fov_deg=360.0, beams=360), max_steps=10)


def _observation(step: int, position, disc_centre, disc_radius: float = 0.5) -> Observation:
    """A scan of one disc (hits where the beams meet it)."""
    position, c = np.asarray(position, float), np.asarray(disc_centre, float)
    angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    u = np.column_stack((np.cos(angles), np.sin(angles)))
    f = c - position
    b = u @ f
    disc = b * b - (f @ f - disc_radius**2)
    r = np.where(disc >= 0, b - np.sqrt(np.clip(disc, 0, None)), np.inf)
    r = np.where(r > 0, r, np.inf)
    hit = r < 5.0
    return Observation(step=step, t=0.5 * step, position=position, heading=0.0, angles=angles,
                       ranges=np.where(hit, r, 5.0), hit=hit, target=np.array([10.0, 0.0]))


def test_approach_rate_ignores_the_robots_own_motion():
    planner = make_planner("fuzzy-wdo")
    planner.reset(_task())
    rates = [planner.approach_rate(_observation(k, (0.5 * k, 0.0), (4.0, 0.3))) for k in range(4)]
    assert max(rates) == pytest.approx(0.0, abs=0.05)  # driving at a static disc is no approach


def test_approach_rate_measures_a_moving_obstacle():
    planner = make_planner("fuzzy-wdo")
    planner.reset(_task())
    # a disc coming from the left at 1.2 m/s (0.6 m per 0.5 s step) while the robot stands still
    rates = [planner.approach_rate(_observation(k, (0.0, 0.0), (0.0, 4.5 - 0.6 * k))) for k in range(4)]
    assert rates[0] == 0.0 and rates[1] == 0.0  # it must persist over two steps
    assert rates[3] == pytest.approx(1.2, abs=0.1)  # in units of the robot's speed (1 m/s)


def test_speed_rules_slow_for_approaching_obstacles_and_near_fronts():
    bp = fuzzy_wdo.unpack(fuzzy_wdo.load_params())
    free = fuzzy_wdo.speed_fraction(5.0, 0.0, bp, 0.1)
    assert free == pytest.approx(1.0)
    assert fuzzy_wdo.speed_fraction(5.0, 3.0, bp, 0.1) == pytest.approx(0.1)  # fast approach: crawl
    assert fuzzy_wdo.speed_fraction(0.0, 0.0, bp, 0.1) < 0.6  # near front: slow
    ante, cons = fuzzy_wdo.speed_table()
    assert ante.shape == (9, 2) and len({tuple(a) for a in ante}) == 9
    # more caution never speeds up: the consequent falls with a nearer front and a faster approach
    table = dict(zip(map(tuple, ante), cons))
    for f in range(3):
        for a in range(3):
            assert table[(f, a)] <= table[(min(f + 1, 2), a)] and table[(f, a)] >= table[(f, min(a + 1, 2))]


def test_side_obstacle_makes_a_medium_turn_away():
    _, cons = fuzzy_wdo.rule_table()
    ante, _ = fuzzy_wdo.rule_table()
    lookup = {tuple(a): c - 3 for a, c in zip(ante, cons)}
    assert lookup[(2, 0, 2, 2)] == -2  # far ahead, left near, right far, target ahead: medium turn right
    assert lookup[(2, 2, 0, 2)] == 2
