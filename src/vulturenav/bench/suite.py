"""Suites: scenarios × planners (with option sets) × seeds, and the cells (episodes) they expand to.

A suite file (YAML)::

    name: my-campaign
    scenarios: [paper-map3, traps/u-trap.yaml, scenes, "clutter/*.yaml"]
                                                    # built-in names, files, folders (their *.yaml, *.yml,
                                                    # *.json, sorted) or globs, relative to the suite file
    group_by: tag                                   # optional: pool the report by the scenarios' tags
                                                    # (default) or by the folder each scenario came from
    planners:
      - avoa                                        # a name: the planner with its default options
      - {name: avoa, label: avoa-a5, options: {alpha2: 5}}
    seeds: 30                                       # 0..29, or a list [0, 4, 7]
    max_steps: 400                                  # optional: override every scenario's step budget
    imports: [my_planners]                          # optional: modules that register custom planners

Each cell is one episode, identified by the hashes of its scenario and planner configuration and
its seed. The episode's seed is the suite seed itself: ``simulate`` derives the world, sensor and
planner generators from it, so every planner meets the same obstacle motion for the same seed
(paired comparisons), and a result depends on (scenario, planner config, seed) alone.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import hashlib
import importlib
import json
import numbers
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from vulturenav import safe_yaml
from vulturenav.safe_yaml import short_repr
from vulturenav.scenario import MAX_STEPS, Scenario, load_scenario, mover_steps_problem, scenario_to_dict

MAX_SUITE_BYTES = 1_000_000  # a suite file lists scenarios and planners: a few kB

PAPER_SCENARIOS = (
    "paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5",
    "paper-dynamic-obstacles", "paper-dynamic-target",
)
DEFAULT_SEEDS = 10
PAPER_PLANNERS = ("avoa", "apso", "fuzzy-wdo", "pso", "gwo", "wdo", "grid", "dwa", "apf", "tangentbug")


class SuiteError(ValueError):
    """A user's mistake in a suite (file, planner, option): one line."""


def digest(data: Any) -> str:
    """A short, stable hash of JSON-ready data (sorted keys)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class PlannerSpec:
    """A planner of a suite: its registered name, its options and the label it is reported under."""

    name: str
    options: dict = field(default_factory=dict)
    label: str = ""

    def config(self) -> dict:
        """The planner's full configuration (defaults included), as ``Planner.config()`` gives it."""
        from vulturenav.planners import make_planner

        return make_planner(self.name, self.options).config()


@dataclass(frozen=True)
class Suite:
    """Scenarios × planners × seeds, with an optional step-budget override."""

    name: str
    scenarios: tuple[Scenario, ...]
    planners: tuple[PlannerSpec, ...]
    seeds: tuple[int, ...]
    max_steps: int | None = None
    imports: tuple[str, ...] = ()
    strict: bool = True  # False: a planner that cannot be built is run anyway and recorded as errors
    group_by: str = "tag"  # "tag": a scenario's tags are its groups; "folder": the folder it was listed from
    folders: tuple[str, ...] = ()  # per scenario: the folder (as the suite spells it) it came from, or ""

    def cells(self) -> list[dict]:
        """Every episode of the suite as a JSON-ready dict (what a worker needs to run it)."""
        import_modules(self.imports)
        configs, by_hash = {}, {}
        for p in self.planners:
            config = _planner_config(p, self.strict)
            twin = by_hash.setdefault(digest(config), p.label or p.name)  # a dict: linear in the planners
            if twin != (p.label or p.name):
                raise SuiteError(f"planners '{twin}' and '{p.label or p.name}' have the same configuration")
            configs[p.label or p.name] = config
        out = []
        for i, scen in enumerate(self.scenarios):
            spec = scenario_to_dict(scen)
            scen_hash = digest({k: v for k, v in spec.items() if k != "tags"})  # tags do not change an episode
            folder = self.folders[i] if i < len(self.folders) else ""
            # a folder's name comes from the file system, unchecked: its control characters (an ESC, a newline)
            # reached the report's CSV files as they were (probe10), so the group is its printable form
            groups = list(scen.tags) if self.group_by == "tag" else [safe_yaml.printable(folder)] if folder else []
            for p in self.planners:
                config = configs[p.label or p.name]
                config_hash = digest(config)
                for seed in self.seeds:
                    cell_id = digest([scen_hash, config_hash, int(seed), self.max_steps])
                    out.append({
                        "cell_id": cell_id, "suite": self.name, "scenario": scen.name, "scenario_hash": scen_hash,
                        "scenario_spec": spec, "planner": p.label or p.name, "planner_name": p.name,
                        "options": dict(p.options), "config": config, "config_hash": config_hash,
                        "seed": int(seed), "max_steps": self.max_steps, "imports": list(self.imports),
                        "groups": groups,
                    })
        return out

    def __len__(self) -> int:
        return len(self.scenarios) * len(self.planners) * len(self.seeds)


