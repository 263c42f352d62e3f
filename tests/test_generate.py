"""Generated scene families: the same seed gives the same files, every scene is valid, parameters are honoured."""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest
import typer
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union
from typer.testing import CliRunner

from oracles import obstacle_shape, static_shapes
from vulturenav.generate import FAMILIES, GenerateError, families_suite, generate, reference, write
from vulturenav.generate.command import generate_command
from vulturenav.generate.crowd import fold
from vulturenav.generate.maze import backtracker, braid, wilson
from vulturenav.motion import LinearGroup
from vulturenav.scenario import Scenario, load_scenario

SMALL = {  # small scenes keep the reference paths cheap
    "clutter": {"width": 6.0, "height": 4.0, "density": 1.0},  # packed thickets: the tightest gaps
    "utrap": {},
    "maze": {"width": 5.0, "height": 4.0},
    "crowd": {},
    "chase": {"width": 8.0, "height": 6.0},
}


@pytest.fixture(scope="module")
def scenes():
    """Three small scenes of every family, seed 3."""
    return {fam: generate(fam, 3, 3, SMALL[fam]) for fam in FAMILIES}


def test_the_same_seed_writes_the_same_files_byte_for_byte(tmp_path, scenes):
    for fam in ("clutter", "maze", "crowd"):
        a = write(scenes[fam], tmp_path / "a")
        b = write(generate(fam, 3, 3, SMALL[fam]), tmp_path / "b")
        assert [p.name for p in a] == [p.name for p in b]
        assert all(p.read_bytes() == q.read_bytes() for p, q in zip(a, b))
        other = generate(fam, 1, 4, SMALL[fam])[0]
        assert other["obstacles"] != scenes[fam][0]["obstacles"]


def test_scene_i_does_not_depend_on_how_many_are_asked_for(scenes):
    assert generate("maze", 1, 3, SMALL["maze"]) == scenes["maze"][:1]


def test_every_file_loads_and_carries_its_family(tmp_path, scenes):
    for fam, group in scenes.items():
        for path in write(group, tmp_path / fam):
            scen = load_scenario(path)
            assert fam in scen.name and fam in scen.description
            if "tags" in Scenario.model_fields:
                assert list(scen.tags) == [fam]


def test_start_and_goal_are_free_and_the_skeleton_has_a_reference_path(scenes):
    for fam, group in scenes.items():
        for data in group:
            scen = load_scenario(data)
            r = scen.robot.radius
            shapes = [obstacle_shape(o) for o in scen.obstacles]  # moving ones where they are at t = 0
            for q in (scen.robot.start, scen.target.position):
                disc = Point(q).buffer(r)
                assert box(*scen.world.bounds).contains(disc)
                assert not any(disc.intersects(s) for s in shapes), (fam, scen.name, q)
            assert math.isfinite(reference(scen))
            if scen.is_static:
                assert math.isfinite(reference(data))


def test_clutter_keeps_every_gap_at_least_the_promised_robot_diameters(scenes):
    for data in scenes["clutter"]:
        scen = load_scenario(data)
        diameter = 2 * scen.robot.radius
        discs = static_shapes(scen)
        assert len(discs) > 10 and {o.radius for o in scen.static_obstacles} == {0.075}
        narrowest = min(a.distance(b) for a, b in itertools.combinations(discs, 2))
        to_edge = min(box(*scen.world.bounds).exterior.distance(d) for d in discs)
        assert min(narrowest, to_edge) >= 1.1 * diameter - 2e-3  # the shapely discs are 256-gons


def test_clutter_gap_parameter_is_honoured():
    data = generate("clutter", 1, 0, {**SMALL["clutter"], "gap": 1.6, "cylinder_radius": 0.1})[0]
    discs = static_shapes(load_scenario(data))
    assert min(a.distance(b) for a, b in itertools.combinations(discs, 2)) >= 1.6 * 0.4 - 2e-3


def test_utrap_is_deeper_than_the_sensor_and_opens_towards_the_robot(scenes):
    for data in scenes["utrap"]:
        scen = load_scenario(data)
        arm_a, arm_b, back = scen.static_obstacles
        depth = math.dist(arm_a.start, arm_a.end)
        assert 1.5 * scen.sensor.range <= depth <= 3.0 * scen.sensor.range
        u = unary_union([obstacle_shape(o) for o in (arm_a, arm_b, back)])
        line = LineString([scen.robot.start, scen.target.position])
        assert line.intersects(obstacle_shape(back))  # the straight way runs into the bottom of the U
        assert not line.intersects(obstacle_shape(arm_a)) and not line.intersects(obstacle_shape(arm_b))
        assert not u.convex_hull.contains(Point(scen.robot.start))  # the robot starts outside, before the mouth
        assert reference(scen) > math.dist(scen.robot.start, scen.target.position) + 0.1  # the way round


