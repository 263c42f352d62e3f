"""The ``vulturenav generate`` command: a thin wrapper over :func:`vulturenav.generate.generate` and ``write``.

Registered in ``vulturenav.cli.COMMANDS``.
"""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer


def generate_command(
    family: str = typer.Argument(..., help="The scene family: clutter, utrap, maze, crowd or chase."),
    n: int = typer.Option(10, "--n", help="How many scenes."),
    seed: int = typer.Option(0, "--seed", help="The generation seed (the same seed gives the same files)."),
    out: Path = typer.Option(..., "--out", help="The folder to write the scenario files (YAML) into."),
    set_: List[str] = typer.Option([], "--set", help="A family parameter KEY=VALUE (repeatable), e.g. --set width=14."),
) -> None:
    """Write N procedurally generated, validated scenario files of a scene family (docs/generate.md)."""
    from vulturenav.cli._common import check_folder, fail
    from vulturenav.generate import FAMILIES, GenerateError, generate, write
    from vulturenav.options import OptionsError, parse_set_items
    from vulturenav.safe_yaml import printable

    check_folder(out, "--out")  # before the scenes are drawn, which can take minutes
    try:
        scenes = generate(family, n, seed, parse_set_items(set_))
        paths = write(scenes, out)
    except (GenerateError, OptionsError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {len(paths)} {family} scenes ({FAMILIES[family].summary}) to {printable(out)}")
