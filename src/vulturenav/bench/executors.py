"""Executors: run cells serially, in local processes, or on a Dask cluster; results come back to the caller.

Workers only compute: :func:`run_cell` returns a row (a dict), :func:`reference_task` a reference
length, and the parent process that iterates over ``executor.run(cells)`` is the only one that
writes to the result store. Every executor yields rows as episodes finish, in any order, keeping
only a bounded number in flight, and takes cells from its iterable only as a slot frees up (so a
sweep claims a cell in the store just before it is submitted).
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import math
import os
import platform
import signal
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Iterator

from vulturenav import __version__
from vulturenav.metrics import METRIC_NAMES

#: Row fields that describe the run (machine, timings, code), not the episode: left out when comparing runs.
TIMING_FIELDS = ("planner_ms_mean", "planner_ms_p95", "wall_time_s", "finished_at", "host", "worker", "code_hash",
                 "sweep", "recorded_at")


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """A hash of vulturenav's source and built-in scenarios: which code produced a row."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted([*root.rglob("*.py"), *root.rglob("*.yaml"), *root.rglob("*.json")]):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def run_cell(cell: dict) -> dict:
    """Run one episode of a cell and return its row; an exception becomes ``status='error'``."""
    from vulturenav.bench.suite import import_modules
    from vulturenav.metrics import episode_metrics
    from vulturenav.planners import make_planner
    from vulturenav.scenario import load_scenario
    from vulturenav.sim import simulate

    row = {k: cell[k] for k in ("cell_id", "suite", "scenario", "scenario_hash", "planner", "planner_name",
                                "config_hash", "seed", "max_steps")}
    row.update(config=cell["config"], version=__version__, code_hash=code_hash(), host=platform.node(), worker=os.getpid(),
               status="ok", error=None, **{m: None for m in METRIC_NAMES})
    try:
        import_modules(cell.get("imports") or ())
        scenario = load_scenario(cell["scenario_spec"])
        planner = make_planner(cell["planner_name"], cell["options"])
        episode = simulate(scenario, planner, cell["seed"], max_steps=cell["max_steps"], record_infos=False)
        row.update(episode_metrics(episode))
    except Exception as exc:  # a user's planner may raise anything: record it, go on
        last = traceback.extract_tb(exc.__traceback__)[-1:] or [None]
        where = f" (at {os.path.basename(last[0].filename)}:{last[0].lineno})" if last[0] else ""
        row.update(status="error", error=" ".join(f"{type(exc).__name__}: {exc}".split()) + where)
    row["finished_at"] = time.time()
    return row


def reference_task(task: dict) -> dict:
    """Compute one static map's reference length in a worker: ``{map_key, length}`` (None: unreachable or not
    computed, the map too large for the graph: no path ratio or score either way)."""
    from vulturenav.reference import reference_length
    from vulturenav.scenario import load_scenario

    try:
        length = reference_length(load_scenario(task["scenario_spec"]), task["seed"])
    except Exception as exc:  # a geometry failure must not stop the sweep: the episodes get no reference
        return {"map_key": task["map_key"], "length": None, "error": f"{type(exc).__name__}: {exc}"}
    return {"map_key": task["map_key"], "length": length if math.isfinite(length) else None, "error": None}


class ExecutorError(ValueError):
    """An executor cannot start (Dask missing, scheduler unreachable): one line."""


def _ignore_sigint() -> None:
    """Worker initializer: let the parent alone handle Ctrl-C, so it can close the store cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


_END = object()


class SerialExecutor:
    """Run cells one after the other in this process."""

    name = "serial"
    workers = 1

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def run(self, cells: Iterable[dict], fn: Callable[[dict], dict] = run_cell) -> Iterator[dict]:
        """Yield the row of each cell as it finishes."""
        for cell in cells:
            yield fn(cell)


class ProcessExecutor:
    """Run cells in a pool of local worker processes (spawned: safe with threads, portable)."""

    name = "processes"

    def __init__(self, workers: int | None = None, start_method: str = "spawn"):
        self.workers = int(workers or os.cpu_count() or 1)
        self.start_method = start_method
        self._pool = None

    def __enter__(self):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context(self.start_method),
                                         initializer=_ignore_sigint)
        return self

    def __exit__(self, *exc) -> None:
        self._pool.shutdown(wait=exc[0] is None, cancel_futures=True)

    def run(self, cells: Iterable[dict], fn: Callable[[dict], dict] = run_cell) -> Iterator[dict]:
        """Yield rows as episodes finish, with at most 2 × workers cells submitted at a time."""
        from concurrent.futures import FIRST_COMPLETED, wait

        todo, pending = iter(cells), set()
        more = True
        while more or pending:
            while more and len(pending) < 2 * self.workers:
                cell = next(todo, _END)
                more = cell is not _END
                if more:
                    pending.add(self._pool.submit(fn, cell))
            if not pending:
                break
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                yield fut.result()


@dataclass(frozen=True)
class TLSFiles:
    """Certificates for a ``tls://`` Dask scheduler: the CA that signed the cluster's, and this client's."""

    ca: str | None = None
    cert: str | None = None
    key: str | None = None

    def __bool__(self) -> bool:
        return any((self.ca, self.cert, self.key))

    def security(self):
        """A ``distributed.security.Security`` requiring encryption (missing files: dask's tls config)."""
        from distributed.security import Security

        for flag, value in (("--tls-ca", self.ca), ("--tls-cert", self.cert), ("--tls-key", self.key)):
            if value is not None and not Path(value).is_file():
                what = "not a regular file (a PEM file is needed)" if Path(value).exists() else "no such file"
                raise ExecutorError(f"{flag} {value}: {what}")
        if self.key and not self.cert:
            raise ExecutorError("--tls-key: needs --tls-cert (the client certificate it belongs to)")
        kw = {k: v for k, v in (("tls_ca_file", self.ca), ("tls_client_cert", self.cert),
                                ("tls_client_key", self.key)) if v}
        return Security(require_encryption=True, **kw)


