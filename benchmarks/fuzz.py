"""Fuzz the scenario loader and `vulturenav run` with the seeded mutator of tests/fuzzing.py.

Writes N mutants to a temporary folder and hands them one at a time to a worker process, which
calls ``load_scenario`` on each (and, for every ``--cli-every``-th file, runs
``vulturenav run FILE --max-steps 5`` in process through typer's CliRunner). Prints the counts:
files loaded, refused in one line, tracebacks (anything else), hangs (a file that takes longer than
``--timeout`` seconds: the worker is killed and restarted) and the peak memory of the workers.
Target: 0 tracebacks, 0 hangs over 10 s, peak memory under 500 MB.

Usage: python benchmarks/fuzz.py [--count 10000] [--seed 0] [--cli-every 10] [--timeout 10]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import fuzzing  # noqa: E402 - tests/fuzzing.py, the one mutator


def _worker(conn) -> None:
    """Check the files sent on ``conn``: reply (outcome, problem, seconds, peak RSS in MB)."""
    from typer.testing import CliRunner

    from vulturenav.scenario import ScenarioError, load_scenario

    runner = CliRunner()
    while True:
        job = conn.recv()
        if job is None:
            return
        path, with_cli = job
        t0 = time.perf_counter()
        problem = fuzzing.check_load(path)
        outcome = "traceback" if problem else "refused"
        if not problem:
            try:
                load_scenario(path)
                outcome = "loaded"
            except ScenarioError:
                pass
        if with_cli and not problem:
            problem = fuzzing.check_cli(runner, path)
            outcome = "traceback (cli)" if problem else outcome
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: KB
        conn.send((outcome, problem, time.perf_counter() - t0, rss))


class _Pool:
    """One worker process, restarted when it hangs or dies."""

    def __init__(self):
        self.proc = None
        self.peak_mb = 0.0
        self._start()

    def _start(self) -> None:
        self.conn, child = mp.Pipe()
        self.proc = mp.get_context("fork").Process(target=_worker, args=(child,), daemon=True)
        self.proc.start()

    def run(self, path: str, with_cli: bool, timeout: float):
        """(outcome, problem, seconds) of one file; ('hang', ...) after ``timeout`` seconds."""
        self.conn.send((path, with_cli))
        if self.conn.poll(timeout):
            try:
                outcome, problem, seconds, rss = self.conn.recv()
            except EOFError:
                self._restart()
                return "crash", "the worker died (out of memory?)", timeout
            self.peak_mb = max(self.peak_mb, rss)
            return outcome, problem, seconds
        self._restart()
        return "hang", f"no answer in {timeout:g} s", timeout

    def _restart(self) -> None:
        self.proc.kill()
        self.proc.join()
        self._start()

    def close(self) -> None:
        self.conn.send(None)
        self.proc.join(5)


def main() -> None:
    """Run the fuzzer and print the counts."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cli-every", type=int, default=10, help="run the CLI on every N-th file (0: never)")
    ap.add_argument("--timeout", type=float, default=10.0)
    args = ap.parse_args()

    t_start = time.perf_counter()
    counts: dict[str, int] = {}
    examples: dict[str, list] = {}
    slowest: list[tuple[float, str]] = []
    pool = _Pool()
    with tempfile.TemporaryDirectory() as folder:
        for k, (name, text) in enumerate(fuzzing.mutants(args.count, args.seed)):
            path = Path(folder) / name
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
            with_cli = bool(args.cli_every) and k % args.cli_every == 0
            outcome, problem, seconds = pool.run(str(path), with_cli, args.timeout)
            counts[outcome] = counts.get(outcome, 0) + 1
            if problem:
                examples.setdefault(outcome, []).append((name, problem))
            slowest = sorted(slowest + [(seconds, name)])[-5:]
            path.unlink()
            if problem and outcome != "refused":
                print(f"[{k}] {outcome}: {name}: {problem.strip().splitlines()[-1][:200]}", file=sys.stderr, flush=True)
            if (k + 1) % 500 == 0:
                print(f"[{k + 1}] {counts}, peak {pool.peak_mb:.0f} MB", file=sys.stderr, flush=True)
    pool.close()
    elapsed = time.perf_counter() - t_start

    print(f"fuzz: {args.count} mutants (seed {args.seed}), CLI on every {args.cli_every}-th, "
          f"timeout {args.timeout:g} s, load average {os.getloadavg()[0]:.1f}, {elapsed:.0f} s")
    for outcome in ("loaded", "refused", "traceback", "traceback (cli)", "hang", "crash"):
        print(f"  {outcome:16s} {counts.get(outcome, 0):6d}")
    print(f"  peak memory of the worker: {pool.peak_mb:.0f} MB")
    print("  slowest files: " + ", ".join(f"{name} {s:.1f} s" for s, name in reversed(slowest)))
    for outcome, items in examples.items():
        for name, problem in items[:3]:
            print(f"\n--- {outcome}: {name}\n{problem}")
    bad = sum(counts.get(o, 0) for o in ("traceback", "traceback (cli)", "hang", "crash"))
    sys.exit(1 if bad or pool.peak_mb >= 500 else 0)


if __name__ == "__main__":
    main()
