"""The ``vulturenav`` command: a thin shell over the library (every command is a library call).

Commands live in this package: the episode commands here (``run``, ``tune``, the listings), the
benchmark commands in :mod:`vulturenav.cli.bench`, the visual ones in :mod:`vulturenav.cli.viz`.
A new command is a plain function in one of them (or a new module) and one line in COMMANDS below.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.table import Table

from vulturenav import __version__
from vulturenav.outputs import write_text
from vulturenav.cli import bench, viz
from vulturenav.generate.command import generate_command
from vulturenav.cli._common import (
    FIGURE_SUFFIXES,
    MAX_STEPS_LIMIT,
    OneLineUsageErrors,
    build_planner,
    check_distinct,
    check_output,
    console,
    fail,
    parse_point,
    plain,
    reported,
    writing,
)

app = typer.Typer(
    cls=OneLineUsageErrors,
    help="Online path planning of a mobile robot in unknown 2-D environments (AVOA and its peers).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        console.print(f"vulturenav {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    """vulturenav: run, compare and inspect online planners in unknown environments."""


def _print_listing(kind: str, rows) -> None:
    """Print (name, description) rows as a two-column table."""
    table = Table(kind, "description", box=None)
    for name, desc in rows:
        table.add_row(name, desc)
    console.print(table)


def scenarios_cmd() -> None:
    """List the built-in scenarios with their one-line descriptions."""
    from vulturenav.scenario import builtin_scenarios

    _print_listing("scenario", builtin_scenarios())


def planners_cmd() -> None:
    """List the registered planners with their one-line descriptions."""
    from vulturenav.planners import available

    _print_listing("planner", available())


def run_cmd(
    scenario: str = typer.Argument(..., help="A built-in scenario name (see `vulturenav scenarios`), a YAML/JSON "
                                   "scenario file, or with --start/--goal an occupancy-grid map (map_server YAML, MovingAI .map)."),
    start: Optional[str] = typer.Option(None, "--start", help="With a map file: the robot's start X,Y (m)."),
    goal: Optional[str] = typer.Option(None, "--goal", help="With a map file: the target X,Y (m)."),
    planner: Optional[str] = typer.Option(None, "--planner", "-p", help="Planner name (see `vulturenav planners`); default avoa."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Episode seed (>= 0): the same seed gives the same episode."),
    set_: List[str] = typer.Option([], "--set", help="Planner option KEY=VALUE (repeatable), e.g. --set alpha2=5."),
    config: Optional[Path] = typer.Option(None, "--config", help="YAML file of planner options (may name the planner)."),
    max_steps: Optional[int] = typer.Option(None, "--max-steps", min=1, max=MAX_STEPS_LIMIT,
                                            help=f"Override the scenario's step budget (1 to {MAX_STEPS_LIMIT:,})."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a figure of the episode (.png, .svg, .pdf)."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write metrics and trajectory as JSON."),
    animate: Optional[Path] = typer.Option(None, "--animate", help="Write an animation of the episode: .gif, or .mp4 (viz extra)."),
    stride: int = typer.Option(1, "--stride", help="With --animate: draw every N-th step."),
    fps: float = typer.Option(20.0, "--fps", help="With --animate: frames per second."),
    html: Optional[Path] = typer.Option(None, "--html", help="Write a self-contained HTML replay (plays offline in a browser)."),
) -> None:
    """Run one episode and print a short summary (every input and output is checked first)."""
    from vulturenav.scenario import load_scenario, scenario_from_map
    from vulturenav.sim import simulate

    start_xy, goal_xy = parse_point(start, "--start"), parse_point(goal, "--goal")
    if (start_xy is None) != (goal_xy is None):
        fail("--start and --goal go together: give both to run on a map file, or neither for a scenario")
    for path, option, suffixes in ((plot, "--plot", FIGURE_SUFFIXES), (json_out, "--json", None),
                                   (animate, "--animate", None), (html, "--html", None)):
        check_output(path, option, suffixes)
    check_distinct(((plot, "--plot"), (json_out, "--json"), (animate, "--animate"), (html, "--html")),
                   ((scenario, "scenario file"), (config, "--config file")))
    with reported():
        scen = load_scenario(scenario) if start_xy is None else scenario_from_map(scenario, start_xy, goal_xy)
        plan = build_planner(planner, set_, config)
        if animate is not None:
            from vulturenav.viz.animate import check_animation

            check_animation(animate, stride, fps)
    with reported():  # the planner's reset() validates what needs the task (e.g. its optimizer)
        ep = simulate(scen, plan, seed, max_steps=max_steps)
    data = ep.to_dict()
    _print_summary(data)
    if json_out is not None:
        with writing(json_out, "--json"):
            write_text(json_out, json.dumps(data))
    if plot is not None:
        from vulturenav.viz.plot import plot_episodes

        with writing(plot, "--plot"):
            plot_episodes([ep], scen, str(plot))
    if animate is not None:
        from vulturenav.viz.animate import MAX_FRAMES, animate_episode, frame_stride

        drawn = frame_stride(ep.steps, stride, animate)
        if drawn != stride:
            console.print(f"--animate: {ep.steps:,} steps drawn with --stride {drawn:,} (at most "
                          f"{MAX_FRAMES[animate.suffix.lower()]:,} frames in a {animate.suffix.lower()[1:].upper()})",
                          highlight=False)
        with writing(animate, "--animate"):
            animate_episode(ep, scen, animate, stride=stride, fps=fps, progress=True)
    if html is not None:
        from vulturenav.viz.html import write_html_replay

        with reported(), writing(html, "--html"):  # a replay too long for one page: one line, exit 2
            write_html_replay(ep, scen, html)


def _print_summary(d: dict) -> None:
    colour = "green" if d["success"] else "red"
    clear = "n/a" if d["min_clearance"] is None else f"{d['min_clearance']:.3f}"
    console.print(
        f"{plain(d['scenario'])} · {plain(d['planner'])} · seed {d['seed']}: [bold {colour}]{d['outcome']}[/] "
        f"in {d['steps']} steps (t = {d['sim_time']:.2f} s), path {d['path_length']:.3f}, "
        f"min clearance {clear}, turning {d['total_turning']:.2f} rad, "
        f"planner {d['planner_ms_mean']:.3f} ms/step (p95 {d['planner_ms_p95']:.3f})",
        highlight=False,
    )


def tune_cmd(
    planner: str = typer.Argument(..., help="The planner whose parameters to tune offline (fuzzy-wdo)."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the tuning run (>= 0)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Where to write the parameters (default: the shipped data file)."),
    workers: int = typer.Option(1, "--workers", "-w", min=1, max=256, help="Processes evaluating a population, 1 to 256 (same result)."),
) -> None:
    """Re-run an offline tuning (Fuzzy-WDO's membership functions by WDO) and write its data file."""
    if planner != "fuzzy-wdo":
        fail(f"tune: no offline tuning for planner '{planner}' (only fuzzy-wdo has one)")
    from vulturenav.planners import fuzzy_wdo

    target = check_output(out if out is not None else fuzzy_wdo.default_params_path(), "--out")  # before the run
    with reported():
        result = fuzzy_wdo.tune(seed=seed, workers=workers, write=False)
    with writing(target, "--out"):  # whole or not at all: by default this is the shipped data file
        fuzzy_wdo.write_params(target, result)
    console.print(result if isinstance(result, str) else json.dumps(result, indent=2, default=str))


COMMANDS = {  # name -> function, in the order of `vulturenav --help`; a new command is one line here
    "scenarios": scenarios_cmd,
    "planners": planners_cmd,
    "run": run_cmd,
    "tune": tune_cmd,
    "bench": bench.bench_cmd,
    "report": bench.report_cmd,
    "reproduce": bench.reproduce_cmd,
    "inspect": viz.inspect_cmd,
    "generate": generate_command,
}
for _name, _command in COMMANDS.items():
    app.command(_name)(_command)


def run() -> None:  # pragma: no cover - entry point alias
    """Entry point for ``python -m vulturenav``."""
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
