"""What every command shares: the consoles, one-line errors (exit status 2), output checks, the planner.

Exit status: 0 done, 2 a user's error (bad file, option or output path: one line on stderr, nothing
run), 130 interrupted. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import contextlib
import errno
import math
import tempfile
from pathlib import Path
from typing import Iterable, Iterator, NoReturn

import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperGroup

from vulturenav.safe_yaml import printable

console = Console()
err_console = Console(stderr=True)

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")  # what --plot and inspect --out write (matplotlib, no extra tools)
MAX_STEPS_LIMIT = 1_000_000  # the largest --max-steps: a step budget, not a way to run for days


MAX_ERROR_CHARS = 1000  # an error line quotes what the user typed: a 100,000-character name is shortened


def fail(message: str) -> NoReturn:
    """Report a user's error in one line (of at most about MAX_ERROR_CHARS) on stderr and exit with status 2."""
    text = printable(message)
    if len(text) > MAX_ERROR_CHARS:  # the start names the option or file, the end usually says what is expected
        head, tail = text[: MAX_ERROR_CHARS * 2 // 3], text[-(MAX_ERROR_CHARS // 3):]
        text = f"{head} ... ({len(text) - len(head) - len(tail):,} characters left out) ... {tail}"
    err_console.print(f"[bold red]error:[/] {escape(text)}", highlight=False, soft_wrap=True)
    raise typer.Exit(2)


def plain(text) -> str:
    """A user's text (a name, a path) for a rich print: on one line, unsafe characters escaped, no markup."""
    return escape(printable(text))


def user_errors() -> tuple[type[Exception], ...]:
    """The exception types that are a user's fault (bad file, bad option), not bugs."""
    from vulturenav.bench.executors import ExecutorError
    from vulturenav.bench.report import ReportError
    from vulturenav.bench.runner import SweepError
    from vulturenav.bench.store import StoreError
    from vulturenav.bench.suite import SuiteError
    from vulturenav.options import OptionsError
    from vulturenav.planners.base import PlannerOptionError
    from vulturenav.scenario import ScenarioError
    from vulturenav.viz.animate import AnimationError
    from vulturenav.viz.html import ReplayError
    from vulturenav.viz.inspect import InspectError

    return (ScenarioError, PlannerOptionError, OptionsError, AnimationError, InspectError,
            SuiteError, StoreError, SweepError, ReportError, ExecutorError, ReplayError)


@contextlib.contextmanager
def reported() -> Iterator[None]:
    """Turn a user's error (and running out of memory) raised inside the block into one line and exit 2."""
    try:
        yield
    except MemoryError:
        fail("out of memory: an option or the scenario asks for more than this machine has "
             "(e.g. pop_size, iterations, w_samples, beams); see the limits in the README")
    except user_errors() as exc:  # evaluated only when something was raised: no imports on success
        fail(str(exc))
    except OSError as exc:
        if exc.errno != errno.ENAMETOOLONG:
            raise
        fail(f"a file name is too long for this system ({exc.strerror})")


class OneLineUsageErrors(TyperGroup):
    """The command group: a bad or missing option, argument or command is one line and exit status 2."""

    def make_context(self, info_name, args, parent=None, **extra):
        """Parse the group's own options, reporting a usage error in one line."""
        with _one_line_usage():
            return super().make_context(info_name, args, parent=parent, **extra)

    def invoke(self, ctx):
        """Resolve and run the subcommand, reporting its usage errors in one line (and Ctrl-C in one line, exit 130)."""
        try:
            with _one_line_usage():
                return super().invoke(ctx)
        except KeyboardInterrupt:
            # every output is written whole or not at all (vulturenav.outputs), so nothing half-written is left
            err_console.print("interrupted (Ctrl-C): stopped before finishing; finished outputs and stored episodes are kept",
                              highlight=False, soft_wrap=True)
            raise typer.Exit(130) from None


# typer raises click's UsageError, from click itself or from the copy of click it carries (typer >= 0.29)
_USAGE_ERROR = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "UsageError")


@contextlib.contextmanager
def _one_line_usage() -> Iterator[None]:
    try:
        yield
    except _USAGE_ERROR as exc:
        if type(exc).__name__ == "NoArgsIsHelpError":
            raise  # a bare command prints its help
        ctx = getattr(exc, "ctx", None)
        where = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        fail(f"{exc.format_message()}{where}")


