"""Hostile scenario and config files: loader attacks, size limits, random circles that cannot fit.

Each test is a reproduction from issue 13 ("Scenario and config loading"); the small ones are also
fixtures in tests/data/bad (checked in test_scenario.py, through load_scenario and the CLI).
"""

import json
import math

import numpy as np
import pytest
from oracles import first_crossing

from vulturenav import geometry as geo
from vulturenav import safe_yaml
from vulturenav import scenario as sc
from vulturenav.options import OptionsError, load_config
from vulturenav.scenario import ScenarioError, load_scenario, scenario_from_dict
from vulturenav.world import World

HEAD = (
    "world: {bounds: [-5, -5, 50, 50], dt: 0.5, max_steps: 500}\n"
    "robot: {start: [0, 0], radius: 0.5, speed: 1.0}\n"
    "target: {position: [45, 45], tolerance: 0.5}\n"
)


def base(**parts) -> dict:
    """A small valid scenario as plain data, with some sections replaced."""
    data = {"name": "t", "world": {"bounds": [-5, -5, 50, 50]}, "robot": {"start": [0, 0]},
            "target": {"position": [45, 45]}, "obstacles": []}
    data.update(parts)
    return data


def load_text(tmp_path, text: str, suffix: str = ".yaml"):
    """load_scenario on a file holding ``text``."""
    path = tmp_path / f"f{suffix}"
    path.write_text(text)
    return load_scenario(str(path))


def one_line_error(tmp_path, text: str, suffix: str = ".yaml") -> str:
    """The ScenarioError of a file holding ``text``, checked to be one line naming the file."""
    with pytest.raises(ScenarioError) as info:
        load_text(tmp_path, text, suffix)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(tmp_path / f"f{suffix}") + ": ")
    return message


# ---------------------------------------------------------------------------------------- YAML attacks
def test_alias_bomb_is_refused_at_once_and_counted_never_expanded():
    from fuzzing import alias_bomb

    bomb = alias_bomb()
    assert len(bomb) < 600
    with pytest.raises(Exception) as info:  # the size is counted from anchors: no expansion, no memory
        safe_yaml.load(bomb)
    assert "more than 250,000 values (counting aliases expanded)" in str(info.value)


def test_aliases_within_the_limit_still_work():
    data = safe_yaml.load("p: &p [1, 2]\nq: *p\nm: &m {x: 1}\nn: {<<: *m, y: 2}\no: {<<: *m, x: 3}\n")
    assert data == {"p": [1, 2], "q": [1, 2], "m": {"x": 1}, "n": {"x": 1, "y": 2}, "o": {"x": 3}}


def test_error_path_of_a_huge_value_is_short_and_cheap():
    # just under the node limit, a list of 200,000 items where a name belongs: the message shows a few
    huge = [list(range(10))] * 20_000
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(base(name=huge), "x.yaml")
    assert len(str(info.value)) < 200
    assert safe_yaml.short_repr(10**5000).startswith("<an integer of about 5000 digits")
    assert len(safe_yaml.short_repr("x" * 10**6)) <= 60


@pytest.mark.parametrize("key", ["[a, b]", "{a: 1}", "!!set {a, b}"])
def test_unhashable_keys_are_one_line(tmp_path, key):
    message = one_line_error(tmp_path, f"name: bad\n? {key}\n: c\n" + HEAD)
    problem = {"[": "a key must be a plain value, not a list", "{": "a key must be a plain value, not a dict",
               "!": "a set (!!set) is not accepted here: its order is not kept; write a list [a, b]"}[key[0]]
    assert message.endswith("line 2, column 3: not valid YAML: " + problem)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
@pytest.mark.parametrize("depth", [65, 1000, 100_000])
def test_deep_nesting_is_one_line(tmp_path, suffix, depth):
    text = '{"name": "bad", "description": ' + "[" * depth + "]" * depth + "}"
    assert one_line_error(tmp_path, text, suffix).endswith("nested more than 64 levels deep")


