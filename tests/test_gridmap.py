"""Occupancy grids: map_server and MovingAI loading, validation, exact lidar/contact/clearance on squares,
the reference path, planners and drawing on grid maps. Every map here is written by the test itself."""

from __future__ import annotations

import base64
import io
import math
import os
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point

from oracles import grid_cells_shape, ray_range, static_shapes
from vulturenav.gridmap import GridFileError, OccupancyGrid, load_grid
from vulturenav.reference import reference_path
from vulturenav.scenario import ScenarioError, dump_scenario, load_scenario, scenario_from_map
from vulturenav.world import World

ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------------------------------------- writers
def write_pgm(path: Path, img: np.ndarray) -> Path:
    """A binary PGM (P5) of a uint8 image, top row first."""
    rows, cols = img.shape
    path.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + np.asarray(img, dtype=np.uint8).tobytes())
    return path


def write_map_yaml(folder: Path, img: np.ndarray, name="map", res=0.1, origin=(0.0, 0.0), **extra) -> Path:
    """A map_server pair: ``name``.pgm and ``name``.yaml (``extra`` keys override or add fields)."""
    write_pgm(folder / f"{name}.pgm", img)
    fields = {"image": f"{name}.pgm", "resolution": res, "origin": [*origin, 0.0][:3], "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196, **extra}
    text = "".join(f"{k}: {v}\n" if not isinstance(v, list) else f"{k}: [{', '.join(map(str, v))}]\n"
                   for k, v in fields.items() if v is not None)
    (folder / f"{name}.yaml").write_text(text, encoding="utf-8")
    return folder / f"{name}.yaml"


def write_movingai(path: Path, rows: list[str]) -> Path:
    """A MovingAI octile map from its rows (top row first)."""
    path.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n")
    return path


def image_of(occupied_bottom_up: np.ndarray) -> np.ndarray:
    """The map_server image (black occupied, white free, top row first) of an occupancy array."""
    return np.where(np.asarray(occupied_bottom_up)[::-1], 0, 254).astype(np.uint8)


def write_scenario(folder: Path, grid_entry: dict, start=(0.5, 0.5), goal=(2.5, 2.5), bounds=(0, 0, 3, 3),
                   radius=0.2) -> Path:
    """A scenario file with one occupancy_grid entry, beside its map."""
    import yaml

    data = {"name": "grid-test", "world": {"bounds": list(bounds), "dt": 0.5, "max_steps": 200},
            "robot": {"start": list(start), "radius": radius, "speed": 1.0},
            "sensor": {"range": 2.0, "beams": 90}, "target": {"position": list(goal), "tolerance": 0.2},
            "obstacles": [grid_entry]}
    path = folder / "scenario.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def random_grid(rng, rows=30, cols=40, fill=0.15) -> np.ndarray:
    """A random occupancy array (row 0 at the bottom)."""
    return rng.random((rows, cols)) < fill


# ---------------------------------------------------------------------------------------------- loading
def test_map_server_image_is_flipped_so_row_zero_is_the_bottom(tmp_path):
    img = np.full((3, 4), 254, np.uint8)
    img[0, 0] = 0  # top-left pixel: the cell at the top-left of the map
    grid = load_grid(write_map_yaml(tmp_path, img, res=0.5, origin=(-1.0, 2.0)))
    assert grid.shape == (3, 4) and grid.extent == (-1.0, 2.0, 1.0, 3.5)
    assert grid.occupied.sum() == 1 and grid.occupied[2, 0]
    assert grid.signed_distance([(-0.75, 3.25)])[0] < 0  # inside that cell
    assert grid.signed_distance([(-0.75, 2.25)])[0] == pytest.approx(0.75)  # 1.5 cells below its lower edge


def test_map_server_thresholds_negate_and_unknown_cells(tmp_path):
    shades = np.array([[0, 100, 150, 205, 230, 254]], np.uint8)  # p = (255 - v) / 255 = 1, .61, .41, .2, .1, 0
    occ = load_grid(write_map_yaml(tmp_path, shades, name="a")).occupied[0]
    assert occ.tolist() == [True, True, True, True, False, False]  # .61/.41/.2 are unknown: occupied by default
    free = load_grid(write_map_yaml(tmp_path, shades, name="b"), unknown="free").occupied[0]
    assert free.tolist() == [True, False, False, False, False, False]
    neg = load_grid(write_map_yaml(tmp_path, shades, name="c", negate=1), unknown="free").occupied[0]
    assert neg.tolist() == [False, False, False, True, True, True]  # negate: p = v / 255 = 0, .39, .59, .8, ...
    loose = load_grid(write_map_yaml(tmp_path, shades, name="d", occupied_thresh=0.3, free_thresh=0.25),
                      unknown="free").occupied[0]
    assert loose.tolist() == [True, True, True, False, False, False]


def test_png_with_alpha_in_scale_mode_and_raw_mode(tmp_path):
    from PIL import Image

    rgba = np.zeros((1, 3, 4), np.uint8)
    rgba[0, 0] = (0, 0, 0, 255)        # black: occupied
    rgba[0, 1] = (254, 254, 254, 255)  # white: free
    rgba[0, 2] = (254, 254, 254, 0)    # transparent: unknown in scale mode
    Image.fromarray(rgba, "RGBA").save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1\norigin: [0, 0, 0]\nmode: scale\n")
    assert load_grid(tmp_path / "m.yaml").occupied[0].tolist() == [True, False, True]
    raw = np.array([[0, 19, 50, 100, 255]], np.uint8)  # occupancy in percent; 255 = unknown
    yaml_path = write_map_yaml(tmp_path, raw, name="r", mode="raw")
    assert load_grid(yaml_path, unknown="free").occupied[0].tolist() == [False, False, False, True, False]
    assert load_grid(yaml_path).occupied[0].tolist() == [False, False, True, True, True]


def test_movingai_terrain_resolution_and_origin(tmp_path):
    path = write_movingai(tmp_path / "m.map", ["@.T", "GSW", "..O"])
    grid = load_grid(path, resolution=0.5, origin=(1.0, -1.0))
    assert grid.extent == (1.0, -1.0, 2.5, 0.5)
    assert grid.occupied[::-1].tolist() == [[True, False, True], [False, False, True], [False, False, True]]


def test_a_scenario_file_finds_its_grid_beside_it_and_dumps_back(tmp_path):
    write_map_yaml(tmp_path, image_of(np.eye(30, dtype=bool)), name="diag")
    other = tmp_path / "elsewhere"
    other.mkdir()
    scen = load_scenario(write_scenario(tmp_path, {"type": "occupancy_grid", "file": "diag.yaml"},
                                        start=(2.5, 0.5), goal=(0.5, 2.5)))
    assert scen.obstacles[0].type == "occupancy_grid" and Path(scen.obstacles[0].file).is_absolute()
    assert scen in scen.static_obstacles or scen.static_obstacles == list(scen.obstacles)
    assert load_scenario(write_scenario(other, {**scen.obstacles[0].model_dump()}, (2.5, 0.5), (0.5, 2.5))) \
        .obstacles == scen.obstacles
    (other / "dumped.yaml").write_text(dump_scenario(scen))
    assert load_scenario(other / "dumped.yaml") == scen


# ---------------------------------------------------------------------------------------------- validation
BAD = [
    ("missing image", {"image": "nowhere.pgm"}, {}, "obstacles[0].file", "image: image file not found"),
    ("threshold > 1", {"occupied_thresh": 1.5}, {}, "obstacles[0].file", "occupied_thresh: must be <= 1"),
    ("free above occupied", {"free_thresh": 0.7}, {}, "obstacles[0].file", "free_thresh: must be <= occupied"),
    ("mode typo", {"mode": "trinery"}, {}, "obstacles[0].file", "did you mean 'trinary'"),
    ("unknown key", {"ocupied_thresh": 0.6}, {}, "obstacles[0].file", "did you mean 'occupied_thresh'"),
    ("bad resolution", {"resolution": -1}, {}, "obstacles[0].file", "resolution: must be > 0"),
    ("rotated", {"origin": [0, 0, 0.5]}, {}, "obstacles[0].file", "rotated map"),
    ("resolution on a YAML", {}, {"resolution": 0.1}, "obstacles[0].resolution", "only for a MovingAI .map"),
    ("bad unknown", {}, {"unknown": "maybe"}, "obstacles[0].unknown", "'occupied' or 'free'"),
]


@pytest.mark.parametrize("label, yaml_fields, entry_fields, field, needle", BAD, ids=[b[0] for b in BAD])
def test_bad_map_server_inputs_are_one_line_naming_the_file_and_field(tmp_path, label, yaml_fields, entry_fields,
                                                                      field, needle):
    write_map_yaml(tmp_path, image_of(np.zeros((30, 30), bool)), **yaml_fields)
    scen = write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml", **entry_fields})
    with pytest.raises(ScenarioError) as err:
        load_scenario(scen)
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"{scen}: {field}: ") and needle in text, text


