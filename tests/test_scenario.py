"""Scenario files: loading, one-line errors for bad input, the built-ins and their solvability.

Solvability is proved with shapely, independently of vulturenav.geometry: the free space of the
robot's centre is the world box shrunk by the radius minus the obstacles grown by the radius;
start and target must lie in the same connected piece of it.
"""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import unary_union

from oracles import obstacle_shape
from vulturenav.scenario import (
    Scenario,
    ScenarioError,
    builtin_names,
    builtin_scenarios,
    dump_scenario,
    initial_position,
    load_scenario,
    obstacle_moves,
    scenario_from_dict,
)

BAD = sorted((Path(__file__).parent / "data" / "bad").glob("*.yaml"))
DOCS = Path(__file__).parents[1] / "docs" / "scenarios.md"
PAPER = {  # name: (start, goal) from the seed paper's figure captions (dynamic ones inferred)
    "paper-map1": ((0, 0), (400, 150)),
    "paper-map2": ((0, 0), (45, 45)),
    "paper-map3": ((0, 0), (45, 45)),
    "paper-map4": ((0, 0), (45, 45)),
    "paper-map5": ((0, 0), (30, 20)),
    "paper-dynamic-obstacles": ((0, 0), (20, 20)),
    "paper-dynamic-target": ((0, 0), (30, 10)),
}


def base(**parts) -> dict:
    """A small valid scenario as plain data, with some sections replaced."""
    data = {
        "name": "t",
        "world": {"bounds": [-5, -5, 50, 50], "dt": 0.5, "max_steps": 500},
        "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
        "target": {"position": [45, 45], "tolerance": 0.5},
        "obstacles": [],
    }
    data.update(parts)
    return data


def expected_message(path: Path) -> str:
    """The message a bad fixture declares on its first line, ``# expect: <path>: <problem>``."""
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: "), path
    return first[len("# expect: "):]


# ---------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_bad_file_gives_one_line_naming_file_field_and_problem(path):
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    message = str(info.value)
    assert message == f"{path}: {expected_message(path)}"
    assert "\n" not in message
    assert isinstance(info.value, ValueError)


def test_there_is_a_fixture_for_every_kind_of_bad_input():
    stems = {p.stem for p in BAD}
    for kind in ("unknown_key", "wrong_type", "missing_field", "negative_radius", "negative_speed",
                 "negative_range", "negative_tolerance", "negative_dt", "negative_thickness", "nan",
                 "infinity", "bounds_order", "start_outside", "target_outside", "start_in_circle",
                 "start_in_moving_circle", "target_in_polygon", "polygon_two_points",
                 "polygon_crossing", "not_yaml"):
        assert kind in stems


def test_cli_run_reports_bad_file_in_one_line_with_exit_status_2():
    typer_testing = pytest.importorskip("typer.testing")
    from vulturenav.cli import app

    runner = typer_testing.CliRunner()
    for path in BAD:
        result = runner.invoke(app, ["run", str(path), "--planner", "straight"])
        assert result.exit_code == 2, (path, result.output)
        assert result.exception is None or isinstance(result.exception, SystemExit)
        text = " ".join(result.output.split())
        assert " ".join(f"{path}: {expected_message(path)}".split()) in text
        assert "Traceback" not in result.output


def test_missing_file():
    with pytest.raises(ScenarioError, match=r"^nowhere/trap\.yaml: file not found$"):
        load_scenario("nowhere/trap.yaml")


def test_unknown_builtin_name_suggests_the_closest():
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper-mapp2")
    assert str(info.value) == "paper-mapp2: no such built-in scenario or file (did you mean 'paper-map2'?)"
    with pytest.raises(ScenarioError, match=r"expected one of: (\S+, )*paper-dynamic-obstacles, "):
        load_scenario("zzz")


def test_several_errors_are_counted():
    data = base(robot={"start": [0, 0], "radius": -1, "speed": -1}, sensor={"range": -1})
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, "x.yaml")
    assert str(info.value) == "x.yaml: robot.radius: must be > 0 (got -1) (and 2 more)"


def test_dict_errors_name_a_dict():
    with pytest.raises(ScenarioError, match=r"^<dict>: world\.max_steps: must be >= 1 \(got 0\)$"):
        load_scenario(base(world={"bounds": [-5, -5, 50, 50], "max_steps": 0}))