def _planner_config(p: PlannerSpec, strict: bool = True) -> dict:
    """The planner's full configuration; a SuiteError naming it (or, not strict, the bare options)."""
    from vulturenav.planners import PlannerOptionError

    try:
        return p.config()
    except PlannerOptionError as exc:
        if strict:
            raise SuiteError(str(exc)) from None
        return {"planner": p.name, **p.options, "unavailable": True}


def import_modules(names) -> None:
    """Import the modules that register a suite's custom planners."""
    if isinstance(names, str) or not isinstance(names, (list, tuple)) or not all(
            isinstance(n, str) and _MODULE_NAME.fullmatch(n) for n in names):
        raise SuiteError(f"imports: must be a list of module names, e.g. [my_planners] (got {short_repr(names)})")
    for name in names:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise SuiteError(f"suite imports '{name}': {exc}") from None


MAX_SEEDS = 10_000  # seeds of one suite: every cell is planned in memory before the sweep
MAX_SEED = 2**63 - 1  # an SQLite INTEGER: a larger seed failed inserting the first row (OverflowError)
MAX_EPISODES = 1_000_000  # scenarios x planners x seeds of one suite (each cell is a dict in memory)
MAX_SCENARIOS = 10_000  # scenarios of one suite, after folders and globs are expanded (each is loaded first)
MAX_GLOB_MATCHES = 100_000  # paths one glob may match (files and folders) before it is refused unsorted
MAX_GLOB_LISTED = 1_000_000  # folder entries one glob may look at: '/*/*/*/*/*/*/*/*.x' walked the disk for minutes
_MODULE_NAME = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*")


def seed_list(seeds: int | list[int] | tuple[int, ...]) -> tuple[int, ...]:
    """``N`` means 0..N-1; a list is taken as is."""
    if isinstance(seeds, bool):
        raise SuiteError(f"seeds: must be a count or a list of integers (got {seeds!r})")
    if isinstance(seeds, int):
        if not 1 <= seeds <= MAX_SEEDS:
            raise SuiteError(f"seeds: must be from 1 to {MAX_SEEDS:,} (got {seeds})")
        return tuple(range(seeds))
    if isinstance(seeds, (list, tuple)) and seeds and all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        if len(seeds) > MAX_SEEDS or min(seeds) < 0:
            raise SuiteError(f"seeds: at most {MAX_SEEDS:,} seeds, each >= 0")
        if max(seeds) > MAX_SEED:
            raise SuiteError(f"seeds: each at most 2^63 - 1, the largest integer the result store keeps "
                             f"(got {short_repr(max(seeds))})")
        seen: set[int] = set()
        for s in seeds:
            if s in seen:
                raise SuiteError(f"seeds: seed {s} is listed twice (each seed is one episode per scenario and planner)")
            seen.add(s)
        return tuple(int(s) for s in seeds)
    raise SuiteError(f"seeds: must be a count or a non-empty list of integers (got {seeds!r})")


