"""Fuzzy-WDO on moving obstacles and in clutter (issue 14): the approach rate, the speed rules, the local
target, outcomes.

The clutter family (tests/peer_scenes.py) is not among the tuning scenes
(src/vulturenav/data/fuzzy_wdo_training/), nor is paper-dynamic-obstacles, nor are the generated
scenes of generation seed 5 (the training holds generation seed 11's).
"""

from __future__ import annotations

import numpy as np
import pytest

from oracles import static_shapes, step_is_contact_free
from peer_scenes import clutter
from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.generate import generate
from vulturenav.metrics import circling_windows
from vulturenav.planners import fuzzy_wdo, make_planner
from vulturenav.scenario import Scenario, load_scenario
from vulturenav.sim import simulate



def circling(ep, speed: float = 0.5) -> int:
    """The episode's 10 s windows of circling in place (the small scenes' robot drives 0.5 m/s, the built-ins' 1 m/s)."""
    return circling_windows(ep.trajectory, ep.dt, speed)


def test_reaches_the_target_among_the_paper_moving_obstacles():
    scene = load_scenario("paper-dynamic-obstacles")
    got = [simulate(scene, make_planner("fuzzy-wdo"), seed=s, record_infos=False).outcome for s in range(10)]
    assert got.count("reached") >= 9, got


def test_no_circling_in_place_in_clutter():
    # 20 cylinders (r 0.075 m) in 6 m x 5.4 m, seeds 0-5: every episode reaches the target without one 10 s
    # stretch of circling, within the family's 500 steps (183-215 steps; the first revision, with the step
    # guard's 80 % speed cap, needed 1000 for seed 1's 810-step detour by a local target)
    eps = [simulate(clutter(20, max_steps=500), make_planner("fuzzy-wdo"), seed=s, record_infos=False) for s in range(6)]
    assert [e.outcome for e in eps] == ["reached"] * 6
    assert [circling(e) for e in eps] == [0] * 6


def test_generated_clutter_is_crossed_without_circling_or_contact():
    # the generator's clutter (robot r 0.2 m at 0.5 m/s, 720 beams, cylinders r 0.075 m in 10 m x 6 m, clumped),
    # generation seed 5, scenes 2-4: before the fix (commit 008a655) scenes 2 and 4 circled (19 and 116 windows
    # of 10 s with < 0.25 m net progress) and scene 3 crept into a cylinder
    scenes = generate("clutter", n=5, seed=5)[2:]
    eps = [simulate(load_scenario(d), make_planner("fuzzy-wdo"), seed=0, record_infos=False) for d in scenes]
    assert [e.outcome for e in eps] == ["reached"] * 3
    assert circling(eps[0]) == 0 and circling(eps[2]) == 0


def _pocket(depth: float = 2.0, width: float = 2.0, max_steps: int = 600) -> Scenario:
    """A U of thin walls (0.1 m) open towards the robot, its bottom at x = 4.5 m across the line to the target."""
    y0, y1, x = 3.0 - width / 2, 3.0 + width / 2, 4.5
    walls = [((x, y0), (x, y1)), ((x - depth, y0), (x, y0)), ((x - depth, y1), (x, y1))]
    return load_scenario({
        "name": "test-pocket", "world": {"bounds": [0, 0, 8, 6], "dt": 0.1, "max_steps": max_steps},
        "robot": {"start": [0.6, 3.0], "heading": 0.0, "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 360}, "target": {"position": [7.4, 3.0], "tolerance": 0.2},
        "obstacles": [{"type": "wall", "from": list(a), "to": list(b), "thickness": 0.1} for a, b in walls]})


def test_boundary_following_gets_the_robot_out_of_a_pocket_facing_the_target():
    # a 2 m x 2 m pocket facing the target: the steering rules alone (with the local target, follow=false)
    # circle in it until the timeout (the shipped controller before the boundary following did too: 69 windows)
    scene = _pocket()
    without = simulate(scene, make_planner("fuzzy-wdo", {"follow": False}), seed=0, record_infos=False)
    assert without.outcome == "timeout" and circling(without) > 50
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=True)
    assert ep.outcome == "reached" and circling(ep) == 0
    assert any(info["following"] for info in ep.infos)  # by the boundary following
    assert not ep.collisions


U_TRAP = [((18.0, 11.0), (18.0, 19.0)), ((10.0, 11.0), (18.0, 11.0)), ((10.0, 19.0), (18.0, 19.0))]  # 8 m x 8 m, open to the start


