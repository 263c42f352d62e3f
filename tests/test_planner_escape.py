"""The progress monitor, the map guidance and the escape mode: completeness in static scenes."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from oracles import static_shapes
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic.escape import MapGuidance, ProgressMonitor
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

SENSOR_RANGE = 5.0


def scene(name, bounds, target, walls, max_steps):
    """A static scenario of 0.4 m thick walls, start (0, 0), the paper's robot and lidar."""
    return load_scenario({
        "name": name, "world": {"bounds": bounds, "dt": 0.5, "max_steps": max_steps},
        "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
        "sensor": {"range": SENSOR_RANGE, "fov_deg": 360, "beams": 180},
        "target": {"position": target, "tolerance": 0.5},
        "obstacles": [{"type": "wall", "from": a, "to": b, "thickness": 0.4} for a, b in walls],
    })


DEPTH = 2 * SENSOR_RANGE  # the U is twice as deep as the sensor reaches
U_TRAP = scene("deep-u", [-5, -20, 45, 20], [32, 0],
               [([20, -6], [20, 6]), ([20 - DEPTH, 6], [20, 6]), ([20 - DEPTH, -6], [20, -6])], 800)
ENCLOSED = scene("enclosed", [-5, -12, 32, 12], [20, 0],
                 [([16, -4], [24, -4]), ([24, -4], [24, 4]), ([24, 4], [16, 4]), ([16, 4], [16, -4])], 2000)


def test_progress_monitor_stalls_only_without_progress():
    mon = ProgressMonitor(window=5, min_gain=0.25)
    mon.reset(10.0)
    assert not any(mon.update(10.0 - 0.5 * k) for k in range(1, 20))  # steady progress
    assert [mon.update(0.6) for _ in range(5)] == [False] * 4 + [True]
    mon.reset(10.0)
    # a target running away by 0.5 m per step while the robot keeps its distance: not a stall
    assert not any(mon.update(10.0, target_shift=0.5) for _ in range(10))


def test_guidance_finds_a_gap_the_robot_fits_and_proves_a_closed_ring_unreachable():
    cell = 0.2
    g = MapGuidance((0, 0, 20, 20), cell, (0.0, 0.0), 0.4, radius=0.5)
    n = int(20 / cell)
    occ = np.zeros((n, n), bool)
    xs = (np.arange(n) + 0.5) * cell
    wall = np.abs(xs - 10.0) < 0.15  # a wall across the world at x = 10 ...
    gap = np.abs(xs - 5.0) < 0.6  # ... with a 1.2 m gap at y = 5 (the robot is 1 m wide)
    occ[np.ix_(wall, ~gap)] = True
    assert g.plan(occ, np.array([3.0, 15.0]), np.array([17.0, 15.0]))
    assert LineString(g.path).intersects(Point(10.0, 5.0).buffer(0.6))  # through the gap
    occ[np.ix_(wall, gap)] = True  # closed: unreachable
    assert not g.plan(occ, np.array([3.0, 15.0]), np.array([17.0, 15.0]))


def test_a_u_trap_twice_as_deep_as_the_sensor_range_is_solved_by_the_escape():
    ep = simulate(U_TRAP, make_planner("avoa"), seed=0)
    assert ep.outcome == "reached"
    walls = static_shapes(U_TRAP)
    path = LineString(ep.trajectory)
    assert min(path.distance(w) for w in walls) >= U_TRAP.robot.radius - 1e-9
    assert any(info and info["mode"] == "escape" for info in ep.infos)
    bare = simulate(U_TRAP, make_planner("avoa", {"escape": "none"}), seed=0, max_steps=300)
    inside = Polygon([(20 - DEPTH, -6), (20, -6), (20, 6), (20 - DEPTH, 6)])
    assert bare.outcome == "timeout" and inside.contains(Point(bare.trajectory[-1]))