def paper_suite(seeds: int | list[int] = 10, planners=None, scenarios=None, max_steps: int | None = None) -> Suite:
    """The named suite ``paper``: the seven built-in scenarios × the ten paper planners."""
    suite = make_suite("paper", scenarios or PAPER_SCENARIOS, planners or PAPER_PLANNERS, seeds, max_steps)
    return dataclasses.replace(suite, strict=False)  # planners still being written are recorded as errors


def make_suite(name: str, scenarios, planners, seeds, max_steps: int | None = None, imports=(),
               base: Path | None = None, group_by: str = "tag") -> Suite:
    """A suite from lists of scenario references (names, files, folders, globs) and planner entries."""
    import_modules(imports)
    if group_by not in GROUP_BY:
        raise SuiteError(f"group_by: must be one of {', '.join(GROUP_BY)} (got {short_repr(group_by)})")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral)
                                  or not 1 <= max_steps <= MAX_STEPS):
        raise SuiteError(f"max_steps: must be an integer from 1 to {MAX_STEPS:,} (got {short_repr(max_steps)})")
    seeds = seed_list(seeds)
    expanded = [item for ref in scenarios for item in expand_scenarios(ref, base)]
    if len(expanded) > MAX_SCENARIOS:
        raise SuiteError(f"scenarios: {len(expanded):,} files and names; the limit is {MAX_SCENARIOS:,}: split the suite")
    if len(expanded) * len(planners) * len(seeds) > MAX_EPISODES:
        raise SuiteError(f"{len(expanded):,} scenarios x {len(planners):,} planners x {len(seeds):,} seeds is more "
                         f"than {MAX_EPISODES:,} episodes: split the suite")
    scens = tuple(_load_scenario(ref, base) for ref, _ in expanded)
    for scen in scens if max_steps is not None else ():  # each file was checked at its own max_steps on load
        problem = mover_steps_problem(scen, int(max_steps))
        if problem:
            raise SuiteError(f"max_steps: scenario '{scen.name}': {problem}")
    folders = tuple(folder for _, folder in expanded)
    specs = tuple(_planner_spec(p, i) for i, p in enumerate(planners))
    dup = _first_repeated(p.label or p.name for p in specs)  # linear: a suite may list 10^5 planners
    if dup is not None:
        raise SuiteError(f"planners: the label '{dup}' is used twice; give each option set its own label")
    same = _first_repeated(s.name for s in scens)
    if same is not None:
        raise SuiteError(f"scenarios: two scenarios are named '{same}'; give each file its own name")
    if not scens or not specs:
        raise SuiteError("a suite needs at least one scenario and one planner")
    return Suite(name, scens, specs, seeds, None if max_steps is None else int(max_steps), tuple(imports),
                 group_by=group_by, folders=folders)


def _first_repeated(items):
    """The first item seen a second time, or None."""
    seen = set()
    for item in items:
        if item in seen:
            return item
        seen.add(item)
    return None


GROUP_BY = ("tag", "folder")
_GLOB_CHARS = set("*?[")
_SCENE_SUFFIXES = (".yaml", ".yml", ".json")


def expand_scenarios(ref, base: Path | None) -> list[tuple[Any, str]]:
    """A suite's scenario entry as (reference, folder) pairs: a folder or a glob gives its (not hidden) files, sorted.

    Paths are relative to ``base`` (the suite file's folder); messages spell the entry as the user did.
    """
    from vulturenav.scenario import builtin_names

    if not isinstance(ref, str) or ref in builtin_names():
        return [(ref, "")]
    root = Path(ref) if base is None or Path(ref).is_absolute() else base / ref
    if _GLOB_CHARS & set(ref):
        matches = _bounded_glob(ref, str(root))
        files = sorted(Path(p) for p in matches if Path(p).is_file())
        if not files:
            raise SuiteError(f"scenarios: '{ref}' matches no file")
        return [(str(f), _folder_of(ref, base, f)) for f in files]
    if root.is_dir():
        # hidden files skipped, as a glob's '*' skips them: '.a.yaml.k3j2.yaml' is the temporary file of a
        # write (vulturenav.outputs) that a kill -9 stopped before its rename
        files = sorted(f for f in root.iterdir()
                       if f.suffix.lower() in _SCENE_SUFFIXES and not f.name.startswith(".") and f.is_file())
        if not files:
            raise SuiteError(f"scenarios: the folder '{ref}' has no .yaml, .yml or .json file")
        return [(str(f), ref.rstrip("/") or ref) for f in files]
    if not root.exists() and ("/" in ref or Path(ref).suffix.lower() in _SCENE_SUFFIXES):
        raise SuiteError(f"scenarios: '{ref}': no such built-in scenario, file or folder")
    return [(ref, _folder_of(ref, base, root) if root.exists() else "")]


