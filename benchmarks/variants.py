"""Planners on variants of the generated families: the generator's parameters beyond our defaults.

    python benchmarks/variants.py [--variants all|NAME,...] [--add NAME=FAMILY:KEY=VALUE;KEY=VALUE]
                                  [--scenes 6] [--gen-seeds 100] [--seeds 1] [--planners avoa] [--workers 2]
                                  [--json rows.json]

A variant is a family with generator parameters (``vulturenav.generate``, values read as YAML like
``vulturenav generate --set``): denser clutter and narrower gaps, other robot radii, speeds, steps and
lidars, maze cells near the robot's diameter, U-traps of other shapes, faster targets, sensor noise
(``VARIANTS`` below; ``--add`` gives one more on the command line). Each runs ``--scenes`` scenes per
generation seed (never 7, 11 or 13: those are held out) through ``families.py``'s episode and table:
success, collisions by kind and at fault, timeouts, gave up, path ratio, median ms per step.
``--json`` writes every episode's row, to compare two versions of the planner (whole or not at all). Nothing is
asserted. Every value is checked before anything is generated (``families.py``'s checks, the CLI's limits: at most
1,000 scenes, 10,000 seeds, 1,000,000 episodes, 1 to 256 workers; ``--json``'s folder; ``--add`` values read as
``--set`` reads them, so an alias bomb is refused): a refused one is one line ``error: ...`` and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from datetime import datetime, timezone

from families import (
    MAX_WORKERS,
    STATIC,
    ArgumentError,
    check_planners,
    check_range,
    family_cells,
    one_line_errors,
    run_cells,
    table,
)

from vulturenav.bench.suite import MAX_EPISODES, MAX_SEEDS
from vulturenav.cli._common import check_output
from vulturenav.generate import MAX_SCENES, GenerateError, family_params
from vulturenav.options import OptionsError, parse_set_items
from vulturenav.outputs import write_text
from vulturenav.safe_yaml import short_repr

HELD_OUT = (7, 11, 13)  # generation seeds of the held-out measurement: never probed here
VARIANTS: dict[str, tuple[str, dict]] = {  # name -> (family, generator parameters)
    "clutter-packed": ("clutter", {"density": 1.0, "open_density": 0.3}),
    "clutter-gap1.05": ("clutter", {"density": 1.0, "gap": 1.05}),
    "clutter-thin": ("clutter", {"cylinder_radius": 0.03, "density": 1.0}),
    "clutter-fat": ("clutter", {"cylinder_radius": 0.25}),
    "clutter-r0.1": ("clutter", {"robot_radius": 0.1, "density": 1.0}),
    "clutter-r0.35": ("clutter", {"robot_radius": 0.35, "width": 12.0, "height": 8.0}),
    "clutter-fast": ("clutter", {"speed": 1.0, "density": 1.0}),
    "clutter-dt0.2": ("clutter", {"dt": 0.2, "density": 1.0}),
    "clutter-dt0.05": ("clutter", {"dt": 0.05}),
    "clutter-lidar3": ("clutter", {"sensor_range": 3.0, "beams": 360, "density": 1.0}),
    "clutter-lidar8": ("clutter", {"sensor_range": 8.0, "beams": 1080, "density": 1.0}),
    "clutter-noise": ("clutter", {"noise_std": 0.01, "density": 1.0}),
    "clutter-big": ("clutter", {"width": 15.0, "height": 10.0}),
    "utrap-narrow": ("utrap", {"width_range": [1.0, 1.6]}),
    "utrap-wide": ("utrap", {"width_range": [5.0, 8.0]}),
    "utrap-shallow": ("utrap", {"depth_range": [0.4, 1.0]}),
    "utrap-lidar3": ("utrap", {"sensor_range": 3.0, "beams": 360}),
    "utrap-lidar8": ("utrap", {"sensor_range": 8.0, "beams": 1080, "depth_range": [1.2, 2.0]}),
    "utrap-thin": ("utrap", {"thickness": 0.05, "noise_std": 0.01}),
    "maze-0.6": ("maze", {"cell_sizes": [0.6]}),
    "maze-0.7": ("maze", {"cell_sizes": [0.7, 0.8]}),
    "maze-big": ("maze", {"width": 16.0, "height": 12.0}),
    "maze-r0.1": ("maze", {"robot_radius": 0.1, "cell_sizes": [0.5, 0.6]}),
    "maze-fast": ("maze", {"speed": 1.0, "dt": 0.1}),
    "maze-noise": ("maze", {"noise_std": 0.01, "cell_sizes": [0.7, 1.0]}),
    "chase-fast": ("chase", {"speed_range": [0.8, 1.2]}),
    "chase-dense": ("chase", {"count_range": [15, 25], "radius_range": [0.2, 0.6]}),
    "crowd-fast": ("crowd", {"speed_range": [1.0, 1.5], "count_range": [8, 12]}),
    "clutter-full": ("clutter", {"density": 1.0, "open_density": 1.0}),
    "clutter-full-r0.1": ("clutter", {"density": 1.0, "open_density": 1.0, "robot_radius": 0.1}),
    "clutter-full-noise": ("clutter", {"density": 1.0, "open_density": 1.0, "noise_std": 0.01}),
    "clutter-sparse-lidar": ("clutter", {"cylinder_radius": 0.03, "density": 1.0, "sensor_range": 8.0, "beams": 360}),
    "clutter-leap": ("clutter", {"speed": 1.5, "dt": 0.2, "density": 1.0}),
    "clutter-r0.05": ("clutter", {"robot_radius": 0.05, "cylinder_radius": 0.03, "width": 6.0, "height": 4.0}),
    "maze-0.55": ("maze", {"cell_sizes": [0.55]}),
    "maze-big-small": ("maze", {"width": 20.0, "height": 15.0, "cell_sizes": [0.7, 1.0]}),
    "maze-lidar3": ("maze", {"sensor_range": 3.0, "beams": 360}),
    "maze-r0.35": ("maze", {"robot_radius": 0.35, "cell_sizes": [1.0, 1.5]}),
    "utrap-r0.5": ("utrap", {"robot_radius": 0.5, "speed": 1.0, "width_range": [1.5, 3.0]}),
    "utrap-deep": ("utrap", {"depth_range": [3.0, 4.0], "sensor_range": 3.0}),
    "chase-faster": ("chase", {"speed_range": [1.0, 1.5], "count_range": [10, 16]}),
    # U-traps where tangentbug beats avoa (docs/results/utraps.md, "Where tangentbug beats avoa in U-traps")
    "utrap-wide-lidar2": ("utrap", {"sensor_range": 2.0, "beams": 360, "width_range": [4.0, 8.0]}),
    "utrap-wide-lidar2-far": ("utrap", {"sensor_range": 2.0, "beams": 360, "width_range": [4.0, 8.0],
                                        "approach_range": [6.0, 10.0], "beyond_range": [6.0, 10.0]}),
    "utrap-start-off": ("utrap", {"start_offset_range": [1.5, 2.5]}),
    # the stress test (docs/results/stress.md): generation seeds 200 and up; avoa on
    # --scenes 4 --gen-seeds 200,203: reached, path ratio (static) or collisions at fault
    "clutter-noise0.05": ("clutter", {"noise_std": 0.05, "density": 1.0}),  # avoa 6/8, 3.18 (seeds 200, 203)
    "clutter-noise0.03": ("clutter", {"noise_std": 0.03, "density": 1.0}),  # 7/8, 1.63
    "clutter-full-big": ("clutter", {"width": 14.0, "height": 10.0, "density": 1.0, "open_density": 1.0}),  # 8/8, 1.48
    "clutter-fov180-lidar2": ("clutter", {"fov_deg": 180.0, "sensor_range": 2.0, "beams": 360, "density": 1.0}),  # 8/8, 1.35
    "maze-braid": ("maze", {"braid": 0.5}),  # 8/8, 1.15
    "maze-braided-cells0.7": ("maze", {"braid": 1.0, "cell_sizes": [0.7], "width": 12.0, "height": 9.0}),  # 8/8, 1.78
    "maze-fov180": ("maze", {"fov_deg": 180.0}),  # 8/8, 1.32
    "maze-lidar2": ("maze", {"sensor_range": 2.0, "beams": 360, "cell_sizes": [0.7, 1.0]}),  # 8/8, 2.02
    "utrap-goal-off-cyl": ("utrap", {"goal_offset_range": [2.0, 4.0], "cylinders_range": [10, 20]}),  # 8/8, 1.64
    "utrap-fov180-lidar2": ("utrap", {"fov_deg": 180.0, "sensor_range": 2.0, "beams": 360}),  # 8/8, 1.62
    "crowd-faster-dense": ("crowd", {"speed_range": [1.2, 1.5], "count_range": [12, 16], "lateral": 3.0}),  # 6/8, 0 at fault
    "crowd-fov180": ("crowd", {"fov_deg": 180.0, "speed_range": [0.8, 1.5]}),  # 7/8, 1 at fault
    "chase-near-speed": ("chase", {"speed_range": [0.85, 1.0], "count_range": [10, 16]}),  # 8/8
}


def parse_add(text: str) -> tuple[str, tuple[str, dict]]:
    """``NAME=FAMILY:KEY=VALUE;KEY=VALUE`` (values as ``--set`` reads them, checked by the generator) -> (NAME, (FAMILY, params))."""
    name, eq, rest = text.partition("=")
    family, _, sets = rest.partition(":")
    shown = short_repr(text)
    if not eq or not name.strip() or not family.strip():
        raise ArgumentError(f"--add {shown}: expected NAME=FAMILY:KEY=VALUE;KEY=VALUE")
    items = list(filter(None, sets.split(";")))
    for item in items:
        key, eq, _ = item.partition("=")
        if not eq or not key.strip():
            raise ArgumentError(f"--add {shown}: {short_repr(item)} is not KEY=VALUE")
    try:  # the CLI's limits: an alias bomb of 300 characters is refused, not expanded
        params = parse_set_items(items)
    except OptionsError as exc:
        raise ArgumentError(f"--add {shown}: {str(exc).removeprefix('--set ')}") from None
    try:
        family_params(family.strip(), params)
    except GenerateError as exc:
        raise ArgumentError(f"--add {shown}: {exc}") from None
    return name.strip(), (family.strip(), params)


def _seeds(text: str) -> list[int]:
    """``--gen-seeds``: comma-separated integers >= 0, none held out."""
    try:
        seeds = [int(s) for s in text.split(",")]
    except ValueError:
        raise ArgumentError(f"--gen-seeds {text!r}: expected comma-separated integers >= 0") from None
    if any(s < 0 for s in seeds):
        raise ArgumentError(f"--gen-seeds {text!r}: expected integers >= 0")
    if set(seeds) & set(HELD_OUT):
        raise ArgumentError(f"--gen-seeds: {sorted(set(seeds) & set(HELD_OUT))} are held out (7, 11, 13)")
    return seeds


def main(argv=None) -> int:
    """Generate each variant's scenes, run them in parallel, print the table and the failures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--variants", default="all", help="all, or comma-separated names ('' = only those of --add)")
    ap.add_argument("--add", action="append", default=[], help="NAME=FAMILY:KEY=VALUE;KEY=VALUE")
    ap.add_argument("--scenes", type=int, default=6, help="scenes per variant and generation seed")
    ap.add_argument("--gen-seeds", default="100", help="comma-separated generation seeds (not 7, 11, 13)")
    ap.add_argument("--seeds", type=int, default=1, help="episode seeds per scene and planner")
    ap.add_argument("--planners", default="avoa")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="write every episode's row to this file")
    args = ap.parse_args(argv)
    variants = dict(VARIANTS)
    with one_line_errors():
        added = dict(parse_add(a) for a in args.add)
        variants.update(added)
        names = list(variants) if args.variants == "all" else [v for v in args.variants.split(",") if v] + list(added)
        names = list(dict.fromkeys(names))
        unknown = [n for n in names if n not in variants]
        if unknown:
            raise ArgumentError(f"--variants: no variant {unknown[0]!r} (known: {', '.join(variants)})")
        gen_seeds = _seeds(args.gen_seeds)
        planners = args.planners.split(",")
        check_planners(planners)
        check_range("--scenes", args.scenes, MAX_SCENES)
        check_range("--seeds", args.seeds, MAX_SEEDS)
        check_range("--workers", args.workers, MAX_WORKERS)
        if len(names) * len(gen_seeds) * args.scenes * len(planners) * args.seeds > MAX_EPISODES:
            raise ArgumentError(f"--scenes x --gen-seeds x --seeds: more than {MAX_EPISODES:,} episodes")
        check_output(args.json, "--json")  # before the run, not after it
    started, load0, t0 = datetime.now(timezone.utc), os.getloadavg(), time.perf_counter()
    with one_line_errors():
        cells = [c for name in names for g in gen_seeds
                 for c in family_cells(name, variants[name][0], args.scenes, g, planners, args.seeds, variants[name][1])]
    rows = run_cells(cells, args.workers)
    print(f"family variants, {started:%Y-%m-%d %H:%M} UTC: {args.scenes} scenes x generation seeds {gen_seeds} x "
          f"episode seeds 0..{args.seeds - 1}, {args.workers} workers, {time.perf_counter() - t0:.0f} s; load average "
          f"{load0[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end\n")
    for name in names:
        print(f"- {name}: {variants[name][0]} {json.dumps(variants[name][1])}")
    static = {n for n in names if variants[n][0] in STATIC}
    print("\n" + "\n".join(table(rows, names, planners, static=static, targets={})))
    failed = sorted(f"{r['planner']} {r['family']} {r['scene']} (seed {r['seed']}): {r['outcome']}"
                    f"{' at fault' if r['at_fault'] else ''}" for r in rows if r["outcome"] != "reached")
    if failed:
        print("\nnot reached: " + "; ".join(failed))
    if args.json:  # whole or not at all
        write_text(args.json, json.dumps(rows, indent=0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