def _walled(walls, target, max_steps: int, name: str, width: float = 30.0, height: float = 30.0,
            motion: dict | None = None) -> Scenario:
    """A room at the built-ins' scale (r 0.5 m, 1 m/s, dt 0.5 s, 180 beams, 5 m), the start midway up its left end, walls 0.5 m thick."""
    return load_scenario({
        "name": name, "world": {"bounds": [0, 0, width, height], "dt": 0.5, "max_steps": max_steps},
        "robot": {"start": [3.0, height / 2], "heading": 0.0, "radius": 0.5, "speed": 1.0},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 180},
        "target": {"position": list(target), "tolerance": 0.5, **({"motion": motion} if motion else {})},
        "obstacles": [{"type": "wall", "from": list(a), "to": list(b), "thickness": 0.5} for a, b in walls]})


def _contact_free(ep, scene) -> bool:
    """Every step of the episode keeps the robot's disc clear of the static obstacles (shapely, tests/oracles.py)."""
    shapes, t = static_shapes(scene), ep.trajectory
    return all(step_is_contact_free(t[k], t[k + 1], scene.robot.radius, shapes) for k in range(len(t) - 1))


def test_boundary_following_leaves_a_deep_u_trap_facing_the_target():
    # an 8 m x 8 m U (like paper-map3's) open towards the robot, its bottom across the line to the target 24 m away:
    # the rules alone (follow=false) circle in it until the timeout, and so did the boundary following of the
    # third revision (its leave rule "nearer and the way clear", with a 10 s limit: 6 windows, timeout); the
    # complete following (DistBug's leave rule against the episode's record) goes round the arm and out
    scene = _walled(U_TRAP, (27.0, 15.0), 400, "test-u-trap")
    without = simulate(scene, make_planner("fuzzy-wdo", {"follow": False}), seed=0, record_infos=False)
    assert without.outcome == "timeout" and circling(without, 1.0) > 0
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=True)
    assert ep.outcome == "reached" and circling(ep, 1.0) == 0
    assert any(info["following"] for info in ep.infos) and any(info["leaving"] for info in ep.infos)
    assert not ep.collisions and _contact_free(ep, scene)


def test_a_following_that_closes_its_laps_tries_the_other_side_then_gives_up():
    # the target walled in (a closed 6 m square): no leave point exists; lap 1 against the record, lap 2 against
    # the lap's own least distance (DistBug), lap 3 on the other side, then gave_up -- not a timeout
    c = [(17.0, 12.0), (23.0, 12.0), (23.0, 18.0), (17.0, 18.0)]
    scene = _walled([(c[i], c[(i + 1) % 4]) for i in range(4)], (20.0, 15.0), 600, "test-walled-in")
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=True)
    assert ep.outcome == "gave_up" and ep.steps < 600
    assert {info.get("side") for info in ep.infos if info["following"]} == {1, -1}
    assert _contact_free(ep, scene)


def test_a_following_squeezed_between_a_disc_and_the_edge_keeps_clear_of_the_edge():
    # a generated chase scene with large discs (seed 100, scene 1): the following passes between a disc and the
    # world's edge, a gap narrower than the follow disc; the step guard with the robot's own disc (where the follow
    # disc grazes) let it creep at a grazing angle into the edge, which is sampled every 0.1 m, a collision at
    # step 304 (its margin ran along the step, not across it; so in 4 of 30 such scenes)
    data = generate("chase", n=2, seed=100, radius_range=[1.0, 2.0], count_range=[8, 14], speed_range=[0.6, 0.9],
                    waypoint_range=[5, 8])[1]
    scene = load_scenario(data)
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=False)
    x0, y0, x1, y1 = scene.world.bounds
    t = ep.trajectory
    edge = np.minimum.reduce([t[:, 0] - x0, t[:, 1] - y0, x1 - t[:, 0], y1 - t[:, 1]])
    assert not ep.collisions and edge.min() > scene.robot.radius


def test_a_target_walking_away_from_a_trap_is_followed_not_given_up():
    # the U of the test above, in a 120 m long room; the target starts 3 m behind its bottom and walks away along
    # the room at half the robot's speed to a stop 94 m on: the record (met while the target was near) and the
    # laps' least distances were distances to where the target had been, so no leave held and the following gave
    # up after three laps, though the target was always reachable; the laps' least distances now widen by the
    # target's travel (the triangle inequality; the record does not), and in a static world nothing changes
    scene = _walled(U_TRAP, (21.0, 15.0), 600, "test-walking-away", width=120.0,
                    motion={"type": "waypoints", "points": [[115.0, 15.0]], "speed": 0.5, "loop": False})
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=True)
    assert any(info["following"] for info in ep.infos)
    assert ep.outcome == "reached" and not ep.collisions