@pytest.mark.parametrize("planner", ("avoa", "grid"))
def test_an_enclosed_target_ends_with_gave_up_not_timeout(planner):
    ep = simulate(ENCLOSED, make_planner(planner), seed=1)
    assert ep.outcome == "gave_up", ep.events
    assert ep.steps < ENCLOSED.world.max_steps
    walls = static_shapes(ENCLOSED)
    assert min(LineString(ep.trajectory).distance(w) for w in walls) >= ENCLOSED.robot.radius - 1e-9
    # it gave up outside the box, having gone far enough round it to see it closed
    box = Polygon([(16, -4), (24, -4), (24, 4), (16, 4)])
    assert not box.contains(Point(ep.trajectory[-1]))


def test_a_reachable_target_behind_an_open_box_is_reached():
    """The same box with a 1.3 m door on the far side (the robot is 1 m wide): escape must go through it."""
    walls = [([16, -4], [24, -4]), ([24, -4], [24, -0.65]), ([24, 0.65], [24, 4]), ([24, 4], [16, 4]),
             ([16, 4], [16, -4])]
    sc = scene("open-box", [-5, -12, 32, 12], [20, 0], walls, 2000)
    ep = simulate(sc, make_planner("avoa"), seed=0)
    assert ep.outcome == "reached", ep.events


def test_compiled_sight_test_matches_the_sampled_definition():
    """escape.segment_clear against the readable definition: linspace samples, cell of each, clipped, all >= need."""
    from vulturenav.planners.metaheuristic.escape import farthest_in_sight, segment_clear

    rng = np.random.default_rng(7)
    for _ in range(300):
        field = rng.uniform(0, 1, (int(rng.integers(3, 30)), int(rng.integers(3, 30))))
        cell, x0, y0, need = float(rng.uniform(0.1, 0.5)), float(rng.uniform(-2, 0)), float(rng.uniform(-2, 0)), 0.2
        a, b = rng.uniform(-3, 8, 2), rng.uniform(-3, 8, 2)
        n = int(np.hypot(*(b - a)) / cell) + 2
        t = np.linspace(0.0, 1.0, n)
        i = np.clip(((a[0] + t * (b[0] - a[0]) - x0) / cell).astype(int), 0, field.shape[0] - 1)
        j = np.clip(((a[1] + t * (b[1] - a[1]) - y0) / cell).astype(int), 0, field.shape[1] - 1)
        assert segment_clear(field, need, x0, y0, cell, *a, *b) == bool(field[i, j].min() >= need)
        path = rng.uniform(-3, 8, (6, 2))
        k = farthest_in_sight(field, need, x0, y0, cell, *a, path, 0, 5)
        assert k == 1 or segment_clear(field, need, x0, y0, cell, *a, *path[k])
        assert all(not segment_clear(field, need, x0, y0, cell, *a, *path[m]) for m in range(k + 1, 6))


NARROW_U = scene("narrow-u", [-5, -12, 35, 12], [26, 0],
                 [([20, -2], [20, 2]), ([20 - DEPTH, 2], [20, 2]), ([20 - DEPTH, -2], [20, -2])], 800)


def test_blocked_line_enters_escape_before_the_u_stalls_the_robot():
    """A U as deep as twice the sensor range, 3.6 m wide inside: enter=blocked turns back once the lidar
    shows the back wall across the line to the target, still far from it; enter=stall drives on until
    the progress monitor stalls at the wall. The path is shorter by about twice the difference."""
    inside = Polygon([(20 - DEPTH, -2), (20, -2), (20, 2), (20 - DEPTH, 2)])
    deepest = {}
    length = {}
    for enter in ("blocked", "stall"):
        ep = simulate(NARROW_U, make_planner("avoa", {"enter": enter}), seed=0)
        assert ep.outcome == "reached", (enter, ep.events)
        deepest[enter] = max(x for x, y in ep.trajectory if inside.contains(Point(x, y)))
        length[enter] = LineString(ep.trajectory).length
    wall_face = 20 - 0.2  # the back wall's inner face
    assert wall_face - deepest["blocked"] > 0.5 * SENSOR_RANGE  # turned back with the wall still half a range away
    assert wall_face - deepest["stall"] < 2.0  # stalled near the wall (Eq. 5's clearance keeps it off)
    assert length["blocked"] < length["stall"] - 1.5 * (deepest["stall"] - deepest["blocked"])


