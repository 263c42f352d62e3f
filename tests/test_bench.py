"""Benchmark sweeps: suites, the result store, resuming, executors agreeing, errors, reports."""

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import pytest
from typer.testing import CliRunner

from vulturenav.bench.executors import TIMING_FIELDS, DaskExecutor, ProcessExecutor, SerialExecutor
from vulturenav.bench.report import ReportError, write_report
from vulturenav.bench.runner import SweepError, run_suite
from vulturenav.bench.store import Store, StoreError
from vulturenav.bench.suite import SuiteError, load_suite, make_suite, paper_suite
from vulturenav.cli import app
from vulturenav.core import Command
from vulturenav.planners import Planner, register

runner = CliRunner()


@register("test-broken")
class Broken(Planner):
    """Raises on the third step (a user's buggy planner)."""

    name = "test-broken"

    def plan(self, observation):
        if observation.step >= 2:
            raise RuntimeError("boom at step 2")
        return Command(heading=0.0)


def tiny_suite(**kw):
    """2 scenarios × 2 cheap planners × 2 seeds, short episodes."""
    kw.setdefault("max_steps", 120)
    return make_suite("tiny", ["paper-map3", "paper-dynamic-obstacles"], ["straight", "apf"], 2, **kw)


def comparable(rows):
    """Rows without the fields that measure the machine (timings, host, pid)."""
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]


def table(db):
    with Store.open(db) as store:
        return comparable(store.rows())


def test_suite_cells_are_keyed_by_scenario_config_and_seed():
    cells = tiny_suite().cells()
    assert len(cells) == 8 and len({c["cell_id"] for c in cells}) == 8
    again = tiny_suite().cells()
    assert [c["cell_id"] for c in cells] == [c["cell_id"] for c in again]
    other = make_suite("x", ["paper-map3"], [{"name": "apf", "options": {}, "label": "apf"}], [0], max_steps=120)
    assert other.cells()[0]["cell_id"] in {c["cell_id"] for c in cells}  # same episode, same key


def test_paper_suite_has_seven_scenarios_and_ten_planners():
    s = paper_suite(1)
    assert len(s.scenarios) == 7 and len(s.planners) == 10 and len(s) == 70


