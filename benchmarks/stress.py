"""Planners on hand-built scene shapes the generator's families do not draw (docs/results/stress.md).

    python benchmarks/stress.py [--shapes all|NAME,...] [--scenes 3] [--gen-seed 200] [--seeds 1]
                                [--planners avoa] [--set KEY=VALUE ...] [--workers 2] [--json rows.json]

Shapes (each scene drawn from ``numpy.random.default_rng([gen_seed, index, k])``, k the shape's number, and
checked on load; a static one also has a reference path): traps of other shapes than the ``utrap`` family's
(``trap-double-u``: a U inside a U; ``trap-comb``: a comb of 3-5 pockets, an E; ``trap-edge-u``: a U whose one
arm is 0.3 m from the world's edge; ``trap-corner``: a concave corner of 60-120 degrees, the goal behind its
vertex; ``trap-spiral``: a square spiral), clutter of mixed shapes (``clutter-mixed``: the ``clutter`` family
with cylinders of 0.15 m shrunk to 0.04-0.15 m; ``clutter-poly``: half of 0.2 m cylinders replaced by inscribed
polygons of 3-6 corners; gaps only grow), crowds the ``crowd`` family does not draw (``crowd-all``: 12-16
``random_circles`` at 1-1.5 robot speeds with headings from every side, drawn by the episode seed;
``crowd-groups``: groups of three discs abreast crossing together; ``crowd-corridor``: a 2.4 m corridor with
6-9 discs, most coming head-on at up to 1.5 robot speeds) and targets that walk the reference path of a
``clutter`` or a ``maze`` scene from 45 % of its length to its end at 0.7 or 0.9 robot speeds
(``chase-clutter``, ``chase-maze``). The robot is the families' (r 0.2 m, 0.5 m/s, dt 0.1 s, 5 m lidar of
720 beams). Each runs through ``families.py``'s episode and table, every planner with the options of ``--set``
(read as the CLI reads them: ``--set sequence=false`` is avoa without its sequence look-ahead). Nothing is
asserted. Every value is checked before anything runs (``families.py``'s checks, the options against every
planner; ``--json``'s folder): a refused one is one line ``error: ...`` and exit status 2.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from datetime import datetime, timezone

import numpy as np
from families import MAX_WORKERS, ArgumentError, check_planners, check_range, one_line_errors, run_cells, table

from vulturenav.bench.suite import MAX_EPISODES, MAX_SEEDS
from vulturenav.cli._common import check_output
from vulturenav.generate import MAX_SCENES, family_params, reference, scene
from vulturenav.generate.base import box, circle, pt, wall
from vulturenav.options import OptionsError, parse_set_items
from vulturenav.outputs import write_text
from vulturenav.reference import reference_path
from vulturenav.scenario import ScenarioError, load_scenario

HELD_OUT = (7, 11, 13)


def _scene(name, bounds, start, goal, obstacles, steps=4000, target_motion=None) -> dict:
    """Scenario data with the families' robot and lidar."""
    target = {"position": pt(*goal), "tolerance": 0.25}
    if target_motion:
        target["motion"] = target_motion
    return {"name": name, "description": f"benchmarks/stress.py shape {name}",
            "world": {"bounds": box(*bounds), "dt": 0.1, "max_steps": steps},
            "robot": {"start": pt(*start), "radius": 0.2, "speed": 0.5},
            "sensor": {"range": 5.0, "fov_deg": 360.0, "beams": 720, "noise_std": 0.0},
            "target": target, "obstacles": obstacles}


def _turn(q, a):
    """``q`` turned by ``a`` about the origin."""
    return (math.cos(a) * q[0] - math.sin(a) * q[1], math.sin(a) * q[0] + math.cos(a) * q[1])


def _turned(name, corners, start, goal, walls, angle) -> dict:
    """A scene of 0.2 m walls turned by ``angle``; bounds: the turned box ``corners`` ((x0, y0), (x1, y1))."""
    (x0, y0), (x1, y1) = corners
    frame = [_turn(q, angle) for q in ((x0, y0), (x0, y1), (x1, y0), (x1, y1))]
    xs, ys = [q[0] for q in frame], [q[1] for q in frame]
    return _scene(name, (min(xs), min(ys), max(xs), max(ys)), _turn(start, angle), _turn(goal, angle),
                  [wall(_turn(a, angle), _turn(b, angle), 0.2) for a, b in walls])


