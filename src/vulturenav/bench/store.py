"""The SQLite result store: one row per episode, committed as it finishes, in WAL mode.

Only the processes that run sweeps write (workers return rows to them), each row in its own
transaction, so killing a sweep at any moment loses at most the episodes still in flight and
leaves a valid file; a reader (``report``, ``sqlite3``) can follow a running sweep. Several sweeps
may share one store: each *claims* a cell (table ``claims``: an atomic insert, with a lease that
expires) before running it, so no cell is run twice and a crashed sweep's cells are run again.
Reference lengths are cached per static map (table ``refs``).
"""

from __future__ import annotations

import functools
import json
import os
import platform
import sqlite3
import threading
import time
import uuid
from pathlib import Path
from typing import Iterable

from vulturenav.metrics import METRIC_NAMES

APPLICATION_ID = 0x56554C54  # "VULT": marks a vulturenav result store in the SQLite header
SCHEMA_VERSION = 1

_BASE_COLUMNS = (
    ("cell_id", "TEXT PRIMARY KEY"), ("suite", "TEXT"), ("scenario", "TEXT NOT NULL"), ("scenario_hash", "TEXT"),
    ("planner", "TEXT NOT NULL"), ("planner_name", "TEXT"), ("config", "TEXT"), ("config_hash", "TEXT"),
    ("seed", "INTEGER NOT NULL"), ("max_steps", "INTEGER"), ("status", "TEXT NOT NULL"), ("error", "TEXT"),
    ("outcome", "TEXT"), ("success", "INTEGER"), ("steps", "INTEGER"), ("sim_time", "REAL"),
    ("path_length", "REAL"), ("reference_length", "REAL"), ("path_ratio", "REAL"), ("score", "REAL"),
    ("collisions_at_fault", "INTEGER"), ("groups", "TEXT"),
    ("min_clearance", "REAL"), ("mean_clearance", "REAL"), ("total_turning", "REAL"), ("max_turn", "REAL"),
    ("planner_ms_mean", "REAL"), ("planner_ms_p95", "REAL"), ("wall_time_s", "REAL"),
    ("version", "TEXT"), ("code_hash", "TEXT"), ("host", "TEXT"), ("worker", "INTEGER"), ("finished_at", "REAL"),
    ("sweep", "TEXT"), ("recorded_at", "REAL"),
)
#: every metric of ``episode_metrics`` gets a column (a metric added there is stored without a schema change)
COLUMNS = _BASE_COLUMNS + tuple((m, "NUMERIC") for m in METRIC_NAMES if m not in dict(_BASE_COLUMNS))
FIELDS = tuple(name for name, _ in COLUMNS)
_JSON_FIELDS = ("config", "groups")
STATUSES = ("ok", "error")  # an episode row is a finished run or a recorded error


class StoreError(ValueError):
    """The file is not a vulturenav result store (or is damaged): one line naming it."""


def _connect(path: Path) -> sqlite3.Connection:
    con = sqlite3.connect(str(path), timeout=30.0, isolation_level=None)  # autocommit; explicit transactions
    con.row_factory = sqlite3.Row
    return con


CREATE_WAIT_S = 30.0  # how long Store.create waits for another sweep that is creating the same store


def _make_tables(con: sqlite3.Connection) -> None:
    """WAL, then the tables of an empty database in one immediate transaction (nothing if it has some)."""
    con.execute("PRAGMA journal_mode = WAL")
    con.execute("BEGIN IMMEDIATE")
    empty = con.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0] == 0
    if empty and con.execute("PRAGMA application_id").fetchone()[0] == 0:
        cols = ", ".join(f"{n} {t}" for n, t in COLUMNS)
        for sql in (f"PRAGMA application_id = {APPLICATION_ID}",
                    "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)",
                    "CREATE TABLE scenarios (hash TEXT PRIMARY KEY, name TEXT, spec TEXT, reference_length REAL)",
                    f"CREATE TABLE episodes ({cols})",
                    "CREATE INDEX episodes_by_cell ON episodes (scenario, planner, seed)",
                    *filter(None, (q.strip() for q in _AUX_TABLES.split(";"))),
                    f"INSERT INTO meta VALUES ('schema_version', '{SCHEMA_VERSION}')"):
            con.execute(sql)
    con.execute("COMMIT")


def _damaged(path: Path, exc: sqlite3.DatabaseError) -> StoreError:
    """A one-line StoreError for an SQLite error on ``path`` (corrupt page, locked, not a database)."""
    return StoreError(f"{path}: cannot use the result store ({' '.join(str(exc).split())})")


