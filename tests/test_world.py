"""The world and the loop: kinematics, continuous collisions, reaching, motions, determinism, lidar."""

import math

import numpy as np
import pytest
from oracles import step_is_contact_free
from shapely.geometry import LineString, Point, Polygon

from vulturenav import geometry as geo
from vulturenav.core import Command
from vulturenav.planners import make_planner
from vulturenav.planners.base import Planner
from vulturenav.scenario import Scenario
from vulturenav.sim import simulate
from vulturenav.metrics import episode_metrics
from vulturenav.world import CONTROL_FAN, World


def scene(**parts) -> Scenario:
    """A scenario from keyword parts, with small defaults."""
    data = {
        "name": "t",
        "world": {"bounds": [-20, -20, 100, 20], "dt": 1.0, "max_steps": 300},
        "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
        "target": {"position": [60, 0]},
        "obstacles": [],
    }
    for key, value in parts.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) and key in data and isinstance(data[key], dict) else value
    return Scenario.model_validate(data)


class FixedHeading(Planner):
    """Always the same heading (a test driver)."""

    name = "fixed"

    def __init__(self, heading=0.0, speed=None):
        super().__init__()
        self.h, self.v = heading, speed

    def plan(self, observation):
        return Command(self.h, self.v)


def test_straight_run_into_wall_collides_at_the_right_step():
    wall = {"type": "wall", "from": [10.25, -5], "to": [10.25, 5], "thickness": 0.5}  # face at x = 10
    ep = simulate(scene(obstacles=[wall]), make_planner("straight"), 0)
    assert ep.outcome == "collision"
    # the disc (r = 0.5) touches x = 10 when its centre is at 9.5: during step 10 (from x = 9 to 10)
    assert ep.steps == 10
    np.testing.assert_allclose(ep.trajectory[-1], [9.5, 0.0], atol=1e-12)
    assert "static obstacle" in ep.events[-1]


@pytest.mark.parametrize("speed", [5.0, 10.0, 37.0])
def test_fast_robot_cannot_tunnel_through_a_thin_wall(speed):
    wall = {"type": "wall", "from": [55, -5], "to": [55, 5], "thickness": 0.1}
    s = scene(robot={"speed": speed}, obstacles=[wall])
    ep = simulate(s, make_planner("straight"), 0)
    assert ep.outcome == "collision"
    assert ep.trajectory[-1][0] == pytest.approx(55 - 0.05 - 0.5)
    # independent check: every position before the last is clear of the wall by the radius
    wall_poly = Polygon(geo.wall_polygon((55, -5), (55, 5), 0.1))
    for a, b in zip(ep.trajectory[:-2], ep.trajectory[1:-1]):
        assert LineString([a, b]).distance(wall_poly) > 0.5


def test_collision_with_a_moving_obstacle_is_detected_mid_step():
    # a disc crossing the robot's line from below; its end-of-step positions never overlap the robot
    mover = {"type": "circle", "center": [5, -6], "radius": 1.0, "motion": {"type": "linear", "velocity": [0, 12]}}
    s = scene(world={"dt": 1.0}, robot={"speed": 10.0}, obstacles=[mover])
    ep = simulate(s, FixedHeading(0.0), 0)
    assert ep.outcome == "collision"
    assert ep.steps == 1
    assert "moving obstacle" in ep.events[-1]
    # at the start and at the end of the step the discs are 7.8 apart (radii sum 1.5); they meet mid-step
    assert math.hypot(0 - 5, 0 + 6) > 1.5 and math.hypot(10 - 5, 0 - 6) > 1.5
    assert 0.3 < ep.trajectory[-1][0] / 10 < 0.5
    assert World(s, 0).clearance() > 0


def test_robot_reaches_moving_target():
    s = scene(target={"position": [20, 0], "motion": {"type": "waypoints", "points": [[20, 10]], "speed": 0.3, "loop": False}})
    ep = simulate(s, make_planner("straight"), 0)
    assert ep.outcome == "reached"
    assert np.hypot(*(ep.trajectory[-1] - ep.targets[-1])) <= 0.5 + 1e-9
    assert ep.targets[-1][1] > 0  # the target did move


def test_leaving_the_world_is_a_collision():
    ep = simulate(scene(), FixedHeading(math.pi / 2), 0)
    assert ep.outcome == "collision" and "bounds" in ep.events[-1]
    assert ep.trajectory[-1][1] == pytest.approx(19.5)


def test_max_turn_rate_limits_the_heading_change():
    s = scene(robot={"max_turn_rate": 0.1, "heading": 0.0})
    ep = simulate(s, FixedHeading(math.pi), 0, max_steps=5)
    np.testing.assert_allclose(np.abs(np.diff(ep.poses[:, 2])), 0.1, atol=1e-12)