def test_nan_and_infinity_rejected_everywhere():
    for where, data in {
        "robot.heading": base(robot={"start": [0, 0], "heading": float("nan")}),
        "target.motion.velocity[0]": base(target={"position": [45, 45], "motion": {"type": "linear", "velocity": [float("inf"), 0]}}),
        "sensor.noise_std": base(sensor={"noise_std": float("-inf")}),
        "obstacles[0].radius[1]": base(obstacles=[{"type": "random_circles", "count": 2, "radius": [1, float("nan")], "region": [10, 10, 20, 20]}]),
    }.items():
        with pytest.raises(ScenarioError, match=rf"^<dict>: {re.escape(where)}: must be a finite number"):
            scenario_from_dict(data)


def test_json_files_are_accepted_and_json_errors_have_a_line(tmp_path):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(base(name="from-json")))
    assert load_scenario(good).name == "from-json"
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x",\n "world": {"bounds": [0, 0, 1, 1]}\n "robot": {}}')
    with pytest.raises(ScenarioError, match=r"bad\.json: line 3, column 2: not valid JSON: Expecting ','"):
        load_scenario(str(bad))


def test_name_defaults_to_the_file_stem_and_sources_agree(tmp_path):
    data = base()
    del data["name"]
    path = tmp_path / "my-trap.yml"
    path.write_text(yaml.safe_dump(data))
    s = load_scenario(path)
    assert s.name == "my-trap"
    assert load_scenario(str(path)) == s == load_scenario(s)
    assert load_scenario({**data, "name": "my-trap"}) == s


def test_circle_motion_must_start_on_its_circle_unless_phase_is_given():
    ob = {"type": "circle", "center": [20, 20], "radius": 1, "motion": {"type": "circle", "center": [20, 25], "radius": 4, "angular_speed": 0.2}}
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.motion\.radius: the obstacle starts 5 from motion\.center"):
        scenario_from_dict(base(obstacles=[ob]))
    ob["motion"]["phase"] = 0.0
    s = scenario_from_dict(base(obstacles=[ob]))
    assert initial_position(ob["center"], s.obstacles[0].motion) == pytest.approx((24, 25))


def test_moving_circle_checked_where_it_is_at_t0():
    # declared far away, but its phase puts it on the start
    ob = {"type": "circle", "center": [20, 20], "radius": 1,
          "motion": {"type": "circle", "center": [0, 3], "radius": 3, "angular_speed": 0.2, "phase": -math.pi / 2}}
    with pytest.raises(ScenarioError, match=r"robot\.start: the start \(0, 0\) is inside obstacles\[0\] \(circle\)"):
        scenario_from_dict(base(obstacles=[ob]))


def test_random_circles_region_must_be_inside_the_world():
    ob = {"type": "random_circles", "count": 3, "radius": [0.5, 1], "region": [10, 10, 60, 20]}
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.region: \[10\.0, 10\.0, 60\.0, 20\.0\] is not inside world\.bounds"):
        scenario_from_dict(base(obstacles=[ob]))


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-4, 49), y=st.floats(-4, 49),
    a=st.tuples(st.floats(5, 40), st.floats(5, 40)), b=st.tuples(st.floats(5, 40), st.floats(5, 40)),
    thickness=st.floats(0, 3),
)
def test_start_overlap_check_agrees_with_shapely(x, y, a, b, thickness):
    assume(math.dist(a, b) > 0.5)
    wall = LineString([a, b]).buffer(thickness / 2, cap_style="flat") if thickness > 0 else LineString([a, b])
    d = wall.distance(Point(x, y))
    assume(abs(d - 0.5) > 1e-6 and 0.5 < x < 49.5 and 0.5 < y < 49.5)
    data = base(robot={"start": [x, y]}, target={"position": [48, -4]},
                obstacles=[{"type": "wall", "from": list(a), "to": list(b), "thickness": thickness}])
    if d <= 0.5:
        with pytest.raises(ScenarioError, match=r"^<dict>: robot\.start: .* obstacles\[0\] \(wall\)"):
            scenario_from_dict(data)
    else:
        scenario_from_dict(data)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=3, max_size=6, unique=True))
def test_polygon_check_agrees_with_shapely_even_on_degenerate_grids(points):
    """Small integer grids make touching, collinear and overlapping edges likely."""
    from shapely.geometry import LinearRing

    from vulturenav.scenario import polygon_problem

    simple = LinearRing(points).is_simple and Polygon(points).area > 0
    assert (polygon_problem(points) is None) == simple
    data = base(obstacles=[{"type": "polygon", "points": [[x + 10, y + 10] for x, y in points]}])
    if simple:
        scenario_from_dict(data)
    else:
        with pytest.raises(ScenarioError, match=r"^<dict>: obstacles\[0\]\.points: the polygon "):
            scenario_from_dict(data)