def test_nesting_within_the_limit_is_read():
    assert safe_yaml.load("x: " + "[" * 63 + "]" * 63) == {"x": json.loads("[" * 63 + "]" * 63)}  # 64 levels


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_integers_of_more_than_4300_digits_are_one_line(tmp_path, suffix):
    text = '{"name": "bad", "world": {"bounds": [-5, -5, 50, 50], "max_steps": ' + "9" * 5000 + "}}"
    assert one_line_error(tmp_path, text, suffix).endswith("an integer with more than 4300 digits")


def test_json_repeats_no_key(tmp_path):
    text = json.dumps(base())[:-1] + ', "name": "again"}'
    assert one_line_error(tmp_path, text, ".json").endswith("not valid JSON: key 'name' is given twice")


def test_config_files_use_the_same_loader(tmp_path):
    path = tmp_path / "opts.yaml"
    for text, problem in (
        ("alpha2: " + "[" * 1000 + "]" * 1000, "line 1"),
        ("? [a, b]\n: c\n", "line 1"),
        ("a: " + "7" * 5000, "line 1"),
    ):
        path.write_text(text)
        with pytest.raises(OptionsError) as info:
            load_config(path)
        assert "\n" not in str(info.value) and problem in str(info.value)
    path.write_text("planner: avoa\noptions: {alpha2: 5}\n")
    assert load_config(path) == ("avoa", {"alpha2": 5})


def test_cli_config_deep_nesting_is_one_line_exit_2(tmp_path):
    typer_testing = pytest.importorskip("typer.testing")
    from vulturenav.cli import app

    path = tmp_path / "opts.yaml"
    path.write_text("alpha2: " + "[" * 1000 + "]" * 1000)
    result = typer_testing.CliRunner().invoke(app, ["run", "paper-map1", "--config", str(path), "--max-steps", "1"])
    assert result.exit_code == 2 and (result.exception is None or isinstance(result.exception, SystemExit))
    assert len(result.stderr.strip().splitlines()) == 1 and "not valid YAML" in result.stderr


# ---------------------------------------------------------------------------------------- files
def test_a_file_above_the_size_limit_is_refused_before_it_is_parsed(tmp_path):
    text = "name: big\ndescription: '" + "d" * 20_000_000 + "'\n" + HEAD  # 20 MB (took 18 s before)
    assert one_line_error(tmp_path, text).endswith("the file is larger than the limit of 1,000,000 bytes (see Limits in docs/scenarios.md)")


def test_an_endless_device_is_not_read():
    with pytest.raises(ScenarioError, match=r"^/dev/zero: is a device, not a regular file"):
        load_scenario("/dev/zero")


def test_a_folder_is_one_line(tmp_path):
    with pytest.raises(ScenarioError, match=r": is a folder, not a scenario file$"):
        load_scenario(str(tmp_path))


# ---------------------------------------------------------------------------------------- limits
@pytest.mark.parametrize("field, value, where", [
    ("description", "x" * (sc.MAX_DESCRIPTION_CHARS + 1), "description: too long: at most 10,000 characters"),
    ("name", "n" * (sc.MAX_NAME_CHARS + 1), "name: too long: at most 200 characters"),
])
def test_long_text_fields_are_refused(field, value, where):
    with pytest.raises(ScenarioError, match=rf"^<dict>: {where} \(got \d[\d,]*\); see Limits"):
        scenario_from_dict(base(**{field: value}))
    ok = scenario_from_dict(base(**{field: value[:-1]}))
    assert len(getattr(ok, field)) == len(value) - 1


@pytest.mark.parametrize("section, field, limit", [
    ("sensor", "beams", sc.MAX_BEAMS), ("world", "max_steps", sc.MAX_STEPS),
])
def test_counts_beyond_their_limit_are_refused(section, field, limit):
    for value in (limit + 1, 10**7, 10**9):
        part = {"bounds": [-5, -5, 50, 50]} if section == "world" else {}
        with pytest.raises(ScenarioError, match=rf"^<dict>: {section}\.{field}: must be <= {limit} \(got {value}\); see Limits"):
            scenario_from_dict(base(**{section: {**part, field: value}}))
    part = {"bounds": [-5, -5, 50, 50]} if section == "world" else {}
    assert getattr(getattr(scenario_from_dict(base(**{section: {**part, field: limit}})), section), field) == limit