def double_u(g, name):
    """A 3-5 m U (1.5-2.5 m wide) inside an 8-12 m one (5-7 m wide), both open towards the robot."""
    d2, w2, d1, w1, x1 = g.uniform(8, 12), g.uniform(5, 7), g.uniform(3, 5), g.uniform(1.5, 2.5), g.uniform(1, 2)
    walls = [((0, w2 / 2), (d2, w2 / 2)), ((0, -w2 / 2), (d2, -w2 / 2)), ((d2, -w2 / 2), (d2, w2 / 2)),
             ((x1, w1 / 2), (x1 + d1, w1 / 2)), ((x1, -w1 / 2), (x1 + d1, -w1 / 2)), ((x1 + d1, -w1 / 2), (x1 + d1, w1 / 2))]
    start, goal = (-3, g.uniform(-0.3, 0.3)), (d2 + 3, g.uniform(-1, 1))
    return _turned(name, ((-6, -w2 / 2 - 3), (d2 + 6, w2 / 2 + 3)), start, goal, walls, g.uniform(-math.pi, math.pi))


def comb(g, name):
    """A back wall with 4-6 prongs towards the robot (3-5 pockets 1.2-2 m wide, 4-8 m deep)."""
    k, pitch, d = int(g.integers(3, 6)), g.uniform(1.2, 2.0), g.uniform(4, 8)
    h = k * pitch
    walls = [((d, -h / 2), (d, h / 2))] + [((0, -h / 2 + j * pitch), (d, -h / 2 + j * pitch)) for j in range(k + 1)]
    start, goal = (-3, g.uniform(-h / 4, h / 4)), (d + 3, g.uniform(-1, 1))
    return _turned(name, ((-6, -h / 2 - 3), (d + 6, h / 2 + 3)), start, goal, walls, g.uniform(-math.pi, math.pi))


def edge_u(g, name):
    """A 6-12 m U (2-4 m wide) whose lower arm is 0.3 m from the world's edge: one way round."""
    d, w = g.uniform(6, 12), g.uniform(2, 4)
    walls = [((0, w / 2), (d, w / 2)), ((0, -w / 2), (d, -w / 2)), ((d, -w / 2), (d, w / 2))]
    start, goal = (-3, g.uniform(-w / 4, w / 4)), (d + 3, g.uniform(-w / 2, 0))
    return _scene(name, (-6, -w / 2 - 0.4, d + 6, w / 2 + 4), start, goal, [wall(a, b, 0.2) for a, b in walls])


def corner(g, name):
    """Two 5-10 m walls meeting at 60-120 degrees, the corner facing the robot, the goal behind its vertex."""
    length, angle = g.uniform(5, 10), math.radians(g.uniform(60, 120))
    v = (4.0, 0.0)
    walls = [(v, (v[0] + length * math.cos(math.pi + s * angle / 2), s * length * math.sin(angle / 2))) for s in (-1, 1)]
    start, goal = (-3, g.uniform(-0.5, 0.5)), (v[0] + 3, g.uniform(-1, 1))
    pts = [q for w in walls for q in w] + [start, goal]
    xs, ys = [q[0] for q in pts], [q[1] for q in pts]
    return _turned(name, ((min(xs) - 3, min(ys) - 3), (max(xs) + 3, max(ys) + 3)), start, goal, walls,
                   g.uniform(-math.pi, math.pi))


def spiral(g, name):
    """A square spiral of six walls, 1.2-1.8 m between turns."""
    s = g.uniform(1.2, 1.8)
    x, y, run, pts = 0.0, 0.0, s, [(0.0, 0.0)]
    for j, (dx, dy) in enumerate([(1, 0), (0, 1), (-1, 0), (0, -1), (1, 0), (0, 1)]):
        x, y = x + dx * run, y + dy * run
        pts.append((x, y))
        run += s if j % 2 == 1 else 0.0
    xs, ys = [q[0] for q in pts], [q[1] for q in pts]
    mid = (min(ys) + max(ys)) / 2
    return _turned(name, ((min(xs) - 6, min(ys) - 3), (max(xs) + 6, max(ys) + 3)), (min(xs) - 3, mid),
                   (max(xs) + 3, mid), list(zip(pts, pts[1:])), g.uniform(-math.pi, math.pi))


def _from_family(family: str, params: dict, edit):
    """A shape made from scene ``index`` of a family: ``edit(scene, rng)`` changes it in place."""
    def build(g, name, seed, index):
        data = copy.deepcopy(scene(family, seed, index, family_params(family, params)))  # generate()[index]
        edit(data, g)
        data["name"] = name
        return data
    return build


def _shrink(data, g):
    """Every cylinder's radius drawn in [0.04, its radius]: gaps only grow."""
    for o in data["obstacles"]:
        o["radius"] = round(float(g.uniform(0.04, o["radius"])), 4)