# ---------------------------------------------------------------------------------------- model helpers
def test_moving_and_static_obstacles_are_told_apart():
    s = scenario_from_dict(base(obstacles=[
        {"type": "circle", "center": [10, 10], "radius": 1},
        {"type": "circle", "center": [20, 10], "radius": 1, "motion": {"type": "random_walk", "speed": 0.5}},
        {"type": "polygon", "points": [[30, 30], [35, 30], [35, 35]]},
        {"type": "wall", "from": [40, 0], "to": [40, 10]},
        {"type": "random_circles", "count": 3, "radius": [0.5, 1], "region": [10, 20, 30, 40], "speed": [0, 1]},
    ]))
    assert [obstacle_moves(o) for o in s.obstacles] == [False, True, False, False, True]
    assert [o.type for o in s.static_obstacles] == ["circle", "polygon", "wall"]
    assert s.moving_obstacles == [s.obstacles[1]] and s.random_obstacles == [s.obstacles[4]]
    assert not s.is_static
    assert load_scenario("paper-map3").is_static and not load_scenario("paper-dynamic-target").is_static


def test_every_feature_round_trips_through_dump():
    data = base(
        description="all features",
        sensor={"range": 4.0, "fov_deg": 270, "beams": 90, "noise_std": 0.01},
        robot={"start": [0, 0], "heading": 0.5, "radius": 0.4, "speed": 1.5, "max_turn_rate": 1.0},
        target={"position": [45, 40], "tolerance": 0.3, "motion": {"type": "circle", "center": [45, 42], "radius": 2, "angular_speed": -0.1}},
        obstacles=[
            {"type": "circle", "center": [10, 10], "radius": 1, "motion": {"type": "linear", "velocity": [1.5, 0], "bounce": False}},
            {"type": "circle", "center": [20, 10], "radius": 1, "motion": {"type": "waypoints", "points": [[25, 10], [25, 15]], "speed": 0.5, "loop": True}},
            {"type": "circle", "center": [30, 10], "radius": 1, "motion": {"type": "random_walk", "speed": 0.5, "turn_std": 0.1}},
            {"type": "polygon", "points": [[30, 30], [35, 30], [32, 32], [35, 35], [30, 35]]},
            {"type": "wall", "from": [40, 0], "to": [40, 10], "thickness": 0.0},
            {"type": "random_circles", "count": 3, "radius": [0.5, 1], "region": [10, 20, 30, 40], "speed": [0, 2]},
        ],
    )
    s = scenario_from_dict(data)
    text = dump_scenario(s)
    assert "from: [40.0, 0.0]" in text and "to: [40.0, 10.0]" in text
    assert scenario_from_dict(yaml.safe_load(text)) == s


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_round_trips_through_dump(name):
    s = load_scenario(name)
    assert scenario_from_dict(yaml.safe_load(dump_scenario(s))) == s


# ---------------------------------------------------------------------------------------- built-ins
def test_the_seven_builtins_are_listed_with_one_line_descriptions():
    listed = builtin_scenarios()
    assert [n for n, _ in listed if n.startswith("paper-")] == sorted(PAPER)  # and office-floor (test_gridmap.py)
    for name, desc in listed:
        assert desc and "\n" not in desc and load_scenario(name).description == desc


@pytest.mark.parametrize("name", sorted(PAPER))
def test_builtin_matches_the_paper_and_the_suggested_units(name):
    s = load_scenario(name)
    start, goal = PAPER[name]
    assert s.name == name
    assert s.robot.start == start and s.target.position == goal
    assert (s.robot.radius, s.robot.speed, s.world.dt) == (0.5, 1.0, 0.5)
    assert (s.sensor.range, s.sensor.beams, s.sensor.fov_deg, s.sensor.noise_std) == (5.0, 180, 360.0, 0.0)
    # enough steps for about four times the straight path
    assert s.world.max_steps * s.robot.speed * s.world.dt >= 4 * math.dist(start, goal)