def test_laps_round_a_trap_while_the_target_moves_do_not_give_up():
    # the same U in a 60 m x 40 m room, the target walking up and down a line 22 m behind it for ever (0.7 m/s):
    # with the lap distances widened by the target's travel (test above) but the laps counted as before, a
    # following gave up at t = 94 s (its "no leave point either way round" proves nothing about a target that is
    # elsewhere by then); laps closed while the target moved are now counted afresh, and the robot catches it
    walls = [((a[0], a[1] + 5.0), (b[0], b[1] + 5.0)) for a, b in U_TRAP]
    scene = _walled(walls, (21.0, 20.0), 600, "test-up-and-down", width=60.0, height=40.0,
                    motion={"type": "waypoints", "points": [[40.0, 20.0], [40.0, 3.0], [40.0, 37.0]], "speed": 0.7,
                            "loop": True})
    ep = simulate(scene, make_planner("fuzzy-wdo"), seed=0, record_infos=False)
    assert ep.outcome == "reached" and not ep.collisions


def test_a_following_that_stands_still_keeps_its_path_short():
    # a robot boxed in (or pinned) while following: every step used to add a point to the lap's path, and the
    # loop test looked at all of them, so time grew with the square of the steps (8000 steps: 30 s); a stop or
    # a crawl now adds none, so the path is bounded by the arc length driven
    task = _task()
    planner = make_planner("fuzzy-wdo")
    planner.reset(task)
    planner.follow = fuzzy_wdo.FollowState(side=1, d_min=10.0)
    for k in range(200):
        assert planner.lap_closed(_observation(k, (1e-4 * k, 0.0), (30.0, 30.0)), 10.0 - 1e-4 * k) is None
    assert len(planner.follow.path) <= 2
    assert planner.follow.path[-1][4] == pytest.approx(10.0 - 1e-4 * 199)  # the least distance is kept


@pytest.mark.parametrize("item", ["universe_points=100000000", "universe_points=1000000000000"])
def test_a_huge_output_universe_is_one_line_not_gigabytes(item):
    from typer.testing import CliRunner

    from vulturenav.cli import app

    result = CliRunner().invoke(app, ["run", "paper-map1", "--planner", "fuzzy-wdo", "--set", item, "--max-steps", "5"])
    assert result.exit_code == 2
    assert "universe_points" in result.output and len(result.output.strip().splitlines()) == 1


def test_a_lap_closes_after_one_round_not_while_standing_still():
    task = _task()  # r 0.5 m, 0.5 m per step: the loop radius is 1 m, a lap needs 4 m of path
    planner = make_planner("fuzzy-wdo")
    planner.reset(task)
    planner.follow = fuzzy_wdo.FollowState(side=1, d_min=10.0)
    for k in range(30):  # stopped on the boundary (an obstacle crossing ahead): no lap
        assert planner.lap_closed(_observation(k, (0.0, 0.0), (30.0, 30.0)), 10.0) is None
    planner.follow = fuzzy_wdo.FollowState(side=1, d_min=10.0)
    ring = [(2.0 * np.sin(a), 2.0 - 2.0 * np.cos(a)) for a in np.linspace(0.0, 2 * np.pi, 26)]  # 25 steps of 0.5 m
    laps = []
    for k, p in enumerate(ring):
        obs = _observation(k, p, (30.0, 30.0))
        obs = Observation(step=k, t=obs.t, position=obs.position, heading=float(np.linspace(0.0, 2 * np.pi, 26)[k]),
                          angles=obs.angles, ranges=obs.ranges, hit=obs.hit, target=obs.target)
        laps.append(planner.lap_closed(obs, 10.0 - p[0]))
    # closed two steps before the start point, 0.995 m from it (within the loop radius), with the lap's least
    # distance (10 m - the ring's largest x, 1.996 m)
    assert all(lap is None for lap in laps[:23]) and laps[23] == pytest.approx(8.0, abs=0.01)