def _check_port(address: str) -> None:
    """ExecutorError unless the port of a scheduler address (if it names one) is 1..65535: 'tcp://host:99999'
    waited the whole connection timeout before failing."""
    from urllib.parse import urlsplit

    try:
        port = urlsplit(address if "://" in address else f"tcp://{address}").port  # dask reads 'host:8786' as tcp
    except ValueError as exc:  # 'Port out of range 0-65535', "Port could not be cast to integer value as 'x'"
        raise ExecutorError(f"--dask {address}: not a scheduler address with a port from 1 to 65535 ({exc})") from None
    if port == 0:
        raise ExecutorError(f"--dask {address}: not a scheduler address with a port from 1 to 65535 (port 0)")


class DaskExecutor:
    """Run cells on Dask: ``'local'`` starts a LocalCluster, ``'tcp://host:8786'`` or ``'tls://...'`` joins one.

    ``tls`` (certificate files) or a ``tls://`` address makes the client speak TLS through
    ``distributed.security.Security``; without files, dask's ``distributed.comm.tls`` config applies.
    """

    name = "dask"

    def __init__(self, address: str = "local", workers: int | None = None, processes: bool = True,
                 timeout: float = 20.0, tls: TLSFiles | None = None):
        self.address, self.processes, self.timeout = address, processes, timeout
        self.workers = workers
        self.tls = tls or TLSFiles()
        self._client = self._cluster = None
        if self.tls and not str(address).startswith("tls://"):
            raise ExecutorError(f"--dask {address}: --tls-ca/--tls-cert/--tls-key need a tls:// scheduler address")
        if address != "local":
            _check_port(str(address))

    def __enter__(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ExecutorError("--dask: Dask is not installed: pip install 'vulturenav[dask]'") from None
        if self.address == "local":
            n = int(self.workers or os.cpu_count() or 1)
            self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=self.processes,
                                         dashboard_address=None)
            self._client = Client(self._cluster)
        else:
            kw = {"security": self.tls.security()} if self.address.startswith("tls://") else {}
            try:
                self._client = Client(self.address, timeout=self.timeout, **kw)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                raise ExecutorError(f"--dask {self.address}: cannot reach the scheduler ({' '.join(str(exc).split())})") from None
        self.workers = len(self._client.scheduler_info().get("workers", {})) or self.workers or 1
        return self

    def __exit__(self, *exc) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def run(self, cells: Iterable[dict], fn: Callable[[dict], dict] = run_cell) -> Iterator[dict]:
        """Yield rows as episodes finish, keeping about 2 × workers tasks on the cluster."""
        from distributed import as_completed

        todo = iter(cells)
        window = max(2, 2 * int(self.workers or 1))
        first = [self._client.submit(fn, c, pure=False) for c in itertools.islice(todo, window)]
        if not first:
            return
        queue = as_completed(first)
        for fut in queue:
            row = fut.result()
            fut.release()
            cell = next(todo, _END)
            if cell is not _END:
                queue.add(self._client.submit(fn, cell, pure=False))
            yield row


def make_executor(workers: int | None = None, dask: str | None = None, tls: TLSFiles | None = None):
    """Serial for ``workers=1``, Dask when ``dask`` is an address or 'local', else local processes."""
    if tls and not dask:
        raise ExecutorError("--tls-ca/--tls-cert/--tls-key: only with --dask tls://host:port")
    if dask:
        return DaskExecutor(dask, workers, tls=tls)
    if workers == 1:
        return SerialExecutor()
    return ProcessExecutor(workers)
