"""The result store under hostile files, concurrent sweeps sharing one store, and safe report outputs."""

import os
import platform
import re
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vulturenav.bench.report import write_report
from vulturenav.bench.runner import run_suite
from vulturenav.bench.store import Store, StoreError
from vulturenav.bench.suite import make_suite
from vulturenav.cli import app

runner = CliRunner()
SRC = str(Path(__file__).resolve().parents[1] / "src")


def fake_row(i: int, **kw) -> dict:
    """A minimal episode row (no simulation needed to exercise the store)."""
    return {"cell_id": f"c{i}", "scenario": "s", "planner": "p", "seed": i, "status": "ok", "config": {"x": i}, **kw}


def small_store(path: Path, n: int = 3) -> Path:
    with Store.create(path) as store:
        for i in range(n):
            store.put(fake_row(i))
    return path


def assert_one_line_exit_2(tmp_path, db: Path, match: str) -> None:
    """``report`` and ``bench`` on ``db``: exit status 2, one line naming the file and the problem, no traceback."""
    suite = tmp_path / "one.yaml"
    suite.write_text("scenarios: [paper-map1]\nplanners: [straight]\nseeds: 1\nmax_steps: 3\n")
    for args in (["report", str(db), "--out", str(tmp_path / "o")],
                 ["bench", "--suite", str(suite), "--db", str(db), "-j", "1", "--resume"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, res.output
        assert "Traceback" not in res.output and not isinstance(res.exception, (KeyError, ValueError, TypeError))
        text = " ".join(res.output.split())
        assert str(db.name) in text and re.search(match, text), text


def test_a_corrupt_page_is_one_line(tmp_path):
    db = tmp_path / "corrupt.sqlite"
    with Store.create(db) as store:
        for i in range(300):
            store.put(fake_row(i, error="x" * 200))
    data = bytearray(db.read_bytes())
    data[len(data) // 2:] = b"\xab" * (len(data) - len(data) // 2)  # the header and schema survive
    db.write_bytes(bytes(data))
    with pytest.raises(StoreError, match="malformed"):
        Store.open(db).rows()
    assert_one_line_exit_2(tmp_path, db, "malformed")


@pytest.mark.parametrize("sql, reads, match", [
    ("UPDATE meta SET value = 'abc' WHERE key = 'schema_version'", False, "schema 'abc'"),
    ("ALTER TABLE episodes ADD COLUMN smuggled TEXT", False, "unknown column 'smuggled'"),
    ("UPDATE episodes SET config = '{not json' WHERE cell_id = 'c1'", True, "episode 'c1': config is not valid JSON"),
    # a RecursionError traceback from json.loads, and TypeErrors from the report's grouping:
    ("UPDATE episodes SET groups = '" + "[" * 100_000 + "]" * 100_000 + "' WHERE cell_id = 'c1'", True,
     "episode 'c1': groups is JSON nested too deeply"),
    ("UPDATE episodes SET groups = '5' WHERE cell_id = 'c1'", True, "episode 'c1': groups is not a list of names"),
    ("UPDATE episodes SET groups = '[[1]]' WHERE cell_id = 'c1'", True, "episode 'c1': groups is not a list of names"),
    ("UPDATE episodes SET config = '[1]' WHERE cell_id = 'c1'", True, "episode 'c1': config is not a JSON object"),
], ids=["schema-abc", "other-columns", "config-not-json", "groups-deep", "groups-int", "groups-lists", "config-list"])
def test_a_tampered_store_is_one_line(tmp_path, sql, reads, match):
    db = small_store(tmp_path / "tampered.sqlite")
    with sqlite3.connect(db) as con:
        con.execute(sql)
    with pytest.raises(StoreError, match=match):
        Store.open(db).rows() if reads else Store.open(db)
    assert_one_line_exit_2(tmp_path, db, match)


def test_an_older_store_gains_the_new_columns_and_tables(tmp_path):
    db = small_store(tmp_path / "old.sqlite")
    with sqlite3.connect(db) as con:
        con.execute("ALTER TABLE episodes DROP COLUMN score")
        con.execute("DROP TABLE claims")
        con.execute("DROP TABLE refs")
    with Store.open(db) as store:
        assert len(store.rows()) == 3 and store.rows()[0]["score"] is None and store.references() == {}


# ------------------------------------------------------------------------------------------- claims
def test_claims_are_exclusive_until_the_lease_expires_or_the_owner_dies(tmp_path):
    db = tmp_path / "claims.sqlite"
    since = time.time()
    with Store.create(db) as store:
        other = "elsewhere.example:123:abcd"  # another host: only its lease can free its claims
        assert store.claim("a", other, lease=100, since=since)
        assert not store.claim("a", "me:1:x", lease=100, since=since)
        assert store.claim("b", other, lease=-1, since=since)  # expired at once
        assert store.claim("b", "me:1:x", lease=100, since=since)
        dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                              text=True).stdout.strip()
        assert store.claim("c", f"{platform.node()}:{dead}:dead", lease=100, since=since)
        assert store.claim("c", "me:1:x", lease=100, since=since)  # its process is gone: taken over
        store.put(fake_row(9, cell_id="d", sweep=other))  # recorded by another sweep after we started
        assert not store.claim("d", "me:1:x", lease=100, since=since)
        store.release(other)
        assert store.live_sweeps() == {"me:1:x"}


def test_a_running_sweep_keeps_its_claims_beyond_the_lease(tmp_path):
    from vulturenav.bench.store import keep_alive

    db = tmp_path / "beat.sqlite"
    since = time.time()
    with Store.create(db) as store:
        assert store.claim("a", "remote.example:1:long", lease=0.4, since=since)
        beating = keep_alive(db, "remote.example:1:long", lease=0.4)
        time.sleep(1.0)  # 2.5 leases: an episode longer than the lease
        assert not store.claim("a", "me:1:x", lease=10, since=since)
        beating.set()
        time.sleep(0.6)  # its sweep died: the lease runs out
        assert store.claim("a", "me:1:x", lease=10, since=since)


GATED = '''
import os, time
from vulturenav.planners import register
from vulturenav.planners.straight import StraightPlanner

@register("test-gated")
class Gated(StraightPlanner):
    """straight, but waits for a file before its first step (so two sweeps surely overlap)."""
    name = "test-gated"
    def plan(self, observation):
        while not os.path.exists(os.environ["VN_TEST_GO"]):
            time.sleep(0.01)
        time.sleep(0.002)
        return super().plan(observation)
'''


def test_two_concurrent_sweeps_share_the_cells_and_run_none_twice(tmp_path):
    (tmp_path / "gated_plugin.py").write_text(GATED)
    suite = tmp_path / "suite.yaml"
    suite.write_text(textwrap.dedent("""\
        name: shared
        scenarios: [paper-map1, paper-map3]
        planners: [test-gated]
        seeds: 6
        max_steps: 20
        imports: [gated_plugin]
    """))
    go = tmp_path / "go"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), SRC]), "VN_TEST_GO": str(go)}
    db = tmp_path / "shared.sqlite"
    # no store yet: both processes create it at once (the tables are made in one transaction, once)
    cmd = [sys.executable, "-m", "vulturenav", "bench", "--suite", str(suite), "--db", str(db), "-j", "1"]
    procs = [subprocess.Popen(c, env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for c in (cmd, cmd + ["--resume"])]  # one without --resume, one with
    deadline = time.monotonic() + 120
    owners = 0
    while owners < 2 and time.monotonic() < deadline and all(p.poll() is None for p in procs):
        time.sleep(0.05)
        if db.exists():
            try:
                with sqlite3.connect(db, timeout=10) as con:
                    owners = con.execute("SELECT COUNT(DISTINCT owner) FROM claims").fetchone()[0]
            except sqlite3.OperationalError:  # being created
                pass
    go.write_text("go")
    outs = [p.communicate(timeout=120) for p in procs]
    assert owners == 2, outs
    assert all(p.returncode == 0 for p in procs), outs
    ran = [int(re.search(r"ran (\d+)", " ".join(o.split())).group(1)) for o, _ in outs]
    with Store.open(db) as store:
        rows = store.rows()
        assert store.con.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0
    assert len(rows) == 12 and len({r["cell_id"] for r in rows}) == 12
    assert sum(ran) == 12 and min(ran) >= 1, ran  # every cell once, shared between the two
    assert len({r["sweep"] for r in rows}) == 2


# ------------------------------------------------------------------------------------------- references
def test_references_are_computed_once_per_static_map_and_cached(tmp_path, monkeypatch):
    from vulturenav.bench import runner as runner_mod

    db = tmp_path / "refs.sqlite"
    suite = make_suite("r", ["paper-map3", "paper-dynamic-obstacles"], ["straight"], 3, max_steps=5)
    first = run_suite(suite, db)
    assert first.references == 1  # one static map; the dynamic scenario has none
    with Store.open(db) as store:
        (key, length), = store.references().items()
        assert length == pytest.approx(66.37, abs=0.01)
    calls = []
    monkeypatch.setattr(runner_mod, "reference_task", lambda t: calls.append(t) or {})
    again = run_suite(suite, db, overwrite=True)
    assert again.references == 0 and calls == [] and again.ran == 6
    rows = Store.open(db).rows()
    assert all(r["reference_length"] == pytest.approx(length) for r in rows if r["scenario"] == "paper-map3")


def test_progress_is_shown_before_the_references(tmp_path, monkeypatch):
    from io import StringIO

    from rich.console import Console

    from vulturenav.bench import runner as runner_mod
    from vulturenav.bench.executors import SerialExecutor

    bars, seen = [], []

    class Recorded(runner_mod._Progress):
        def __init__(self, *a, **kw):
            super().__init__(*a, **kw)
            bars.append(self)

    class Watching(SerialExecutor):
        def run(self, cells, fn=None):
            seen.append([(t.description, t.total) for t in bars[0].bar.tasks] if bars else None)
            return super().run(cells, fn) if fn else super().run(cells)

    monkeypatch.setattr(runner_mod, "_Progress", Recorded)
    console = Console(file=StringIO(), force_terminal=False, width=120)
    suite = make_suite("p", ["paper-map3"], ["straight"], 1, max_steps=3)
    run_suite(suite, tmp_path / "p.sqlite", Watching(), progress=True, console=console)
    assert seen[0] == [("references ×1", 1), ("serial ×1", 1)]  # both bars up before the first reference


# ------------------------------------------------------------------------------------------- hostile names
HOSTILE = ("x/../../escaped_by_name", "<img src=x onerror=alert(1)>", "a$b$ \\frac{", "</script><script>alert(2)</script>")


def test_hostile_scenario_and_planner_names_stay_inside_out_and_inert(tmp_path):
    from vulturenav.scenario import load_scenario, scenario_to_dict

    base = scenario_to_dict(load_scenario("paper-map3"))
    specs = [{**base, "name": n, "description": "<img src=y onerror=alert(3)>"} for n in HOSTILE]
    planners = [{"name": "straight", "label": "<svg onload=alert(4)>"}]
    db = tmp_path / "<img src=z onerror=alert(5)>.sqlite"  # the store's name heads summary.md
    run_suite(make_suite("hostile", specs, planners, 1, max_steps=5), db)
    out = tmp_path / "deep" / "out"
    files = write_report(db, out, baseline="<svg onload=alert(4)>")  # rows carry the label, so it names the baseline
    assert all(f.resolve().is_relative_to(out.resolve()) for f in files)
    written = {p.resolve() for p in tmp_path.rglob("*")}
    assert not any("escaped_by_name" in p.name for p in written if not p.is_relative_to(out.resolve()))
    assert len([f for f in out.iterdir() if f.name.startswith("paths_")]) == len(HOSTILE)
    page = (out / "report.html").read_text()
    for live in ("<img src=x", "<svg onload", "<script>alert", "onerror=alert(1)>"):
        assert live not in page
    assert page.count("<script>") == 1  # the page's own sorting script only
    summary = (out / "summary.md").read_text()
    assert "<img src=x" not in summary and "<svg" not in summary and "<img src=z" not in summary


def test_safe_stems():
    from vulturenav.bench.figures import safe_stem

    assert safe_stem("paper-map2") == "paper-map2"
    stems = {safe_stem(n) for n in HOSTILE} | {safe_stem("x-..-..-escaped_by_name")}
    assert len(stems) == len(HOSTILE) + 1
    assert all(re.fullmatch(r"[A-Za-z0-9._-]+", s) and "/" not in s and not s.startswith(".") for s in stems)


# ------------------------------------------------------------------------------------------- Dask TLS
def test_dask_over_tls_with_self_signed_certificates(tmp_path):
    pytest.importorskip("cryptography")
    from distributed import LocalCluster
    from distributed.security import Security

    from vulturenav.bench.executors import DaskExecutor, ExecutorError, TLSFiles

    sec = Security.temporary()  # a self-signed CA and certificate, made in memory
    for name, pem in (("ca", sec.tls_ca_file), ("cert", sec.tls_client_cert), ("key", sec.tls_client_key)):
        (tmp_path / f"{name}.pem").write_text(pem)
    tls = TLSFiles(str(tmp_path / "ca.pem"), str(tmp_path / "cert.pem"), str(tmp_path / "key.pem"))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://", security=sec,
                      dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://")
        suite = make_suite("tls", ["paper-map3"], ["straight"], 2, max_steps=5)
        res = run_suite(suite, tmp_path / "tls.sqlite", DaskExecutor(address, tls=tls, timeout=10))
        assert res.ran == 2
        with pytest.raises(ExecutorError, match="cannot reach the scheduler"):  # plain tcp is refused
            run_suite(suite, tmp_path / "tcp.sqlite", DaskExecutor(address.replace("tls://", "tcp://"), timeout=2))
    with pytest.raises(ExecutorError, match="need a tls:// scheduler"):
        DaskExecutor("tcp://127.0.0.1:8786", tls=tls)
    with pytest.raises(ExecutorError, match="--tls-ca .*: no such file"):
        DaskExecutor("tls://127.0.0.1:1", tls=TLSFiles(str(tmp_path / "nope.pem"))).__enter__()
    with pytest.raises(ExecutorError, match="--tls-ca /dev/zero: not a regular file"):  # was 'no such file'
        DaskExecutor("tls://127.0.0.1:1", tls=TLSFiles("/dev/zero")).__enter__()
    res = runner.invoke(app, ["bench", "--suite", "paper", "--db", str(tmp_path / "x.sqlite"), "--tls-ca",
                              str(tmp_path / "ca.pem")])
    assert res.exit_code == 2 and "only with --dask tls://" in res.output


@pytest.mark.parametrize("update, needle", [
    ("steps = 'abc'", r"steps = 'abc' is not what this column holds"),
    ("seed = 'x'", r"seed = 'x' is not what this column holds"),
    ("status = 'weird'", r"status = 'weird' is not what this column holds"),
    ("path_length = 'zz'", r"path_length = 'zz'"),
])
def test_foreign_values_in_a_row_are_one_line(tmp_path, update, needle):
    db = small_store(tmp_path / "foreign.sqlite")
    con = sqlite3.connect(db)
    con.execute(f"UPDATE episodes SET {update} WHERE cell_id = 'c1'")
    con.commit()
    con.close()
    assert_one_line_exit_2(tmp_path, db, needle)