def free_space(s: Scenario, clearance: float):
    """Where the centre of a disc of radius ``clearance`` may be among the static obstacles."""
    xmin, ymin, xmax, ymax = s.world.bounds
    room = box(xmin + clearance, ymin + clearance, xmax - clearance, ymax - clearance)
    blocked = unary_union([obstacle_shape(o) for o in s.static_obstacles])
    return room.difference(blocked.buffer(clearance, quad_segs=32)) if not blocked.is_empty else room


def piece_containing(free, p):
    """The connected piece of free space that contains point p (None if p is not free)."""
    return next((g for g in getattr(free, "geoms", [free]) if g.contains(Point(p))), None)


def final_target_position(s: Scenario):
    m = s.target.motion
    return m.points[-1] if m.type == "waypoints" else s.target.position


@pytest.mark.parametrize("name", sorted(PAPER))
def test_builtin_is_solvable_for_the_robot_with_passages_of_2_5_diameters(name):
    s = load_scenario(name)
    for clearance in (s.robot.radius * 1.0001, 2.5 * s.robot.radius):  # the disc; a disc of 2.5 diameters
        piece = piece_containing(free_space(s, clearance), s.robot.start)
        assert piece is not None, (name, clearance)
        assert piece.contains(Point(s.target.position)), (name, clearance)
        assert piece.contains(Point(final_target_position(s))), (name, clearance)


def test_static_maps_are_not_solved_by_the_straight_line():
    for name in ("paper-map2", "paper-map3", "paper-map4", "paper-map5"):
        s = load_scenario(name)
        line = LineString([s.robot.start, s.target.position]).buffer(s.robot.radius)
        assert any(line.intersects(obstacle_shape(o)) for o in s.obstacles), name


def test_map3_is_a_u_trap_opening_towards_the_robot_deeper_than_the_sensor_range():
    s = load_scenario("paper-map3")
    back, arm1, arm2 = s.obstacles
    start, goal = np.array(s.robot.start), np.array(s.target.position)
    u = (goal - start) / np.linalg.norm(goal - start)
    # the straight line crosses the back wall, which is perpendicular to it
    assert LineString([start, goal]).intersects(obstacle_shape(back))
    assert abs(np.dot(np.subtract(back.end, back.start), u)) < 1e-9
    # both arms run from the back wall towards the robot: the opening faces the robot
    mouth = np.array([arm1.start, arm2.start], dtype=float)
    back_ends = np.array([back.start, back.end], dtype=float)
    assert np.all(mouth @ u < back_ends @ u)
    depth = float(back_ends.mean(axis=0) @ u - mouth.mean(axis=0) @ u)
    assert depth > s.sensor.range
    # and the straight line enters through the opening (it does not cross an arm)
    line = LineString([start, goal])
    assert not line.intersects(obstacle_shape(arm1)) and not line.intersects(obstacle_shape(arm2))


def test_map4_starts_the_robot_in_a_cup_that_opens_away_from_the_goal():
    s = load_scenario("paper-map4")
    cup = unary_union([obstacle_shape(o) for o in s.obstacles[:3]])
    start, goal = Point(s.robot.start), np.array(s.target.position)
    assert cup.convex_hull.contains(start)
    # no way out towards the goal's side: the cup's bottom blocks the straight line
    assert LineString([s.robot.start, goal]).intersects(cup)
    # the cup's bottom is beyond the sensor range at the start (the robot does not see the trap)
    assert cup.distance(start) > s.sensor.range


def linear_bounce_positions(ob, bounds, t):
    """Centre positions (len(t), 2) of a linearly moving disc reflecting at the bounds (disc inside)."""
    lo = np.array(bounds[:2]) + ob.radius
    hi = np.array(bounds[2:]) - ob.radius
    raw = np.asarray(ob.center) + np.outer(t, ob.motion.velocity)
    span = hi - lo
    y = np.mod(raw - lo, 2 * span)
    return lo + np.where(y > span, 2 * span - y, y)


def robot_along_line(s: Scenario, t, wait, speed):
    """Positions of a robot that waits ``wait`` s at the start, then drives straight at ``speed``."""
    start, goal = np.array(s.robot.start), np.array(s.target.position)
    length = np.linalg.norm(goal - start)
    travelled = np.clip(speed * (t - wait), 0.0, length)
    return start + np.outer(travelled / length, goal - start)


def min_clearance(s: Scenario, t, robot_xy):
    """Smallest surface-to-surface distance between the robot and each moving obstacle over ``t``."""
    out = []
    for ob in s.moving_obstacles:
        xy = linear_bounce_positions(ob, s.world.bounds, t)
        out.append(float(np.min(np.hypot(*(xy - robot_xy).T)) - ob.radius - s.robot.radius))
    return out