def test_suite_file_and_its_errors(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: mine\nscenarios: [paper-map3]\nplanners: [straight, {name: apf, label: apf2}]\nseeds: [3, 5]\n")
    s = load_suite(f)
    assert s.name == "mine" and s.seeds == (3, 5) and [p.label for p in s.planners] == ["straight", "apf2"]
    f.write_text("scenarios: [paper-map3]\nplanners: [straight]\nseed: 3\n")
    with pytest.raises(SuiteError, match="unknown key 'seed'"):
        load_suite(f)
    f.write_text("scenarios: [paper-map3]\nplanners: [nosuch]\n")
    with pytest.raises(SuiteError, match="unknown planner 'nosuch'"):
        load_suite(f).cells()
    with pytest.raises(SuiteError, match="same configuration"):
        make_suite("x", ["paper-map1"], ["straight", {"name": "straight", "label": "s2"}], 1).cells()
    with pytest.raises(SuiteError, match="two scenarios are named"):
        make_suite("x", ["paper-map1", "paper-map1"], ["straight"], 1)


def test_serial_sweep_records_every_metric_and_resumes(tmp_path):
    db = tmp_path / "r.sqlite"
    res = run_suite(tiny_suite(), db)
    assert (res.ran, res.skipped, res.errors) == (8, 0, 0)
    with Store.open(db) as store:
        rows = store.rows()
        mode = store.con.execute("PRAGMA journal_mode").fetchone()[0]
    assert mode == "wal" and len(rows) == 8
    r = next(r for r in rows if r["scenario"] == "paper-map3")
    assert r["status"] == "ok" and r["version"] and len(r["config_hash"]) == 16 and r["config"]["planner"] == r["planner"]
    assert r["reference_length"] > 63 and r["path_ratio"] == pytest.approx(r["path_length"] / r["reference_length"])
    dyn = next(r for r in rows if r["scenario"] == "paper-dynamic-obstacles")
    assert dyn["path_ratio"] is None  # not a static scenario
    with pytest.raises(SweepError, match="--resume"):
        run_suite(tiny_suite(), db)
    again = run_suite(tiny_suite(), db, resume=True)
    assert (again.ran, again.skipped) == (0, 8)


def test_a_failing_episode_is_recorded_and_the_sweep_goes_on(tmp_path):
    db = tmp_path / "e.sqlite"
    suite = make_suite("err", ["paper-map3"], ["test-broken", "straight"], 2, max_steps=50)
    res = run_suite(suite, db)
    assert res.ran == 4 and res.errors == 2
    rows = Store.open(db).rows()
    bad = [r for r in rows if r["planner"] == "test-broken"]
    assert all(r["status"] == "error" and "RuntimeError: boom at step 2" in r["error"] for r in bad)
    assert all(r["status"] == "ok" for r in rows if r["planner"] == "straight")
    out = write_report(db, tmp_path / "rep", baseline="straight", figures=False)
    assert "boom" in out[0].read_text()


def test_executors_give_identical_rows(tmp_path):
    suite = tiny_suite()
    run_suite(suite, tmp_path / "serial.sqlite", SerialExecutor())
    run_suite(suite, tmp_path / "procs.sqlite", ProcessExecutor(2))
    run_suite(suite, tmp_path / "dask.sqlite", DaskExecutor("local", workers=2, processes=False))
    serial = table(tmp_path / "serial.sqlite")
    assert len(serial) == 8
    assert table(tmp_path / "procs.sqlite") == serial
    assert table(tmp_path / "dask.sqlite") == serial


PLUGIN = '''
import time
from vulturenav.core import Command
from vulturenav.planners import register
from vulturenav.planners.straight import StraightPlanner as Straight

@register("test-sleepy")
class Sleepy(Straight):
    """straight, slowly (so that a sweep can be killed in the middle)."""
    name = "test-sleepy"
    def plan(self, observation):
        time.sleep(0.004)
        return super().plan(observation)
'''


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["SIGKILL", "SIGINT"])
def test_resume_after_a_kill_gives_the_same_table(tmp_path, sig):
    (tmp_path / "sleepy_plugin.py").write_text(PLUGIN)
    suite_file = tmp_path / "suite.yaml"
    suite_file.write_text(textwrap.dedent("""\
        name: killme
        scenarios: [paper-map1, paper-map3]
        planners: [test-sleepy, straight]
        seeds: 3
        max_steps: 60
        imports: [sleepy_plugin]
    """))
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    db = tmp_path / "killed.sqlite"
    cmd = [sys.executable, "-m", "vulturenav", "bench", "--suite", str(suite_file), "--db", str(db), "-j", "1"]
    proc = subprocess.Popen(cmd, env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    n, deadline = 0, time.monotonic() + 120
    while n < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
        if db.exists():
            try:
                with sqlite3.connect(db) as con:
                    n = con.execute("SELECT COUNT(*) FROM episodes").fetchone()[0]
            except sqlite3.OperationalError:
                pass
    assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
    proc.send_signal(sig)
    code = proc.wait()
    assert code == (-signal.SIGKILL if sig == signal.SIGKILL else 130), proc.stderr.read().decode()[-2000:]
    with Store.open(db) as store:
        assert 3 <= store.count() < 12
        assert store.con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    done = subprocess.run(cmd + ["--resume"], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    fresh = tmp_path / "fresh.sqlite"
    sys.path.insert(0, str(tmp_path))
    try:
        run_suite(load_suite(suite_file), fresh)
    finally:
        sys.path.remove(str(tmp_path))
    assert table(db) == table(fresh) and len(table(fresh)) == 12


def test_foreign_and_corrupt_files_get_a_clear_error(tmp_path):
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not a database at all" * 100)
    with pytest.raises(StoreError, match="not a SQLite database"):
        Store.open(junk)
    foreign = tmp_path / "foreign.sqlite"
    with sqlite3.connect(foreign) as con:
        con.execute("CREATE TABLE people (name TEXT)")
    with pytest.raises(StoreError, match="not a vulturenav result store"):
        Store.create(foreign)
    for path in (junk, foreign):
        res = runner.invoke(app, ["report", str(path), "--out", str(tmp_path / "o")])
        assert res.exit_code == 2 and "error" in res.output
        res = runner.invoke(app, ["bench", "--suite", "paper", "--seeds", "1", "--db", str(path), "-j", "1",
                                  "-p", "apf", "--scenario", "paper-map1", "--max-steps", "5"])
        assert res.exit_code == 2, res.output


def test_report_on_an_empty_store_says_so(tmp_path):
    db = tmp_path / "empty.sqlite"
    Store.create(db).close()
    with pytest.raises(ReportError, match="no episodes recorded"):
        write_report(db, tmp_path / "out")
    res = runner.invoke(app, ["report", str(db), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and "no episodes recorded" in res.output


def test_bench_and_report_commands(tmp_path):
    db = tmp_path / "cli.sqlite"
    args = ["bench", "--suite", "paper", "--seeds", "2", "--db", str(db), "-j", "1", "-p", "apf,tangentbug",
            "--scenario", "paper-map1", "--scenario", "paper-map2", "--max-steps", "150"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "ran 8" in res.output and "apf" in res.output
    res = runner.invoke(app, args + ["--resume"])
    assert res.exit_code == 0 and "skipped 8" in res.output
    out = tmp_path / "report"
    res = runner.invoke(app, ["report", str(db), "--out", str(out), "--baseline", "apf"])
    assert res.exit_code == 0, res.output
    for name in ("summary.md", "summary.csv", "summary.json", "paired.csv", "report.html", "bars_success_rate.png",
                 "paths_paper-map2.png"):
        assert (out / name).is_file(), name
    assert "Wilcoxon" in (out / "summary.md").read_text()


def test_rows_record_the_code_and_reproduce_reruns_other_code(tmp_path, monkeypatch):
    from vulturenav.bench import executors

    db = tmp_path / "c.sqlite"
    suite = make_suite("c", ["paper-map3"], ["straight"], 2, max_steps=30)
    run_suite(suite, db)
    assert {r["code_hash"] for r in Store.open(db).rows()} == {executors.code_hash()}
    monkeypatch.setattr(executors, "code_hash", lambda: "another-version")
    kept = run_suite(suite, db, resume=True)
    assert (kept.ran, kept.skipped, kept.stale) == (0, 2, 2)
    redone = run_suite(suite, db, resume=True, same_code=True)
    assert (redone.ran, redone.stale) == (2, 0)
    assert {r["code_hash"] for r in Store.open(db).rows()} == {"another-version"}


def test_random_static_circles_get_a_reference_per_seed(tmp_path):
    from vulturenav.reference import reference_length
    from vulturenav.scenario import load_scenario

    spec = load_scenario("paper-map1").model_dump(mode="json", by_alias=True)
    spec.update(name="scatter", world={**spec["world"], "bounds": [-5, -5, 30, 30]}, target={"position": [25, 25]},
                obstacles=[{"type": "random_circles", "count": 12, "radius": [0.5, 1.5], "region": [2, 2, 23, 23]}])
    suite = make_suite("rand", [spec], ["straight"], 3, max_steps=5)
    run_suite(suite, tmp_path / "rand.sqlite")
    rows = Store.open(tmp_path / "rand.sqlite").rows()
    scen = load_scenario(spec)
    assert [r["reference_length"] for r in rows] == [pytest.approx(reference_length(scen, s)) for s in (0, 1, 2)]
    assert len({round(r["reference_length"], 6) for r in rows}) > 1


def test_an_unreachable_dask_scheduler_is_one_clear_error(tmp_path):
    from vulturenav.bench.executors import ExecutorError

    with pytest.raises(ExecutorError, match="cannot reach the scheduler"):
        run_suite(tiny_suite(), tmp_path / "d.sqlite", DaskExecutor("tcp://127.0.0.1:1", timeout=1))


def test_a_dask_address_with_a_bad_port_is_refused_at_once():
    """'tcp://host:99999' waited the 20 s connection timeout, then said it could not reach the scheduler."""
    from vulturenav.bench.executors import ExecutorError

    for address in ("tcp://host:99999", "tls://[::1]:70000", "host:0", "tcp://host:x"):
        with pytest.raises(ExecutorError, match=r"^--dask .*: not a scheduler address with a port from 1 to 65535"):
            DaskExecutor(address)
    DaskExecutor("tcp://host:8786"), DaskExecutor("host:8786"), DaskExecutor("local")  # not connected yet


# ------------------------------------------------------------------------------------------- folders, groups, score
def _scene(tmp_path, rel: str, name: str, tags=()) -> None:
    import json

    from vulturenav.scenario import dump_scenario, load_scenario, scenario_to_dict

    scen = load_scenario("paper-map3").model_copy(update={"name": name, "tags": tuple(tags)})
    path = tmp_path / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(scenario_to_dict(scen)) if path.suffix == ".json" else dump_scenario(scen))


def test_a_folder_of_scenes_skips_hidden_files_such_as_a_killed_writers_temporary_file(tmp_path):
    _scene(tmp_path, "scenes/a.yaml", "a")
    (tmp_path / "scenes" / ".a.yaml.k3j2x9.yaml").write_text("")  # vulturenav.outputs' temporary file, left by a kill -9
    _scene(tmp_path, "scenes/.b.yaml", "b")  # hidden: as a glob's '*' skips it
    suite = tmp_path / "s.yaml"
    suite.write_text("scenarios: [scenes]\nplanners: [straight]\nseeds: 1\n")
    assert [s.name for s in load_suite(suite).scenarios] == ["a"]


def test_suites_accept_folders_and_globs_relative_to_the_file(tmp_path):
    _scene(tmp_path, "scenes/b.yaml", "b", ["dense"])
    _scene(tmp_path, "scenes/a.yaml", "a", ["open"])
    _scene(tmp_path, "scenes/c.json", "c")
    (tmp_path / "scenes" / "notes.txt").write_text("not a scene")
    suite = tmp_path / "s.yaml"
    for entry, names in (("scenes", "abc"), ("scenes/", "abc"), ('"scenes/*.yaml"', "ab"), ('"scenes/[bc].*"', "bc")):
        suite.write_text(f"scenarios: [{entry}]\nplanners: [straight]\nseeds: 1\n")
        assert "".join(s.name for s in load_suite(suite).scenarios) == names, entry
    for entry, message in (("nosuch/", "'nosuch/': no such built-in scenario, file or folder"),
                           ('"scenes/*.yml"', "'scenes/\\*.yml' matches no file"),
                           ("empty", "the folder 'empty' has no .yaml")):
        (tmp_path / "empty").mkdir(exist_ok=True)
        suite.write_text(f"scenarios: [{entry}]\nplanners: [straight]\n")
        with pytest.raises(SuiteError, match=message):
            load_suite(suite)
    suite.write_text("scenarios: [scenes]\nplanners: [straight]\nseeds: 1\ngroup_by: folder\n")
    assert {tuple(c["groups"]) for c in load_suite(suite).cells()} == {("scenes",)}
    suite.write_text("scenarios: [scenes]\nplanners: [straight]\nseeds: 1\n")
    assert [c["groups"] for c in load_suite(suite).cells()] == [["open"], ["dense"], []]
    suite.write_text("scenarios: [scenes]\nplanners: [straight]\ngroup_by: colour\n")
    with pytest.raises(SuiteError, match="group_by: must be one of tag, folder"):
        load_suite(suite)


def test_tags_do_not_change_the_cells():
    from vulturenav.scenario import load_scenario

    plain = load_scenario("paper-map3")
    tagged = plain.model_copy(update={"tags": ("family-x",)})
    a = make_suite("t", [plain], ["straight"], 1).cells()[0]
    b = make_suite("t", [tagged], ["straight"], 1).cells()[0]
    assert a["cell_id"] == b["cell_id"] and b["groups"] == ["family-x"] and a["groups"] == []


def test_navigation_score_is_the_barn_formula():
    from vulturenav.bench.summary import navigation_score

    # OT = 10 / 2 = 5 s: AT below 2·OT counts as 2·OT, above 8·OT as 8·OT
    assert navigation_score(True, 10.0, 2.0, 6.0) == pytest.approx(5 / 10)
    assert navigation_score(True, 10.0, 2.0, 20.0) == pytest.approx(5 / 20)
    assert navigation_score(True, 10.0, 2.0, 400.0) == pytest.approx(5 / 40)
    assert navigation_score(False, 10.0, 2.0, 6.0) == 0.0
    assert navigation_score(True, None, 2.0, 6.0) is None


def test_group_rows_have_intervals_over_scenes_not_seeds():
    from vulturenav.bench.summary import summarize_groups, wilson

    def row(scene, seed, outcome, score, groups=("g",)):
        return {"scenario": scene, "planner": "p", "seed": seed, "status": "ok", "outcome": outcome,
                "score": score, "path_ratio": 1.2 if outcome == "reached" else None, "sim_time": 10.0,
                "groups": list(groups), "collisions_at_fault": 1 if outcome == "collision" else None}

    rows = [row(f"s{i}", 0, o, sc) for i, (o, sc) in enumerate(
        [("reached", 0.4), ("reached", 0.3), ("collision", 0.0), ("reached", 0.5)])]
    rows.append(row("lonely", 0, "reached", 0.5, groups=("h",)))
    recs = {r["group"]: r for r in summarize_groups(rows)}
    g = recs["g"]
    assert (g["scenes"], g["episodes"], g["success_rate"]) == (4, 4, 0.75)
    assert (g["success_rate_lo"], g["success_rate_hi"]) == pytest.approx(wilson(3, 4))
    assert g["collisions_at_fault"] == 1 and g["collisions_fault_unknown"] == 0
    assert g["score_mean"] == pytest.approx(0.3) and g["score_lo"] < 0.3 < g["score_hi"]
    h = recs["h"]  # one scene: a mean without an interval, never ± 0
    assert h["score_mean"] == 0.5 and h["score_lo"] is None and h["success_rate_hi"] == 1.0 > h["success_rate_lo"]
    assert recs["all"]["scenes"] == 5
    seeds = [row("one", s, "reached", 0.5) for s in range(10)]  # ten seeds of one scene: still one scene
    assert summarize_groups(seeds)[0]["score_lo"] is None
    alike = [row(f"z{i}", 0, "collision", 0.0) for i in range(3)]  # three scenes, all 0: no [0, 0] interval
    z = summarize_groups(alike)[0]
    assert z["score_lo"] is None and z["success_rate_hi"] > 0.5


def test_report_has_group_rows_and_scores(tmp_path):
    from vulturenav.bench.summary import navigation_score

    _scene(tmp_path, "scenes/a.yaml", "a", ["fam1"])
    _scene(tmp_path, "scenes/b.yaml", "b", ["fam1"])
    suite = tmp_path / "s.yaml"
    suite.write_text("scenarios: [scenes, paper-dynamic-obstacles]\nplanners: [straight, apf]\nseeds: 1\nmax_steps: 60\n")
    db = tmp_path / "g.sqlite"
    run_suite(load_suite(suite), db)
    rows = Store.open(db).rows()
    for r in rows:
        expect = navigation_score(r["success"], r["reference_length"], 1.0, r["sim_time"])
        assert r["score"] == (None if expect is None else pytest.approx(expect))
    assert {r["score"] is None for r in rows if r["scenario"] == "paper-dynamic-obstacles"} == {True}
    write_report(db, tmp_path / "rep", baseline="straight", figures=False)
    text = (tmp_path / "rep" / "groups.csv").read_text()
    assert "fam1,apf,2,2" in text and "all,straight,3,3" in text
    assert "## Groups" in (tmp_path / "rep" / "summary.md").read_text()


def test_reproduce_counts_each_episode_once_and_says_where_the_rest_came_from():
    from vulturenav.bench.reproduce import run_sentence, seed_range

    fresh = run_sentence(70, 56, 7, 119, 0, 12.0, "process", 2)
    assert "56 episodes, 7 of them the paper suite's own" in fresh and "119 distinct episodes" in fresh
    assert "executed all of them" in fresh and "already" not in fresh and "concurrent" not in fresh
    resumed = run_sentence(70, 56, 7, 9, 30, 3.0, "serial", 1)
    assert "executed 9 of them" in resumed and "(serial, 1 worker)" in resumed
    assert "80 were already in `results.sqlite` and 30 were run by a concurrent sweep" in resumed
    assert (seed_range(1), seed_range(4)) == ("seed 0", "seeds 0–3")


def test_report_csvs_show_formula_like_names_as_text(tmp_path):
    """A scenario named '=HYPERLINK(..)' (or a label '+1+1', a folder '@SUM(..)') opened as a formula in a spreadsheet."""
    import csv

    from vulturenav.bench.report import csv_cell

    evil = '=HYPERLINK("http://example.invalid/?x","open me")'
    _scene(tmp_path, "@SUM(A1:A9)/a.yaml", evil)
    suite = tmp_path / "s.yaml"
    suite.write_text("scenarios: ['@SUM(A1:A9)']\ngroup_by: folder\nplanners: [straight, {name: apf, label: '+1+1'}, {name: dwa, label: '-2'}]\n"
                     "seeds: 1\nmax_steps: 3\n")
    db = tmp_path / "f.sqlite"
    run_suite(load_suite(suite), db)
    write_report(db, tmp_path / "rep", baseline="straight", figures=False)
    cells = {}
    for name in ("summary.csv", "groups.csv", "paired.csv"):
        with open(tmp_path / "rep" / name, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        assert rows, name
        cells[name] = rows
        for row in rows:  # no cell a spreadsheet would evaluate
            assert not any(v.startswith(("=", "+", "-", "@", "\t", "\r")) and v != "-2" for v in row.values()), (name, row)
    assert {r["scenario"] for r in cells["summary.csv"]} == {"'" + evil}
    assert {r["planner"] for r in cells["summary.csv"]} == {"straight", "'+1+1", "-2"}  # '-2' is a number, no formula
    assert "'@SUM(A1:A9)" in {r["group"] for r in cells["groups.csv"]}
    assert {r["other"] for r in cells["paired.csv"]} == {"'+1+1", "-2"}
    assert csv_cell(-2.5) == -2.5 and csv_cell("a=b") == "a=b" and csv_cell("\tx") == "'\tx"  # numbers stay numbers


def test_csv_cells_see_through_spaces_and_full_width_signs_and_keep_plain_numbers():
    """' =1+1' (a spreadsheet trimming spaces) and '＝HYPERLINK(..)' (full-width) passed as text; a label '-1' or
    '+5' was quoted although no spreadsheet runs it, breaking a reader that joins on the label."""
    from vulturenav.bench.report import csv_cell

    for evil in (" =1+1", "\u3000=1+1", "\u00a0@SUM(A1)", "\uff1dHYPERLINK(\"x\")", "\ufe66cmd", "\uff0b1+1", "\n=1"):
        assert csv_cell(evil) == "'" + evil, evil
    for number in ("-1", "+5", "-2.5", "1e5", "-.5e-3"):
        assert csv_cell(number) == number
    assert csv_cell("-2+3") == "'-2+3" and csv_cell("-1,5") == "'-1,5"


def test_a_glob_is_expanded_as_glob_does_and_bounded_in_what_it_looks_at(tmp_path, monkeypatch):
    """A pattern matching nothing ('/*/*/*/*/*/*/*/*/*/*.nomatch') walked the whole disk for minutes."""
    import glob as glob_mod

    from vulturenav.bench import suite as suite_mod

    for rel in ("a/x.yaml", "a/.h.yaml", "a/b/y.yaml", "c/z.yml", "c/d/e/w.yaml", "f.yaml", ".g/v.yaml", "a/[k].yaml"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("")
    monkeypatch.chdir(tmp_path)
    for pattern in ("*/*.yaml", "*/*/*.yaml", "a/*", "*.yaml", ".g/*", ".*/*.yaml", "?/*.y*ml", "[ac]/*", "a/[[]k].yaml",
                    "c/d/*/w.yaml", str(tmp_path / "*" / "*.yaml"), "nothing/*", "*/nothing"):
        assert sorted(suite_mod._bounded_glob(pattern, pattern)) == sorted(glob_mod.glob(pattern)), pattern
    (tmp_path / "lnk").symlink_to(tmp_path / "a")
    (tmp_path / "broken.yaml").symlink_to(tmp_path / "nowhere")
    for pattern in ("*/", "a/*/", "lnk/*", "**/*.yaml", "**", "*", "broken.*", "x[!y]*/*", "[.]g/*", "a//*.yaml"):
        assert sorted(map(os.path.normpath, suite_mod._bounded_glob(pattern, pattern))) == sorted(
            map(os.path.normpath, glob_mod.glob(pattern))), pattern  # '*/' listed the files too
    monkeypatch.setattr(suite_mod, "MAX_GLOB_LISTED", 5)
    with pytest.raises(suite_mod.SuiteError, match=r"'\*/\*/\*\.nomatch' looks at more than 5 folder entries; narrow it"):
        suite_mod.expand_scenarios("*/*/*.nomatch", tmp_path)