@pytest.mark.parametrize("carve", [backtracker, wilson])
def test_maze_carvers_make_perfect_mazes(carve):
    rows, cols = 5, 7
    passages = carve(np.random.default_rng(1), rows, cols)
    assert len(passages) == rows * cols - 1  # a spanning tree: connected with no loop
    reached, todo = {(0, 0)}, [(0, 0)]
    while todo:
        cell = todo.pop()
        for pair in passages:
            if cell in pair:
                (other,) = pair - {cell}
                if other not in reached:
                    reached.add(other)
                    todo.append(other)
    assert len(reached) == rows * cols


@pytest.mark.parametrize("carve", [backtracker, wilson])
def test_a_fully_braided_maze_has_no_dead_end_and_keeps_every_passage(carve):
    rows, cols = 5, 7
    perfect = carve(np.random.default_rng(2), rows, cols)
    braided = braid(np.random.default_rng(3), perfect, rows, cols, 1.0)
    assert perfect <= braided and len(braided) > len(perfect)  # loops: more passages than a spanning tree
    for cell in itertools.product(range(rows), range(cols)):
        assert sum(cell in pair for pair in braided) >= 2
    assert all(sum(abs(a - b) for a, b in zip(*sorted(pair))) == 1 for pair in braided)  # neighbours only


def test_braid_zero_draws_the_perfect_mazes_of_before_and_a_braided_one_has_a_shorter_or_equal_way():
    params = {"width": 5.0, "height": 4.0, "cell_sizes": [1.0]}
    assert generate("maze", 2, 3, {**params, "braid": 0.0}) == generate("maze", 2, 3, params)
    for perfect, braided in zip(generate("maze", 2, 3, params), generate("maze", 2, 3, {**params, "braid": 1.0})):
        assert "braided 1" in braided["description"]
        shapes = [obstacle_shape(o) for o in load_scenario(braided).obstacles]
        assert unary_union(shapes).area < unary_union([obstacle_shape(o) for o in load_scenario(perfect).obstacles]).area
        assert reference(braided) <= reference(perfect) + 1e-9


def test_maze_uses_the_given_cell_sizes_and_corridors_of_cell_minus_thickness():
    for cell in (0.8, 1.25):
        data = generate("maze", 1, 0, {"width": 5.0, "height": 4.0, "cell_sizes": [cell], "thickness": 0.1})[0]
        scen = load_scenario(data)
        assert scen.robot.start == (cell / 2, cell / 2)
        assert f"cells of {cell:g} m" in scen.description
        walls = unary_union(static_shapes(scen))
        assert walls.distance(Point(scen.robot.start)) == pytest.approx(cell / 2 - 0.05, abs=1e-6)


def test_crowd_discs_cross_the_route_no_faster_than_one_and_a_half_robot_speeds(scenes):
    for data in scenes["crowd"]:
        scen = load_scenario(data)
        movers = scen.moving_obstacles
        assert 5 <= len(movers) <= 8 and not scen.static_obstacles
        for o in movers:
            speed = math.hypot(*o.motion.velocity) if o.motion.type == "linear" else o.motion.speed
            assert o.motion.type in ("linear", "waypoints")
            assert 0.3 * scen.robot.speed - 1e-3 <= speed <= 1.5 * scen.robot.speed + 1e-3
            start = Point(scen.robot.start).buffer(scen.robot.radius)
            assert start.distance(obstacle_shape(o)) > 1.5 - 1e-3


def test_fold_gives_where_a_bouncing_disc_is():
    lo, hi, dt = np.array([-1.0, -2.0]), np.array([3.0, 2.0]), 0.1
    u0, v = np.array([7.3, -5.1]), np.array([0.9, -1.3])
    (x, sx), (y, sy) = fold(u0[0], lo[0], hi[0]), fold(u0[1], lo[1], hi[1])
    group = LinearGroup([[x, y]], [[v[0] * sx, v[1] * sy]], [0.0], [True], (*lo, *hi))
    for _ in range(123):
        group.advance(dt, np.random.default_rng(0))
    u = u0 + v * 12.3
    assert group.pos[0] == pytest.approx([fold(u[0], lo[0], hi[0])[0], fold(u[1], lo[1], hi[1])[0]], abs=1e-9)


