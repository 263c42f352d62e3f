"""A hostile user: named pipes, devices and odd paths, bad values on every command, the Python API.

Each test is a reproduction of something that once hung, printed a traceback or said too little; the
answer must be one line naming the file, option or field, and (through the CLI) exit status 2.
"""

import json
import os
import re

import numpy as np

import pytest
from test_cli import assert_one_line_error as one_line_error
from typer.testing import CliRunner

from vulturenav import safe_yaml
from vulturenav.cli import app

runner = CliRunner()
needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes on this system")


def run(*args):
    """Invoke the CLI in-process."""
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def fifo(tmp_path):
    """A named pipe that no one writes to (opening it for reading the usual way blocks forever)."""
    def make(name):
        path = tmp_path / name
        os.mkfifo(path)
        return path
    return make


# ---------------------------------------------------------------------------------------- files that are not files
@needs_fifo
@pytest.mark.parametrize("name", ["scene.yaml", "scene.json"])
def test_a_named_pipe_as_a_scenario_is_refused_unread(fifo, name):
    from vulturenav.scenario import ScenarioError, load_scenario

    path = fifo(name)
    with pytest.raises(ScenarioError, match=r": is a named pipe \(FIFO\), not a regular file"):
        load_scenario(str(path))
    one_line_error(run("run", path), str(path), "named pipe")


@needs_fifo
def test_a_named_pipe_as_a_config_suite_or_map_is_refused_unread(fifo, tmp_path):
    one_line_error(run("run", "paper-map1", "--config", fifo("opts.yaml")), "opts.yaml", "named pipe")
    one_line_error(run("bench", "--suite", fifo("suite.yaml"), "--db", tmp_path / "r.sqlite"),
                   "suite.yaml", "named pipe")
    one_line_error(run("run", fifo("grid.map"), "--start", "1,1", "--goal", "2,2"), "grid.map", "named pipe")
    one_line_error(run("run", fifo("grid.yaml"), "--start", "1,1", "--goal", "2,2"), "grid.yaml", "named pipe")


@needs_fifo
def test_a_scenario_naming_a_named_pipe_as_its_grid_is_refused(fifo):
    from vulturenav.scenario import ScenarioError, scenario_from_dict

    grid = fifo("g.map")
    data = {"name": "g", "world": {"bounds": [0, 0, 10, 10]}, "robot": {"start": [1, 1]},
            "target": {"position": [8, 8]}, "obstacles": [{"type": "occupancy_grid", "file": str(grid)}]}
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.file: .*named pipe"):
        scenario_from_dict(data)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_a_device_is_refused_without_reading_it():
    with pytest.raises(safe_yaml.UnreadableFile, match="^is a device, not a regular file"):
        safe_yaml.read_text("/dev/zero", 10)
    one_line_error(run("run", "paper-map1", "--config", "/dev/zero"), "/dev/zero", "device")


def test_read_text_bounds_the_read_and_names_the_problem(tmp_path):
    path = tmp_path / "f.txt"
    path.write_bytes(b"x" * 11)
    with pytest.raises(safe_yaml.UnreadableFile, match="larger than the limit of 10 bytes"):
        safe_yaml.read_text(path, 10)
    assert safe_yaml.read_text(path, 11) == "x" * 11
    path.write_bytes(b"ok \xff")
    with pytest.raises(safe_yaml.UnreadableFile, match=r"not UTF-8 text \(byte 3\)"):
        safe_yaml.read_text(path, 100)
    with pytest.raises(safe_yaml.UnreadableFile, match="is a folder"):
        safe_yaml.read_text(tmp_path, 100)
    with pytest.raises(safe_yaml.UnreadableFile, match="file not found"):
        safe_yaml.read_text(tmp_path / "nowhere", 100)
    loop = tmp_path / "loop.yaml"
    loop.symlink_to(loop)
    with pytest.raises(safe_yaml.UnreadableFile, match="cannot read the file"):
        safe_yaml.read_text(loop, 100)


# ---------------------------------------------------------------------------------------- bounded loading
TRICKY_YAML = [
    "a: 1\nb: [1, 2.5, .nan, -.inf, 0x1f, 0o17, 1_000, 1:30, yes, no, on, ~, '', \"x\", 2021-01-02, 2021-01-02 10:00:00]\n",
    "a: 1e5\nb: 1.0e+5\nc: +.5\nd: '1'\ne: \"2\"\nf: !!str 3\ng: !!float 4\nh: ! 5\ni: !!binary aGVsbG8=\n",
    "- !!map {a: 1}\n- !!seq [1]\n- ! [1]\n- {}\n- []\n- [[], {}]\n", "", "# only a comment\n", "---\n...\n", "--- 1\n",
    "? [a]\n: 1\n", "a: 1\na: 2\n", "{1: a, 1.0: b}\n", "{true: a, 1: b}\n", "a: =\n", "<<: {a: 1}\n",
    "a: &x [1]\nb: *x\n", "--- 1\n--- 2\n", "x: !!set {a}\n", "x: !!omap [{a: 1}]\n", "x: !foo 1\n", "a: [1\n",
    "[" * 64 + "]" * 64, "[" * 63 + "1" + "]" * 63, "[" * 64 + "1" + "]" * 64, "x: " + "9" * 4301 + "\n",
    "x: 2021-13-45\n", "x: !!int abc\n", "\ufeffa: 1\n", "a:\n  - b: 1\n    c: [2, {d: 3}]\n",
]


def _same(a, b) -> bool:
    """Equal data, NaN equal to NaN, keys in the same order, bools not ints."""
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def _outcome(load, text):
    try:
        return "data", load(text)
    except Exception as exc:  # noqa: BLE001 - what is compared
        return type(exc).__name__, str(exc)


def test_the_fast_yaml_path_gives_the_data_and_errors_of_the_full_one():
    import fuzzing

    texts = TRICKY_YAML + [p.read_text(encoding="utf-8") for p in fuzzing.SEED_FILES]
    texts += [text for _, text in fuzzing.mutants(80, seed=29) if len(text) < 20_000]  # the small ones: quick
    plain = 0
    for text in texts:
        full = _outcome(safe_yaml._load_full, text)
        try:
            fast = ("data", safe_yaml._load_plain(text))
            plain += 1
        except safe_yaml._NotPlain:
            fast = None
        assert fast is None or (full[0] == "data" and _same(fast[1], full[1])), text[:200]
        both = _outcome(safe_yaml.load, text)
        assert both[0] == full[0] and (_same(both[1], full[1]) if both[0] == "data" else both == full), text[:200]
    assert plain >= 30  # the fast path is the usual one


def test_every_builtin_scenario_takes_the_fast_yaml_path():
    import fuzzing

    for path in fuzzing.SEED_FILES[:8]:
        assert isinstance(safe_yaml._load_plain(path.read_text(encoding="utf-8")), dict), path.name


