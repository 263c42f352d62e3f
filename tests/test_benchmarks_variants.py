"""The command lines of benchmarks/variants.py, families.py and peers.py (which share families.py's checks):
hostile values are one line naming the field and exit status 2, before anything is generated or run (never a
traceback), and an output path is checked before the run, not after it."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import families
import peers
import stress
import variants

BOMB = "[&a [1,1,1,1,1,1,1,1,1]" + "".join(f",&{b} [" + ",".join([f"*{a}"] * 9) + "]" for a, b in zip("abcdefg", "bcdefgh")) + "]"


@pytest.mark.parametrize(("argv", "field"), [
    (["--add", "x"], "--add"),  # no '=FAMILY'
    (["--add", "=clutter:density=1"], "--add"),  # no name
    (["--add", "x=nofamily:"], "--add"),
    (["--add", "x=clutter:density=["], "--add"),  # not YAML
    (["--add", "x=clutter:bogus=1"], "--add"),
    (["--add", "x=clutter:density=-5"], "--add"),
    (["--add", "x=clutter:=1"], "--add"),  # no key
    (["--variants", "nosuch"], "--variants"),
    (["--gen-seeds", "a"], "--gen-seeds"),
    (["--gen-seeds", "7"], "--gen-seeds"),
    (["--gen-seeds", "-1"], "--gen-seeds"),
    (["--scenes", "0"], "--scenes"),
    (["--seeds", "-2"], "--seeds"),
    (["--workers", "0"], "--workers"),
    (["--workers", "257"], "--workers"),  # the CLI's 1 to 256
    (["--scenes", "5000"], "--scenes"),  # a GenerateError traceback
    (["--seeds", "10001"], "--seeds"),
    (["--add", f"x=utrap:width_range={BOMB}"], "--add"),  # 300 characters that yaml.safe_load expanded to 9^8 values
    (["--json", "/nonexistent/x.json"], "--json"),  # a FileNotFoundError after the whole run
    (["--json", "{tmp}"], "--json"),  # a folder
    (["--planners", "avoa,nosuch"], "--planners"),
])
def test_hostile_arguments_are_one_line_and_exit_2(argv, field, capsys, monkeypatch, tmp_path):
    """Each is refused with 'error: FIELD ...' on one line and exit status 2."""
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    nothing_runs(monkeypatch, variants)
    refused(capsys, field, variants.main, ["--variants", ""] + argv if argv[0] != "--variants" else argv)


def nothing_runs(monkeypatch, module) -> None:
    """Generating or running anything in ``module`` fails the test (every check comes first)."""
    for name in ("family_cells", "run_cells", "fuzzy_rows", "builtin_rows", "measure", "shape_scene"):
        if hasattr(module, name):
            monkeypatch.setattr(module, name, lambda *a, **k: pytest.fail("ran before the arguments were checked"))


def refused(capsys, field, main, argv) -> str:
    """``main(argv)`` exits with status 2 and one line 'error: FIELD ...' on stderr; the line."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {field}") and "\n" not in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize(("argv", "field"), [
    (["--scenes", "5000"], "--scenes"),
    (["--scenes", "0"], "--scenes"),
    (["--seeds", "0"], "--seeds"),
    (["--workers", "257"], "--workers"),
    (["--gen-seed", "-1"], "--gen-seed"),
    (["--families", "clutter,nosuch"], "--families"),
    (["--planners", "nosuch"], "--planners"),
])
def test_families_hostile_arguments_are_one_line_and_exit_2(argv, field, capsys, monkeypatch):
    nothing_runs(monkeypatch, families)
    refused(capsys, field, families.main, argv)