def test_line_blocked_matches_shapely_on_the_memorys_points():
    """escape.line_blocked against shapely: a live cell's mean point within the radius of the segment."""
    from vulturenav.planners.metaheuristic.escape import line_blocked
    from vulturenav.planners.metaheuristic.sensing import StaticMemory

    rng = np.random.default_rng(3)
    for trial in range(40):
        mem = StaticMemory((0, 0, 10, 8), 0.2, pad=1.0)
        for step in range(3):
            mem.add(rng.uniform(-0.5, 10.5, (int(rng.integers(0, 12)), 2)), step)
        step = int(rng.integers(2, 6))
        live = mem.occupied(step).ravel()
        g = mem.grid
        pts = np.column_stack((g.sum_x[live] / g.count[live], g.sum_y[live] / g.count[live]))
        a, b = rng.uniform(-1, 11, 2), rng.uniform(-1, 11, 2)
        if trial % 5 == 0:
            b = a.copy()  # a point, not a segment
        radius = float(rng.uniform(0.05, 1.5))
        seg = LineString([a, b]) if trial % 5 else Point(a)
        want = bool(len(pts)) and min(seg.distance(Point(q)) for q in pts) < radius
        got = line_blocked(g.count, g.last, g.sum_x, g.sum_y, step - mem.recent, mem.x0, mem.y0, mem.cell, mem.ny,
                           *map(float, a), *map(float, b), radius)
        assert got == want


def test_progress_along_a_longer_new_path_is_not_taken_for_being_stuck():
    """The stuck count restarts when a replan lengthens the path; standing still is still stuck."""
    from vulturenav.planners.metaheuristic.escape import EscapeMode

    g = MapGuidance((0, -5, 30, 5), 0.2, (0.0, -5.0), 0.4, radius=0.5)
    mode = EscapeMode(g, ProgressMonitor(window=5, min_gain=0.25), 0.5, 2.0, 20, leave="gain", enter="stall")
    g.path = np.column_stack((np.linspace(0, 10, 101), np.zeros(101)))
    for x in np.arange(0.0, 4.0, 0.5):
        assert not mode._stuck(np.array([x, 0.0]))
    p = np.array([4.0, 0.0])  # a wall seen ahead: the new path is a 20 m detour
    g.path = np.vstack((np.column_stack((np.full(51, 4.0), np.linspace(0, 5, 51)))[:-1],
                        np.column_stack((np.linspace(4, 19, 151), np.full(151, 5.0)))))
    mode._replanned(p)
    for y in np.arange(0.0, 5.0, 0.3):  # 17 steps of progress along the new path, left > the old 6 m
        assert not mode._stuck(np.array([4.0, y]))
    assert any(mode._stuck(np.array([4.0, 4.8])) for _ in range(2 * 5))  # then standing still


def test_escape_map_keeps_a_once_seen_wall_only_without_movers():
    """A cell hit in one step is on the escape's map for good in a static scene, for `recent` steps with movers about."""
    from vulturenav.core import SensorSpec, Task

    task = Task(start=np.zeros(2), heading=0.0, target=np.array([8.0, 0.0]), target_tolerance=0.2, robot_radius=0.2,
                speed=0.5, dt=0.1, max_turn_rate=None, bounds=(-1.0, -3.0, 9.0, 3.0),
                sensor=SensorSpec(range=5.0, fov_deg=360.0, beams=360), max_steps=100)
    planner = make_planner("avoa")
    planner.reset(task)
    wall = np.column_stack((np.full(30, 5.0), np.linspace(-1.5, 1.5, 30)))
    planner.memory.add(wall, step=0)
    later = 50
    assert planner._map(later, dynamic=False).sum() == planner._map(0, dynamic=True).sum() > 0
    assert not planner._map(later, dynamic=True).any()
    assert planner._line_blocked(np.zeros(2), task.target, 0.2, -10**9)
    assert not planner._line_blocked(np.zeros(2), task.target, 0.2, later - planner.memory.recent)


