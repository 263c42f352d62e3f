"""Run a suite into a result store: skip what is done, share the work with concurrent sweeps, show progress.

A sweep first computes the reference lengths its static maps still lack (on the executor, in
parallel, cached in the store per static map), then runs its episodes. Before a cell is submitted
the sweep *claims* it in the store (``Store.claim``: an atomic insert with a lease); a cell another
sweep has claimed or recorded meanwhile is left to that sweep, so two ``bench`` processes on one
store share the cells and run none twice. A crashed sweep's claims are void once its process is
gone (same host) or its lease has expired (``lease`` seconds after the sweep last renewed it: a
thread renews the sweep's claims every ``lease / 4`` seconds while it runs).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from vulturenav.bench.executors import SerialExecutor, reference_task
from vulturenav.bench.store import Store, keep_alive, new_owner
from vulturenav.bench.suite import Suite
from vulturenav.bench.summary import navigation_score

LEASE_S = 120.0  # a claim's lease, renewed every LEASE_S / 4 while its sweep runs


class SweepError(ValueError):
    """A user's mistake when starting a sweep (e.g. results already there without --resume)."""


@dataclass
class SweepResult:
    """What a sweep did: cells in the suite, run now, skipped as done, errors, and whether it was cut short."""

    total: int
    ran: int = 0
    skipped: int = 0
    stale: int = 0  # skipped episodes that another version of the code produced
    errors: int = 0
    shared: int = 0  # cells left to another sweep running on the same store at the same time
    references: int = 0  # reference lengths computed (not found in the store's cache)
    interrupted: bool = False


class _References:
    """Reference lengths of a suite's static maps (per seed where random circles make the map), cached in the store."""

    def __init__(self, cells: list[dict], store: Store):
        from vulturenav.scenario import load_scenario

        first = {c["scenario_hash"]: c for c in cells}
        self.scenarios = {h: load_scenario(c["scenario_spec"]) for h, c in first.items()}
        self.cache = store.references()
        self._keys: dict[tuple[str, int | None], str | None] = {}

    def key(self, cell: dict) -> str | None:
        """The static map key of a cell's episode (None for a dynamic scenario: no reference)."""
        from vulturenav.reference import static_map_key

        scen = self.scenarios[cell["scenario_hash"]]
        memo = (cell["scenario_hash"], cell["seed"] if scen.random_obstacles else None)
        if memo not in self._keys:
            self._keys[memo] = static_map_key(scen, cell["seed"]) if scen.is_static else None
        return self._keys[memo]

    def tasks(self, cells: list[dict]) -> list[dict]:
        """One task per static map of ``cells`` whose reference is not cached yet."""
        out = {}
        for c in cells:
            k = self.key(c)
            if k is not None and k not in self.cache and k not in out:
                out[k] = {"map_key": k, "scenario_spec": c["scenario_spec"], "seed": c["seed"]}
        return list(out.values())

    def length(self, cell: dict) -> float | None:
        """The cell's reference length (None: dynamic scenario or unreachable target)."""
        k = self.key(cell)
        return None if k is None else self.cache.get(k)


def plan_cells(cells: list[dict], store: Store, resume: bool = False, overwrite: bool = False,
               retry_errors: bool = False, same_code: bool = False) -> tuple[list[dict], int, int, int]:
    """The cells still to run, how many are skipped as recorded (how many of those by other code), how many shared.

    ``same_code`` re-runs the recorded cells that another version of the code produced. Cells
    recorded by a sweep that is still running are fresh results of a concurrent sweep: never
    re-run, not "already recorded", counted as shared.
    """
    from vulturenav.bench.executors import code_hash

    if resume and overwrite:  # overwrite would win silently: every recorded episode run again
        raise SweepError("--resume and --overwrite contradict each other: --resume skips the recorded episodes, "
                         "--overwrite runs them again; give one")
    done = store.statuses()
    live = store.live_sweeps()
    fresh = {c["cell_id"] for c in cells if c["cell_id"] in done and done[c["cell_id"]][2] in live}
    have = [c for c in cells if c["cell_id"] in done and c["cell_id"] not in fresh]
    if have and not (resume or overwrite):
        raise SweepError(f"{store.path}: {len(have)} of these {len(cells)} episodes are already recorded; "
                         "pass --resume to skip them or --overwrite to run them again")
    if overwrite:
        return [c for c in cells if c["cell_id"] not in fresh], 0, 0, len(fresh)
    here = code_hash()
    keep = {c["cell_id"] for c in have if not (retry_errors and done[c["cell_id"]][0] == "error")
            and not (same_code and done[c["cell_id"]][1] != here)}
    stale = sum(done[k][1] != here for k in keep)
    return [c for c in cells if c["cell_id"] not in keep | fresh], len(keep), stale, len(fresh)