def test_a_resolution_written_with_an_exponent_is_a_number(tmp_path):
    """YAML 1.1 reads ``5e-1`` (no dot) as a string: it was refused as 'must be a finite number (got '5e-1')'."""
    grid = load_grid(write_map_yaml(tmp_path, image_of(np.zeros((4, 4), bool)), res="5e-1", origin=("-1e0", 0.0)))
    assert grid.resolution == 0.5 and grid.extent == (-1.0, 0.0, 1.0, 2.0)
    write_map_yaml(tmp_path, image_of(np.zeros((4, 4), bool)), name="bad", res="fine")
    with pytest.raises(GridFileError, match=r"resolution: must be a finite number \(got 'fine'\)"):
        load_grid(tmp_path / "bad.yaml")


def test_an_image_that_is_not_an_image_is_one_line(tmp_path):
    write_map_yaml(tmp_path, image_of(np.zeros((30, 30), bool)))
    (tmp_path / "map.pgm").write_bytes(b"P5 this is not a picture")
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.file: .*map\.yaml: image: cannot read map\.pgm as an image"):
        load_scenario(write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml"}))


@pytest.mark.parametrize("rows, needle", [
    (["...", "..x", "..."], "line 6: unknown terrain 'x' at column 3"),
    (["...", "..", "..."], "line 6: a row of 2 characters, but width is 3"),
    (["...", "..."], "map: 2 rows, but height is 3"),
])
def test_bad_movingai_files_are_one_line(tmp_path, rows, needle):
    path = tmp_path / "m.map"
    text = "type octile\nheight 3\nwidth 3\nmap\n" + "\n".join(rows) + "\n"
    path.write_text(text)
    scen = write_scenario(tmp_path, {"type": "occupancy_grid", "file": "m.map", "resolution": 1.0})
    with pytest.raises(ScenarioError) as err:
        load_scenario(scen)
    assert needle in str(err.value) and "obstacles[0].file" in str(err.value)


def test_start_inside_an_occupied_cell_grown_by_the_radius_is_refused(tmp_path):
    occ = np.zeros((30, 30), bool)
    occ[:, 10] = True  # a wall of cells at x in [1.0, 1.1]
    write_map_yaml(tmp_path, image_of(occ))
    entry = {"type": "occupancy_grid", "file": "map.yaml"}
    load_scenario(write_scenario(tmp_path, entry, start=(0.75, 0.5), radius=0.2))  # 0.25 from the wall: fine
    with pytest.raises(ScenarioError, match=r"robot\.start: the start \(0\.85, 0\.5\) is 0\.15 from obstacles\[0\] "
                                            r"\(occupancy_grid\): the robot's disc \(radius 0\.2\)"):
        load_scenario(write_scenario(tmp_path, entry, start=(0.85, 0.5), radius=0.2))
    with pytest.raises(ScenarioError, match=r"target\.position: the target \(1\.05, 2\.5\) is inside obstacles\[0\]"):
        load_scenario(write_scenario(tmp_path, entry, goal=(1.05, 2.5)))
    with pytest.raises(ScenarioError, match=r"robot\.start: the start \(4, 0\.5\) is off the grid"):
        load_scenario(write_scenario(tmp_path, entry, start=(4.0, 0.5), bounds=(0, 0, 5, 3)))


def test_bad_grid_through_the_real_command_exits_2_without_a_traceback(tmp_path):
    write_map_yaml(tmp_path, image_of(np.zeros((30, 30), bool)), free_thresh=2)
    scen = write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml"})
    proc = subprocess.run([sys.executable, "-m", "vulturenav", "run", str(scen), "--planner", "straight"],
                          capture_output=True, text=True, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert proc.returncode == 2 and "Traceback" not in proc.stderr + proc.stdout
    assert "free_thresh: must be <= 1" in proc.stderr + proc.stdout


# ---------------------------------------------------------------------------------------------- geometry on squares
@pytest.fixture(scope="module")
def random_map():
    """A random 30 x 40 grid at 0.1 m with its origin off zero, and its shapely union of squares."""
    occ = random_grid(np.random.default_rng(7))
    grid = OccupancyGrid(occ, 0.1, (-1.0, 2.0))
    return grid, grid_cells_shape(occ, 0.1, (-1.0, 2.0))


def free_points(grid, shape, rng, n, margin=0.0):
    """``n`` random points in (and a little around) the grid, outside every occupied square."""
    x0, y0, x1, y1 = grid.extent
    out = []
    while len(out) < n:
        p = rng.uniform((x0 - 0.3, y0 - 0.3), (x1 + 0.3, y1 + 0.3))
        if shape.distance(Point(p)) > margin:
            out.append(p)
    return np.array(out)


def test_ray_casts_match_shapely_on_the_union_of_squares(random_map):
    grid, shape = random_map
    rng = np.random.default_rng(1)
    angles = np.concatenate((rng.uniform(-np.pi, np.pi, 40), np.arange(8) * np.pi / 4))  # axis-aligned ones too
    for p in free_points(grid, shape, rng, 25):
        got = grid.ray_cast(p, angles, 2.5)
        want = [ray_range(p, a, 2.5, [shape]) for a in angles]
        np.testing.assert_allclose(got, want, atol=1e-9)


def test_a_ray_from_inside_an_occupied_cell_has_range_zero(random_map):
    grid, shape = random_map
    i, j = np.argwhere(grid.occupied)[0]
    p = grid.cell_centres([i], [j])[0]
    assert np.all(grid.ray_cast(p, np.linspace(-3, 3, 7), 2.0) == 0.0)


def test_ray_casts_on_a_brute_force_grid_walk_at_10_m():
    occ = random_grid(np.random.default_rng(3), 400, 400, fill=0.002)
    grid = OccupancyGrid(occ, 0.05, (0.0, 0.0))
    p, angles = np.array([10.01, 9.98]), np.linspace(-np.pi, np.pi, 90, endpoint=False)
    got = grid.ray_cast(p, angles, 10.0)
    t = np.arange(0, 10.0, 0.0005)  # walk each ray in steps of 1/100 cell: the first occupied cell met
    for a, r in zip(angles, got):
        q = p + t[:, None] * (math.cos(a), math.sin(a))
        i, j = np.floor(q[:, 1] / 0.05).astype(int), np.floor(q[:, 0] / 0.05).astype(int)
        ok = (i >= 0) & (i < 400) & (j >= 0) & (j < 400)
        hit = np.flatnonzero(ok & occ[np.clip(i, 0, 399), np.clip(j, 0, 399)])
        assert r == pytest.approx(t[hit[0]] if len(hit) else 10.0, abs=0.0006)


def test_signed_distance_and_clearance_match_shapely(random_map):
    grid, shape = random_map
    rng = np.random.default_rng(2)
    x0, y0, x1, y1 = grid.extent
    pts = rng.uniform((x0 - 1, y0 - 1), (x1 + 1, y1 + 1), (300, 2))
    got = grid.signed_distance(pts)
    for p, d in zip(pts, got):
        inside = shape.contains(Point(p))
        want = -shape.exterior.distance(Point(p)) if inside and shape.geom_type == "Polygon" else None
        if inside:
            assert d <= 0 and abs(d) <= Point(p).distance(shape.boundary) + 1e-9
            assert abs(d) == pytest.approx(Point(p).distance(shape.boundary), abs=1e-9) or want is None
        else:
            assert d == pytest.approx(shape.distance(Point(p)), abs=1e-9)
            assert grid.clearance(p) == pytest.approx(d, abs=1e-12)


def test_swept_disc_contact_matches_a_fine_walk_along_the_step(random_map):
    grid, shape = random_map
    rng = np.random.default_rng(4)
    r = 0.15
    for p0 in free_points(grid, shape, rng, 20, margin=r + 1e-6):
        p1 = p0 + rng.normal(0, 0.6, 2)
        s = grid.swept_contact(p0, p1, r)
        ts = np.linspace(0, 1, 2001)
        d = shapely.distance(shapely.points(p0 + ts[:, None] * (p1 - p0)), shape)
        touching = np.flatnonzero(d <= r + 1e-9)
        if len(touching) == 0:
            assert s == math.inf or shape.distance(Point(p0 + s * (p1 - p0))) == pytest.approx(r, abs=1e-6)
        else:
            assert s <= ts[touching[0]] + 1e-12
            assert shape.distance(Point(p0 + s * (p1 - p0))) == pytest.approx(r, abs=1e-6)


def test_fast_robot_cannot_tunnel_through_a_one_cell_wall(tmp_path):
    occ = np.zeros((30, 30), bool)
    occ[:, 15] = True
    scen = load_scenario(write_scenario(tmp_path / "" if False else tmp_path,
                                        {"type": "occupancy_grid", "file": write_map_yaml(tmp_path,
                                                                                           image_of(occ)).name},
                                        start=(0.5, 1.5), goal=(2.5, 1.5), radius=0.1))
    world = World(scen, 0)
    world.speed = 5.0  # 2.5 m in one step of 0.5 s: over the wall and the target
    from vulturenav.core import Command

    event = world.advance(Command(heading=0.0))
    assert event.kind == "collision" and event.detail.startswith("static obstacle 0 (occupancy_grid)")
    assert world.position[0] == pytest.approx(1.5 - 0.1)


def test_the_world_lidar_sees_grid_cells_and_circles_together(tmp_path):
    occ = np.zeros((30, 30), bool)
    occ[20:, :] = True
    write_map_yaml(tmp_path, image_of(occ))
    path = write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml"}, start=(1.5, 0.5), goal=(2.5, 1.5))
    import yaml

    data = yaml.safe_load(path.read_text())
    data["obstacles"].append({"type": "circle", "center": [2.5, 0.7], "radius": 0.2})
    path.write_text(yaml.safe_dump(data))
    scen = load_scenario(path)
    world = World(scen, 0)
    obs = world.observe()
    shapes = static_shapes(scen)
    want = [ray_range(world.position, a, scen.sensor.range, shapes) for a in obs.angles]
    np.testing.assert_allclose(obs.ranges, want, atol=1e-4)  # the circle oracle is a 256-gon
    assert world.clearance() == pytest.approx(min(s.distance(Point(1.5, 0.5)) for s in shapes) - 0.2, abs=1e-4)


# ---------------------------------------------------------------------------------------------- reference path
def polygons_scenario(scen, grid):
    """The same map with each occupied cell as a polygon: the visibility-graph reference applies."""
    data = scen.model_dump(mode="json", by_alias=True)
    x0, y0 = grid.origin
    res = grid.resolution
    polys = []
    for i, j in np.argwhere(grid.occupied):
        a, b = x0 + j * res, y0 + i * res
        polys.append({"type": "polygon", "points": [[a, b], [a + res, b], [a + res, b + res], [a, b + res]]})
    data["obstacles"] = polys
    return load_scenario(data)


@pytest.mark.parametrize("cells_per_10cm", [2, 4])
def test_reference_on_a_grid_is_close_to_the_visibility_graph_optimum(tmp_path, cells_per_10cm):
    occ = np.zeros((30, 30), bool)
    occ[12:14, 0:22] = True   # two walls with gaps at opposite ends: a zigzag
    occ[20:22, 8:30] = True
    occ[5:8, 15:18] = True    # a block
    k, res = cells_per_10cm, 0.1 / cells_per_10cm
    write_map_yaml(tmp_path, image_of(np.kron(occ, np.ones((k, k), bool))), res=res)
    scen = load_scenario(write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml"},
                                        start=(0.5, 0.5), goal=(0.5, 2.7), radius=0.15))
    ref = reference_path(scen)
    best = reference_path(polygons_scenario(scen, OccupancyGrid(occ, 0.1, (0.0, 0.0)))).length  # 4.860
    assert ref.reachable and best - 1e-9 <= ref.length <= best + 5 * res  # about 1.3 cells per bend (3 here)
    line = LineString(ref.points)
    assert line.distance(static_shapes(scen)[0]) >= 0.15 - 1e-6  # feasible: it runs through whole free cells
    assert np.allclose(ref.points[0], scen.robot.start) and np.allclose(ref.points[-1], scen.target.position)


def test_reference_on_a_grid_is_unreachable_behind_a_closed_wall(tmp_path):
    occ = np.zeros((30, 30), bool)
    occ[15, :] = True
    write_map_yaml(tmp_path, image_of(occ))
    scen = load_scenario(write_scenario(tmp_path, {"type": "occupancy_grid", "file": "map.yaml"}))
    assert not reference_path(scen).reachable


# ---------------------------------------------------------------------------------------------- the whole toolkit
@pytest.fixture
def small_map(tmp_path):
    """A 6 m x 4 m room (0.05 m cells) with a box in the middle, as a map_server pair."""
    occ = np.zeros((80, 120), bool)
    occ[30:50, 50:70] = True
    return write_map_yaml(tmp_path, image_of(occ), res=0.05)


def test_a_map_file_given_as_a_scenario_says_how_to_run_it(small_map, tmp_path):
    for path in (small_map, write_movingai(tmp_path / "m.map", ["..", ".."])):
        with pytest.raises(ScenarioError, match=r"an occupancy-grid map, not a scenario: run it with --start X,Y"):
            load_scenario(path)


@pytest.mark.parametrize("stem, name", [("evil\x1b[31m", "evil\\x1b[31m"), ("   ", "map"), ("a" * 250, "a" * 200)])
def test_a_map_file_name_that_is_no_scenario_name_still_runs(tmp_path, stem, name):
    """The scenario is named after the file: an ESC, a blank or a long file name was refused as a name."""
    path = write_movingai(tmp_path / f"{stem}.map", ["....", "...."])
    assert scenario_from_map(path, (0.5, 0.5), (3.5, 1.5), robot={"radius": 0.2}).name == name


def test_scenario_from_map_uses_the_grid_extent_and_scenario_defaults(small_map):
    scen = scenario_from_map(small_map, (0.5, 2.0), (5.5, 2.0), robot={"radius": 0.3}, world={"max_steps": 50})
    assert scen.world.bounds == (0.0, 0.0, 6.0, 4.0) and scen.robot.radius == 0.3 and scen.world.max_steps == 50
    assert scen.sensor.range == 5.0 and scen.name == "map"
    with pytest.raises(ScenarioError, match=r"robot\.start: the start \(3, 2\) is inside obstacles\[0\]"):
        scenario_from_map(small_map, (3.0, 2.0), (5.5, 2.0))
    with pytest.raises(ScenarioError, match=r"nowhere\.yaml: file not found"):
        scenario_from_map(small_map.parent / "nowhere.yaml", (0.5, 2.0), (5.5, 2.0))


def test_every_planner_runs_unchanged_on_a_grid_map(small_map):
    from vulturenav.planners import available, make_planner
    from vulturenav.sim import simulate

    scen = scenario_from_map(small_map, (0.5, 2.0), (5.5, 2.0), robot={"radius": 0.3}, world={"dt": 0.5})
    outcomes = {}
    for name, _ in available():
        planner = make_planner(name, {"iterations": 5} if name in ("avoa", "apso", "pso", "gwo", "wdo") else None)
        if not type(planner).__module__.startswith("vulturenav."):
            continue  # a planner another test registered
        ep = simulate(scen, planner, seed=0, max_steps=15)
        assert ep.steps >= 1 and np.isfinite(ep.clearance).all()
        outcomes[name] = ep.outcome
    assert outcomes["straight"] == "collision"  # straight into the box


def test_plots_and_the_html_replay_draw_the_grid_as_one_image(small_map, tmp_path):
    from PIL import Image

    from vulturenav.planners import make_planner
    from vulturenav.sim import simulate
    from vulturenav.viz.html import replay_data
    from vulturenav.viz.plot import plot_episodes

    scen = scenario_from_map(small_map, (0.5, 2.0), (5.5, 2.0))
    ep = simulate(scen, make_planner("straight"), seed=0, max_steps=3)
    fig = plot_episodes([ep], scen, str(tmp_path / "p.png"))
    ax = fig.axes[0]
    assert len(ax.images) == 1 and ax.images[0].get_array().shape == (80, 120)
    assert len(ax.patches) < 20  # no patch per cell
    from vulturenav.viz.animate import SceneRenderer

    renderer = SceneRenderer(World(scen, 0))
    assert len(renderer.ax.images) == 1
    import matplotlib.pyplot as plt

    plt.close(renderer.fig)
    plt.close(fig)
    grid = replay_data(ep, scen)["grid"]
    assert grid["extent"] == [0.0, 0.0, 6.0, 4.0]
    png = Image.open(io.BytesIO(base64.b64decode(grid["png"].split(",", 1)[1])))
    alpha = np.asarray(png)[..., 3]
    assert png.size == (120, 80) and (alpha[::-1] > 0).tolist() == load_grid(small_map).occupied.tolist()


def test_builtin_office_floor_is_its_script_output_and_reachable(tmp_path):
    runpy.run_path(str(ROOT / "scripts" / "make_office_floor.py"))["main"](tmp_path)
    shipped = ROOT / "src" / "vulturenav" / "scenarios" / "maps"
    for name in ("office-floor.pgm", "office-floor.yaml"):
        assert (tmp_path / name).read_bytes() == (shipped / name).read_bytes()
    scen = load_scenario("office-floor")
    assert scen.obstacles[0].type == "occupancy_grid"
    ref = reference_path(scen)
    assert ref.reachable and ref.length > math.dist(scen.robot.start, scen.target.position)
