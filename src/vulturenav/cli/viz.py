"""The visual commands (``inspect``): thin calls of :mod:`vulturenav.viz`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import typer

from vulturenav.cli._common import (
    FIGURE_SUFFIXES,
    build_planner,
    check_output,
    console,
    plain,
    reported,
    writing,
)


def inspect_cmd(
    scenario: str = typer.Argument(..., help="A built-in scenario name or a YAML/JSON file."),
    step: Optional[int] = typer.Option(None, "--step", "-k", min=0, help="The planning step to inspect, >= 0 (default: the first that optimised)."),
    planner: Optional[str] = typer.Option(None, "--planner", "-p", help="A metaheuristic planner (avoa, apso, pso, gwo, wdo, grid); default avoa."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Episode seed (>= 0)."),
    set_: List[str] = typer.Option([], "--set", help="Planner option KEY=VALUE (repeatable)."),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML file of planner options (may name the planner)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Figure file (PNG, SVG, PDF); default inspect-SCENARIO-PLANNER-stepK.png."),
) -> None:
    """Look inside one planning step: cost over the heading range, agents' samples, convergence."""
    from vulturenav.scenario import load_scenario
    from vulturenav.viz.inspect import inspect_step, plot_inspection

    check_output(out, "--out", FIGURE_SUFFIXES)
    with reported():
        scen = load_scenario(scenario)
        plan = build_planner(planner, set_, config)
        ins = inspect_step(scen, plan, step=step, seed=seed)
    from vulturenav.bench.figures import safe_stem  # a bounded, plain file name for any scenario name

    default = Path(f"inspect-{safe_stem(scen.name)}-{safe_stem(ins.planner)}-step{ins.step}.png")
    path = check_output(out or default, "--out")
    evals = sum(len(v) for v in ins.values)
    console.print(
        f"{plain(ins.scenario)} · {plain(ins.planner)} · seed {ins.seed} · step {ins.step} ({ins.mode}): "
        f"{len(ins.samples)} iterations, {evals} evaluations, best cost {ins.best_cost:.6g} "
        f"(dense grid: {ins.grid_costs.min():.6g}), heading {math.degrees(ins.chosen_heading):.1f}°",
        highlight=False,
    )
    with writing(path, "--out"):
        plot_inspection(ins, str(path))