def test_timeout_after_max_steps():
    ep = simulate(scene(), FixedHeading(math.pi, speed=0.0), 0, max_steps=7)
    assert ep.outcome == "timeout" and ep.steps == 7


def test_give_up_ends_the_episode():
    class Quitter(Planner):
        name = "quitter"

        def plan(self, observation):
            return Command(0.0, give_up=observation.step >= 3)

    ep = simulate(scene(), Quitter(), 0)
    assert ep.outcome == "gave_up" and ep.steps == 3


def random_scene():
    return scene(
        world={"bounds": [-10, -10, 40, 40], "dt": 0.5, "max_steps": 80},
        sensor={"noise_std": 0.05},
        target={"position": [30, 30], "motion": {"type": "random_walk", "speed": 0.3, "turn_std": 0.4}},
        obstacles=[
            {"type": "random_circles", "count": 8, "radius": [0.5, 1.5], "region": [0, 0, 30, 30], "speed": [0.2, 1.5]},
            {"type": "circle", "center": [15, 5], "radius": 1, "motion": {"type": "circle", "center": [15, 10], "radius": 5, "angular_speed": 0.3}},
            {"type": "polygon", "points": [[5, 20], [10, 20], [7, 25]]},
        ],
    )


def test_same_seed_gives_the_identical_episode():
    a = simulate(random_scene(), make_planner("straight"), 3).to_json(timings=False)
    b = simulate(random_scene(), make_planner("straight"), 3).to_json(timings=False)
    c = simulate(random_scene(), make_planner("straight"), 4).to_json(timings=False)
    assert a == b
    assert a != c


def test_random_circles_avoid_start_and_target_and_moving_obstacles_stay_inside():
    s = random_scene()
    for seed in range(20):
        w = World(s, seed)
        circles = w.shapes().circles
        for p in (np.array([0.0, 0.0]), np.array([30.0, 30.0])):
            assert np.all(np.hypot(*(circles[:, :2] - p).T) - circles[:, 2] > w.radius)
    w = World(s, 1)
    for _ in range(300):
        w.movers.advance(0.5, w.rng)
        pos, r = w.movers.positions(), w.movers.radius
        lin = np.arange(len(r)) < 8  # the random circles (linear, bouncing)
        assert np.all(pos[lin] - r[lin, None] >= -10 - 1e-9) and np.all(pos[lin] + r[lin, None] <= 40 + 1e-9)


def test_noise_free_lidar_agrees_with_shapely():
    polys = [np.array([[3, -2], [6, -2], [6, 3], [4.5, 0.5], [3, 3]]), geo.wall_polygon((-4, -6), (-4, 6), 0.3)]
    s = scene(sensor={"beams": 360, "range": 8.0}, obstacles=[{"type": "polygon", "points": p.tolist()} for p in polys])
    w = World(s, 0)
    obs = w.observe()
    for a, r, h in zip(obs.angles, obs.ranges, obs.hit):
        ray = LineString([(0, 0), (8 * math.cos(a), 8 * math.sin(a))])
        hits = [Point(0, 0).distance(ray.intersection(Polygon(p).boundary)) for p in polys
                if ray.intersects(Polygon(p).boundary)]
        expect = min(hits) if hits else 8.0
        assert r == pytest.approx(expect, abs=1e-9)
        assert h == bool(hits)
    np.testing.assert_allclose(np.hypot(*(obs.points - obs.position).T), obs.ranges[obs.hit])


def test_clearance_is_true_surface_distance():
    s = scene(obstacles=[{"type": "circle", "center": [5, 0], "radius": 1.0}], target={"position": [0, 10]})
    ep = simulate(s, make_planner("straight"), 0)
    assert ep.clearance[0] == pytest.approx(5 - 1 - 0.5)


# ------------------------------------------------------------------ positions recorded at an event


def _linear(center, velocity, radius=1.0):
    return {"type": "circle", "center": list(center), "radius": radius,
            "motion": {"type": "linear", "velocity": list(velocity), "bounce": False}}