def _guarded(method):
    """Turn SQLite errors raised by a Store method (a damaged file) into one-line StoreErrors."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except sqlite3.DatabaseError as exc:
            raise _damaged(self.path, exc) from None

    return wrapper


def _check(con: sqlite3.Connection, path: Path) -> None:
    """Raise StoreError unless ``con`` is a vulturenav store of a known schema with known columns."""
    try:
        app_id = con.execute("PRAGMA application_id").fetchone()[0]
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path}: not a SQLite database ({exc})") from None
    if app_id != APPLICATION_ID or not {"meta", "episodes", "scenarios"} <= tables:
        what = ", ".join(sorted(tables)) or "none"
        raise StoreError(f"{path}: a SQLite database but not a vulturenav result store (tables: {what})")
    version = con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    got = None if version is None else version[0]
    if str(got) != str(SCHEMA_VERSION):
        raise StoreError(f"{path}: result store schema {got!r}, this vulturenav reads schema {SCHEMA_VERSION}")
    have = [r[1] for r in con.execute("PRAGMA table_info(episodes)")]
    foreign = [c for c in have if c not in FIELDS]
    if foreign or "cell_id" not in have:
        what = f"an unknown column '{foreign[0]}'" if foreign else "no cell_id column"
        raise StoreError(f"{path}: the episodes table has {what}: not written by this vulturenav; refusing it")


def _add_missing(con: sqlite3.Connection) -> None:
    """Bring a store written by an older vulturenav up to date: the columns and tables it lacks."""
    have = {r[1] for r in con.execute("PRAGMA table_info(episodes)")}
    for name, kind in COLUMNS:
        if name not in have:
            con.execute(f"ALTER TABLE episodes ADD COLUMN {name} {kind}")
    con.executescript(_AUX_TABLES)


_AUX_TABLES = """
CREATE TABLE IF NOT EXISTS claims (cell_id TEXT PRIMARY KEY, owner TEXT NOT NULL, expires REAL NOT NULL);
CREATE TABLE IF NOT EXISTS refs (map_key TEXT PRIMARY KEY, length REAL);
"""


def new_owner() -> str:
    """An identifier of this sweep: host, pid and a random part (``host:pid:xxxxxxxx``)."""
    return f"{platform.node()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def keep_alive(path: str | Path, owner: str, lease: float) -> threading.Event:
    """Renew ``owner``'s claims every ``lease / 4`` seconds from a thread of its own; set the event to stop.

    So a cell whose episode runs longer than the lease stays claimed while its sweep lives; the
    thread has its own connection (SQLite connections stay in their thread).
    """
    stop = threading.Event()

    def beat() -> None:
        while not stop.wait(max(0.05, lease / 4)):
            try:
                con = sqlite3.connect(str(path), timeout=max(1.0, lease / 4))
                try:
                    con.execute("UPDATE claims SET expires = ? WHERE owner = ?", (time.time() + lease, owner))
                    con.commit()
                finally:
                    con.close()
            except sqlite3.Error:  # busy or damaged: the next beat tries again; the lease is the safety net
                pass

    threading.Thread(target=beat, name=f"claims {owner}", daemon=True).start()
    return stop


def _owner_is_dead(owner: str) -> bool:
    """True when ``owner`` names a process of this host that no longer runs (its claims are void)."""
    host, _, rest = owner.partition(":")
    pid = rest.partition(":")[0]
    if host != platform.node() or not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return True
    except (PermissionError, OSError):
        return False
    return False


class Store:
    """A result store on disk: ``Store.create(path)`` (or open an existing one), ``Store.open(path)``."""

    def __init__(self, con: sqlite3.Connection, path: Path):
        self.con, self.path = con, path

    @classmethod
    def open(cls, path: str | Path) -> "Store":
        """Open an existing store for reading and writing; StoreError if it is missing, foreign or damaged."""
        path = Path(path)
        if not path.is_file():
            what = ("is a folder, not a result store" if path.is_dir() else
                    "not a regular file, so not a result store" if path.exists() else "no such result store")
            raise StoreError(f"{path}: {what}")
        try:
            con = _connect(path)
        except sqlite3.DatabaseError as exc:
            raise _damaged(path, exc) from None
        try:
            _check(con, path)
            _add_missing(con)
        except sqlite3.DatabaseError as exc:
            con.close()
            raise _damaged(path, exc) from None
        except StoreError:
            con.close()
            raise
        return cls(con, path)

    @classmethod
    def create(cls, path: str | Path) -> "Store":
        """Open ``path`` if it is a store, or make a new store there (or in an empty database); StoreError otherwise.

        Safe when several sweeps create one store at once: the tables are made in one
        ``BEGIN IMMEDIATE`` transaction, only if the database has no table yet.
        """
        path = Path(path)
        if path.is_dir():
            raise StoreError(f"{path}: is a folder, not a result store")
        if path.exists() and not path.is_file():  # a FIFO, a device, a socket: SQLite cannot keep a store there
            raise StoreError(f"{path}: not a regular file, so not a result store")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            con = _connect(path)
        except (OSError, sqlite3.DatabaseError) as exc:
            raise StoreError(f"{path}: cannot create the result store ({' '.join(str(exc).split())})") from None
        deadline = time.monotonic() + CREATE_WAIT_S
        while True:
            try:
                _make_tables(con)
                break
            except sqlite3.OperationalError as exc:  # another sweep is creating it: SQLite may not wait on its own
                if con.in_transaction:
                    con.execute("ROLLBACK")
                if "locked" not in str(exc) or time.monotonic() > deadline:
                    con.close()
                    raise StoreError(f"{path}: cannot create the result store ({' '.join(str(exc).split())})") from None
                time.sleep(0.05)
            except sqlite3.DatabaseError as exc:
                con.close()
                raise StoreError(f"{path}: not a SQLite database ({' '.join(str(exc).split())})") from None
        con.close()
        return cls.open(path)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection."""
        self.con.close()

    # ------------------------------------------------------------------ writing
    @_guarded
    def configure_writer(self) -> None:
        """WAL with synchronous=NORMAL: a committed row survives a crash of this process."""
        self.con.execute("PRAGMA journal_mode = WAL")
        self.con.execute("PRAGMA synchronous = NORMAL")

    @_guarded
    def add_scenario(self, scenario_hash: str, name: str, spec: dict, reference_length: float | None) -> None:
        """Remember a scenario's full specification (so a report can replay any episode)."""
        self.con.execute("INSERT OR REPLACE INTO scenarios VALUES (?, ?, ?, ?)",
                         (scenario_hash, name, json.dumps(spec), reference_length))

    @_guarded
    def put(self, row: dict) -> None:
        """Insert (or replace) one episode's row and drop its claim, in one transaction."""
        values = [row.get(f) for f in FIELDS]
        for key in _JSON_FIELDS:
            values[FIELDS.index(key)] = json.dumps(row.get(key), sort_keys=True)
        values[FIELDS.index("recorded_at")] = time.time()
        if values[FIELDS.index("success")] is not None:
            values[FIELDS.index("success")] = int(bool(values[FIELDS.index("success")]))
        marks = ", ".join("?" * len(FIELDS))
        with self._transaction():
            self.con.execute(f"INSERT OR REPLACE INTO episodes ({', '.join(FIELDS)}) VALUES ({marks})", values)
            self.con.execute("DELETE FROM claims WHERE cell_id = ?", (row["cell_id"],))

    @_guarded
    def delete(self, cell_ids: Iterable[str]) -> None:
        """Forget the given cells (to re-run them)."""
        self.con.executemany("DELETE FROM episodes WHERE cell_id = ?", [(c,) for c in cell_ids])

    def _transaction(self):
        """``with store._transaction():`` BEGIN IMMEDIATE ... COMMIT (ROLLBACK on an exception)."""
        con = self.con

        class _Tx:
            def __enter__(self):
                con.execute("BEGIN IMMEDIATE")

            def __exit__(self, kind, *rest):
                con.execute("ROLLBACK" if kind else "COMMIT")

        return _Tx()

    # ------------------------------------------------------------------ sharing the work
    @_guarded
    def claim(self, cell_id: str, owner: str, lease: float, since: float) -> bool:
        """Atomically claim a cell for ``owner`` for ``lease`` seconds; False when another sweep has it.

        A claim whose lease has expired, or whose owner is a dead process of this host, is taken
        over. A cell another sweep recorded since ``since`` (this sweep's start) is done: not claimed.
        """
        now = time.time()
        with self._transaction():
            held = self.con.execute("SELECT owner, expires FROM claims WHERE cell_id = ?", (cell_id,)).fetchone()
            if held is not None and held[0] != owner:
                if held[1] > now and not _owner_is_dead(held[0]):
                    return False
            rec = self.con.execute("SELECT sweep, recorded_at FROM episodes WHERE cell_id = ?", (cell_id,)).fetchone()
            if rec is not None and rec[0] != owner and (rec[1] or 0) >= since:
                return False
            self.con.execute("INSERT OR REPLACE INTO claims VALUES (?, ?, ?)", (cell_id, owner, now + lease))
        return True

    @_guarded
    def renew(self, owner: str, lease: float) -> None:
        """Extend the lease of every claim ``owner`` holds (called as its episodes come back)."""
        self.con.execute("UPDATE claims SET expires = ? WHERE owner = ?", (time.time() + lease, owner))

    @_guarded
    def release(self, owner: str) -> None:
        """Drop every claim of ``owner`` (a sweep that stops, finished or interrupted)."""
        self.con.execute("DELETE FROM claims WHERE owner = ?", (owner,))

    def live_sweeps(self, now: float | None = None) -> set[str]:
        """The owners holding an unexpired claim (sweeps running now)."""
        now = time.time() if now is None else now
        return {r[0] for r in self.con.execute("SELECT DISTINCT owner FROM claims WHERE expires > ?", (now,))
                if not _owner_is_dead(r[0])}

    # ------------------------------------------------------------------ reference lengths
    @_guarded
    def references(self) -> dict[str, float | None]:
        """static map key -> cached reference length (None: unreachable)."""
        return {r[0]: r[1] for r in self.con.execute("SELECT map_key, length FROM refs")}

    @_guarded
    def put_reference(self, map_key: str, length: float | None) -> None:
        """Cache the reference length of one static map."""
        self.con.execute("INSERT OR REPLACE INTO refs VALUES (?, ?)", (map_key, length))

    # ------------------------------------------------------------------ reading
    @_guarded
    def statuses(self) -> dict[str, tuple[str, str, str | None]]:
        """cell_id -> (status, code_hash, sweep) of every recorded episode."""
        return {r[0]: (r[1], r[2], r[3])
                for r in self.con.execute("SELECT cell_id, status, code_hash, sweep FROM episodes")}

    @_guarded
    def rows(self) -> list[dict]:
        """Every episode row as a dict (config and groups parsed), sorted by scenario, planner, seed."""
        cur = self.con.execute(f"SELECT {', '.join(FIELDS)} FROM episodes ORDER BY scenario, planner, seed, cell_id")
        out = []
        for r in cur:
            d = dict(r)
            for key in _JSON_FIELDS:
                d[key] = self._json(d[key], f"episode {d['cell_id']!r}: {key}")
            groups, config = d["groups"], d["config"]
            if groups is not None and not (isinstance(groups, list) and all(isinstance(g, str) for g in groups)):
                raise StoreError(f"{self.path}: episode {d['cell_id']!r}: groups is not a list of names "
                                 "(a damaged or foreign store)")
            if config is not None and not isinstance(config, dict):
                raise StoreError(f"{self.path}: episode {d['cell_id']!r}: config is not a JSON object "
                                 "(a damaged or foreign store)")
            self._check_types(d)
            d["success"] = None if d["success"] is None else bool(d["success"])
            d["groups"] = d["groups"] or []
            out.append(d)
        return out

    def _check_types(self, row: dict) -> None:
        """StoreError naming the row and column when a value is not of its column's kind (a foreign store)."""
        for name, kind in COLUMNS:
            value = row[name]
            if value is None or name in _JSON_FIELDS:  # JSON columns are checked as they are parsed
                continue
            if kind.startswith("INTEGER"):
                ok = isinstance(value, int)
            elif kind in ("REAL", "NUMERIC"):
                ok = isinstance(value, (int, float)) or (name == "collision_kind" and isinstance(value, str))
            else:
                ok = isinstance(value, str)
            if name == "status" and value not in STATUSES:
                ok = False
            if not ok:
                raise StoreError(f"{self.path}: episode {row['cell_id']!r}: {name} = {str(value)[:40]!r} is not "
                                 "what this column holds (a damaged or foreign store)")

    def _json(self, text, what: str):
        """Parse a JSON column; StoreError naming the row when it is not JSON."""
        if text is None or text == "":
            return None
        try:
            return json.loads(text)
        except (TypeError, ValueError):
            raise StoreError(f"{self.path}: {what} is not valid JSON (a damaged or foreign store)") from None
        except RecursionError:  # '[[[[...' nested deeper than Python recurses
            raise StoreError(f"{self.path}: {what} is JSON nested too deeply (a damaged or foreign store)") from None

    @_guarded
    def scenario_specs(self) -> dict[str, dict]:
        """scenario hash -> {name, spec, reference_length}."""
        out = {}
        for h, name, spec, ref in self.con.execute("SELECT hash, name, spec, reference_length FROM scenarios"):
            parsed = self._json(spec, f"scenario {name!r}: spec")
            if not isinstance(parsed, dict):
                raise StoreError(f"{self.path}: scenario {name!r}: spec is not a JSON object")
            out[h] = {"name": name, "spec": parsed, "reference_length": ref}
        return out

    @_guarded
    def count(self) -> int:
        """Number of recorded episodes."""
        return int(self.con.execute("SELECT COUNT(*) FROM episodes").fetchone()[0])