def test_dynamic_obstacles_cross_the_line_one_faster_than_the_robot():
    s = load_scenario("paper-dynamic-obstacles")
    movers = s.moving_obstacles
    assert len(movers) == 2 and all(o.motion.type == "linear" for o in movers)
    speeds = [math.hypot(*o.motion.velocity) for o in movers]
    assert max(speeds) > s.robot.speed > min(speeds)
    # a robot driving straight at full speed would be hit by each of them
    t = np.arange(0.0, 40.0, 0.01)
    assert all(c < 0 for c in min_clearance(s, t, robot_along_line(s, t, 0.0, s.robot.speed)))


def test_dynamic_obstacles_can_be_avoided():
    """Some 'wait, then drive straight' plan keeps clear of both movers until it arrives in time."""
    s = load_scenario("paper-dynamic-obstacles")
    length = math.dist(s.robot.start, s.target.position)
    found = []
    for wait in np.arange(0.0, 20.0, 0.5):
        for speed in (1.0, 0.8, 0.6):
            arrival = wait + length / speed
            t = np.arange(0.0, arrival + 1e-9, 0.01)
            if arrival <= s.world.max_steps * s.world.dt and min(min_clearance(s, t, robot_along_line(s, t, wait, speed))) > 0.2:
                found.append((wait, speed))
    assert found


def test_dynamic_target_is_slower_than_the_robot_and_can_be_caught():
    s = load_scenario("paper-dynamic-target")
    m = s.target.motion
    assert m.type == "waypoints" and m.speed < s.robot.speed and not m.loop
    assert tuple(m.points[0]) == s.target.position  # either reading of "the first point" agrees
    # plan: drive straight to where the target stops and wait for it there
    stop = m.points[-1]
    route = LineString([s.robot.start, stop]).buffer(s.robot.radius)
    assert not any(route.intersects(obstacle_shape(o)) for o in s.obstacles)
    target_arrival = sum(math.dist(a, b) for a, b in zip(m.points[:-1], m.points[1:])) / m.speed
    robot_arrival = math.dist(s.robot.start, stop) / s.robot.speed
    assert robot_arrival < target_arrival <= s.world.max_steps * s.world.dt
    # the target's whole path is where the robot may be
    path = LineString([s.target.position, *m.points])
    assert free_space(s, s.robot.radius).contains(path)


# ---------------------------------------------------------------------------------------- docs
def yaml_blocks(text: str) -> list[str]:
    return re.findall(r"```yaml\n(.*?)```", text, flags=re.S)


def test_every_full_yaml_example_in_the_docs_loads():
    full = [b for b in yaml_blocks(DOCS.read_text()) if b.lstrip().startswith("name:")]
    assert full
    for block in full:
        scenario_from_dict(yaml.safe_load(block), "docs/scenarios.md")


def test_every_obstacle_and_motion_example_in_the_docs_validates():
    seen = set()
    for block in yaml_blocks(DOCS.read_text()):
        data = yaml.safe_load(block)
        if isinstance(data, dict) and "obstacles" in data and "name" not in data:
            scenario_from_dict(base(obstacles=data["obstacles"]), "docs/scenarios.md")
            seen |= {o["type"] for o in data["obstacles"]}
            seen |= {o.get("motion", {}).get("type", "static") for o in data["obstacles"]}
        if isinstance(data, dict) and "target" in data and "name" not in data:
            scenario_from_dict(base(target=data["target"]), "docs/scenarios.md")
            seen.add(data["target"].get("motion", {}).get("type", "static"))
    assert {"circle", "polygon", "wall", "random_circles", "static", "linear", "waypoints", "random_walk"} <= seen


def test_a_byte_order_mark_is_skipped_in_json_as_in_yaml(tmp_path):
    """A JSON scenario saved by an editor with a UTF-8 BOM was 'not valid JSON: Unexpected UTF-8 BOM'; YAML took it."""
    from vulturenav.scenario import load_scenario, scenario_to_dict

    spec = scenario_to_dict(load_scenario("paper-map3"))
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + json.dumps(spec).encode())
    (tmp_path / "bom.yaml").write_bytes(b"\xef\xbb\xbf" + yaml.safe_dump(spec).encode())
    assert load_scenario(tmp_path / "bom.json") == load_scenario(tmp_path / "bom.yaml") == load_scenario(spec)