@pytest.mark.parametrize(("argv", "field"), [
    (["--workers", "0"], "--workers"),
    (["--workers", "257"], "--workers"),
    (["--seeds", "0"], "--seeds"),
    (["--planners", "nosuch"], "--planners"),
    (["--fuzzy", "--set", f"params={BOMB}"], "--set"),  # the values were not read as YAML at all
    (["--fuzzy", "--set", "nokey"], "--set"),  # a ValueError traceback
    (["--fuzzy", "--set", "stall_s=1e308"], "--set"),  # refused only in the workers, after the scenes were built
    (["--save", "/nonexistent/now.json"], "--save"),  # a FileNotFoundError after the whole run
    (["--before", "/nonexistent/before.json"], "--before"),
    (["--before", "/dev/zero"], "--before"),  # read until memory ran out
    (["--before", "{tmp}/bad.json"], "--before"),  # a JSONDecodeError traceback
])
def test_peers_hostile_arguments_are_one_line_and_exit_2(argv, field, capsys, monkeypatch, tmp_path):
    (tmp_path / "bad.json").write_text("{not json")
    nothing_runs(monkeypatch, peers)
    refused(capsys, field, peers.main, [a.replace("{tmp}", str(tmp_path)) for a in argv])


def test_a_variant_that_cannot_be_generated_is_one_line(capsys, monkeypatch):
    """A generator's GenerateError while drawing the scenes (parameters valid one by one) was a traceback."""
    from vulturenav.generate import GenerateError

    def cannot(label, *a, **k):
        raise GenerateError("clutter: no valid scene in 50 draws (seed 100, scene 0)")

    monkeypatch.setattr(families, "generate", cannot)
    monkeypatch.setattr(variants, "run_cells", lambda *a, **k: pytest.fail("ran after a generation failed"))
    err = refused(capsys, "variant clutter-packed", variants.main, ["--variants", "clutter-packed", "--scenes", "1"])
    assert "no valid scene in 50 draws" in err


def test_add_reads_values_as_yaml():
    """A valid --add: the name, the family and the parameters read as YAML (with the CLI's limits)."""
    assert variants.parse_add("v=clutter:density=1.0;gap=1.2") == ("v", ("clutter", {"density": 1.0, "gap": 1.2}))
    with pytest.raises(variants.ArgumentError, match=r": width_range: more than 250,000 values \(counting aliases"):
        variants.parse_add(f"x=utrap:width_range={BOMB}")


def test_every_listed_variant_is_a_valid_family_request():
    from vulturenav.generate import family_params

    for name, (family, params) in variants.VARIANTS.items():
        assert family_params(family, params), name


@pytest.mark.parametrize(("argv", "field"), [
    (["--shapes", "nosuch"], "--shapes"), (["--shapes", ","], "--shapes"), (["--gen-seed", "7"], "--gen-seed"),
    (["--gen-seed", "-1"], "--gen-seed"), (["--scenes", "0"], "--scenes"), (["--planners", "nosuch"], "--planners"),
    (["--json", "/nonexistent-folder/x.json"], "--json"), (["--set", "nosuch=1"], "--set"),
    (["--set", "sequence=maybe"], "--set"), (["--planners", "avoa,dwa", "--set", "sequence=false"], "--set"),
])
def test_stress_refuses_bad_values_in_one_line_before_anything_runs(monkeypatch, capsys, argv, field):
    nothing_runs(monkeypatch, stress)
    refused(capsys, field, stress.main, argv)