def _walls_around(point, n):
    """n diagonal walls whose bounding boxes hold ``point`` but which keep 2 to 4 m from it."""
    import math

    walls = []
    for i in range(n):
        a = math.radians(45 + 90 * (i % 4) + (i // 4 % 20 - 10) * 0.5)
        d = 2 + (i // 80 % 20) * 0.1
        cx, cy, tx, ty = point[0] + d * math.cos(a), point[1] + d * math.sin(a), -math.sin(a), math.cos(a)
        walls.append({"type": "wall", "from": [cx - 5 * tx, cy - 5 * ty], "to": [cx + 5 * tx, cy + 5 * ty],
                      "thickness": 0.1})
    return walls


def test_ten_thousand_walls_around_the_start_load_and_are_checked_exactly():
    # each wall's bounding box holds the start: the per-wall check took 8.5 s, now one vectorised query
    from vulturenav.scenario import ScenarioError, scenario_from_dict

    data = {"name": "ring", "world": {"bounds": [0, 0, 100, 100]}, "robot": {"start": [50, 50], "radius": 0.5},
            "target": {"position": [50, 50.2], "tolerance": 0.1}, "obstacles": _walls_around((50, 50), 10_000)}
    assert len(scenario_from_dict(data).obstacles) == 10_000
    data["robot"]["radius"] = 2.2  # now the nearest walls (2 m away, 0.05 m thick) touch the disc
    with pytest.raises(ScenarioError, match=r"^<dict>: robot\.start: the start \(50, 50\) is 1\.95 from obstacles\[0\] "
                                            r"\(wall\).* \(and \d+ more\)$"):
        scenario_from_dict(data)


def test_start_and_target_clearances_match_shapely():
    import numpy as np
    from oracles import obstacle_shape
    from shapely.geometry import Point

    from vulturenav import scenario as sc

    rng = np.random.default_rng(3)
    obstacles = _walls_around((20, 20), 40)
    for _ in range(30):
        c = rng.uniform(5, 35, 2)
        obstacles.append({"type": "circle", "center": c.tolist(), "radius": float(rng.uniform(0.2, 2))})
        k = int(rng.integers(3, 9))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        pts = c + rng.uniform(0.5, 3) * np.column_stack((np.cos(ang), np.sin(ang)))
        obstacles.append({"type": "polygon", "points": pts.tolist()})
    scenario = sc.Scenario.model_construct(obstacles=[sc.WallObstacle.model_validate(o) if o["type"] == "wall" else
                                                      sc.CircleObstacle.model_validate(o) if o["type"] == "circle" else
                                                      sc.PolygonObstacle.model_validate(o) for o in obstacles])
    points = [tuple(rng.uniform(0, 40, 2)) for _ in range(40)] + [(20.0, 20.0)]
    r = 1.5
    found = sc._clearances(points, r, scenario)
    for p, got in zip(points, found):
        want = {}
        for i, ob in enumerate(scenario.obstacles):
            shape = obstacle_shape(ob)
            d = shape.exterior.distance(Point(p)) if ob.type != "wall" or ob.thickness > 0 else shape.distance(Point(p))
            d = -d if shape.contains(Point(p)) else d
            if d <= r:
                want[i] = d
        assert got.keys() == want.keys(), p
        for i in want:  # the oracle's circles are 256-gons: within 1e-4 of the true circle
            tol = 1e-4 * scenario.obstacles[i].radius if scenario.obstacles[i].type == "circle" else 1e-9
            assert got[i] == pytest.approx(want[i], abs=tol), (p, i)


# ---------------------------------------------------------------------------------------- the optimizers' costs
def _sphere(X):
    return (X ** 2).sum(axis=1)


@pytest.mark.parametrize("method", ["avoa", "apso", "pso", "gwo", "wdo", "random", "grid"])
@pytest.mark.parametrize("cost, kind", [
    (lambda X: _sphere(X) + 1e-3j, "complex128"),  # the imaginary part was dropped silently
    (lambda X: [None] * len(X), "object"),  # was reported as NaN
    (lambda X: ["1.5"] * len(X), "<U3"),  # was read as the number 1.5
])
def test_a_cost_that_is_not_real_numbers_is_refused(method, cost, kind):
    from vulturenav.optim import minimize

    with pytest.raises(ValueError, match=rf"^fun must return real numbers \(floats or integers\); got {kind} values$"):
        minimize(cost, [(-1, 1)] * 2, method, pop_size=6, iterations=3, seed=0)


@pytest.mark.parametrize("method", ["avoa", "apso", "pso", "gwo", "wdo", "random", "grid"])
def test_infinite_costs_are_penalties_or_the_best_value_and_nan_is_refused(method):
    import numpy as np

    from vulturenav.optim import minimize

    def penalised(X):  # +inf outside the unit disc: a penalty
        v = _sphere(X)
        return np.where(v > 1.0, np.inf, v)

    res = minimize(penalised, [(-2, 2)] * 2, method, pop_size=8, iterations=10, seed=0)
    assert np.isfinite(res.fun) and res.fun == pytest.approx(_sphere(res.x[None])[0])

    def bottomless(X):  # -inf on the right half: the lowest value there is
        return np.where(X[:, 0] > 0.5, -np.inf, _sphere(X))

    res = minimize(bottomless, [(-1, 1)] * 2, method, pop_size=8, iterations=10, seed=0)
    assert res.fun == -np.inf and res.x[0] > 0.5

    with pytest.raises(ValueError, match=r"^fun returned NaN at point \["):
        minimize(lambda X: np.where(X[:, 0] > 0, np.nan, 1.0), [(-1, 1)] * 2, method, pop_size=8, iterations=3, seed=0)


def test_integer_boolean_and_narrow_float_costs_are_numbers():
    import numpy as np

    from vulturenav.optim import minimize

    for cost in (lambda X: (X > 0).sum(axis=1), lambda X: X[:, 0] > 0, lambda X: _sphere(X).astype(np.float32),
                 lambda X: list(_sphere(X)), lambda X: _sphere(X)[:, None]):
        res = minimize(cost, [(-1, 1)] * 2, "avoa", pop_size=6, iterations=3, seed=0)
        assert isinstance(res.fun, float)


# ---------------------------------------------------------------------------------------- names on terminals, pages, files
def _scenario_file(tmp_path, name_yaml: str, extra: str = "") -> str:
    path = tmp_path / "s.yaml"
    path.write_text(f"name: {name_yaml}\n{extra}world: {{bounds: [0, 0, 10, 10], max_steps: 3}}\n"
                    "robot: {start: [1, 1]}\ntarget: {position: [8, 8]}\n", encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("name_yaml, shown", [
    (r'"map\e[2J"', r"'\x1b' at character 4"),  # an escape sequence would clear the terminal
    (r'"a\rb"', r"'\r' at character 2"),
    (r'"abc\u202Efdp.exe"', r"'\u202e' at character 4"),  # a right-to-left override
    (r'"x\u2028y"', r"'\u2028' at character 2"),
    (r'"\0"', r"'\x00' at character 1"),
])
def test_a_scenario_name_with_control_characters_is_refused(tmp_path, name_yaml, shown):
    line = one_line_error(run("run", _scenario_file(tmp_path, name_yaml), "-p", "straight"),
                          "name: must not contain control or invisible format characters")
    assert shown in line


def test_a_blank_name_is_refused_and_a_description_keeps_its_lines(tmp_path):
    one_line_error(run("run", _scenario_file(tmp_path, '"  "'), "-p", "straight"), "name: must not be empty or blank")
    from vulturenav.scenario import load_scenario

    scen = load_scenario(_scenario_file(tmp_path, "'村 ok 👩‍🔬 [v2]'", 'description: "two\\nlines\\tand a tab"\n'))
    assert scen.name == "村 ok 👩‍🔬 [v2]" and scen.description == "two\nlines\tand a tab"
    line = one_line_error(run("run", _scenario_file(tmp_path, "ok", 'description: "bell\\a"\n'), "-p", "straight"))
    assert "description: must not contain control" in line


def test_names_that_look_like_rich_markup_are_printed_as_they_are(tmp_path):
    # '[/]' in a scenario name was read as rich markup by the run summary and the tables: a MarkupError traceback
    path = _scenario_file(tmp_path, "'x[/]y [bold]z'")
    res = run("run", path, "-p", "straight", "--json", tmp_path / "o.json")
    assert res.exit_code == 0, res.output
    assert res.output.startswith("x[/]y [bold]z · straight · seed 0")
    suite = tmp_path / "suite.yaml"
    suite.write_text(f"scenarios: [{path}]\nplanners: [{{name: straight, label: 's[/]'}}]\nseeds: 1\n")
    res = run("bench", "--suite", suite, "--db", tmp_path / "r.sqlite", "-j", "1")
    assert res.exit_code == 0, res.output
    assert "x[/]y [bold]z" in res.output and "s[/]" in res.output


def test_error_lines_show_control_characters_as_escapes():
    line = one_line_error(run("run", "evil\x1b[31m\x07\u202e"), "no such built-in scenario")
    assert line.startswith(r"error: evil\x1b[31m\x07\u202e: ")
    assert safe_yaml.printable("a\x1bb\n c\u200dd 中") == "a\\x1bb c\u200dd 中"  # joiners are kept


# ---------------------------------------------------------------------------------------- occupancy-grid images
def _png_header_only(path, width, height):
    """A PNG that claims width x height grey pixels and holds almost none (a decompression bomb's header)."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(b"\0" * 100)) + chunk(b"IEND", b""))


@pytest.mark.parametrize("width, height, needle", [
    (20_000, 10_000, "bomb.png has more than 100,000,000 pixels"),  # was Pillow's DecompressionBombError traceback
    (10_000, 9_000, "cannot read bomb.png as an image"),  # was Pillow's DecompressionBombWarning on stderr first
])
def test_an_image_bomb_is_one_line(tmp_path, width, height, needle):
    _png_header_only(tmp_path / "bomb.png", width, height)
    (tmp_path / "map.yaml").write_text("image: bomb.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
    one_line_error(run("run", tmp_path / "map.yaml", "--start", "1,1", "--goal", "2,2"), "map.yaml: image: ", needle)


@pytest.mark.parametrize("field_yaml, where", [
    ("world: {bounds: [0, 0, 10, 10], max_steps: yes}\nrobot: {start: [1, 1]}\n", "world.max_steps"),
    ("world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1], radius: on}\n", "robot.radius"),
    ("world: {bounds: [false, 0, 10, 10]}\nrobot: {start: [1, 1]}\n", "world.bounds[0]"),
    ("world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1]}\nsensor: {beams: true}\n", "sensor.beams"),
])
def test_a_boolean_is_not_a_number(tmp_path, field_yaml, where):
    # pydantic read true as 1 and YAML reads yes/on as true: `max_steps: yes` ran one step
    path = tmp_path / "b.yaml"
    path.write_text("name: b\n" + field_yaml + "target: {position: [8, 8]}\n")
    one_line_error(run("run", path, "-p", "straight"), f"{where}: must be a number, not the boolean")


def test_inspect_names_its_default_figure_within_file_name_limits(tmp_path, monkeypatch):
    # 200 accented letters are 400 bytes: the default name was 'File name too long' (the user gave no --out)
    path = _scenario_file(tmp_path, "é" * 200, "obstacles: [{type: circle, center: [5, 5], radius: 1}]\n")
    monkeypatch.chdir(tmp_path)
    res = run("inspect", path)
    assert res.exit_code == 0, res.output
    (figure,) = tmp_path.glob("inspect-*.png")
    assert len(figure.name.encode()) < 100 and figure.name.startswith("inspect-unnamed-")


@pytest.mark.parametrize("args, needle", [
    (["--animate", "{tmp}/a.txt"], "animation format must be .gif or .mp4"),
    (["--animate", "{tmp}/a.gif", "--stride", "0"], "--stride must be an integer"),
    (["--animate", "{tmp}/a.gif", "--fps", "nan"], "--fps must be from 0.1 to 100 (got nan)"),
    (["--animate", "{tmp}/missing/a.gif"], "does not exist"),
    (["--animate", "{tmp}"], "is a folder"),
    (["--animate", "{tmp}/a.gif", "--set", "alpah2=1"], "did you mean 'alpha2'"),
    (["--animate", "{tmp}/" + "a" * 300 + ".gif"], "File name too long"),
])
def test_a_bad_animation_request_is_one_line_on_stderr(tmp_path, args, needle):
    res = run("run", "paper-map1", "--max-steps", "3", *[a.format(tmp=tmp_path) for a in args])
    one_line_error(res, needle)
    assert res.stdout == "" and res.stderr.count("error:") == 1


# ---------------------------------------------------------------------------------------- suite files
@pytest.mark.parametrize("extra, needle", [
    ("max_steps: 1e20\n", "max_steps: must be an integer from 1 to 1,000,000 (got '1e20')"),  # was a ValueError traceback
    ("max_steps: abc\n", "max_steps: must be an integer from 1 to 1,000,000 (got 'abc')"),
    ("max_steps: 99999999999\n", "max_steps: must be an integer from 1 to 1,000,000"),  # was accepted
    ("max_steps: yes\n", "max_steps: must be an integer from 1 to 1,000,000 (got True)"),
    ("imports: os\n", "imports: must be a list of module names"),  # was imported letter by letter ('o')
    ("imports: ['..']\n", "imports: must be a list of module names"),
    ("seeds: 10000\nplanners: [" + ", ".join(f"{{name: straight, label: s{i}}}" for i in range(13)) + "]\n"
     "scenarios: [paper-map1, paper-map2, paper-map3, paper-map4, paper-map5, paper-dynamic-obstacles, "
     "paper-dynamic-target, office-floor]\n", "8 scenarios x 13 planners x 10,000 seeds is more than 1,000,000 episodes"),
    ("seeds: [0, 3, 0]\n", "seeds: seed 0 is listed twice"),  # was run once, silently
    ("seeds: [99999999999999999999999]\n", "seeds: each at most 2^63 - 1"),  # an OverflowError from SQLite
    ('planners: [{name: straight, label: "ok\\e[31m\\u202e"}]\n',  # reached the report as it was
     "planners[0].label: must not contain control or invisible format characters (got '\\x1b' at character 3)"),
    ("planners: [{name: straight, label: '  '}]\n", "planners[0].label: must be a non-blank string (got '"),
    ("planners: [{name: straight, label: 5}]\n", "planners[0].label: must be a non-blank string (got 5)"),
    ("name: {a: 1}\n", "name: must be a non-blank string (got {'a': 1})"),  # was the name "{'a': 1}"
    ('name: "\\u202eevil"\n', "name: must not contain control or invisible format characters"),
])
def test_a_suite_file_with_bad_values_is_one_line(tmp_path, extra, needle):
    body = {k: v for k, v in (("scenarios", "[paper-map1]"), ("planners", "[straight]"), ("seeds", "1")) if k + ":" not in extra}
    suite = tmp_path / "suite.yaml"
    suite.write_text("".join(f"{k}: {v}\n" for k, v in body.items()) + extra)
    one_line_error(run("bench", "--suite", suite, "--db", tmp_path / "r.sqlite", "-j", "1"), "suite.yaml: ", needle)
    assert not (tmp_path / "r.sqlite").exists()


@needs_fifo
def test_a_named_pipe_or_device_as_the_store_is_one_line(fifo, tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text("scenarios: [paper-map1]\nplanners: [straight]\nseeds: 1\nmax_steps: 2\n")
    pipe = fifo("r.sqlite")
    one_line_error(run("bench", "--suite", suite, "--db", pipe, "-j", "1"), "r.sqlite: not a regular file")
    one_line_error(run("report", pipe, "--out", tmp_path / "rep"), "r.sqlite: not a regular file, so not a result store")
    one_line_error(run("report", tmp_path, "--out", tmp_path / "rep"), ": is a folder, not a result store")
    one_line_error(run("report", tmp_path / "none.sqlite", "--out", tmp_path / "rep"), "none.sqlite: no such result store")


def test_a_negative_inspect_step_is_refused_before_the_episode_runs(monkeypatch):
    import vulturenav.viz.inspect

    monkeypatch.setattr(vulturenav.viz.inspect, "inspect_step", lambda *a, **k: pytest.fail("ran the episode"))
    one_line_error(run("inspect", "paper-map3", "--step", "-1"), "--step", "greater than or equal to 0")


def test_an_animation_written_to_a_pipe_leaves_stderr_empty(tmp_path):
    # off a terminal the progress bar is not drawn (rich left an empty line before an error or 'wrote')
    res = run("run", "paper-map1", "-p", "straight", "--max-steps", "3", "--animate", tmp_path / "a.gif")
    assert res.exit_code == 0 and res.stderr == "" and res.stdout.rstrip().endswith("a.gif"), res.output


@pytest.mark.parametrize("options", [{"horizon": True}, {"stall_travel": True}, {"alpha1": False}])
def test_a_boolean_where_a_planner_option_wants_a_number_is_refused(options):
    from vulturenav.planners import PlannerOptionError, make_planner

    with pytest.raises(PlannerOptionError, match=f"option '{next(iter(options))}': .*boolean"):
        make_planner("avoa", options)
    make_planner("avoa", {"memory": False, "intercept": True})  # boolean options stay booleans


@pytest.mark.parametrize("name, options, says", [(None, None, "name must be a string"),
                                                ("avoa", {1: 2}, "key that is not a string"),
                                                ("avoa", [("alpha1", 1.0)], "got list")])
def test_a_planner_asked_for_with_the_wrong_types_is_one_clear_error(name, options, says):
    from vulturenav.planners import PlannerOptionError, make_planner

    with pytest.raises(PlannerOptionError, match=says):
        make_planner(name, options)


def test_a_boolean_planner_option_on_the_command_line_is_one_line(tmp_path):
    result = CliRunner().invoke(app, ["run", "paper-map1", "--set", "horizon=true"])
    assert result.exit_code == 2
    assert "horizon" in result.output and "boolean" in result.output


def test_report_with_a_baseline_not_in_the_store_is_one_line_and_status_2(tmp_path):
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "r.sqlite"
    run_suite(make_suite("b", ["paper-map1"], ["straight"], 1, max_steps=5), db)
    result = CliRunner().invoke(app, ["report", str(db), "--out", str(tmp_path / "rep"), "--baseline", "nope",
                                      "--no-figures"])
    assert result.exit_code == 2
    assert "--baseline 'nope'" in result.output and "straight" in result.output
    ok = CliRunner().invoke(app, ["report", str(db), "--out", str(tmp_path / "rep"), "--no-figures"])
    assert ok.exit_code == 0, ok.output  # the default baseline (avoa) may be absent


@pytest.mark.parametrize("workers", ["0", "257", "1000000", "x"])
def test_tune_workers_out_of_range_is_one_line_before_any_tuning(workers):
    result = CliRunner().invoke(app, ["tune", "fuzzy-wdo", "--workers", workers])
    assert result.exit_code == 2
    assert "--workers" in result.output and len(result.output.strip().splitlines()) == 1


@pytest.mark.parametrize("item", ["stuck_s=1e308", "stall_s=1e308", "escape_s=1e308"])
def test_fuzzy_wdo_seconds_beyond_an_hour_are_one_line_not_an_overflow(item):
    result = CliRunner().invoke(app, ["run", "paper-map1", "--planner", "fuzzy-wdo", "--set", item, "--max-steps", "5"])
    assert result.exit_code == 2
    assert item.split("=")[0] in result.output and "less than or equal to 3600" in result.output


@pytest.mark.parametrize("item, says", [("safety_margin=1e300", "less than or equal to 100"),
                                        ("safety_margin=1e4", "less than or equal to 100"),
                                        ("clearance_cap=1e300", "less than or equal to 1000000"),
                                        ("plan_cell=1e308", "less than or equal to 100"),
                                        ("search_bounds=[-1e308,1e308]", "greater than or equal to -100")])
def test_avoa_margins_too_large_are_one_line_not_an_overflow_or_gigabytes(item, says):
    result = CliRunner().invoke(app, ["run", "paper-map3", "--planner", "avoa", "--set", item, "--max-steps", "5"])
    assert result.exit_code == 2
    assert item.split("=")[0] in result.output and says in result.output


# ---------------------------------------------------------------------------------------- nothing is lost
def test_a_failed_write_leaves_the_old_file_and_no_scrap(tmp_path):
    from vulturenav.outputs import replacing, write_text

    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(OSError):
        with replacing(target) as tmp:
            assert tmp.parent == tmp_path and tmp.suffix == ".json"  # writers choose the format by the suffix
            tmp.write_text("half a fi")
            raise OSError(28, "No space left on device")
    assert target.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["out.json"]
    write_text(target, "new")
    assert target.read_text() == "new" and sorted(os.listdir(tmp_path)) == ["out.json"]


def test_a_replaced_file_keeps_its_mode_and_a_link_keeps_pointing(tmp_path):
    from vulturenav.outputs import write_text

    real, link = tmp_path / "real.txt", tmp_path / "link.txt"
    real.write_text("old")
    real.chmod(0o640)
    link.symlink_to(real)
    write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new" and (real.stat().st_mode & 0o777) == 0o640
    fresh = write_text(tmp_path / "fresh.txt", "x")
    assert (fresh.stat().st_mode & 0o777) == 0o666 & ~_umask()
    write_text(os.devnull, "into the device, not over it")  # a device is written in place
    assert os.path.exists(os.devnull) and not os.path.isfile(os.devnull)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def test_a_figure_that_fails_half_written_leaves_the_old_one(tmp_path, monkeypatch):
    import matplotlib.figure

    def broken(self, path, **kw):
        open(path, "wb").write(b"\x89PNG half")
        raise OSError(28, "No space left on device")

    old = tmp_path / "map.png"
    old.write_bytes(b"the old figure")
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    res = run("run", "paper-map1", "--planner", "straight", "--max-steps", "3", "--plot", old)
    assert res.exit_code == 2, res.output
    last = res.output.strip().splitlines()[-1]  # after the episode's summary
    assert last.startswith("error: --plot") and "No space left on device" in last
    assert old.read_bytes() == b"the old figure" and os.listdir(tmp_path) == ["map.png"]


def test_two_outputs_or_an_output_over_an_input_are_refused_before_running(tmp_path):
    same = tmp_path / "same.json"
    one_line_error(run("run", "paper-map1", "--json", same, "--html", same), "--html", "also the --json output")
    scene = tmp_path / "scene.yaml"
    scene.write_text(open(os.path.join(os.path.dirname(safe_yaml.__file__), "scenarios", "paper-map1.yaml")).read())
    before = scene.read_text()
    (tmp_path / "x").mkdir()
    one_line_error(run("run", scene, "--json", tmp_path / "x" / ".." / "scene.yaml"), "scenario file",
                   "overwrite an input")
    assert scene.read_text() == before and not same.exists()


def test_generate_checks_its_folder_before_drawing_scenes(tmp_path, monkeypatch):
    import vulturenav.generate as gen

    monkeypatch.setattr(gen, "generate", lambda *a, **k: pytest.fail("scenes drawn before --out was checked"))
    afile = tmp_path / "afile"
    afile.write_text("")
    one_line_error(run("generate", "utrap", "--n", "1", "--out", afile), "--out", "is a file, not a folder")


def test_a_glob_matching_too_many_paths_stops_early(tmp_path, monkeypatch):
    from vulturenav.bench import suite as suite_mod

    monkeypatch.setattr(suite_mod, "MAX_GLOB_MATCHES", 3)
    for i in range(5):
        (tmp_path / f"s{i}.yaml").write_text("")
    with pytest.raises(suite_mod.SuiteError, match=r"scenarios: '\*\.yaml' matches more than 3 paths; narrow it"):
        suite_mod.expand_scenarios("*.yaml", tmp_path)


BOMB = "[&a [1,1,1,1,1,1,1,1,1]" + "".join(f",&{b} [" + ",".join([f"*{a}"] * 9) + "]" for a, b in zip("abcdefg", "bcdefgh")) + "]"


@pytest.mark.parametrize("args", [["generate", "utrap", "--n", "1", "--out", "{tmp}", "--set", f"width_range={BOMB}"],
                                  ["run", "paper-map1", "--max-steps", "2", "--set", f"alpha2={BOMB}"]])
def test_an_alias_bomb_in_a_set_value_is_refused_not_expanded(tmp_path, args):
    """300 characters that expand to 9^8 values: the generator's error message expanded them (a MemoryError)."""
    res = run(*[a.replace("{tmp}", str(tmp_path / "g")) for a in args])
    one_line_error(res, "--set", "more than 250,000 values (counting aliases expanded)")


def test_a_set_value_that_only_looks_like_an_alias_stays_text_as_before():
    from vulturenav.options import parse_set_items

    # '*x' named no anchor: before safe_yaml it was the text itself, as every other unparsable value still is
    assert parse_set_items(["label=*fast*", "o=*x"]) == {"label": "*fast*", "o": "*x"}


def test_set_values_keep_plain_text_and_refuse_what_yaml_cannot_build():
    from vulturenav.options import OptionsError, parse_set_items

    assert parse_set_items(["escape=a: b: c", "x=5", "y=[1, 2]", "z="]) == {"escape": "a: b: c", "x": 5, "y": [1, 2], "z": ""}
    with pytest.raises(OptionsError, match="--set d: cannot read this value"):
        parse_set_items(["d=2021-13-45"])


def test_tune_checks_its_target_first_and_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    """tune writes the shipped data file by default after ~13 minutes: a full disk then truncated it."""
    import pathlib

    from vulturenav.planners import fuzzy_wdo

    monkeypatch.setattr(fuzzy_wdo, "default_params_path", lambda: tmp_path / "gone" / "fuzzy_wdo.json")
    monkeypatch.setattr(fuzzy_wdo, "tune", lambda **kw: pytest.fail("tuned before the target was checked"))
    one_line_error(run("tune", "fuzzy-wdo"), "--out", "fuzzy_wdo.json", "does not exist")
    monkeypatch.setattr(fuzzy_wdo, "tune", lambda **kw: {"params": [1.0], "write": kw.get("write")})
    out = tmp_path / "params.json"
    assert run("tune", "fuzzy-wdo", "--out", out).exit_code == 0
    assert json.loads(out.read_text()) == {"params": [1.0], "write": False}

    def full(self, text, **kw):
        open(self, "w").write(text[:5])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    res = run("tune", "fuzzy-wdo", "--out", out)
    assert res.exit_code == 2 and res.output.strip().splitlines()[-1].startswith("error: --out")
    assert json.loads(out.read_text()) == {"params": [1.0], "write": False} and os.listdir(tmp_path) == ["params.json"]


def test_report_tables_show_control_and_bidi_characters_escaped():
    """A report group is the folder a scenario came from, as the suite spells it: 'f\\x1b[31m\\u202eX' went in raw."""
    from vulturenav.bench.report import md_text
    from vulturenav.viz.html import _table_html

    name = "f\x1b[31m\u202eX"
    assert md_text(name) == "f\\x1b&#91;31m\\u202eX"
    cell = _table_html([{"group": name, "n": 1}])
    assert "\x1b" not in cell and "\u202e" not in cell and "f\\x1b[31m\\u202eX" in cell


def test_resume_and_overwrite_together_are_refused_before_running(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text("scenarios: [paper-map1]\nplanners: [straight]\nseeds: 1\nmax_steps: 2\n")
    db = tmp_path / "r.sqlite"
    assert run("bench", "--suite", suite, "--db", db, "-j", "1").exit_code == 0
    one_line_error(run("bench", "--suite", suite, "--db", db, "-j", "1", "--resume", "--overwrite"),
                   "--resume and --overwrite contradict each other")


@pytest.mark.parametrize("name", ["summary.md", "report.html", "paths_x.png"])
def test_a_report_over_its_own_store_is_refused(tmp_path, name):
    """A store named like a report file, reported into its own folder, was overwritten by the report."""
    import shutil

    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "r.sqlite"
    run_suite(make_suite("b", ["paper-map1"], ["straight"], 1, max_steps=2), db)
    store = tmp_path / name
    shutil.copy(db, store)
    before = store.read_bytes()
    one_line_error(run("report", store, "--out", tmp_path, "--no-figures"), "would overwrite the result store")
    assert store.read_bytes() == before


def test_a_report_whose_file_links_to_its_store_is_refused(tmp_path):
    """The report's writer follows links: a summary.csv in --out linked to the store would overwrite the store."""
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "r.sqlite"
    run_suite(make_suite("b", ["paper-map1"], ["straight"], 1, max_steps=2), db)
    (tmp_path / "rep").mkdir()
    (tmp_path / "rep" / "summary.csv").symlink_to(db)
    before = db.read_bytes()
    one_line_error(run("report", db, "--out", tmp_path / "rep", "--no-figures"), "would overwrite the result store")
    assert db.read_bytes() == before


def test_path_overlays_are_drawn_for_a_bounded_number_of_scenarios(tmp_path, monkeypatch):
    """Each overlay re-runs its episodes: a store of 10,000 scenes kept report busy for hours."""
    from vulturenav.bench import figures, report
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "r.sqlite"
    run_suite(make_suite("b", ["paper-map1", "paper-map2"], ["straight"], 1, max_steps=2), db)
    monkeypatch.setattr(figures, "MAX_OVERLAYS", 1)
    monkeypatch.setattr(report, "MAX_OVERLAYS", 1)
    files = report.write_report(db, tmp_path / "rep")
    assert [f.name for f in files if f.name.startswith("paths_")] == ["paths_paper-map1.png"]
    assert "Path overlays are drawn for the first 1 of the 2 scenarios" in (tmp_path / "rep" / "summary.md").read_text()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write any file")
def test_a_read_only_output_stays_protected(tmp_path):
    from vulturenav.outputs import write_text

    target = tmp_path / "kept.json"
    target.write_text("old")
    target.chmod(0o444)
    with pytest.raises(PermissionError):
        write_text(target, "new")  # renaming over it would have worked: the folder is writable
    assert target.read_text() == "old"


def test_a_name_that_is_bad_mathtext_is_drawn_as_it_is(tmp_path):
    """'$\\undefined$' in a scenario name raised matplotlib's mathtext ValueError in --plot and --animate."""
    import yaml

    from vulturenav.scenario import load_scenario, scenario_to_dict
    from vulturenav.viz.inspect import inspect_step, plot_inspection
    from vulturenav.planners import make_planner

    data = {**scenario_to_dict(load_scenario("paper-map3")), "name": "a$b$ \\frac{ $\\undefined$"}
    scene = tmp_path / "math.yaml"
    scene.write_text(yaml.safe_dump(data))
    res = run("run", scene, "--planner", "straight", "--max-steps", "3", "--plot", tmp_path / "m.png",
              "--animate", tmp_path / "m.gif")
    assert res.exit_code == 0, res.output
    ins = inspect_step(load_scenario(data), make_planner("avoa", {"iterations": 2, "pop_size": 4}), step=90, seed=0)
    plot_inspection(ins, str(tmp_path / "i.png"))
    assert (tmp_path / "i.png").stat().st_size > 0


@pytest.mark.parametrize("planner, item, says", [
    ("dwa", "horizon=1e308", "less than or equal to 60"),  # round(horizon / dt) overflowed in plan()
    ("dwa", "distance_cap=1e308", "less than or equal to 100"),  # so did its arc sample count
    ("dwa", "margin=1e308", "less than or equal to 100"),
    ("dwa", "max_accel=1e308", "less than or equal to 1000"),  # sqrt(2 dist a) overflowed (a warning)
    ("dwa", "max_yaw_accel=1e308", "less than or equal to 1000"),
    ("dwa", "max_yaw_rate=1e308", "less than or equal to 100"),
    ("dwa", "velocity_weight=1e308", "less than or equal to 1000000"),  # two such weights summed to inf
    ("tangentbug", "loop_radius=1e308", "less than or equal to 100"),  # int(4 loop_radius / step) overflowed
    ("tangentbug", "margin=1e308", "less than or equal to 100"),
    ("tangentbug", "follow_gap=1e308", "less than or equal to 100"),
    ("tangentbug", "follow_gain=1e308", "less than or equal to 1000"),  # gain x distance error overflowed
])
def test_dwa_and_tangentbug_options_too_large_are_one_line_not_an_overflow(planner, item, says):
    res = run("run", "paper-map3", "--planner", planner, "--set", item, "--max-steps", "5")
    one_line_error(res, item.split("=")[0], says)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_fuzzy_wdo_params_file_is_a_bounded_regular_file_of_json(tmp_path):
    """/dev/zero was read until memory ran out; a YAML file gave a JSONDecodeError traceback."""
    go = ("run", "paper-map3", "--planner", "fuzzy-wdo", "--max-steps", "2", "--set")
    one_line_error(run(*go, "params_file=/dev/zero"), "params_file", "/dev/zero", "is a device")
    yml = tmp_path / "p.yaml"
    yml.write_text("params:\n  front_c1: 0.5\n")
    one_line_error(run(*go, f"params_file={yml}"), "params_file", "p.yaml", "not JSON (line 1, column 1")
    one_line_error(run(*go, f"params_file={tmp_path / 'gone.json'}"), "params_file", "no such file")
    big = tmp_path / "big.json"
    big.write_text(" " * 1_000_001)
    one_line_error(run(*go, f"params_file={big}"), "params_file", "larger than the limit")
    for text, says in [("[1, 2]", "expected a JSON object"), ('{"params": 3}', "expected a JSON object"),
                       ('{"params": {"front_c1": NaN}}', "front_c1: must be a finite number"),
                       ('{"params": {"front_c": 1}}', "unknown parameter 'front_c' (did you mean 'front_c1'?)"),
                       ('{"params": {"front_c1": 0.5}}', "lacks front_d2"),
                       ("[" * 100_000, "not JSON")]:
        bad = tmp_path / "bad.json"
        bad.write_text(text)
        one_line_error(run(*go, f"params_file={bad}"), "params_file", says)


@pytest.mark.parametrize("value, says", [
    ("{front_c1: .nan}", "'params': front_c1: must be a finite number"),  # was a KeyError traceback
    ("{front_c1: nan}", "'params': front_c1: must be a finite number, got 'nan'"),  # YAML reads nan as text
    ("{front_c1: true}", "'params': front_c1: must be a finite number, got True"),
    ("{front_c1: -1}", "'params': front_c1: must be greater than 0"),
    ("{steer_f1: 2}", "'params': steer_f1: must be at most 1"),
    ("{front_c1: 1e308}", "'params': front_c1: must be at most 100"),
    ("{front_c: 1}", "'params': unknown parameter 'front_c' (did you mean 'front_c1'?)"),
    ("[1, 2]", "'params': expected a mapping of parameter names to numbers"),
])
def test_fuzzy_wdo_params_are_known_finite_numbers(value, says):
    res = run("run", "paper-map3", "--planner", "fuzzy-wdo", "--max-steps", "2", "--set", f"params={value}")
    one_line_error(res, says)


def test_fuzzy_wdo_params_given_in_part_override_the_file():
    from vulturenav.planners import make_planner
    from vulturenav.planners.fuzzy_wdo import load_params

    planner = make_planner("fuzzy-wdo", {"params": {"front_c1": 0.5}})
    assert planner.params == {**load_params(), "front_c1": 0.5}


def test_tune_from_python_checks_its_folder_first_and_writes_whole_or_not_at_all(tmp_path, monkeypatch):
    """fuzzy_wdo.tune(write=True) wrote its JSON in place after ~13 minutes: a full disk left half a file."""
    import pathlib
    import types

    import numpy as np

    import vulturenav.optim
    from vulturenav.planners import fuzzy_wdo

    monkeypatch.setattr(vulturenav.optim, "minimize", lambda *a, **k: pytest.fail("tuned before the target was checked"))
    with pytest.raises(FileNotFoundError, match="gone"):
        fuzzy_wdo.tune(scenes=[], out=tmp_path / "gone" / "p.json")
    best = [fuzzy_wdo.DEFAULT_PARAMS[k] for k in fuzzy_wdo.PARAM_NAMES]
    monkeypatch.setattr(vulturenav.optim, "minimize", lambda *a, **k: types.SimpleNamespace(x=best, fun=1.0))
    monkeypatch.setattr(fuzzy_wdo, "objective", lambda X, scenes, **k: np.zeros(len(np.atleast_2d(X))))
    out = tmp_path / "p.json"
    out.write_text("old")

    def full(self, text, **kw):
        with open(self, "w") as f:
            f.write(text[:5])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    with pytest.raises(OSError, match="No space"):
        fuzzy_wdo.tune(scenes=[], out=out)
    assert out.read_text() == "old" and os.listdir(tmp_path) == ["p.json"]
    monkeypatch.undo()
    monkeypatch.setattr(vulturenav.optim, "minimize", lambda *a, **k: types.SimpleNamespace(x=best, fun=1.0))
    monkeypatch.setattr(fuzzy_wdo, "objective", lambda X, scenes, **k: np.zeros(len(np.atleast_2d(X))))
    fuzzy_wdo.tune(scenes=[], out=out)
    assert fuzzy_wdo.load_params(out) == fuzzy_wdo.DEFAULT_PARAMS


# ---------------------------------------------------------------------------------------- safe_yaml's refusals by type
@pytest.mark.parametrize("text, problem", [
    ("[" * 70 + "]" * 70, "nested more than 64 levels deep"),
    (BOMB, "more than 250,000 values (counting aliases expanded)"),
    ("&a [*a]", "is used inside the node it names"),
    ("1" * 5000, "an integer with more than 4300 digits"),
    ("2021-13-45", "cannot read this value"),
    ("{a: 1, a: 2}", "key 'a' is given twice"),
    ("{[a]: 1}", "a key must be a plain value"),
])
def test_every_limit_of_safe_yaml_is_a_limit_error(text, problem):
    with pytest.raises(safe_yaml.LimitError, match=re.escape(problem)) as info:
        safe_yaml.load(text)
    assert info.value.problem_mark is not None and "\n" not in info.value.problem


def test_set_refuses_a_limit_error_whatever_its_text():
    """options.py matched safe_yaml's errors by their text: a repeated key (another text) became the value's text."""
    from vulturenav.options import OptionsError, parse_set_items

    with pytest.raises(OptionsError, match=r"^--set w: key 'a' is given twice$"):
        parse_set_items(["w={a: 1, a: 2}"])
    with pytest.raises(OptionsError, match=r"^--set w: nested more than 64 levels deep$"):
        parse_set_items(["w=" + "[" * 70 + "]" * 70])
    assert parse_set_items(["w=*fast*", "v=a: b: c"]) == {"w": "*fast*", "v": "a: b: c"}  # not YAML: the text


def test_run_says_when_it_subsamples_an_animation_and_refuses_an_overlong_replay_after_the_other_outputs(
        tmp_path, monkeypatch):
    from vulturenav.viz import animate, html

    monkeypatch.setitem(animate.MAX_FRAMES, ".gif", 4)
    monkeypatch.setattr(html, "MAX_REPLAY_STEPS", 5)
    out = tmp_path / "a.json"
    res = run("run", "paper-map3", "--planner", "straight", "--max-steps", "12", "--json", out,
              "--animate", tmp_path / "a.gif", "--html", tmp_path / "a.html")
    assert res.exit_code == 2 and "--animate: 12 steps drawn with --stride 4 (at most 4 frames in a GIF)"  # was 'every 2th', '3th'... in res.output
    assert res.output.strip().splitlines()[-1] == ("error: the episode has 12 steps; an HTML replay holds at most 5 "
                                                   "(use --max-steps, or --animate, which draws every N-th step)")
    assert json.loads(out.read_text())["steps"] == 12 and (tmp_path / "a.gif").exists()
    assert not (tmp_path / "a.html").exists()


def test_apf_options_have_upper_bounds():
    """influence=1e308 raised OverflowError inside simulate (a traceback from `run --set influence=1e308`)."""
    from vulturenav.planners import make_planner
    from vulturenav.planners.base import PlannerOptionError

    for key, value in (("influence", 1e308), ("k_att", 1e308), ("k_rep", 1e9), ("d_att", 1e7), ("min_rho", 1e3)):
        with pytest.raises(PlannerOptionError, match=f"option '{key}': Input should be less than or equal to"):
            make_planner("apf", {key: value})
    one_line_error(run("run", "paper-map3", "--planner", "apf", "--set", "influence=1e308"), "influence")


def test_simulate_takes_a_scenario_dict_and_refuses_other_objects_in_one_line():
    """simulate(dict, ...) and simulate(None, ...) were AttributeErrors ('dict' object has no attribute 'world')."""
    from vulturenav.planners import make_planner
    from vulturenav.scenario import ScenarioError, load_scenario, scenario_to_dict
    from vulturenav.sim import simulate

    spec = scenario_to_dict(load_scenario("paper-map3"))
    assert simulate(spec, make_planner("straight"), seed=0, max_steps=3).steps == 3
    for bad in (None, 3, b"paper-map3"):
        with pytest.raises(ScenarioError, match=r"^scenario: expected a built-in name, a file path, a dict or a Scenario"):
            simulate(bad, make_planner("straight"))
    with pytest.raises(ValueError, match=r"^max_steps: must be at most 1,000,000 \(got 1000000000\)$"):
        simulate(spec, make_planner("straight"), max_steps=10 ** 9)


def test_generate_shows_its_folder_name_with_control_characters_escaped(tmp_path):
    """The closing line printed --out raw: a folder named with ESC [2J cleared the user's terminal."""
    out = tmp_path / "g\x1b[2J"
    res = run("generate", "utrap", "--n", "1", "--out", out)
    assert res.exit_code == 0 and "\x1b" not in res.output and "g\\x1b[2J" in res.output


def test_report_on_a_full_disk_is_one_line_and_keeps_the_old_files(tmp_path, monkeypatch):
    """A full disk while the report wrote its files was an OSError traceback (exit status 1)."""
    from vulturenav.bench import report

    db = tmp_path / "r.sqlite"
    suite = tmp_path / "s.yaml"
    suite.write_text("scenarios: [paper-map3]\nplanners: [straight]\nseeds: 1\nmax_steps: 3\n")
    assert run("bench", "--suite", suite, "--db", db, "-j", "1").exit_code == 0
    out = tmp_path / "rep"
    out.mkdir()
    (out / "summary.md").write_text("the old summary")

    def full(path, text):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report, "write_text", full)
    one_line_error(run("report", db, "--out", out, "--no-figures"), f"--out {out}: cannot write", "No space left")
    assert (out / "summary.md").read_text() == "the old summary"


@pytest.mark.parametrize("args, end", [(["run", "paper-map3", "--planner", "x" * 100_000], "'; known: apf, apso"),
                                       (["run", "paper-map3", "--set", "k" * 100_000 + "=1"], "memory_cell, record"),
                                       (["generate", "y" * 100_000, "--out", "g"], "crowd, chase)")])
def test_an_error_line_quoting_a_huge_value_is_shortened(args, end):
    """A 100,000-character planner name or --set key was quoted whole: a 100 kB error line."""
    line = one_line_error(run(*args), "characters left out")
    assert len(line) < 1200 and end in line[-330:]  # the start names the option, the end what is expected


def test_inspect_step_checks_its_planner_and_step_before_running(monkeypatch):
    """A planner name for the instance was an AttributeError, step='3' a TypeError after the whole episode."""
    import vulturenav.sim
    from vulturenav.planners import make_planner
    from vulturenav.viz.inspect import InspectError, inspect_step

    monkeypatch.setattr(vulturenav.sim, "simulate", lambda *a, **k: pytest.fail("ran before checking"))
    with pytest.raises(InspectError, match=r"^planner: expected a planner instance"):
        inspect_step("paper-map3", "avoa", step=3)
    for step in ("3", -1, 2.5, True):
        with pytest.raises(InspectError, match=r"--step .*: must be an integer >= 0"):
            inspect_step("paper-map3", make_planner("avoa"), step=step)


def test_bar_charts_show_a_bounded_number_of_scenarios(tmp_path, monkeypatch):
    """Every scenario was a group of bars: 1,000 scenarios took 40 s per report (10,000 minutes) and were unreadable."""
    import matplotlib.axes

    from vulturenav.bench import figures, report
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import make_suite

    db = tmp_path / "r.sqlite"
    run_suite(make_suite("b", ["paper-map1", "paper-map2", "paper-map3"], ["straight"], 1, max_steps=2), db)
    monkeypatch.setattr(figures, "MAX_BAR_SCENARIOS", 2)
    monkeypatch.setattr(report, "MAX_BAR_SCENARIOS", 2)
    ticks = []
    real = matplotlib.axes.Axes.set_xticklabels
    monkeypatch.setattr(matplotlib.axes.Axes, "set_xticklabels",
                        lambda self, labels, **kw: (ticks.append(list(labels)), real(self, labels, **kw))[1])
    monkeypatch.setattr(figures, "path_overlays", lambda *a, **k: [])
    report.write_report(db, tmp_path / "rep")
    assert ticks and all(t == ["map1", "map2"] for t in ticks)
    assert "bar charts show the first 2" in (tmp_path / "rep" / "summary.md").read_text()


def test_ctrl_c_is_one_line_and_exit_130_keeping_the_old_output(tmp_path, monkeypatch):
    """Ctrl-C ended a command with exit 130 and nothing on stderr (probe9): one line now, and an output the
    command had not finished keeps its old contents."""
    import vulturenav.sim

    out = tmp_path / "ep.json"
    out.write_text("old")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(vulturenav.sim, "simulate", interrupted)
    result = runner.invoke(app, ["run", "paper-map1", "--json", str(out)])
    assert result.exit_code == 130
    assert result.stderr.strip().splitlines() == [
        "interrupted (Ctrl-C): stopped before finishing; finished outputs and stored episodes are kept"]
    assert out.read_text() == "old"


# ---------------------------------------------------------------------------------------- probe10
def _small_scene(**world):
    """A 20 m square with one disc; ``world`` overrides the world section."""
    return {"name": "small", "world": {"bounds": [0, 0, 20, 20], "dt": 0.5, "max_steps": 5, **world},
            "robot": {"start": [1, 1]}, "target": {"position": [18, 18]},
            "obstacles": [{"type": "circle", "center": [10, 10], "radius": 1}]}


@pytest.mark.parametrize("dt", [5e-324, 1e-300, 1e-10])
@pytest.mark.parametrize("planner", ["avoa", "fuzzy-wdo"])
def test_a_time_step_below_a_nanosecond_is_refused_in_one_line(tmp_path, dt, planner):
    """dt = 5e-324 s (or 1e-300) reached the planners, whose windows in steps overflowed: OverflowError traceback
    from avoa's and fuzzy-wdo's reset() (probe10). dt >= 1e-9 s keeps every time span of <= 1e9 s an int64 of steps."""
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(_small_scene(dt=dt)))
    result = run("run", path, "--planner", planner)
    assert result.exit_code == 2, result.output
    one_line_error(result, "world.dt: must be >= 1e-09")


def _crowd(count: int, max_steps: int) -> dict:
    """Random discs that move (``count`` of them) in a 1 km square, ``max_steps`` steps."""
    return {"name": "crowd", "world": {"bounds": [0, 0, 1000, 1000], "dt": 0.5, "max_steps": max_steps},
            "robot": {"start": [1, 1]}, "target": {"position": [999, 999]},
            "obstacles": [{"type": "random_circles", "count": count, "radius": [0.01, 0.01],
                           "region": [100, 100, 900, 900], "speed": [1, 1]}]}


def test_moving_obstacles_times_steps_are_bounded_in_a_file_a_run_and_a_suite(tmp_path):
    """10,000 moving discs (the limit) for 1,000,000 steps (the limit) asked an episode to record 160 GB of
    positions (probe10): the product is at most MAX_MOVER_STEPS, in the file and with --max-steps."""
    from vulturenav import scenario as sc
    from vulturenav.bench.suite import SuiteError, make_suite
    from vulturenav.planners import make_planner
    from vulturenav.sim import simulate

    path = tmp_path / "crowd.json"
    path.write_text(json.dumps(_crowd(10_000, 1_000_000)))
    one_line_error(run("run", path, "--planner", "straight"),
                   "world.max_steps: 1,000,000 steps x 10,000 moving obstacles is 10,000,000,000 recorded positions")
    path.write_text(json.dumps(_crowd(10_000, 2)))
    one_line_error(run("run", path, "--planner", "straight", "--max-steps", "1000000"),
                   "max_steps: 1,000,000 steps x 10,000 moving obstacles")
    scen = sc.load_scenario(str(path))
    assert sc.moving_count(scen) == 10_000
    with pytest.raises(sc.ScenarioError, match="recorded positions; at most 20,000,000"):
        simulate(scen, make_planner("straight"), max_steps=sc.MAX_MOVER_STEPS // 10_000 + 1)
    with pytest.raises(SuiteError, match="max_steps: scenario 'crowd': 1,000,000 steps"):
        make_suite("s", [str(path)], ["straight"], 1, max_steps=1_000_000)
    ep = simulate(scen, make_planner("straight"))  # at its own two steps: fine
    assert ep.obstacles.shape == (3, 10_000, 2)


def test_the_gym_environment_keeps_the_step_limits_of_scenario_files():
    """max_steps=10**12 was accepted, and each step keeps the obstacles' positions for render (probe10)."""
    pytest.importorskip("gymnasium")
    from vulturenav.gym import UnknownNavEnv
    from vulturenav.scenario import load_scenario

    with pytest.raises(ValueError, match="max_steps must be at most 1,000,000"):
        UnknownNavEnv("paper-map3", max_steps=10**12)
    with pytest.raises(ValueError, match="max_steps: 1,000,000 steps x 10,000 moving obstacles"):
        UnknownNavEnv(load_scenario(_crowd(10_000, 2)), max_steps=1_000_000)


def test_an_html_replay_counts_the_moving_obstacles_positions_in_its_bound(tmp_path):
    """2,000 steps of 10,000 moving discs put 4e7 numbers into one page, uncounted (probe10): refused in one line."""
    path = tmp_path / "crowd.json"
    path.write_text(json.dumps(_crowd(10_000, 300)))
    out = tmp_path / "replay.html"
    result = run("run", path, "--planner", "straight", "--html", out)
    assert result.exit_code == 2 and result.exception is None or isinstance(result.exception, SystemExit)
    last = result.output.strip().splitlines()[-1]  # after the run's summary, as a replay too long is
    assert re.fullmatch(r"error: the episode's moving obstacles have [\d,]+ coordinates over its steps; an HTML "
                        r"replay holds at most 5,000,000 values \(use --max-steps, or --animate\)", last), last
    assert not out.exists()


@pytest.mark.parametrize("where, text", [
    ("scenario", "name: s\nworld: {bounds: [0, 0, 20, 20]}\nrobot: {start: [1, 1]}\ntarget: {position: !!set {18, 17}}\n"),
    ("set", "search_bounds=!!set {-1, 1}"),
    ("suite", "scenarios: !!set {paper-map1}\nplanners: [straight]\n"),
])
def test_a_yaml_set_is_refused_where_its_order_would_be_lost(tmp_path, where, text):
    """``position: !!set {18, 17}`` ran with the target at (17, 18), ``--set 'search_bounds=!!set {1, 2}'`` was
    taken in hash order (probe10): a set is refused with its line; no field of ours is a set."""
    if where == "set":
        result = run("run", "paper-map3", "--set", text, "--max-steps", "1")
    else:
        path = tmp_path / f"{where}.yaml"
        path.write_text(text)
        result = run("bench", "--suite", path, "--db", tmp_path / "r.sqlite") if where == "suite" else run("run", path)
    one_line_error(result, "a set (!!set) is not accepted here: its order is not kept; write a list")


@pytest.mark.parametrize("field, value", [("start", {9.0, 2.0}), ("start", frozenset({2.0, 9.0}))])
def test_a_python_set_is_refused_where_a_scenario_wants_a_point(field, value):
    from vulturenav.scenario import ScenarioError, load_scenario

    data = _small_scene()
    data["robot"] = {field: value}
    with pytest.raises(ScenarioError, match=r"robot.start: must be a list, not a set"):
        load_scenario(data)


def test_a_folder_group_named_with_control_characters_reaches_reports_escaped(tmp_path):
    """group_by: folder takes a group's name from the file system, unchecked: an ESC and a newline in a folder's
    name went into groups.csv as they were (probe10). The group is the name's printable form."""
    import csv

    folder = tmp_path / "ev\x1bil\nx\u202e"
    folder.mkdir()
    (folder / "a.json").write_text(json.dumps(_small_scene()))
    suite = tmp_path / "s.yaml"
    suite.write_text(json.dumps({"scenarios": [folder.name], "planners": ["straight"], "seeds": 1,
                                 "group_by": "folder"}))
    assert run("bench", "--suite", suite, "--db", tmp_path / "r.sqlite").exit_code == 0
    assert run("report", tmp_path / "r.sqlite", "--out", tmp_path / "rep", "--no-figures").exit_code == 0
    with open(tmp_path / "rep" / "groups.csv", newline="") as f:
        groups = {row["group"] for row in csv.DictReader(f)}
    assert groups == {"all", "ev\\x1bil x\\u202e"}


def test_python_api_refuses_a_world_of_another_map_numpy_booleans_and_bad_world_arguments():
    """simulate(map3, planner, world=World(map1)) ran map 1 and labelled the episode map 3; World('paper-map3') and
    world='x' were AttributeErrors; World(s, 1.7) ran seed 1; np.bool_(True) was read as max_steps 1 (probe10)."""
    from vulturenav.planners import make_planner
    from vulturenav.scenario import ScenarioError, load_scenario
    from vulturenav.sim import simulate
    from vulturenav.world import World

    map1, map3 = load_scenario("paper-map1"), load_scenario("paper-map3")
    for world in (World(map1, 0), World(map3, 1), "x"):
        with pytest.raises(ValueError, match="world: must be a fresh World.scenario, seed. of this scenario"):
            simulate(map3, make_planner("straight"), seed=0, world=world, max_steps=2)
    assert simulate(map3, make_planner("straight"), seed=0, world=World(map3, 0), max_steps=2).steps == 2
    with pytest.raises(TypeError, match="scenario: expected a Scenario"):
        World("paper-map3", 0)
    for seed in (1.7, True, -1, "3"):
        with pytest.raises(ValueError, match="seed: must be an integer >= 0"):
            World(map3, seed)
    data = _small_scene(max_steps=np.bool_(True))
    with pytest.raises(ScenarioError, match="world.max_steps: must be a number, not the boolean true"):
        load_scenario(data)


def test_a_report_replays_no_more_steps_than_the_store_says_an_episode_ran():
    """The path overlays re-run episodes from the store's rows, up to each row's max_steps: a store of 100 scenes at
    1,000,000 steps could keep a report busy for days (probe10). A replay stops at the row's own step count."""
    from vulturenav.bench.figures import replay
    from vulturenav.scenario import load_scenario, scenario_to_dict

    spec = scenario_to_dict(load_scenario("paper-map3"))
    row = {"config": {"planner": "straight"}, "planner_name": "straight", "seed": 0, "max_steps": None}
    _, whole = replay({**row, "steps": None}, spec)
    assert whole.steps > 3
    _, ep = replay({**row, "steps": 3}, spec)
    assert ep.steps == 3
    np.testing.assert_array_equal(ep.trajectory, whole.trajectory[:4])


def test_a_map_image_that_is_a_device_is_named_as_one_not_as_missing(tmp_path):
    """``image: /dev/zero`` in a map_server YAML said 'image file not found' (probe10)."""
    (tmp_path / "m.yaml").write_text("image: /dev/zero\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    one_line_error(run("run", tmp_path / "m.yaml", "--start", "1,1", "--goal", "2,2"),
                   "image: image file is not a regular file (a device, a pipe or a folder): refused unread: /dev/zero")


def test_scenario_helpers_refuse_other_types_in_one_line():
    """dump_scenario('paper-map3') was an AttributeError, scenario_from_map(5, ...) a TypeError from pathlib (probe10)."""
    from vulturenav.scenario import ScenarioError, dump_scenario, scenario_from_map, scenario_to_dict

    for call in (dump_scenario, scenario_to_dict):
        with pytest.raises(TypeError, match="scenario: expected a Scenario .e.g. load_scenario"):
            call("paper-map3")
    with pytest.raises(ScenarioError, match="map: expected the path of a map_server YAML or a MovingAI .map .got int"):
        scenario_from_map(5, (1, 1), (2, 2))


@pytest.mark.parametrize("planner, key", [("avoa", "search_bounds"), ("dwa", "v_samples")])
def test_a_python_set_is_not_taken_as_a_planners_option_list(planner, key):
    """make_planner("avoa", {"search_bounds": {1, 2}}) took the set in hash order ({2, 1} ran as (1, 2); probe10)."""
    from vulturenav.planners import PlannerOptionError, make_planner

    with pytest.raises(PlannerOptionError, match=f"option '{key}': expected a list, got a set"):
        make_planner(planner, {key: {2.0, 1.0}})