def _bounded_glob(ref: str, pattern: str) -> list[str]:
    """``glob.glob(pattern)`` (``*``, ``?``, ``[...]``, ``**`` as ``*``; hidden names only for a pattern starting with
    '.'; a trailing '/' for folders only), level by
    level, refused in one line beyond MAX_GLOB_MATCHES paths at a level or MAX_GLOB_LISTED folder entries looked at
    (a pattern matching nothing still walked every folder it could reach)."""
    parts = Path(pattern).parts
    current, levels = ([parts[0]], parts[1:]) if Path(pattern).is_absolute() else ([""], parts)
    looked_at, dir_only = 0, pattern.endswith(os.sep)  # 'maps/*/' matches folders only, as in glob
    for i, part in enumerate(levels):
        last, found = i == len(levels) - 1 and not dir_only, []
        for folder in current:
            if not _GLOB_CHARS & set(part):
                path = os.path.join(folder, part)
                if os.path.lexists(path) if last else os.path.isdir(path):
                    found.append(path)
                continue
            try:
                with os.scandir(folder or ".") as entries:
                    for entry in entries:
                        looked_at += 1
                        if looked_at > MAX_GLOB_LISTED:
                            raise SuiteError(f"scenarios: '{ref}' looks at more than {MAX_GLOB_LISTED:,} folder "
                                             "entries; narrow it")
                        hidden = entry.name.startswith(".") and not part.startswith(".")
                        if not hidden and fnmatch.fnmatchcase(entry.name, part) and (last or entry.is_dir()):
                            found.append(os.path.join(folder, entry.name))
            except OSError:  # an unreadable folder matches nothing, as in glob
                continue
        if len(found) > MAX_GLOB_MATCHES:
            raise SuiteError(f"scenarios: '{ref}' matches more than {MAX_GLOB_MATCHES:,} paths; narrow it")
        current = found
    return current


def _folder_of(ref: str, base: Path | None, file: Path) -> str:
    """The folder of a listed file as the suite would spell it (relative to the suite file's folder)."""
    try:
        rel = file.parent.relative_to(base) if base is not None else file.parent
    except ValueError:
        rel = file.parent
    return "" if str(rel) == "." else rel.as_posix()


def _load_scenario(ref, base: Path | None) -> Scenario:
    from vulturenav.scenario import ScenarioError, builtin_names

    if isinstance(ref, str) and base is not None and ref not in builtin_names() and not Path(ref).is_absolute():
        candidate = base / ref
        ref = str(candidate) if candidate.is_file() else ref
    try:
        return load_scenario(ref)
    except ScenarioError as exc:
        raise SuiteError(str(exc)) from None


def shown_name(value, where: str) -> str:
    """A suite's name or a planner's label: a non-blank string of at most MAX_NAME_CHARS without control or
    invisible format characters (it reaches terminals, report pages and file names, as a scenario name does)."""
    from vulturenav.scenario import MAX_NAME_CHARS, printable

    if not isinstance(value, str) or not value.strip():
        raise SuiteError(f"{where}: must be a non-blank string (got {short_repr(value)})")
    if len(value) > MAX_NAME_CHARS:
        raise SuiteError(f"{where}: at most {MAX_NAME_CHARS} characters (got {len(value):,})")
    try:
        return printable(value, "")
    except ValueError as exc:
        raise SuiteError(f"{where}: {exc}") from None