def test_moving_obstacles_are_recorded_where_they_are_at_a_mid_step_collision():
    """The last recorded centres are those at the contact instant (linear motion: c0 + v·t), discs touching."""
    hit, far = _linear([5, -6], [0, 12]), _linear([30, 10], [-0.7, 0.3], radius=0.5)
    ep = simulate(scene(robot={"speed": 10.0}, obstacles=[hit, far]), FixedHeading(0.0), 0)
    assert ep.outcome == "collision" and ep.steps == 1 and 0 < ep.times[-1] < 1
    t = ep.times[-1]
    truth = np.array([[5, -6 + 12 * t], [30 - 0.7 * t, 10 + 0.3 * t]])
    np.testing.assert_allclose(ep.obstacles[-1], truth, atol=1e-12)
    assert np.abs(ep.obstacles[-1] - [[5, 6], [29.3, 10.3]]).max() > 1.0  # not the end of the full step
    robot = Point(ep.trajectory[-1]).buffer(0.5, quad_segs=256)
    disc = Point(ep.obstacles[-1][0]).buffer(1.0, quad_segs=256)
    assert robot.distance(disc) < 1e-4 and robot.intersection(disc).area < 1e-6  # touching: contact, no overlap


def test_moving_obstacles_are_recorded_where_they_are_when_the_target_is_reached_mid_step():
    ep = simulate(scene(target={"position": [4.5, 0]}, obstacles=[_linear([0, 10], [0.4, -0.3])]),
                  make_planner("straight"), 0)
    assert ep.outcome == "reached" and ep.times[-1] == pytest.approx(4.5)  # lands on the target mid-step 5
    np.testing.assert_allclose(ep.obstacles[-1], [[0.4 * 4.5, 10 - 0.3 * 4.5]], atol=1e-12)


# ------------------------------------------------------------------ collisions classified


def _oracle_avoidable(p0, heading0, lim, speed, dt, radius, static=(), movers=(), n=CONTROL_FAN) -> bool:
    """Some command of the control set (stop, or n headings within ±lim at full speed) is contact-free (shapely)."""
    ends = [tuple(p0)] + [(p0[0] + speed * dt * math.cos(h), p0[1] + speed * dt * math.sin(h))
                          for h in heading0 + np.linspace(-lim, lim, n)]
    return any(step_is_contact_free(tuple(p0), e, radius, static, movers) for e in ends)


def test_driving_into_a_wall_is_an_at_fault_collision_with_that_wall():
    """straight into a wall: the wall (index 2) is named, static, speed 0; stopping was clear, so at fault."""
    wall = {"type": "wall", "from": [10.25, -5], "to": [10.25, 5], "thickness": 0.5}
    others = [{"type": "circle", "center": [5, 8], "radius": 1.0}, {"type": "polygon", "points": [[3, -9], [6, -9], [5, -6]]}]
    s = scene(obstacles=[*others, wall])
    ep = simulate(s, make_planner("straight"), 0)
    (c,) = ep.collisions
    assert (c.kind, c.obstacle, c.type, c.speed, c.step) == ("static", 2, "wall", 0.0, ep.steps)
    assert c.avoidable and c.t == pytest.approx(ep.times[-1])
    assert "static obstacle 2 (wall)" in ep.events[-1] and "at fault" in ep.events[-1]
    shapes = [Polygon(geo.wall_polygon((10.25, -5), (10.25, 5), 0.5)), Point(5, 8).buffer(1.0), Polygon(others[1]["points"])]
    assert _oracle_avoidable(ep.trajectory[-2], ep.poses[-2, 2], math.pi, 1.0, 1.0, 0.5, static=shapes)
    assert episode_metrics(ep)["collisions_at_fault"] == 1 and episode_metrics(ep)["collision_kind"] == "static"


def test_hit_from_behind_by_a_disc_it_cannot_escape_is_not_at_fault():
    """A disc at 10 m/s from behind: no heading at any speed, nor stopping, keeps the robot clear."""
    chaser = _linear([-4, 0], [10, 0])
    s = scene(obstacles=[{"type": "circle", "center": [30, 12], "radius": 1.0}, chaser])
    ep = simulate(s, make_planner("straight"), 0)
    (c,) = ep.collisions
    assert (c.kind, c.obstacle, c.type, c.step, c.avoidable) == ("moving", 1, "circle", 1, False)
    assert c.speed == pytest.approx(10.0)
    assert "moving obstacle 1 (circle, 10.00 m/s), not avoidable" in ep.events[-1]
    assert episode_metrics(ep)["collisions_at_fault"] == 0 and episode_metrics(ep)["collision_kind"] == "moving"
    movers = [((-4, 0), (6, 0), 1.0)]
    for v in (0.25, 0.5, 0.75, 1.0):  # a superset of the control set: finer fan, intermediate speeds
        assert not _oracle_avoidable((0.0, 0.0), 0.0, math.pi, v, 1.0, 0.5, movers=movers, n=721)