def test_chase_target_walks_clear_legs_slower_than_the_robot_and_stops(scenes):
    for data in scenes["chase"]:
        scen = load_scenario(data)
        m = scen.target.motion
        assert m.type == "waypoints" and not m.loop
        assert 0.3 * scen.robot.speed - 1e-3 <= m.speed <= 0.6 * scen.robot.speed + 1e-3
        route = LineString([scen.target.position, *m.points])
        assert unary_union(static_shapes(scen)).distance(route) > scen.robot.radius


def test_bad_requests_are_one_line_errors():
    cases = [(("clutterr", 1), "did you mean 'clutter'"), (("maze", 1, 0, {"cell_size": [1]}), "cell_size: unknown parameter"),
             (("clutter", 1, 0, {"width": 2}), "clutter: width:"), (("utrap", 0), "--n"),
             (("crowd", 1, 0, {"speed_range": [2, 1]}), re.escape("speed_range: must be [lo, hi] with 0 <= lo <= hi (got [2.0, 1.0])")),
             (("chase", 1, 0, {"clear": 6}), "chase: the parameters do not fit together"),
             (("crowd", 1, 0, {"start_clear": 20}), "no valid scene in 50 draws .*last draw: no room for a disc"),
             (("utrap", 1, 0, [("beams", 90)]), "utrap: the parameters must be a mapping of name: value \\(got list\\)"),
             (("utrap", 1, 0, {"beams": True}), re.escape("utrap: beams: must be a number, not a boolean (got True)")),
             (("crowd", 1, 0, {"count_range": [True, True]}), "count_range: must be a number, not a boolean"),
             (("utrap", 1, 0, {"cylinder_radius": 10, "cylinders_range": [200, 200]}),  # was "(high - low < 0)"
              "last draw: utrap: no room for a cylinder of radius 10 in the world")]
    for args, text in cases:
        with pytest.raises(GenerateError, match=text) as info:
            generate(*args)
        assert "\n" not in str(info.value) and str(info.value).count("(got ") <= 1


def test_command_writes_files_and_reports_bad_parameters_in_one_line(tmp_path):
    app = typer.Typer()
    app.command("generate")(generate_command)
    runner = CliRunner()
    res = runner.invoke(app, ["maze", "--n", "2", "--seed", "5", "--out", str(tmp_path), "--set", "width=4"])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["maze-s5-000.yaml", "maze-s5-001.yaml"]
    assert (tmp_path / "maze-s5-000.yaml").read_text() == write(generate("maze", 1, 5, {"width": 4}), tmp_path / "x")[0].read_text()
    bad = runner.invoke(app, ["maze", "--out", str(tmp_path), "--set", "widht=4"])
    assert bad.exit_code == 2 and "widht: unknown parameter (did you mean 'width'?)" in bad.output
    assert "Traceback" not in bad.output


def test_families_suite_holds_the_generated_scenes():
    suite = families_suite(seeds=2, n=1, planners=["straight"], families=["utrap", "crowd"])
    assert suite.name == "families" and [s.name for s in suite.scenarios] == ["utrap-s0-000", "crowd-s0-000"]
    assert len(suite.cells()) == 4


def test_an_unwritable_out_folder_is_a_one_line_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(GenerateError, match="--out .*: cannot write there"):
        write(generate("crowd", 1, 0), blocker)


@pytest.mark.parametrize("family, n, params, needle", [
    ("clutter", 100_000_000, {}, "--n: must be an integer from 1 to 1000"),
    ("maze", 1, {"width": 1e9}, "width: must be <= 30"),
    ("clutter", 1, {"robot_radius": 1e-9}, "robot_radius: must be >= 0.02"),
    ("crowd", 1, {"count_range": [1, 100_000]}, "count_range: must be <= 500"),
    ("maze", 1, {"cell_sizes": [0.001]}, "cell_sizes: must be >= 0.5"),
    ("clutter", 1, {"width": 30, "height": 30}, "at most 150 m²"),
])
def test_absurd_sizes_are_refused_at_once(family, n, params, needle):
    with pytest.raises(GenerateError, match=re.escape(needle)):
        generate(family, n, 0, params)


