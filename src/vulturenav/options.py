"""Planner options from the command line (``--set key=value``) and from YAML config files."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

import yaml

from vulturenav import safe_yaml


MAX_CONFIG_BYTES = 1_000_000  # a planner config file is a few lines; a larger file is refused unread


class OptionsError(ValueError):
    """A ``--set`` item or a config file that cannot be read as options."""


def parse_set_items(items: Iterable[str]) -> dict[str, Any]:
    """Turn ``["alpha2=5", "escape=none"]`` into ``{"alpha2": 5, "escape": "none"}`` (values as YAML scalars)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise OptionsError(f"--set {item!r}: expected KEY=VALUE, e.g. --set alpha2=5")
        try:  # with the limits of files: an alias bomb of 300 characters is refused, not expanded
            out[key] = safe_yaml.load(raw) if raw.strip() else ""
        except safe_yaml.LimitError as exc:  # too deep, too many values, a value YAML cannot build, a key twice
            raise OptionsError(f"--set {key}: {exc.problem}") from None
        except yaml.YAMLError:  # not YAML ('a: b: c', '*fast*' naming no anchor): the text itself, as before
            out[key] = raw
        except RecursionError:
            raise OptionsError(f"--set {key}: value nested too deeply") from None
    return out


def _first_line(exc: BaseException) -> str:
    return str(exc).split("\n", 1)[0].split(";", 1)[0]


def load_config(path: str | Path) -> tuple[str | None, dict[str, Any]]:
    """Read a planner config file: a mapping of options, optionally with ``planner: NAME``.

    ``options:`` may also hold the options under the planner name, e.g.
    ``{planner: avoa, options: {alpha2: 5}}``. Returns (planner name or None, options).
    """
    p = Path(path)
    try:  # a regular file of at most MAX_CONFIG_BYTES: a FIFO or /dev/zero is refused, not read
        data = safe_yaml.load(safe_yaml.read_text(p, MAX_CONFIG_BYTES))
    except safe_yaml.UnreadableFile as exc:
        problem = {"missing": "no such file", "folder": "is a folder, not a config file"}.get(exc.kind, exc.problem)
        raise OptionsError(f"{p}: {problem}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        raise OptionsError(f"{p}: not valid YAML{where}" + (f": {problem}" if problem else "")) from None
    except RecursionError:
        raise OptionsError(f"{p}: nested too deeply to be a config file") from None
    except ValueError as exc:  # a value YAML cannot build, e.g. an integer of more than 4300 digits
        raise OptionsError(f"{p}: {_first_line(exc)}") from None
    if data is None:
        return None, {}
    if not isinstance(data, dict):
        raise OptionsError(f"{p}: expected a mapping of planner options, got {type(data).__name__}")
    data = dict(data)
    planner = data.pop("planner", None)
    if "options" in data:
        opts = data.pop("options")
        if not isinstance(opts, dict):
            raise OptionsError(f"{p}: options: expected a mapping, got {type(opts).__name__}")
        if data:
            raise OptionsError(f"{p}: unexpected keys beside 'options': {', '.join(map(str, data))}")
        data = opts
    if planner is not None and not isinstance(planner, str):
        raise OptionsError(f"{p}: planner: expected a name, got {planner!r}")
    return planner, {str(k): v for k, v in data.items()}
