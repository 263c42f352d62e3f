"""Fuzz the scenario loader and `vulturenav run` with the seeded mutator of tests/fuzzing.py.

Writes N mutants to a temporary folder and hands them one at a time to a worker process, which
calls ``load_scenario`` on each (and, for every ``--cli-every``-th file, runs
``vulturenav run FILE --max-steps 5`` in process through typer's CliRunner). Prints the counts:
files loaded, refused in one line, tracebacks (anything else), hangs (a file that takes more than
``--timeout`` seconds of CPU, or leaves its worker silent for ``--wall-timeout`` seconds: then the
worker is killed and restarted) and the peak memory of the workers. CPU time, not wall time,
because the machine is shared: a busy neighbour must not turn a 3 s file into a "hang".
Target: 0 tracebacks, 0 hangs over 10 s, peak memory under 500 MB.

Usage: python benchmarks/fuzz.py [--count 10000] [--seed 0] [--cli-every 10] [--timeout 10] [--jobs 2]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import multiprocessing.connection as mp_connection
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import fuzzing


def _worker(conn) -> None:
    """Check the files sent on ``conn``: reply (outcome, problem, CPU seconds, peak RSS in MB)."""
    from typer.testing import CliRunner

    from vulturenav.scenario import ScenarioError, load_scenario

    runner = CliRunner()
    fuzzing.check_cli(runner, "paper-map1", max_steps=1)  # imports and compiles before the clock starts
    conn.send("ready")
    while True:
        job = conn.recv()
        if job is None:
            return
        path, with_cli = job
        t0 = time.process_time()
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
        conn.send((outcome, problem, time.process_time() - t0, rss))


class _Worker:
    """One worker process, restarted when it hangs or dies."""

    def __init__(self):
        self.proc = None
        self.job = None  # (name, path, sent at)
        self._start()

    def _start(self) -> None:
        self.conn, child = mp.Pipe()
        self.proc = mp.get_context("fork").Process(target=_worker, args=(child,), daemon=True)
        self.proc.start()
        if not self.conn.poll(300) or self.conn.recv() != "ready":
            raise RuntimeError("the fuzz worker did not start")

    def send(self, name: str, path: str, with_cli: bool) -> None:
        self.conn.send((path, with_cli))
        self.job = (name, path, time.perf_counter())

    def restart(self) -> None:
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
    ap.add_argument("--timeout", type=float, default=10.0, help="a file taking more CPU seconds is a hang")
    ap.add_argument("--wall-timeout", type=float, default=60.0, help="a worker silent this long is killed (a hang)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = ap.parse_args()

    t_start = time.perf_counter()
    counts: dict[str, int] = {}
    examples: dict[str, list] = {}
    slowest: list[tuple[float, str]] = []
    peak_mb = 0.0
    workers = [_Worker() for _ in range(args.jobs)]
    todo = enumerate(fuzzing.mutants(args.count, args.seed))
    done = 0

    def record(k: int, name: str, outcome: str, problem, seconds: float) -> None:
        nonlocal slowest, done
        if outcome in ("loaded", "refused") and seconds > args.timeout:
            outcome, problem = "hang", f"{seconds:.1f} s of CPU"
        counts[outcome] = counts.get(outcome, 0) + 1
        if problem:
            examples.setdefault(outcome, []).append((name, problem))
            print(f"{outcome}: {name}: {problem.strip().splitlines()[-1][:200]}", file=sys.stderr, flush=True)
        slowest = sorted(slowest + [(seconds, name)])[-5:]
        done += 1
        if done % 500 == 0:
            print(f"[{done}] {counts}, peak {peak_mb:.0f} MB", file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory() as folder:
        def feed(w: _Worker) -> bool:
            item = next(todo, None)
            if item is None:
                return False
            k, (name, text) = item
            path = Path(folder) / name
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
            w.send(name, str(path), bool(args.cli_every) and k % args.cli_every == 0)
            return True

        busy = [w for w in workers if feed(w)]
        while busy:
            ready = mp_connection.wait([w.conn for w in busy], timeout=1.0)
            for w in list(busy):
                name, path, sent = w.job
                if w.conn in ready:
                    try:
                        outcome, problem, seconds, rss = w.conn.recv()
                        peak_mb = max(peak_mb, rss)
                    except EOFError:
                        w.restart()
                        outcome, problem, seconds = "crash", "the worker died (out of memory?)", 0.0
                elif time.perf_counter() - sent > args.wall_timeout:
                    w.restart()
                    outcome, problem, seconds = "hang", f"no answer in {args.wall_timeout:g} s", args.wall_timeout
                else:
                    continue
                Path(path).unlink()
                record(0, name, outcome, problem, seconds)
                if not feed(w):
                    busy.remove(w)
    for w in workers:
        w.close()
    elapsed = time.perf_counter() - t_start

    print(f"fuzz: {args.count} mutants (seed {args.seed}), CLI on every {args.cli_every}-th, {args.jobs} workers, "
          f"hang = over {args.timeout:g} CPU s or {args.wall_timeout:g} s silent, "
          f"load average {os.getloadavg()[0]:.1f}, {elapsed:.0f} s")
    for outcome in ("loaded", "refused", "traceback", "traceback (cli)", "hang", "crash"):
        print(f"  {outcome:16s} {counts.get(outcome, 0):6d}")
    print(f"  peak memory of a worker: {peak_mb:.0f} MB")
    print("  slowest files: " + ", ".join(f"{name} {s:.1f} s" for s, name in reversed(slowest)))
    for outcome, items in examples.items():
        for name, problem in items[:3]:
            print(f"\n--- {outcome}: {name}\n{problem}")
    bad = sum(counts.get(o, 0) for o in ("traceback", "traceback (cli)", "hang", "crash"))
    sys.exit(1 if bad or peak_mb >= 500 else 0)


if __name__ == "__main__":
    main()