def test_utrap_start_and_goal_off_the_axis_a_turned_u_and_cylinders_round_it():
    off = generate("utrap", 2, 0, {"start_offset_range": [3.0, 3.0], "goal_offset_range": [1.0, 1.0], "cylinders_range": [3, 3]})
    for data in off:
        scen = load_scenario(data)
        arm_a, arm_b, back, *cylinders = scen.static_obstacles
        mouth = (np.add(arm_a.start, arm_b.start) / 2)
        axis = LineString([mouth, np.add(arm_a.end, arm_b.end) / 2])
        far = LineString([mouth - 100 * np.subtract(axis.coords[1], mouth), mouth + 100 * np.subtract(axis.coords[1], mouth)])
        assert far.distance(Point(scen.robot.start)) == pytest.approx(3.0, abs=1e-3)
        assert far.distance(Point(scen.target.position)) == pytest.approx(1.0, abs=1e-3)
        assert len(cylinders) == 3 and all(c.radius == 0.3 for c in cylinders)
        walls = unary_union([obstacle_shape(o) for o in (arm_a, arm_b, back)])
        for c in cylinders:
            assert walls.distance(obstacle_shape(c)) >= 2 * scen.robot.radius - 1e-3
    turned = generate("utrap", 2, 0, {"turn_range": [30.0, 30.0]})
    for data in turned:
        scen = load_scenario(data)
        arm = scen.static_obstacles[0]
        a, g = np.subtract(arm.end, arm.start), np.subtract(scen.target.position, scen.robot.start)
        angle = math.degrees(math.acos(abs(a @ g) / (np.hypot(*a) * np.hypot(*g))))
        assert 20.0 < angle < 40.0  # 30 degrees against the frame, the start within a quarter width of it


def test_the_lidar_field_of_view_is_a_parameter_of_every_family():
    for fam in FAMILIES:
        scen = load_scenario(generate(fam, 1, 3, {**SMALL[fam], "fov_deg": 180.0})[0])
        assert scen.sensor.fov_deg == 180.0
    assert load_scenario(generate("maze", 1, 3, SMALL["maze"])[0]).sensor.fov_deg == 360.0
    with pytest.raises(GenerateError, match="fov_deg"):
        generate("maze", 1, 3, {"fov_deg": 400.0})


@pytest.mark.parametrize("family, key, value", [("clutter", "gap", 1e308), ("maze", "cell_sizes", [1e308]),
                                                ("crowd", "jitter", 1e308), ("chase", "radius_range", [1e308, 1e308]),
                                                ("chase", "speed_range", [0, 0]), ("clutter", "tolerance", 1e308)])
def test_extreme_family_parameters_are_one_line_not_a_traceback(family, key, value):
    """IndexError, OverflowError and ZeroDivisionError tracebacks while drawing (probe9)."""
    from vulturenav.generate import GenerateError

    with pytest.raises(GenerateError, match=f"{key}: must be"):
        generate(family, 1, 0, {key: value})


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_every_number_parameter_refuses_infinity_and_nan_naming_the_field(value):
    """crowd's ``jitter: .inf`` was accepted and drawing failed with a traceback (numpy's uniform on an infinite
    range); every float parameter of every family is refused as not finite, in one line naming it."""
    from vulturenav.generate import family_params

    for fam, spec in FAMILIES.items():
        for name, field in spec.params.model_fields.items():
            if field.annotation is float:
                with pytest.raises(GenerateError, match=rf"^{fam}: {name}: must be a finite number"):
                    family_params(fam, {name: value})


def test_a_scene_too_large_for_its_reference_path_is_one_line_not_gigabytes(monkeypatch):
    """Cylinders of 1 cm for a robot of 2 cm: the reference's graph asked for 24 GB and the process was killed
    (probe10); beyond reference.MAX_CORNERS the generator says so instead of calling the scene unreachable."""
    from vulturenav import reference

    monkeypatch.setattr(reference, "MAX_CORNERS", 10)
    monkeypatch.setattr(reference, "_CACHE", {})
    with pytest.raises(GenerateError, match="too large for its reference path .more than 10 corners"):
        generate("clutter", n=1, seed=0)


def test_a_scene_with_too_many_tangent_segments_names_them_not_only_the_corners(monkeypatch):
    """The reference is NaN beyond MAX_TANGENT_PAIRS too, with fewer corners than MAX_CORNERS: the line named
    only the corners, which the scene did not exceed (review14)."""
    from vulturenav import reference

    monkeypatch.setattr(reference, "MAX_TANGENT_PAIRS", 10)
    monkeypatch.setattr(reference, "_CACHE", {})
    with pytest.raises(GenerateError, match=r"more than 10,000 corners of obstacles or 10 tangent segments"):
        generate("clutter", n=1, seed=0)