def run_suite(suite: Suite, db: str | Path, executor=None, *, resume: bool = False, overwrite: bool = False,
              retry_errors: bool = False, same_code: bool = False, progress: bool = False,
              console=None, lease: float = LEASE_S) -> SweepResult:
    """Run every cell of ``suite`` not yet in ``db`` on ``executor``; each row is committed as it arrives."""
    executor = executor or SerialExecutor()
    owner, since = new_owner(), time.time()
    bar = _Progress(console, executor) if progress else None  # from the start: references can take minutes
    ok = False
    try:
        with Store.create(db) as store:
            store.configure_writer()
            cells = suite.cells()
            todo, skipped, stale, shared = plan_cells(cells, store, resume, overwrite, retry_errors, same_code)
            result = SweepResult(total=len(cells), skipped=skipped, stale=stale, shared=shared)
            if todo:
                _sweep(store, todo, executor, result, bar, owner, since, lease)
        ok = True
    finally:
        if bar is not None:
            bar.stop(keep=ok)  # a sweep refused or failed leaves its one-line error alone on the terminal
    return result


def _warm_kernels(todo: list[dict]) -> None:
    """Compile (or load) the metaheuristic planner's numba kernels in this process before workers start.

    Workers then load the on-disk cache instead of each compiling at once (and each printing the notice)."""
    from vulturenav.planners import make_planner
    from vulturenav.planners.metaheuristic.planner import MetaheuristicPlanner, warm_up

    for name in {c["planner_name"] for c in todo}:
        try:
            meta = isinstance(make_planner(name), MetaheuristicPlanner)
        except Exception:  # a planner from an import the worker does; its own errors are recorded per cell
            continue
        if meta:
            warm_up()
            return


def _sweep(store: Store, todo: list[dict], executor, result: SweepResult, bar, owner: str, since: float,
           lease: float) -> None:
    """Compute the missing references, record the scenarios, then claim and run the cells of ``todo``."""
    refs = _References(todo, store)
    tasks = refs.tasks(todo)
    beating = keep_alive(store.path, owner, lease)
    if getattr(executor, "name", "serial") != "serial":
        _warm_kernels(todo)
    try:
        with executor:
            if bar is not None:
                bar.started(executor, len(tasks), len(todo))
            for ref in executor.run(tasks, fn=reference_task):
                refs.cache[ref["map_key"]] = ref["length"]
                if ref["error"] is None:
                    store.put_reference(ref["map_key"], ref["length"])
                result.references += 1
                if bar is not None:
                    bar.reference_done()
            for c in {c["scenario_hash"]: c for c in todo}.values():
                per_seed = bool(refs.scenarios[c["scenario_hash"]].random_obstacles)
                store.add_scenario(c["scenario_hash"], c["scenario"], c["scenario_spec"],
                                   None if per_seed else refs.length(c))
            by_id = {c["cell_id"]: c for c in todo}

            def claimed():
                for c in todo:
                    if store.claim(c["cell_id"], owner, lease, since):
                        yield c
                    else:
                        result.shared += 1
                        if bar is not None:
                            bar.advance(None)

            for row in executor.run(claimed()):
                cell = by_id[row["cell_id"]]
                ref = refs.length(cell)
                ok = row["status"] == "ok" and ref and row["path_length"] is not None
                row["reference_length"] = ref
                row["path_ratio"] = row["path_length"] / ref if ok else None
                speed = cell["scenario_spec"]["robot"]["speed"]
                row["score"] = (navigation_score(row["success"], ref, speed, row["sim_time"])
                                if row["status"] == "ok" else None)
                row.update(groups=cell.get("groups") or [], sweep=owner)
                store.put(row)
                store.renew(owner, lease)
                result.ran += 1
                result.errors += row["status"] == "error"
                if bar is not None:
                    bar.advance(row)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        beating.set()
        store.release(owner)


class _Progress:
    """Rich progress bars (references, then episodes) with ETA and running counts of outcomes."""

    def __init__(self, console, executor):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
            TimeRemainingColumn

        self.counts: dict[str, int] = {}
        self.bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                            TextColumn("{task.fields[counts]}"), console=console, transient=False)
        self.refs = self.bar.add_task(f"starting {executor.name}", total=None, counts="")
        self.task = None
        self.bar.start()

    def started(self, executor, n_refs: int, n_cells: int) -> None:
        """The executor is up: show the reference and episode tasks."""
        self.bar.update(self.refs, description=f"references ×{executor.workers}", total=n_refs,
                        completed=0, counts="" if n_refs else "all cached")
        self.task = self.bar.add_task(f"{executor.name} ×{executor.workers}", total=n_cells, counts="")

    def reference_done(self) -> None:
        self.bar.update(self.refs, advance=1)

    def advance(self, row: dict | None) -> None:
        """One cell done (``None``: left to a concurrent sweep)."""
        key = "other sweep" if row is None else row["outcome"] if row["status"] == "ok" else "error"
        self.counts[key] = self.counts.get(key, 0) + 1
        text = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        self.bar.update(self.task, advance=1, counts=text)

    def stop(self, keep: bool = True) -> None:
        """Stop the display; ``keep=False`` erases it."""
        self.bar.live.transient = not keep
        self.bar.stop()