def _polygons(data, g):
    """Half the cylinders replaced by polygons of 3-6 corners inscribed in them."""
    out = []
    for o in data["obstacles"]:
        if g.random() < 0.5:
            k, a0, (cx, cy), r = int(g.integers(3, 7)), g.uniform(0, 2 * math.pi), o["center"], o["radius"]
            o = {"type": "polygon", "points": [pt(cx + r * math.cos(a0 + 2 * math.pi * j / k),
                                                  cy + r * math.sin(a0 + 2 * math.pi * j / k)) for j in range(k)]}
        out.append(o)
    data["obstacles"] = out


def crowd_all(g, name):
    """12-16 discs of 0.2-0.35 m at 0.5-0.75 m/s, headings uniform (drawn by the episode seed), on a 10 m route."""
    count = int(g.integers(12, 17))
    return _scene(name, (-2, -5, 12, 5), (0, 0), (10, 0), [{"type": "random_circles", "count": count, "radius": [0.2, 0.35],
                                                             "region": [-1.5, -4.5, 11.5, 4.5], "speed": [0.5, 0.75]}], steps=800)


def crowd_groups(g, name):
    """3-4 groups of three 0.25 m discs 0.75 m apart abreast, crossing the route at 45-135 degrees, 0.5-0.75 m/s,
    timed to meet a robot driving straight."""
    obs = []
    for _ in range(int(g.integers(3, 5))):
        xc = g.uniform(3, 9)
        a = g.uniform(math.radians(45), math.radians(135)) * (1 if g.random() < 0.5 else -1)
        v, d = g.uniform(0.5, 0.75), np.array([math.cos(a), math.sin(a)])
        t = xc / 0.5 + g.uniform(-2, 2)
        for k in (-1, 0, 1):
            c0 = np.array([xc, 0.0]) + np.array([-d[1], d[0]]) * 0.75 * k - d * v * t
            obs.append(circle(float(c0[0]), float(c0[1]), 0.25,
                              {"type": "linear", "velocity": [round(v * d[0], 4), round(v * d[1], 4)], "bounce": False}))
    obs = [o for o in obs if math.dist(o["center"], (0, 0)) > 1.5 and math.dist(o["center"], (12, 0)) > 1.5]
    return _scene(name, (-2, -30, 14, 30), (0, 0), (12, 0), obs, steps=800)


def crowd_corridor(g, name):
    """A 14 m corridor 2.4 m wide; 6-9 discs of 0.2-0.3 m, 70 % coming head-on at 0.5-0.75 m/s, the others
    going the robot's way at 0.1-0.25 m/s, bouncing at its ends."""
    obs = [wall((-2, 1.2), (16, 1.2), 0.1), wall((-2, -1.2), (16, -1.2), 0.1)]
    for _ in range(int(g.integers(6, 10))):
        r = g.uniform(0.2, 0.3)
        y, x = g.uniform(-1.0 + r, 1.0 - r), g.uniform(4, 12)
        vx = -g.uniform(0.5, 0.75) if g.random() < 0.7 else g.uniform(0.1, 0.25)
        obs.append(circle(x, y, r, {"type": "linear", "velocity": [round(vx, 4), 0.0], "bounce": True}))
    return _scene(name, (-2, -1.5, 16, 1.5), (0, 0), (14, 0), obs, steps=1000)


def _chase_on(family: str, params: dict, speed: float):
    """A target walking the second part of a family scene's reference path at ``speed`` x the robot's, from 45 % of
    its length (or, where that rounded point leaves the target's disc touching a wall, the first point 5 cm on that
    does not: the path runs r + 1e-6 from the walls)."""
    def build(g, name, seed, index):
        data = copy.deepcopy(scene(family, seed, index, family_params(family, params)))  # generate()[index]
        path = reference_path(load_scenario(data), quad_segs=3).points
        seg = np.diff(path, axis=0)
        ends = np.concatenate([[0.0], np.cumsum(np.hypot(*seg.T))])
        for along in np.arange(0.45 * ends[-1], ends[-1], 0.05):
            k = min(int(np.searchsorted(ends, along, side="right")) - 1, len(seg) - 1)
            first = path[k] + seg[k] * (along - ends[k]) / max(ends[k + 1] - ends[k], 1e-9)
            data["target"] = {"position": pt(*first), "tolerance": 0.25,
                              "motion": {"type": "waypoints", "points": [pt(*q) for q in path[k + 1:]],
                                         "speed": round(speed * data["robot"]["speed"], 4), "loop": False}}
            try:
                load_scenario(data)
                break
            except ScenarioError:  # the target's disc meets a wall at its start
                continue
        data["world"]["max_steps"] *= 2
        data["name"] = name
        return data
    return build


