"""Procedural scene families written as scenario files: clutter, utrap, maze, crowd, chase.

``generate(family, n, seed, **params)`` returns ``n`` validated scenario dicts; ``write(scenes, out)``
writes them as YAML. Scene ``i`` of a seed is drawn from the generator seeded with
``(family, seed, i, draw)``, for ``draw = 0, 1, ...`` until a draw passes every check: it loads
(``scenario_from_dict``), and the reference path of its static skeleton exists (moving obstacles
left out, the target at the place where it stops; see :func:`skeleton`). The same seed therefore
gives the same files, byte for byte, and scene ``i`` does not depend on ``n``. The parameters of each
family are a pydantic model in its module (``ClutterParams`` ...), documented in docs/generate.md.
"""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np
from pydantic import ValidationError

from vulturenav.generate import chase, clutter, crowd, maze, utrap
from vulturenav.generate.base import MAX_SCENES, Params, Rejected, steps_for
from vulturenav.outputs import write_text

REFERENCE_QUAD_SEGS = 3  # reference paths of generated scenes: arcs as 12-gons (<= 3.5 % longer on them)
MAX_DRAWS = 50  # draws per scene before giving up
SUITE_PLANNERS = ("avoa", "tangentbug", "dwa", "apf", "fuzzy-wdo")


class Family(NamedTuple):
    """A scene family: its parameter model, its builder and a one-line summary."""

    params: type[Params]
    build: Callable[[np.random.Generator, Any], dict]
    summary: str


FAMILIES: dict[str, Family] = {
    "clutter": Family(clutter.ClutterParams, clutter.build, "dense fields of small cylinders (Poisson-disc, clumped by a cellular automaton)"),
    "utrap": Family(utrap.UTrapParams, utrap.build, "a U-trap 1.5-3 sensor ranges deep, opening towards the robot"),
    "maze": Family(maze.MazeParams, maze.build, "perfect mazes of several cell sizes (recursive backtracker, Wilson)"),
    "crowd": Family(crowd.CrowdParams, crowd.build, "discs crossing the robot's way at up to 1.5x its speed"),
    "chase": Family(chase.ChaseParams, chase.build, "a target walking along waypoints among static discs"),
}


class GenerateError(ValueError):
    """A user's mistake in a generate request (family, parameter, count): one line."""


def family_params(family: str, params: dict | None = None) -> Params:
    """The validated parameters of ``family`` (defaults where not given); GenerateError naming the field."""
    from vulturenav.scenario import did_you_mean

    if family not in FAMILIES:
        raise GenerateError(f"no scene family {family!r}" + did_you_mean(family, FAMILIES))
    model = FAMILIES[family].params
    if params is not None and not isinstance(params, dict):
        raise GenerateError(f"{family}: the parameters must be a mapping of name: value (got {type(params).__name__})")
    try:
        return model.model_validate(dict(params or {}))
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(k) for k in err["loc"])
        if not key:  # a check across fields (LIMITS): the message names the field
            raise GenerateError(f"{family}: {err['msg'].replace('Value error, ', '')}") from None
        if err["type"] == "extra_forbidden":
            raise GenerateError(f"{family}: {key}: unknown parameter" + did_you_mean(key, model.model_fields)) from None
        msg = err["msg"].replace("Value error, ", "").replace("Input should be", "must be")
        got = "" if "(got " in msg else f" (got {err.get('input')!r})"  # a check of ours names the value itself
        raise GenerateError(f"{family}: {key}: {msg}{got}") from None


def skeleton(data: dict) -> dict:
    """The static part of a scene: moving obstacles dropped, the target still where it finally stops."""
    target = dict(data["target"])
    motion = target.get("motion") or {"type": "static"}
    if motion["type"] == "waypoints" and not motion.get("loop", True):
        target["position"] = motion["points"][-1]
    target["motion"] = {"type": "static"}
    moving = ("linear", "waypoints", "circle", "random_walk")
    obstacles = [o for o in data.get("obstacles", [])
                 if not (o["type"] == "circle" and (o.get("motion") or {"type": "static"})["type"] in moving)
                 and o["type"] != "random_circles"]
    return {**data, "target": target, "obstacles": obstacles}


def reference(scenario) -> float:
    """The reference length of a generated scene's skeleton (inf when unreachable, NaN when too large to search)."""
    from vulturenav.reference import reference_path
    from vulturenav.scenario import load_scenario, scenario_to_dict

    scen = load_scenario(scenario)
    if not scen.is_static:
        scen = load_scenario(skeleton(scenario_to_dict(scen)))
    return reference_path(scen, quad_segs=REFERENCE_QUAD_SEGS).length