def test_a_loop_back_to_a_place_left_seconds_ago_starts_boundary_following():
    task = _task()  # dt 0.5 s, 1 m/s: the circling distance is 0.5 m, stuck_s 5 s = 10 steps, a window 20 steps
    planner = make_planner("fuzzy-wdo")
    planner.reset(task)
    none = np.empty((0, 2))
    ring = [(2.5 * np.cos(a), 2.5 * np.sin(a)) for a in np.linspace(0.0, 2 * np.pi, 13)]  # a loop of 12 steps of 1.3 m
    for k, p in enumerate(ring[:12]):  # never stuck, never within 1 m of a place 5 s or more ago
        _target(planner, _observation(k, p, (30.0, 30.0)), none)
        assert planner.follow is None
    _target(planner, _observation(12, ring[12], (30.0, 30.0)), none)  # back where it was 12 steps (6 s) ago
    assert planner.follow is not None


def test_local_target_after_a_stall_and_back_on_progress():
    task = _task()  # target 10 m ahead, dt 0.5 s: stall_s = 10 s is 20 steps
    planner = make_planner("fuzzy-wdo", {"stall_s": 10.0, "escape_s": 4.0, "stuck_s": 100.0})  # the stall alone
    planner.reset(task)
    wall = np.array([[1.0 + 0.1 * k, y] for k in range(3) for y in np.arange(-3.0, 0.05, 0.1)])  # blocks the right
    goals = []
    for k in range(25):  # standing still: no progress
        obs = _observation(k, (0.0, 0.0), (30.0, 30.0))
        goals.append(_target(planner, obs, wall))
    assert np.allclose(goals[0], task.target) and np.allclose(goals[19], task.target)  # t = 9.5 s
    assert np.allclose(goals[20], (0.0, 4.0)) and np.allclose(goals[24], (0.0, 4.0))  # square to the target's bearing, on the freer (left) side, 4 s ahead
    # progress (one robot radius nearer than the best before the switch) gives the target back
    back = _target(planner, _observation(26, (0.6, 0.0), (30.0, 30.0)), wall)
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


def test_circling_windows_count_ten_second_windows_without_net_progress():
    t = np.arange(301) * 0.1  # 30 s at dt = 0.1 s, 0.5 m/s: a window is 100 steps, circling below 0.25 m net
    loops = np.column_stack((0.1 * np.cos(t), 0.1 * np.sin(t)))  # a 0.1 m circle: never 0.25 m from where it was
    straight = np.column_stack((0.05 * np.arange(301), np.zeros(301)))
    assert circling_windows(loops, 0.1, 0.5) == 201  # every window (301 positions - 100)
    assert circling_windows(straight, 0.1, 0.5) == 0
    # 10 s of loops between two straight runs: only the windows that begin and end near the loop (a few
    # steps either side of it, 0.05 m per step), not the 100 windows that overlap it
    path = np.concatenate((straight[:100], straight[99] + loops[:101] - loops[0], straight[99] + straight[1:101]))
    assert 0 < circling_windows(path, 0.1, 0.5) <= 20
    assert circling_windows(loops[:100], 0.1, 0.5) == 0  # shorter than a window: none
    assert circling_windows(loops, 0.5, 1.0) > 0  # the window is 20 steps at dt = 0.5 s, 0.5 m at 1 m/s


def _target(planner, obs: Observation, pts: np.ndarray) -> np.ndarray:
    """One step of the steering target, the position remembered first as plan() does."""
    planner.remember(obs.position)
    return planner.steering_target(obs, pts)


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


def test_step_guard_leaves_the_full_speed_in_the_open_and_stops_short_of_contact():
    task = _task()  # 1 m/s, dt 0.5 s: a 0.5 m step; r 0.5 m, so the guard's margin is 0.025 m
    planner = make_planner("fuzzy-wdo", {"speed_rules": False, "max_steer_deg": 1e-3})  # steering ~ straight on
    planner.reset(task)
    assert planner.plan(_observation(0, (0.0, 0.0), (30.0, 30.0))).speed is None  # open: full speed (was 95 %)
    planner.reset(task)
    # a disc whose surface is 0.3 m in front of the robot's: the step ends 0.025 m short of it
    assert planner.plan(_observation(0, (0.0, 0.0), (1.3, 0.0))).speed == pytest.approx((0.3 - 0.025) / 0.5, abs=1e-3)


