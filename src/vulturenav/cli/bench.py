"""The benchmark commands (``bench``, ``report``, ``reproduce``): thin calls of :mod:`vulturenav.bench`."""

from __future__ import annotations

import contextlib
import errno
from collections.abc import Iterator
from pathlib import Path
from typing import List, Optional

import typer

from vulturenav.cli._common import MAX_STEPS_LIMIT, check_folder, console, fail, plain, reported, split_list


def bench_cmd(
    suite: str = typer.Option("paper", "--suite", help="A named suite (paper, families) or a suite YAML file."),
    seeds: Optional[int] = typer.Option(None, "--seeds", min=1, max=10_000, help="Run seeds 0..N-1 (default: the suite's; paper: 10)."),
    db: Path = typer.Option(Path("results.sqlite"), "--db", help="The SQLite result store (created if missing)."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", min=1, max=256, help="Local worker processes, 1 to 256 (default: all cores; 1 = serial)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Run on Dask: 'local' (a LocalCluster) or a scheduler address tcp://host:8786 (trusted networks only) or tls://host:8786."),
    resume: bool = typer.Option(False, "--resume", help="Skip the episodes already in the store."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Run again the episodes already in the store."),
    retry_errors: bool = typer.Option(False, "--retry-errors", help="With --resume: run again the episodes recorded as errors."),
    planner: List[str] = typer.Option([], "--planner", "-p", help="Only these planners of the suite (repeatable or comma-separated)."),
    scenario: List[str] = typer.Option([], "--scenario", help="Only these scenarios of the suite (repeatable or comma-separated)."),
    max_steps: Optional[int] = typer.Option(None, "--max-steps", min=1, max=MAX_STEPS_LIMIT,
                                            help=f"Override every scenario's step budget (1 to {MAX_STEPS_LIMIT:,})."),
    tls_ca: Optional[str] = typer.Option(None, "--tls-ca", help="With --dask tls://...: the CA certificate (PEM) that signed the cluster's."),
    tls_cert: Optional[str] = typer.Option(None, "--tls-cert", help="With --dask tls://...: this client's certificate (PEM)."),
    tls_key: Optional[str] = typer.Option(None, "--tls-key", help="With --dask tls://...: this client's private key (PEM)."),
) -> None:
    """Run a benchmark suite (planners × scenarios × seeds) into a resumable SQLite store."""
    from vulturenav.bench.executors import TLSFiles, make_executor
    from vulturenav.bench.runner import run_suite
    from vulturenav.bench.suite import load_suite, select

    with reported():
        if db.is_dir():
            fail(f"--db {db}: is a folder; give the store's file name")
    check_folder(db.parent, "--db")  # the store makes the missing folders
    with reported():
        s = select(load_suite(suite, seeds, max_steps), split_list(planner), split_list(scenario))
        executor = make_executor(workers, dask, TLSFiles(tls_ca, tls_cert, tls_key))
        result = run_suite(s, db, executor, resume=resume, overwrite=overwrite,
                           retry_errors=retry_errors, progress=True, console=console)
    _print_sweep(result, db, {c["cell_id"] for c in s.cells()})
    if result.interrupted:
        raise typer.Exit(130)


def _print_sweep(result, db: Path, cell_ids: set[str]) -> None:
    from vulturenav.bench.store import Store
    from vulturenav.bench.summary import summarize

    note = " (interrupted: rerun with --resume to finish)" if result.interrupted else ""
    if result.shared:
        note += f"; {result.shared} left to another sweep running on this store"
    if result.stale:
        note += f"; note: {result.stale} of the skipped episodes were run by another version of the code"
    console.print(f"{plain(db)}: ran {result.ran}, skipped {result.skipped} already recorded, "
                  f"{result.errors} errors, of {result.total} episodes{note}", highlight=False, soft_wrap=True)
    with reported(), Store.open(db) as store:
        rows = [r for r in store.rows() if r["cell_id"] in cell_ids]  # this suite's rows only
    if rows:
        _summary_table(summarize(rows))


def _summary_table(summary: list[dict]) -> None:
    from rich.table import Table

    from vulturenav.bench.report import fmt

    table = Table("scenario", "planner", "n", "reached", "collision", "length", "ratio", "ms/step", "errors",
                  box=None, caption="length, ratio: mean over episodes that reached the target")
    for r in summary:
        length = fmt(r["path_length_mean"], 2)
        table.add_row(plain(r["scenario"].removeprefix("paper-")), plain(r["planner"]), str(r["episodes"]), fmt(r["success_rate"], pct=True),
                      fmt(r["collision_rate"], pct=True), length, fmt(r["path_ratio_mean"]),
                      fmt(r["planner_ms_mean"], 2), str(r["errors"]))
    console.print(table)


def report_cmd(
    db: Path = typer.Argument(..., help="A result store written by `vulturenav bench`."),
    out: Path = typer.Option(Path("report"), "--out", "-o", help="Directory for the Markdown, CSV, JSON and figures."),
    baseline: Optional[str] = typer.Option(None, "--baseline", help="The planner compared with every other (Wilcoxon; default avoa, if present)."),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="Draw bar charts and path overlays."),
) -> None:
    """Summarise a result store per scenario × planner, with paired tests and figures."""
    from vulturenav.bench.report import write_report

    check_folder(out, "--out")
    with reported(), _writing_into(out):
        files = write_report(db, out, baseline=baseline, figures=figures)
    console.print(f"wrote {len(files)} files to {plain(out)}/ ({plain(', '.join(f.name for f in files[:4]))}, ...)",
                  highlight=False)


@contextlib.contextmanager
def _writing_into(out: Path) -> Iterator[None]:
    """A failed write of a file into the folder ``out`` (a full disk, a removed folder) as one line, exit 2;
    each file is whole or as it was (vulturenav.outputs)."""
    try:
        yield
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise  # reported() says it
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        fail(f"--out {out}: cannot write{where} ({exc.strerror or exc})")


def reproduce_cmd(
    seeds: Optional[int] = typer.Option(None, "--seeds", min=1, max=10_000, help="Seeds per scenario × planner (default: a budget that finishes in < 10 min on 2 cores)."),
    out: Path = typer.Option(Path("reproduction"), "--out", "-o", help="Directory for results.sqlite, REPRODUCTION.md and figures."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", min=1, max=256, help="Local worker processes, 1 to 256 (default: all cores)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Run on Dask: 'local' or tcp://host:8786."),
) -> None:
    """Run the seed paper's suite and write REPRODUCTION.md: our Tables 2-3 beside the published ones."""
    from vulturenav.bench.executors import make_executor
    from vulturenav.bench.reproduce import reproduce

    check_folder(out, "--out")
    with reported(), _writing_into(out):
        path = reproduce(out, seeds=seeds, executor=make_executor(workers, dask), console=console)
    console.print(f"wrote {plain(path)}", highlight=False)