def _label(family: str, seed: int, index: int, draw: int, p: Params, detail: str) -> tuple[str, str]:
    """The scene's name and description (the family named in both, for schemas without tags)."""
    changed = {k: v for k, v in p.model_dump().items() if v != type(p).model_fields[k].default}
    where = f"vulturenav generate {family} --seed {seed}: scene {index}, draw {draw}"
    text = f"generated {family} scene ({where}){': ' + detail if detail else ''}"
    if changed:
        text += "; parameters " + ", ".join(f"{k}={v}" for k, v in changed.items())
    return f"{family}-s{seed}-{index:03d}", text


def scene(family: str, seed: int, index: int, p: Params) -> dict:
    """Scene ``index`` of ``seed``: the first draw that loads and whose skeleton has a reference path."""
    from vulturenav.scenario import Scenario, ScenarioError, scenario_from_dict, scenario_to_dict

    last = ""
    for draw in range(MAX_DRAWS):
        rng = np.random.default_rng([zlib.crc32(family.encode()), seed, index, draw])
        try:
            data = FAMILIES[family].build(rng, p)
        except Rejected as exc:
            last = str(exc)
            continue
        except ValueError as exc:  # numpy refusing a draw: the parameters contradict each other
            raise GenerateError(f"{family}: the parameters do not fit together ({exc})") from None
        name, description = _label(family, seed, index, draw, p, data.pop("description", ""))
        data = {"name": name, "description": description, **data}
        if "tags" in Scenario.model_fields:  # the schema's tags field (added on another branch)
            data["tags"] = [family]
        try:
            scen = scenario_from_dict(data)
        except ScenarioError as exc:
            last = exc.path + ": " + exc.problem
            continue
        length = reference(scen)
        if np.isnan(length):  # more corners or tangent segments than the reference's graph takes
            from vulturenav.reference import MAX_CORNERS, MAX_TANGENT_PAIRS

            raise GenerateError(f"{family}: the scene is too large for its reference path (more than "
                                f"{MAX_CORNERS:,} corners of obstacles or {MAX_TANGENT_PAIRS:,} tangent segments "
                                "between them); use fewer or larger obstacles")
        if not np.isfinite(length):
            last = "no collision-free path from the start to the goal"
            continue
        data["world"]["max_steps"] = max(data["world"]["max_steps"], steps_for(p, length))
        return scenario_to_dict(scenario_from_dict(data))
    raise GenerateError(f"{family}: no valid scene in {MAX_DRAWS} draws (seed {seed}, scene {index}); "
                        f"loosen the parameters (last draw: {last})")


def generate(family: str, n: int, seed: int = 0, params: dict | None = None, **more: Any) -> list[dict]:
    """``n`` validated scenes of ``family`` as scenario dicts (parameters in ``params`` or as keywords)."""
    bad = params is not None and not isinstance(params, dict)  # refused by family_params, naming its type
    p = family_params(family, params if bad else {**(params or {}), **more})
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SCENES:
        raise GenerateError(f"--n: must be an integer from 1 to {MAX_SCENES} (got {n!r})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise GenerateError(f"--seed: must be an integer >= 0 (got {seed!r})")
    return [scene(family, int(seed), i, p) for i in range(int(n))]


def write(scenes: list[dict], out: str | Path) -> list[Path]:
    """Write each scene as ``<out>/<name>.yaml`` (the folder is created); returns the paths."""
    from vulturenav.scenario import dump_scenario, load_scenario

    folder = Path(out)
    paths = [folder / f"{data['name']}.yaml" for data in scenes]
    texts = [dump_scenario(load_scenario(data)) for data in scenes]
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for path, text in zip(paths, texts):
            write_text(path, text)
    except OSError as exc:
        raise GenerateError(f"--out {folder}: cannot write there ({exc.strerror or exc})") from None
    return paths


def families_suite(seeds: int | list[int] = 5, n: int = 4, planners=None, max_steps: int | None = None,
                   seed: int = 0, families=None):
    """The named suite ``families``: ``n`` scenes of each family (generation seed ``seed``) x planners x seeds."""
    from vulturenav.bench.suite import make_suite

    scenes = [s for fam in (families or FAMILIES) for s in generate(fam, n, seed)]
    return make_suite("families", scenes, planners or SUITE_PLANNERS, seeds, max_steps)