def test_a_hit_seen_once_and_later_seen_through_leaves_the_escape_map():
    """A phantom (a noise outlier, a mover's first glimpse) hit once, then seen through from within reach, is
    forgotten as a point hit twice is: it neither blocks the line to the target nor keeps the escape active."""
    from vulturenav.core import Observation, SensorSpec, Task

    def after_seeing_through(hit_steps):
        sensor = SensorSpec(range=5.0, fov_deg=360.0, beams=180)
        task = Task(start=np.zeros(2), heading=0.0, target=np.array([10.0, 0.0]), target_tolerance=0.5,
                    robot_radius=0.5, speed=1.0, dt=0.5, max_turn_rate=None, bounds=(-5.0, -5.0, 15.0, 5.0),
                    sensor=sensor, max_steps=100)
        planner = make_planner("avoa", {"stall_travel": 8.0})  # held in place for 12 steps: no stall in them
        planner.reset(task, np.random.default_rng(0))
        angles = sensor.relative_angles
        ahead = int(np.argmin(np.abs(angles)))
        for step in range(12):  # 6 steps 3 m from the phantom (beyond reach), then 6 steps 1.5 m from it
            p = np.zeros(2) if step < 6 else np.array([1.5, 0.0])
            ranges, hit = np.full(len(angles), sensor.range), np.zeros(len(angles), dtype=bool)
            if step in hit_steps:
                ranges[ahead], hit[ahead] = 3.0, True
            planner.plan(Observation(step, 0.5 * step, p, 0.0, angles.copy(), ranges, hit, task.target.copy()))
        return planner.memory.grid.count.sum(), planner._line_blocked(p, task.target, 0.5, -10**9), planner.escape.active

    assert after_seeing_through({0, 1}) == (0, False, False)  # hit twice: carved
    assert after_seeing_through({0}) == (0, False, False)  # hit once: carved as well (it was kept, blocking the line)


def test_line_blocked_matches_shapely_on_dense_memories_and_lines_leaving_the_grid():
    """escape.line_blocked against shapely on dense memories, steep, flat and axis-parallel segments, segments
    that leave the grid and points stored in its edge cells from beyond it, radius 0 included."""
    import shapely
    from vulturenav.planners.metaheuristic.escape import line_blocked
    from vulturenav.planners.metaheuristic.sensing import StaticMemory

    rng = np.random.default_rng(11)
    for trial in range(300):
        w, h = rng.uniform(0.5, 20, 2)
        mem = StaticMemory((0, 0, w, h), float(rng.choice([0.05, 0.2, 0.37])), pad=float(rng.choice([0.0, 1.0])))
        for step in range(3):
            mem.add(rng.uniform(-2, max(w, h) + 2, (int(rng.integers(0, 200)), 2)), step)
        step = int(rng.integers(2, 6))
        live = mem.occupied(step).ravel()
        g = mem.grid
        pts = np.column_stack((g.sum_x[live] / g.count[live], g.sum_y[live] / g.count[live]))
        a, b = rng.uniform(-3, max(w, h) + 3, (2, 2))
        if trial % 4 == 1:
            b[0] = a[0]  # vertical
        elif trial % 4 == 2:
            b[1] = a[1]  # horizontal
        elif trial % 8 == 3:
            b = a.copy()  # a point
        radius = 0.0 if trial % 10 == 0 else float(rng.uniform(0.01, 2.0))
        seg = Point(a) if (a == b).all() else LineString([a, b])
        want = bool(len(pts)) and float(shapely.distance(seg, shapely.points(pts)).min()) < radius
        got = line_blocked(g.count, g.last, g.sum_x, g.sum_y, step - mem.recent, mem.x0, mem.y0, mem.cell, mem.ny,
                           *map(float, a), *map(float, b), radius)
        assert got == want, trial