def test_a_stuck_robot_switches_to_a_local_target_before_the_stall_time():
    task = _task()  # dt 0.5 s, 1 m/s: stuck_s = 5 s is 10 steps, stall_s = 10 s is 20
    planner = make_planner("fuzzy-wdo", {"stuck_s": 5.0, "stall_s": 10.0})
    planner.reset(task)
    none = np.empty((0, 2))
    goals = [_target(planner, _observation(k, (0.01 * (k % 2), 0.0), (30.0, 30.0)), none) for k in range(12)]
    assert np.allclose(goals[9], task.target)  # 4.5 s of dithering on the spot: still the target
    assert not np.allclose(goals[10], task.target)  # 5 s: a local target square to the bearing, escape_s (10 s) ahead
    assert abs(goals[10][0]) < 0.1 and abs(goals[10][1]) == pytest.approx(10.0, abs=0.1)


def test_approach_rate_ignores_the_robots_own_motion():
    planner = make_planner("fuzzy-wdo")
    planner.reset(_task())
    rates = [planner.approach(_observation(k, (0.5 * k, 0.0), (4.0, 0.3)))[0] for k in range(4)]
    assert max(rates) == pytest.approx(0.0, abs=0.05)  # driving at a static disc is no approach


def test_approach_rate_measures_a_moving_obstacle():
    planner = make_planner("fuzzy-wdo")
    planner.reset(_task())
    # a disc coming from the left at 1.2 m/s (0.6 m per 0.5 s step) while the robot stands still
    rates, drifts = zip(*[planner.approach(_observation(k, (0.0, 0.0), (0.0, 4.5 - 0.6 * k))) for k in range(4)])
    assert rates[0] == 0.0 and rates[1] == 0.0  # it must persist over two steps
    assert rates[3] == pytest.approx(1.2, abs=0.1)  # in units of the robot's speed (1 m/s)
    assert drifts == (0.0,) * 4  # straight at the robot: a steady bearing


def test_bearing_drift_tells_a_disc_crossing_ahead_from_one_coming_at_the_robot():
    planner = make_planner("fuzzy-wdo")
    planner.reset(_task())
    # a disc 3 m ahead-left moving right across the robot's path at 1.2 m/s: its bearing drifts to the front
    got = [planner.approach(_observation(k, (0.0, 0.0), (3.0, 2.4 - 0.6 * k))) for k in range(4)]
    rate, drift = got[3]
    assert rate > 0.3 and drift > 0.2  # rad/s: "forward", fully
    bp = fuzzy_wdo.unpack(fuzzy_wdo.load_params())
    crossing = fuzzy_wdo.speed_fraction(5.0, 3.0, bp, 0.1, drift=0.5)
    steady = fuzzy_wdo.speed_fraction(5.0, 3.0, bp, 0.1, drift=0.0)
    assert crossing == pytest.approx(0.1) and steady == pytest.approx(1.0)  # let it pass / slowing would not help


def test_speed_rules_slow_for_approaching_obstacles_and_near_fronts():
    bp = fuzzy_wdo.unpack(fuzzy_wdo.load_params())
    free = fuzzy_wdo.speed_fraction(5.0, 0.0, bp, 0.1)
    assert free == pytest.approx(1.0)
    assert fuzzy_wdo.speed_fraction(5.0, 3.0, bp, 0.1) == pytest.approx(0.1)  # fast approach, crossing ahead: crawl
    assert fuzzy_wdo.speed_fraction(0.0, 0.0, bp, 0.1) < 0.6  # near front: slow
    ante, cons = fuzzy_wdo.speed_table()
    assert ante.shape == (18, 3) and len({tuple(a) for a in ante}) == 18
    # more caution never speeds up: the consequent falls with a nearer front and, for an obstacle crossing
    # ahead, with a faster approach; a steady bearing never slows more than a crossing one
    table = dict(zip(map(tuple, ante), cons))
    for f in range(3):
        for a in range(3):
            for b in range(2):
                assert table[(f, a, b)] <= table[(min(f + 1, 2), a, b)]
                assert table[(f, a, b)] >= table[(f, min(a + 1, 2), b)] or b == 1
                assert table[(f, a, 0)] <= table[(f, a, 1)]


def test_side_obstacle_makes_a_medium_turn_away():
    _, cons = fuzzy_wdo.rule_table()
    ante, _ = fuzzy_wdo.rule_table()
    lookup = {tuple(a): c - 3 for a, c in zip(ante, cons)}
    assert lookup[(2, 0, 2, 2)] == -2  # far ahead, left near, right far, target ahead: medium turn right
    assert lookup[(2, 2, 0, 2)] == 2