def test_obstacle_counts_are_limited():
    circle = {"type": "circle", "center": [20, 5], "radius": 0.5}
    with pytest.raises(ScenarioError, match=r"^<dict>: obstacles: too long: at most 10,000 items \(got 100,000\)"):
        scenario_from_dict(base(obstacles=[circle] * 100_000))
    rc = {"type": "random_circles", "count": 6000, "radius": [0.5, 1], "region": [10, 10, 40, 40]}
    with pytest.raises(ScenarioError, match=r"^<dict>: obstacles: the random_circles entries ask for 12,000 discs in all; the limit is 10,000$"):
        scenario_from_dict(base(obstacles=[rc, rc]))
    with pytest.raises(ScenarioError, match=r"^<dict>: obstacles\[0\]\.count: must be <= 10000 \(got 10000000\)"):
        scenario_from_dict(base(obstacles=[{**rc, "count": 10**7}]))
    wall = {"type": "wall", "from": [20, 0], "to": [20, 1]}
    poly = {"type": "polygon", "points": [[30 + math.cos(t), 10 + math.sin(t)] for t in np.linspace(0, 6, 9000)]}
    with pytest.raises(ScenarioError, match=r"^<dict>: obstacles: the polygons and walls have 117,000 edges in all; the limit is 100,000$"):
        scenario_from_dict(base(obstacles=[poly] * 12 + [wall] * 2250))


def test_polygon_vertex_limit_and_a_big_polygon_loads():
    ring = lambda n: [[20 + 5 * math.cos(2 * math.pi * i / n), 20 + 5 * math.sin(2 * math.pi * i / n)] for i in range(n)]
    with pytest.raises(ScenarioError, match=r"^<dict>: obstacles\[0\]\.points: too long: at most 10,000 items \(got 20,000\)"):
        scenario_from_dict(base(obstacles=[{"type": "polygon", "points": ring(20_000)}]))
    s = scenario_from_dict(base(obstacles=[{"type": "polygon", "points": ring(10_000)}]))  # O(n log n), not 10^8 pairs
    assert len(s.obstacles[0].points) == 10_000


def test_self_crossing_agrees_with_the_brute_force_oracle():
    rng = np.random.default_rng(7)
    for trial in range(300):
        m = int(rng.integers(3, 10))
        pts = rng.integers(0, 4, size=(m, 2)).astype(float) if trial % 2 else rng.uniform(0, 1, (m, 2))
        if len(np.unique(pts, axis=0)) < m:
            continue
        assert geo.self_crossing(pts) == first_crossing(pts.tolist()), pts.tolist()