def test_every_stress_shape_loads_and_a_static_one_has_a_way_longer_than_the_straight_line():
    from vulturenav.generate import reference
    from vulturenav.scenario import load_scenario

    for name, (_, _, static) in stress.SHAPES.items():
        if name in stress.FROM_FAMILY:  # a family scene edited: the generator's own tests cover the drawing
            continue
        data = stress.shape_scene(name, 200, 0)
        scen = load_scenario(data)
        assert scen.is_static == static, name
        if static and name != "trap-spiral":
            assert reference(data) > math.dist(scen.robot.start, scen.target.position) + 0.5, name
    import numpy as np
    from shapely.geometry import Point, Polygon

    cylinders = [{"type": "circle", "center": [float(i), 0.0], "radius": 0.2} for i in range(20)]
    data = {"obstacles": [dict(c) for c in cylinders]}
    stress._polygons(data, np.random.default_rng(0))
    kinds = {o["type"] for o in data["obstacles"]}
    assert kinds == {"circle", "polygon"}
    for c, o in zip(cylinders, data["obstacles"]):  # inscribed (convex, corners on the circle): a gap never narrows
        if o["type"] == "polygon":
            assert Polygon(o["points"]).is_valid and Polygon(o["points"]).convex_hull.equals(Polygon(o["points"]))
            assert max(Point(c["center"]).distance(Point(q)) for q in o["points"]) <= 0.2 + 1e-4


def test_a_chase_shape_starts_its_target_clear_of_the_walls_where_the_rounded_path_point_is_not():
    """Generation seed 999's first chase-maze scene: the reference path passes r + 1e-6 from a wall and the point at
    45 % of it, rounded to 0.1 mm, lies 0.2 m from it (the scenario was refused); the target starts a little on."""
    data = stress.shape_scene("chase-maze", 999, 0)  # loads (load_scenario refuses a target whose disc meets a wall)
    assert data["target"]["motion"]["points"]
    assert stress.shape_scene("chase-maze", 200, 0) == stress.shape_scene("chase-maze", 200, 0)


def test_stress_runs_a_shape_named_twice_once(monkeypatch, capsys):
    ran = []
    monkeypatch.setattr(stress, "run_cells", lambda cells, workers: ran.extend(cells) or [])
    monkeypatch.setattr(stress, "table", lambda rows, names, *a, **k: [" ".join(names)])
    assert stress.main(["--shapes", "crowd-all,crowd-all", "--scenes", "1"]) == 0
    assert len(ran) == 1 and capsys.readouterr().out.strip().endswith("crowd-all")
    ran.clear()
    assert stress.main(["--shapes", "crowd-corridor", "--scenes", "1", "--set", "sequence=false"]) == 0
    assert [c["options"] for c in ran] == [{"sequence": False}]  # every episode's planner gets the options
    refused(capsys, "--workers", stress.main, ["--workers", str(families.MAX_WORKERS + 1)])


def test_a_stress_shape_from_a_family_builds_only_its_own_scene(monkeypatch):
    """Scene 2 of a shape made from a family scene draws that one scene (not scenes 0..2: --scenes N drew N²/2)."""
    import vulturenav.generate as gen

    wanted = gen.generate("maze", 3, 200)[2]
    built, inner = [], gen.scene
    counting = lambda family, seed, index, p: built.append(index) or inner(family, seed, index, p)  # noqa: E731
    monkeypatch.setattr(gen, "scene", counting)
    monkeypatch.setattr(stress, "scene", counting, raising=False)
    data = stress.shape_scene("chase-maze", 200, 2)
    assert built == [2]
    assert data["obstacles"] == wanted["obstacles"] and data["robot"] == wanted["robot"]


def test_an_episode_row_without_a_reference_is_strict_json(monkeypatch):
    """A moving scene's reference is NaN (so is one of a map too large to search): the rows that stress.py and
    variants.py write with --json held NaN tokens, which strict JSON (JSON.parse, jq) refuses (review14)."""
    import json

    from vulturenav.scenario import load_scenario, scenario_to_dict

    scene = scenario_to_dict(load_scenario("paper-dynamic-obstacles"))
    scene["world"]["max_steps"] = 3
    row = families.run_episode({"family": "crowd", "scene": scene, "planner": "straight", "seed": 0,
                                "reference": math.nan})
    assert row["reference"] is None
    json.dumps(row, allow_nan=False)
    table = families.table([row, {**row, "outcome": "reached"}], ["crowd"], ["straight"], static=("crowd",))
    assert "nan" not in "\n".join(table)
