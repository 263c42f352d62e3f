"""Planners on the generated scene families: success, collisions by kind, path ratio, planning time.

    python benchmarks/families.py [--scenes 6] [--seeds 1] [--planners avoa,tangentbug,dwa,apf]
                                  [--families clutter,utrap,maze,crowd,chase] [--gen-seed 0] [--workers 2]

Generates ``--scenes`` scenes of each family (``vulturenav.generate``, generation seed ``--gen-seed``),
runs every planner on each with episode seeds 0..``--seeds``-1 in parallel worker processes
(``bench.executors.ProcessExecutor``), and prints one row per family x planner: episodes, success,
collisions with static obstacles, other collisions (moving obstacles, world bounds), collisions at fault
(``Collision.avoidable``: some command of the control set would have avoided contact), timeouts,
gave_up, the path ratio (mean over successes of path length / reference length; static families
only: the reference is the shortest path in the known map, ``vulturenav.generate.reference``) and
the median over episodes of the median planning time per step (ms, wall clock, load-dependent).
Issue 12's targets are printed beside it. Nothing is asserted. The arguments are checked before anything is
generated (the checks ``variants.py`` and ``peers.py`` share, with the CLI's limits): a refused value, or a family
the generator cannot draw, is one line ``error: ...`` and exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Iterator
from datetime import datetime, timezone

import numpy as np
import typer

from vulturenav.bench.executors import ProcessExecutor, SerialExecutor
from vulturenav.bench.suite import MAX_EPISODES, MAX_SEEDS
from vulturenav.generate import (
    FAMILIES,
    MAX_SCENES,
    GenerateError,
    family_params,
    generate,
    reference,
)
from vulturenav.planners import PlannerOptionError, make_planner

PLANNERS = ("avoa", "tangentbug", "dwa", "apf")
TARGETS = {  # issue 12: success, collisions, path ratio
    "clutter": ">= 97 %, 0 static, <= 1.5", "utrap": "100 %, 0, <= 1.3", "maze": "100 %, 0, <= 1.5",
    "crowd": ">= 98 %, 0 at-fault", "chase": "100 %, 0 at-fault",
}
STATIC = ("clutter", "utrap", "maze")
MAX_WORKERS = 256  # as the CLI's --workers


class ArgumentError(ValueError):
    """A command-line value refused: the message names the field."""


@contextlib.contextmanager
def one_line_errors() -> Iterator[None]:
    """A refused value raised in the block: one line 'error: ...' on stderr and exit status 2 (the CLI's rule)."""
    try:
        yield
    except ArgumentError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    except typer.Exit as exc:  # check_output printed its line
        raise SystemExit(exc.exit_code) from None


def check_range(option: str, value: int, top: int) -> None:
    """Refuse an integer option outside 1..top."""
    if not 1 <= value <= top:
        raise ArgumentError(f"{option}: must be an integer from 1 to {top:,} (got {value})")


def check_planners(names, options: dict | None = None, option: str = "--planners") -> None:
    """Refuse an unknown planner name (or options it does not take) before anything runs."""
    for name in names:
        try:
            make_planner(name, options)
        except PlannerOptionError as exc:
            raise ArgumentError(f"{option}: {exc}") from None


def check_families(names, option: str = "--families") -> None:
    """Refuse a name that is not a scene family (with the generator's did-you-mean)."""
    for name in names:
        try:
            family_params(name)
        except GenerateError as exc:
            raise ArgumentError(f"{option}: {exc}") from None


def run_episode(cell: dict) -> dict:
    """One episode of a cell (its planner with the cell's ``options``, if any): outcome, what was hit, path length,
    median planning time."""
    from vulturenav.metrics import path_length
    from vulturenav.planners import make_planner
    from vulturenav.scenario import load_scenario
    from vulturenav.sim import simulate

    ep = simulate(load_scenario(cell["scene"]), make_planner(cell["planner"], cell.get("options")), cell["seed"],
                  record_infos=False)
    hit, at_fault = "", False
    if ep.outcome == "collision":
        hit = "static" if "static obstacle" in ep.events[-1] else "other"
        at_fault = bool(ep.collisions) and ep.collisions[-1].avoidable is not False  # unknown counts against us
    ms = float(np.median(ep.planner_ms)) if len(ep.planner_ms) else 0.0
    return {"scene": cell["scene"]["name"], "family": cell["family"], "planner": cell["planner"], "outcome": ep.outcome, "hit": hit, "at_fault": at_fault, "seed": cell["seed"],
            "length": path_length(ep.trajectory), "reference": finite_or_none(cell["reference"]), "ms": ms,
            "steps": ep.steps}


def finite_or_none(value):
    """``value`` if a finite number, else None: a row's reference (NaN for a moving scene or a map too large to
    search) as strict JSON can hold it (--json wrote NaN tokens that JSON.parse and jq refuse)."""
    return value if value is not None and math.isfinite(value) else None


def table(rows: list[dict], families, planners, static=STATIC, targets=TARGETS) -> list[str]:
    """The Markdown table of the results, one line per family x planner (``static``: the rows with a path ratio)."""
    out = ["| family | planner | episodes | success | static coll. | other coll. | at fault | timeouts | gave up | path ratio | median ms | target |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    groups = defaultdict(list)
    for r in rows:
        groups[r["family"], r["planner"]].append(r)
    for fam in families:
        for pl in planners:
            g = groups.get((fam, pl), [])
            if not g:
                continue
            count = lambda pred: sum(1 for r in g if pred(r))  # noqa: E731
            ok = [r for r in g if r["outcome"] == "reached"]
            ratios = [r["length"] / r["reference"] for r in ok if fam in static and r["reference"]]
            ratio = f"{statistics.fmean(ratios):.2f}" if ratios else "-"
            out.append(
                f"| {fam} | {pl} | {len(g)} | {100 * len(ok) / len(g):.0f} % | {count(lambda r: r['hit'] == 'static')} | "
                f"{count(lambda r: r['hit'] == 'other')} | {count(lambda r: r['at_fault'])} | {count(lambda r: r['outcome'] == 'timeout')} | "
                f"{count(lambda r: r['outcome'] == 'gave_up')} | {ratio} | {statistics.median(r['ms'] for r in g):.2f} | "
                f"{targets.get(fam, '') if pl == planners[0] else ''} |")
    return out


def family_cells(label: str, family: str, scenes: int, gen_seed: int, planners, seeds: int,
                 params: dict | None = None) -> list[dict]:
    """The episodes of ``scenes`` scenes of ``family`` (generator ``params``) x planners x episode seeds, labelled ``label``."""
    cells = []
    try:  # parameters valid one by one may still not fit together, or give no valid scene in the draws
        drawn = generate(family, scenes, gen_seed, params)
    except GenerateError as exc:
        raise ArgumentError(f"{'variant ' + label + ': ' if label != family else ''}{exc}") from None
    for scene in drawn:
        length = reference(scene) if family in STATIC else math.nan
        cells += [{"family": label, "scene": scene, "planner": pl, "seed": s, "reference": length}
                  for pl in planners for s in range(seeds)]
    return cells


def run_cells(cells: list[dict], workers: int) -> list[dict]:
    """Every cell's episode (long ones first, for the load balance), in ``workers`` processes."""
    cells = sorted(cells, key=lambda c: -c["scene"]["world"]["max_steps"])
    rows = []
    with (SerialExecutor() if workers == 1 else ProcessExecutor(workers)) as ex:
        for row in ex.run(cells, fn=run_episode):
            rows.append(row)
            print(f"\r{len(rows)}/{len(cells)} episodes", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return rows


def main(argv=None) -> int:
    """Generate, run in parallel, print the table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=6, help="scenes per family")
    ap.add_argument("--seeds", type=int, default=1, help="episode seeds per scene and planner")
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--gen-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    families, planners = args.families.split(","), args.planners.split(",")
    with one_line_errors():
        check_range("--scenes", args.scenes, MAX_SCENES)
        check_range("--seeds", args.seeds, MAX_SEEDS)
        check_range("--workers", args.workers, MAX_WORKERS)
        if args.gen_seed < 0:
            raise ArgumentError(f"--gen-seed: must be an integer >= 0 (got {args.gen_seed})")
        check_families(families)
        check_planners(planners)
        if len(families) * args.scenes * len(planners) * args.seeds > MAX_EPISODES:
            raise ArgumentError(f"--scenes x --seeds: more than {MAX_EPISODES:,} episodes")
    started, load0, t0 = datetime.now(timezone.utc), os.getloadavg(), time.perf_counter()
    with one_line_errors():
        cells = [c for fam in families for c in family_cells(fam, fam, args.scenes, args.gen_seed, planners, args.seeds)]
    t_gen = time.perf_counter() - t0
    rows = run_cells(cells, args.workers)
    wall = time.perf_counter() - t0
    print(f"generated scene families, {started:%Y-%m-%d %H:%M} UTC: {args.scenes} scenes per family (generation seed "
          f"{args.gen_seed}, default parameters) x episode seeds 0..{args.seeds - 1}, {args.workers} workers; "
          f"generation {t_gen:.0f} s, total {wall:.0f} s; load average {load0[0]:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end ({os.cpu_count()} cores)\n")
    print("\n".join(table(rows, families, planners)))
    failed = sorted(f"{r['planner']} {r['scene']} (seed {r['seed']}): {r['outcome']}{' at fault' if r['at_fault'] else ''}"
                    for r in rows if r["outcome"] != "reached")
    if failed:
        print("\nnot reached: " + "; ".join(failed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