def star(n: int) -> np.ndarray:
    """A closed polygon of n vertices that winds round the circle many times (about n^2 / 3 crossings)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[np.cos((n * 7 // 10 + 1) * t), np.sin((n * 7 // 10 + 1) * t)]


def test_self_crossing_of_a_star_is_the_oracles_and_a_big_one_is_found():
    assert geo.self_crossing(star(301)) == first_crossing(star(301).tolist())
    with pytest.raises(ScenarioError, match=r"the polygon crosses itself \(edge 0 meets edge \d+\)"):
        scenario_from_dict(base(obstacles=[{"type": "polygon", "points": (20 + star(10_000)).tolist()}]))


# ---------------------------------------------------------------------------------------- random circles
def test_random_circles_that_cannot_fit_are_refused_at_load(tmp_path):
    text = "name: bad\n" + HEAD + "obstacles:\n  - {type: random_circles, count: 1, radius: [0.5, 0.6], region: [-1, -1, 1, 1]}\n"
    assert one_line_error(tmp_path, text).endswith(
        "obstacles[0].region: no room for a disc of radius 0.5 in [-1.0, -1.0, 1.0, 1.0]: every centre there is "
        "within 2.5 of the start or the target (radius + robot.radius + 1 m + target.tolerance)"
    )
    zero = base(obstacles=[{"type": "random_circles", "count": 0, "radius": [0.5, 0.6], "region": [-1, -1, 1, 1]}])
    assert scenario_from_dict(zero).obstacles[0].count == 0  # nothing to place


def test_random_circles_in_a_sliver_are_placed_clear_of_start_and_target():
    # the corners of the region are just outside the kept-clear disc: 1000 draws rarely hit them
    rc = {"type": "random_circles", "count": 200, "radius": [0.5, 0.5], "region": [-1.8, -1.8, 1.8, 1.8]}
    s = scenario_from_dict(base(obstacles=[rc]))
    world = World(s, seed=1)
    circles = world.static.circles
    assert len(circles) == 200
    keep = sc.random_circles_keep_out(s)
    for target in (np.array(s.robot.start), np.array(s.target.position)):
        assert np.all(np.hypot(*(circles[:, :2] - target).T) > circles[:, 2] + keep)
    assert np.all(np.abs(circles[:, :2]) <= 1.8 + 1e-12)


def test_random_circle_draws_are_those_of_the_one_by_one_rejection_loop():
    """The batched draws give the same numbers as drawing one attempt at a time (the reference loop)."""
    rc = {"type": "random_circles", "count": 60, "radius": [0.5, 3], "region": [-5, -5, 10, 10], "speed": [0, 1]}
    s = scenario_from_dict(base(obstacles=[rc]))
    rng = np.random.default_rng(np.random.SeedSequence(3).spawn(3)[0])
    start, target, clear = np.array([0.0, 0.0]), np.array([45.0, 45.0]), sc.random_circles_keep_out(s)
    expected = []
    for _ in range(60):
        while True:
            rad = rng.uniform(0.5, 3)
            c = rng.uniform((-5, -5), (10, 10))
            if np.hypot(*(c - start)) > rad + clear and np.hypot(*(c - target)) > rad + clear:
                break
        speed, ang = rng.uniform(0, 1), rng.uniform(-np.pi, np.pi)
        expected.append((c[0], c[1], rad, speed * math.cos(ang), speed * math.sin(ang)))
    world = World(s, seed=3)
    got = sorted(zip(*world.movers.positions().T, world.movers.radius, *world.movers.velocities().T))
    assert np.allclose(sorted(e for e in expected if e[3] or e[4]), got, rtol=0, atol=1e-12)


def test_world_refuses_in_one_line_a_region_left_unchecked():
    ok = scenario_from_dict(base(obstacles=[{"type": "random_circles", "count": 1, "radius": [0.5, 0.6], "region": [10, 10, 20, 20]}]))
    bad_entry = ok.obstacles[0].model_copy(update={"region": (-1.0, -1.0, 1.0, 1.0)})
    unchecked = ok.model_copy(update={"obstacles": [bad_entry]})  # skips validation
    with pytest.raises(ScenarioError, match=r"^t: obstacles\[0\]\.region: no room for a random circle"):
        World(unchecked, seed=0)


def test_numbers_beyond_1e9_are_refused():
    with pytest.raises(ScenarioError, match=r"^<dict>: world\.bounds\[2\]: must be <= 1e\+09 \(got 1e\+300\); see Limits"):
        scenario_from_dict(base(world={"bounds": [-5, -5, 1e300, 50]}))
    with pytest.raises(ScenarioError, match=r"^<dict>: robot\.speed: must be <= 1e\+09 \(got 10000000000\.0\)"):
        scenario_from_dict(base(robot={"start": [0, 0], "speed": 1e10}))
    big = scenario_from_dict(base(world={"bounds": [-1e9, -1e9, 1e9, 1e9]}, target={"position": [1e8, 1e8]}))
    assert big.world.bounds[2] == 1e9


def test_a_huge_unknown_key_is_shown_short():
    data = base()
    data["k" * 1_000_000] = 1
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert len(str(info.value)) < 200 and str(info.value).endswith(": unknown key (expected one of: name, "
                                                                   "description, tags, world, robot, sensor, target, obstacles)")