SHAPES = {  # name -> (builder, k, static)
    "trap-double-u": (double_u, 1, True), "trap-comb": (comb, 2, True), "trap-edge-u": (edge_u, 3, True),
    "trap-corner": (corner, 4, True), "trap-spiral": (spiral, 5, True),
    "clutter-mixed": (_from_family("clutter", {"cylinder_radius": 0.15, "density": 1.0, "open_density": 0.4}, _shrink), 6, True),
    "clutter-poly": (_from_family("clutter", {"cylinder_radius": 0.2, "density": 1.0, "open_density": 0.4}, _polygons), 7, True),
    "crowd-all": (crowd_all, 8, False), "crowd-groups": (crowd_groups, 9, False), "crowd-corridor": (crowd_corridor, 10, False),
    "chase-clutter": (_chase_on("clutter", {"density": 1.0}, 0.7), 11, False),
    "chase-maze": (_chase_on("maze", {}, 0.9), 12, False),
}
FROM_FAMILY = ("clutter-mixed", "clutter-poly", "chase-clutter", "chase-maze")  # builders taking (seed, index)


def shape_scene(name: str, seed: int, index: int) -> dict:
    """Scene ``index`` of shape ``name`` for generation seed ``seed`` (checked on load)."""
    build, k, _ = SHAPES[name]
    g = np.random.default_rng([seed, index, k])
    label = f"{name}-s{seed}-{index:03d}"
    data = build(g, label, seed, index) if name in FROM_FAMILY else build(g, label)
    load_scenario(data)
    return data


def main(argv=None) -> int:
    """Build each shape's scenes, run them in parallel, print the table and the failures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shapes", default="all", help="all, or comma-separated names")
    ap.add_argument("--scenes", type=int, default=3, help="scenes per shape")
    ap.add_argument("--gen-seed", type=int, default=200, help="generation seed (not 7, 11, 13)")
    ap.add_argument("--seeds", type=int, default=1, help="episode seeds per scene and planner")
    ap.add_argument("--planners", default="avoa")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a planner option (every planner)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="write every episode's row to this file")
    args = ap.parse_args(argv)
    with one_line_errors():
        names = list(SHAPES) if args.shapes == "all" else list(dict.fromkeys(s for s in args.shapes.split(",") if s))
        unknown = [n for n in names if n not in SHAPES]
        if unknown or not names:
            raise ArgumentError(f"--shapes: no shape {(unknown or [''])[0]!r} (known: {', '.join(SHAPES)})")
        if args.gen_seed < 0 or args.gen_seed in HELD_OUT:
            raise ArgumentError(f"--gen-seed: an integer >= 0, not 7, 11 or 13 (held out) (got {args.gen_seed})")
        planners = args.planners.split(",")
        try:  # as the CLI reads --set: an alias bomb is refused, not expanded
            options = parse_set_items(args.set)
        except OptionsError as exc:
            raise ArgumentError(str(exc)) from None
        check_planners(planners)
        check_planners(planners, options, "--set")
        check_range("--scenes", args.scenes, MAX_SCENES)
        check_range("--seeds", args.seeds, MAX_SEEDS)
        check_range("--workers", args.workers, MAX_WORKERS)
        if len(names) * args.scenes * len(planners) * args.seeds > MAX_EPISODES:
            raise ArgumentError(f"--scenes x --seeds: more than {MAX_EPISODES:,} episodes")
        check_output(args.json, "--json")
    started = datetime.now(timezone.utc)
    cells = []
    for name in names:
        for i in range(args.scenes):
            data = shape_scene(name, args.gen_seed, i)
            ref = reference(data) if SHAPES[name][2] else math.nan
            if SHAPES[name][2]:  # the families' budget: 8 x the reference route's duration
                data["world"]["max_steps"] = max(data["world"]["max_steps"], math.ceil(8 * ref / (0.5 * 0.1)))
            cells += [{"family": name, "scene": data, "planner": p, "seed": s, "reference": ref, "options": options}
                      for p in planners for s in range(args.seeds)]
    rows = run_cells(cells, args.workers)
    print(f"stress shapes, {started:%Y-%m-%d %H:%M} UTC: {args.scenes} scenes x generation seed {args.gen_seed} x "
          f"episode seeds 0..{args.seeds - 1}, {args.workers} workers" + (f", options {options}" if options else "") + "\n")
    print("\n".join(table(rows, names, planners, static={n for n in names if SHAPES[n][2]}, targets={})))
    failed = sorted(f"{r['planner']} {r['scene']} (seed {r['seed']}): {r['outcome']}{' at fault' if r['at_fault'] else ''}"
                    for r in rows if r["outcome"] != "reached")
    if failed:
        print("\nnot reached: " + "; ".join(failed))
    if args.json:
        write_text(args.json, json.dumps(rows, indent=0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