def check_output(path: Path | None, option: str, suffixes: Iterable[str] | None = None) -> Path | None:
    """Fail in one line unless ``path`` can be written as a file (checked before anything runs)."""
    if path is None:
        return None
    path = Path(path)
    with _path_errors(option, path):
        if path.is_dir():
            fail(f"{option} {path}: is a folder; give a file name")
        if suffixes is not None and path.suffix.lower() not in suffixes:
            got = f"'{path.suffix}'" if path.suffix else "no suffix"
            fail(f"{option} {path}: unsupported format ({got}); use one of {', '.join(suffixes)}")
        folder = path.parent
        if not folder.exists():
            fail(f"{option} {path}: folder '{folder}' does not exist")
        if not folder.is_dir():
            fail(f"{option} {path}: '{folder}' is not a folder")
        _try_writing_in(folder, option, path)
    return path


def check_distinct(outputs: Iterable[tuple[Path | None, str]], inputs: Iterable[tuple[object, str]] = ()) -> None:
    """Fail in one line when two outputs name one file, or an output names an input file (it would be overwritten).

    Outputs into a device (``/dev/null``, ``/dev/stdout``) may share it: each is written in place, in turn."""
    from vulturenav.outputs import in_place

    seen: dict[Path, str] = {}
    for path, what in inputs:
        if path is not None and isinstance(path, (str, Path)):
            with contextlib.suppress(OSError, ValueError):
                if Path(path).is_file():
                    seen.setdefault(Path(path).resolve(), what)
    inputs_seen = dict(seen)
    for path, option in outputs:
        if path is None or in_place(path):
            continue
        with _path_errors(option, Path(path)):
            key = Path(path).resolve()
        if key in seen:
            if key in inputs_seen:
                fail(f"{option} {path}: is the {seen[key]}: writing would overwrite an input; give the output "
                     "its own file")
            fail(f"{option} {path}: is also the {seen[key]} output; give each output its own file")
        seen[key] = option


def check_folder(path: Path, option: str) -> Path:
    """Fail in one line unless ``path`` is a writable folder or can be made one (checked before running)."""
    path = Path(path)
    with _path_errors(option, path):
        existing = next(p for p in (path, *path.parents) if p.exists())
        if not existing.is_dir():
            fail(f"{option} {path}: '{existing}' is a file, not a folder")
        _try_writing_in(existing, option, path)
    return path


def _try_writing_in(folder: Path, option: str, path: Path) -> None:
    """Create and remove a scratch file in ``folder``: the only test that holds for root, /proc and read-only mounts."""
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".vulturenav-check-"):
            pass
    except OSError as exc:
        fail(f"{option} {path}: cannot write in folder '{folder}' ({exc.strerror or exc})")


@contextlib.contextmanager
def _path_errors(option: str, path: Path) -> Iterator[None]:
    """A path the system refuses to look at (too long, bad characters) as one line."""
    try:
        yield
    except (OSError, ValueError) as exc:
        fail(f"{option} {str(path)[:80]}{'...' if len(str(path)) > 80 else ''}: "
             f"not a usable path ({getattr(exc, 'strerror', None) or exc})")


@contextlib.contextmanager
def writing(path: Path, option: str) -> Iterator[None]:
    """Report a failed write of ``path`` (disk full, removed folder) in one line instead of a traceback."""
    try:
        yield
    except OSError as exc:
        fail(f"{option} {path}: cannot write ({exc.strerror or exc})")
    console.print(f"wrote {plain(path)}", highlight=False)


def build_planner(planner: str | None, set_items: list[str], config: Path | None):
    """The planner named on the command line, with options from --config then --set (default avoa)."""
    from vulturenav.options import load_config, parse_set_items
    from vulturenav.planners import make_planner

    options: dict = {}
    name_from_file = None
    if config is not None:
        name_from_file, options = load_config(config)
    options.update(parse_set_items(set_items))
    name = planner if planner is not None else name_from_file if name_from_file is not None else "avoa"
    return make_planner(name, options)


def split_list(values: list[str]) -> list[str]:
    """Repeatable options that also take comma-separated values: ``-p a,b -p c`` -> [a, b, c]."""
    return [v for item in values for v in item.split(",") if v]


def parse_point(text: str | None, option: str) -> tuple[float, float] | None:
    """``"x,y"`` as two finite floats (None stays None); a malformed point is one line and exit 2."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        x, y = (float(v) for v in parts) if len(parts) == 2 else (math.nan, math.nan)
    except ValueError:
        x = y = math.nan
    if not (math.isfinite(x) and math.isfinite(y)):
        fail(f"{option} {text!r}: expected two finite numbers X,Y, e.g. {option} 1.5,2")
    return x, y