def test_the_turn_rate_limit_decides_whether_a_head_on_disc_could_be_dodged():
    """Head-on at 10 m/s: a 90° swerve at 3 m/s escapes, ±0.1 rad of turn does not."""
    s = dict(robot={"speed": 3.0, "heading": 0.0}, obstacles=[_linear([8, 0], [-10, 0])])
    free = simulate(scene(**s), FixedHeading(0.0), 0)
    s["robot"]["max_turn_rate"] = 0.1
    limited = simulate(scene(**s), FixedHeading(0.0), 0)
    assert free.collisions[0].avoidable and not limited.collisions[0].avoidable
    movers = [((8, 0), (-2, 0), 1.0)]
    assert _oracle_avoidable((0.0, 0.0), 0.0, math.pi, 3.0, 1.0, 0.5, movers=movers, n=721)
    assert not _oracle_avoidable((0.0, 0.0), 0.0, 0.1, 3.0, 1.0, 0.5, movers=movers, n=721)


@pytest.mark.parametrize("hit, kind", [
    ({"type": "circle", "center": [9, 0.3], "radius": 1.0}, "circle"),
    ({"type": "random_circles", "count": 1, "region": [9, -0.01, 9.01, 0.01], "radius": [1.0, 1.01],
      "speed": [0.0, 0.0]}, "random_circles"),
    ({"type": "polygon", "points": [[9, -1], [11, -1], [10, 1]]}, "polygon"),
])
def test_a_static_collision_names_the_obstacle_touched(hit, kind):
    """Whatever else is around, the entry touched is named (its index in the scenario's list)."""
    around = [{"type": "circle", "center": [20, 6], "radius": 1.0}, {"type": "polygon", "points": [[3, -9], [6, -9], [5, -6]]}]
    ep = simulate(scene(obstacles=[*around, hit, {"type": "circle", "center": [30, 0], "radius": 1.0}]),
                  make_planner("straight"), 0)
    (c,) = ep.collisions
    assert (c.kind, c.obstacle, c.type, c.speed, c.avoidable) == ("static", 2, kind, 0.0, True)


def test_leaving_the_bounds_names_the_side_and_is_at_fault():
    ep = simulate(scene(), FixedHeading(math.pi / 2), 0)
    (c,) = ep.collisions
    assert (c.kind, c.obstacle, c.type, c.avoidable) == ("bounds", None, "y_max", True)


def _crowd(seed: int, n: int = 8):
    """n discs in straight-line motion (no bounce) across the robot's way, drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    discs = []
    for _ in range(n):
        c, rad = rng.uniform((5, -8), (40, 8)), rng.uniform(0.5, 1.5)
        speed, ang = rng.uniform(0.5, 4.0), rng.uniform(-np.pi, np.pi)
        discs.append((c, speed * np.array([math.cos(ang), math.sin(ang)]), rad))
    return scene(obstacles=[_linear(c, v, r) for c, v, r in discs]), discs


def test_collision_verdicts_agree_with_shapely_over_random_crowds():
    """The named disc touches the robot at the contact instant; 'avoidable' matches the oracle's verdict."""
    verdicts = []
    for seed in range(40):
        s, discs = _crowd(seed)
        ep = simulate(s, make_planner("straight"), 0)
        if ep.outcome != "collision":
            assert ep.collisions == () and episode_metrics(ep)["collisions_at_fault"] == 0
            continue
        (c,) = ep.collisions
        assert c.kind == "moving"
        t0, t1 = ep.times[-2], ep.times[-1]
        at_contact = np.array([c0 + v * t1 for c0, v, _ in discs])
        np.testing.assert_allclose(ep.obstacles[-1], at_contact, atol=1e-9)
        c0, v, rad = discs[c.obstacle]
        assert Point(ep.trajectory[-1]).distance(Point(at_contact[c.obstacle])) == pytest.approx(0.5 + rad, abs=1e-9)
        assert c.speed == pytest.approx(np.hypot(*v))
        movers = [(tuple(c0 + v * t0), tuple(c0 + v * (t0 + 1.0)), r) for c0, v, r in discs]
        expect = _oracle_avoidable(ep.trajectory[-2], ep.poses[-2, 2], math.pi, 1.0, 1.0, 0.5, movers=movers)
        assert c.avoidable == expect, seed
        verdicts.append(c.avoidable)
    assert True in verdicts and False in verdicts  # both kinds of verdict were exercised


def test_simulate_checks_its_arguments():
    from vulturenav.planners import make_planner as mk

    with pytest.raises(TypeError, match="expected a Planner"):
        simulate("paper-map1", "avoa")
    for bad in ({"max_steps": 0}, {"max_steps": -1}, {"seed": 1.5}, {"seed": -1}):
        with pytest.raises(ValueError):
            simulate("paper-map1", mk("straight"), **bad)