def _planner_spec(entry, i: int) -> PlannerSpec:
    if isinstance(entry, str):
        return PlannerSpec(entry, {}, entry)
    if isinstance(entry, dict) and isinstance(entry.get("name"), str):
        unknown = set(entry) - {"name", "options", "label"}
        if unknown:
            raise SuiteError(f"planners[{i}]: unknown key '{sorted(unknown)[0]}' (expected name, options, label)")
        options = entry.get("options") or {}
        if not isinstance(options, dict):
            raise SuiteError(f"planners[{i}].options: must be a mapping of option: value")
        label = entry.get("label")
        return PlannerSpec(entry["name"], dict(options),
                           entry["name"] if label is None else shown_name(label, f"planners[{i}].label"))
    raise SuiteError(f"planners[{i}]: must be a planner name or {{name, options, label}} (got {entry!r})")


def load_suite(source: str | Path, seeds: int | list[int] | None = None, max_steps: int | None = None) -> Suite:
    """The named suite ``paper`` or a suite YAML file; ``seeds``/``max_steps`` override the file's."""
    if str(source) == "paper":
        return paper_suite(seeds or DEFAULT_SEEDS, max_steps=max_steps)
    if str(source) == "families":  # generated scenes of every family (vulturenav.generate)
        from vulturenav.generate import families_suite

        return families_suite(**({"seeds": seeds} if seeds else {}), max_steps=max_steps)
    path = Path(source)
    try:  # a regular file of at most MAX_SUITE_BYTES, with the YAML limits of scenario files
        data = safe_yaml.load(safe_yaml.read_text(path, MAX_SUITE_BYTES))
    except safe_yaml.UnreadableFile as exc:
        if exc.kind == "missing":
            raise SuiteError(f"{path}: no such suite file (and not a named suite: paper, families)") from None
        raise SuiteError(f"{path}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise SuiteError(f"{path}: cannot read the suite ({' '.join(str(exc).split())})") from None
    if not isinstance(data, dict):
        raise SuiteError(f"{path}: a suite file must be a mapping with scenarios, planners and seeds")
    unknown = set(data) - {"name", "scenarios", "planners", "seeds", "max_steps", "imports", "group_by"}
    if unknown:
        raise SuiteError(f"{path}: unknown key '{sorted(unknown)[0]}'")
    for key in ("scenarios", "planners"):
        if not isinstance(data.get(key), list) or not data[key]:
            raise SuiteError(f"{path}: {key}: must be a non-empty list")
    try:
        name = shown_name(data["name"], "name") if data.get("name") is not None else path.stem
        return make_suite(name, data["scenarios"], data["planners"],
                          seeds if seeds is not None else data.get("seeds", DEFAULT_SEEDS),
                          max_steps if max_steps is not None else data.get("max_steps"),
                          data.get("imports") or (), base=path.parent,
                          group_by=data.get("group_by", "tag"))
    except SuiteError as exc:
        raise SuiteError(f"{path}: {exc}") from None


def select(suite: Suite, planners=(), scenarios=()) -> Suite:
    """The suite restricted to the given planner labels and scenario names (empty = all)."""
    for what, wanted, have in (("planner", planners, [p.label or p.name for p in suite.planners]),
                               ("scenario", scenarios, [s.name for s in suite.scenarios])):
        missing = [w for w in wanted if w not in have]
        if missing:
            raise SuiteError(f"--{what} {missing[0]}: not in suite '{suite.name}' (it has {', '.join(have)})")
    keep = [i for i, s in enumerate(suite.scenarios) if not scenarios or s.name in scenarios]
    return dataclasses.replace(
        suite,
        planners=tuple(p for p in suite.planners if not planners or (p.label or p.name) in planners),
        scenarios=tuple(suite.scenarios[i] for i in keep),
        folders=tuple(suite.folders[i] for i in keep if i < len(suite.folders)),
    )
