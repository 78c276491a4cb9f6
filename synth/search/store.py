"""SQLite store of search results: resumable, lossless, never mixing plants or criteria.

One row per optimised topology (one per admittance family) and per reference network
(SC-1 … SC-5).  A row's primary key is ``(family_key, plant_version, criterion,
settings_key)``: results computed on another plant, for another criterion or with other
optimiser settings live side by side but are never read together, because every query
takes a :class:`Scope` naming all three.

The ``plans`` table keeps enumerated task lists (the enumerator can take minutes), so a
resumed run starts optimising at once.

Durability: the database runs in WAL mode with ``synchronous=FULL`` and every result is
written in its own transaction, so a run killed at any instant (SIGKILL included) loses
at most the topologies that were still being optimised.  Only the search's parent process
writes; workers never touch the database.

Example::

    with ResultStore("results.sqlite") as store:
        scope = Scope("synthetic-v1", "Jf", "3f2a…")
        store.put(scope, record)              # one atomic commit
        store.done_keys(scope)                # {"s(b,c,k)", ...}
        store.results(scope, role="search")   # list[ResultRecord], best J first
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sqlite3
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterable

from synth.errors import SynthError

SCHEMA_VERSION = 1
#: ``PRAGMA application_id`` of a synth result store ("SYNT"): a file without it (and
#: without the tables of a store made before it was set) is not ours and is never written.
APPLICATION_ID = 0x53594E54
_SQLITE_MAGIC = b"SQLite format 3\x00"
_TABLES = {"meta", "runs", "results", "plans"}

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    name TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER PRIMARY KEY AUTOINCREMENT,
    plant_version TEXT NOT NULL,
    criterion TEXT NOT NULL,
    settings_key TEXT NOT NULL,
    settings TEXT NOT NULL,
    started_at REAL NOT NULL,
    finished_at REAL,
    status TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    family_key TEXT NOT NULL,
    plant_version TEXT NOT NULL,
    criterion TEXT NOT NULL,
    settings_key TEXT NOT NULL,
    role TEXT NOT NULL CHECK (role IN ('search', 'reference')),
    name TEXT,
    network TEXT NOT NULL,
    element_count INTEGER NOT NULL,
    springs INTEGER NOT NULL,
    dampers INTEGER NOT NULL,
    inerters INTEGER NOT NULL,
    mcmillan_degree INTEGER,
    status TEXT NOT NULL CHECK (status IN ('ok', 'unstable', 'failed')),
    J REAL,
    params TEXT NOT NULL,
    worst TEXT NOT NULL,
    detail TEXT NOT NULL,
    seed INTEGER NOT NULL,
    elapsed_s REAL NOT NULL,
    run_id INTEGER NOT NULL REFERENCES runs(run_id),
    stored_at REAL NOT NULL,
    PRIMARY KEY (family_key, plant_version, criterion, settings_key)
);
CREATE TABLE IF NOT EXISTS plans (
    plan_key TEXT PRIMARY KEY,
    created_at REAL NOT NULL,
    tasks TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS results_by_scope_j
    ON results (plant_version, criterion, settings_key, role, J);
"""


class StoreError(SynthError, RuntimeError):
    """The result store is unusable (wrong schema, conflicting row, closed)."""


class StoreInUseError(StoreError):
    """Another process holds the store's lock (a second ``synth search`` on one store)."""

    exit_code = 1


class StoreEnvironmentError(StoreError):
    """The store's folder does not allow what a search needs (its lock file)."""

    exit_code = 1


class StoreLock:
    """An exclusive lock of one store for one search: ``<store>.lock`` held with
    ``flock`` (released by the kernel if the process dies, so a killed run never leaves a
    stale lock), holding the owner's pid, host and start time for the refusal message.

    A second search on the store is refused at once with :class:`StoreInUseError`
    naming the owner.  The file is removed on release.  Use as a context manager.
    """

    def __init__(self, store_path: str | Path):
        self.path = Path(str(store_path) + ".lock")
        self._fd: int | None = None

    def acquire(self) -> "StoreLock":
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise StoreEnvironmentError(
                    f"cannot create the lock file {self.path} beside the store: "
                    f"{exc.strerror or exc}; choose a --store in a writable folder") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = os.pread(fd, 4096, 0).decode("utf-8", "replace").strip()
                os.close(fd)
                raise StoreInUseError(
                    f"the store {str(self.path)[:-5]} is in use by another synth search "
                    f"({owner or 'owner unknown'}); wait for it to finish or stop it, "
                    "or give another --store") from None
            try:                # its last owner may have removed the file meanwhile
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            text = (f"pid {os.getpid()} on host {socket.gethostname()}, started "
                    f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}")
            os.ftruncate(fd, 0)
            os.pwrite(fd, text.encode(), 0)
            self._fd = fd
            return self

    def release(self) -> None:
        if self._fd is not None:
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "StoreLock":
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


@dataclass(frozen=True)
class Scope:
    """What results are comparable: same plant, same criterion, same optimiser settings.

    Attributes
    ----------
    plant_version : str
        The plant grid's version (model version and parameter hash).
    criterion : str
        ``"Jt"`` or ``"Jf"``.
    settings_key : str
        Hash of every setting that changes a result (package version, optimiser, starts,
        iterations, seed, frequencies, parent starts, the stability rule's settings).
    """

    plant_version: str
    criterion: str
    settings_key: str


@dataclass(frozen=True)
class ResultRecord:
    """One optimised topology (or reference network) as stored.

    Attributes
    ----------
    family_key : str
        The admittance family's key (or the reference's task key).
    role : str
        ``"search"`` (a family of the enumeration) or ``"reference"`` (SC-1 … SC-5, the
        order-n references).
    network : str
        The network optimised, in the grammar ``s(...)``/``p(...)`` (or a placeholder for
        a reference with no network, such as SC-5).
    element_count : int
        Number of elements.
    springs, dampers, inerters : int
        Number of elements of each kind.
    mcmillan_degree : int or None
        The family's McMillan degree, if known.
    status : str
        ``"ok"`` (stable optimum), ``"unstable"`` (no start reached a stable design) or
        ``"failed"`` (the optimiser raised; ``detail["error"]`` says why).
    J : float or None
        The criterion at the optimum (dimensionless; None when the optimisation failed).
    params : dict[str, float]
        Element values by name (k N·m/rad, c N·m·s/rad, b kg·m²).
    worst : dict
        The limiting trim: ``{"roll_deg", "speed", "omega"}`` (deg, m/s, rad/s).
    seed : int
        The task's seed of its random starts.
    elapsed_s : float
        Wall time of the task (s).
    name : str, optional
        The reference's name (``"SC-3"``, ``"order-2"``), or a search family's named twin.
    detail : dict, optional
        The optimiser's details (starts, method; timings under ``"timing"``).
    """

    family_key: str
    role: str
    network: str
    element_count: int
    springs: int
    dampers: int
    inerters: int
    mcmillan_degree: int | None
    status: str
    J: float | None
    params: dict[str, float]
    worst: dict[str, Any]
    seed: int
    elapsed_s: float
    name: str | None = None
    detail: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def same_result(self, other: "ResultRecord") -> bool:
        """Equal in everything but timing (what 'bit for bit' compares)."""
        a, b = self.to_dict(), other.to_dict()
        for d in (a, b):
            d.pop("elapsed_s")
            d["detail"] = {k: v for k, v in d["detail"].items() if k != "timing"}
        return a == b


_RECORD_COLUMNS = ("family_key", "role", "name", "network", "element_count", "springs",
                   "dampers", "inerters", "mcmillan_degree", "status", "J", "params",
                   "worst", "detail", "seed", "elapsed_s")
_JSON_COLUMNS = ("params", "worst", "detail")


class ResultStore:
    """A search-result database (see the module docstring); use as a context manager.

    Writable opening creates a new store where no file exists; an existing file is used
    only when it is a synth store (:func:`check_store_file`): an empty, truncated,
    non-SQLite or foreign SQLite file is refused with a :class:`StoreError` before anything
    is written to it.

    Parameters
    ----------
    path : str or pathlib.Path
        The SQLite file.
    readonly : bool, optional
        Open an existing store with SQLite's ``mode=ro`` (what reports use): nothing is
        written, the journal mode is left alone.

    Raises
    ------
    StoreError
        The file cannot be opened, or is not a synth result store.
    """

    def __init__(self, path: str | Path, *, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        exists = self.path.exists()
        if exists or readonly:
            check_store_file(self.path)
        try:
            if readonly:
                uri = self.path.resolve().as_uri() + "?mode=ro"
                self._conn = sqlite3.connect(uri, uri=True, timeout=30.0, isolation_level=None)
            else:
                self._conn = sqlite3.connect(str(self.path), timeout=30.0, isolation_level=None)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open result store {self.path}: {exc}") from None
        try:
            self._conn.row_factory = sqlite3.Row
            if exists:
                self._check_ours()
            if not readonly:
                self._make_writable(new=not exists)
        except sqlite3.DatabaseError as exc:
            self._conn.close()
            raise StoreError(f"{self.path} is damaged or not a synth result store ({exc}); "
                             "choose another --store") from None
        except BaseException:
            self._conn.close()
            raise

    def _check_ours(self) -> None:
        """Refuse (without writing) a database that is not a synth result store."""
        app_id = self._conn.execute("PRAGMA application_id").fetchone()[0]
        tables = {r[0] for r in self._conn.execute(
            "SELECT name FROM sqlite_master WHERE type='table'")}
        if app_id not in (0, APPLICATION_ID) or not _TABLES <= tables:
            raise StoreError(f"{self.path} is an SQLite database but not a synth result store "
                             f"(tables: {', '.join(sorted(tables)) or 'none'}); it was not "
                             "changed; choose another --store")
        row = self._conn.execute("SELECT value FROM meta WHERE name='schema_version'").fetchone()
        if row is None or str(row[0]) != str(SCHEMA_VERSION):
            raise StoreError(f"{self.path} has schema version {None if row is None else row[0]}, "
                             f"this code reads version {SCHEMA_VERSION}; it was not changed; "
                             "use a matching synth version or another --store")
        # a full read of every table catches a truncated file before it is used
        for table in sorted(_TABLES):
            self._conn.execute(f"SELECT COUNT(*) FROM {table}").fetchone()

    def _make_writable(self, new: bool) -> None:
        mode = self._conn.execute("PRAGMA journal_mode=WAL").fetchone()[0]
        if mode.lower() != "wal":
            raise StoreError(f"{self.path}: SQLite refused WAL mode (got {mode!r})")
        self._conn.execute("PRAGMA synchronous=FULL")
        self._conn.execute("PRAGMA foreign_keys=ON")
        if new:
            self._create_schema()
        self._conn.execute(f"PRAGMA application_id={APPLICATION_ID}")
        self._conn.execute(f"PRAGMA user_version={SCHEMA_VERSION}")

    # -- lifecycle ---------------------------------------------------------------
    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._conn.close()

    def _create_schema(self) -> None:
        self._conn.executescript(_SCHEMA)
        row = self._conn.execute("SELECT value FROM meta WHERE name='schema_version'").fetchone()
        if row is None:
            self._conn.execute("INSERT INTO meta VALUES ('schema_version', ?)",
                               (str(SCHEMA_VERSION),))
        elif int(row[0]) != SCHEMA_VERSION:
            raise StoreError(f"{self.path} has schema version {row[0]}, "
                             f"this code reads version {SCHEMA_VERSION}")

    def _transaction(self):
        return _Transaction(self._conn)

    # -- runs --------------------------------------------------------------------
    def begin_run(self, scope: Scope, settings: dict[str, Any]) -> int:
        """Record the start of a run in ``scope``; returns its run id."""
        with self._transaction():
            cur = self._conn.execute(
                "INSERT INTO runs (plant_version, criterion, settings_key, settings, "
                "started_at, status) VALUES (?, ?, ?, ?, ?, 'running')",
                (scope.plant_version, scope.criterion, scope.settings_key,
                 json.dumps(settings, sort_keys=True), time.time()))
        return int(cur.lastrowid)

    def finish_run(self, run_id: int, status: str) -> None:
        """Mark a run ``"complete"``, ``"interrupted"`` or ``"failed"`` (a killed run stays
        ``"running"``)."""
        with self._transaction():
            self._conn.execute("UPDATE runs SET finished_at=?, status=? WHERE run_id=?",
                               (time.time(), status, run_id))

    def runs(self) -> list[dict[str, Any]]:
        """Every run, oldest first."""
        rows = self._conn.execute("SELECT * FROM runs ORDER BY run_id").fetchall()
        return [dict(r) | {"settings": json.loads(r["settings"])} for r in rows]

    # -- results -----------------------------------------------------------------
    def put(self, scope: Scope, record: ResultRecord, run_id: int) -> None:
        """Store one result in its own atomic transaction.

        Raises :class:`StoreError` if the key is already stored in ``scope`` (a run
        never recomputes a finished topology, so a duplicate means a logic error).
        """
        row = record.to_dict()
        for col in _JSON_COLUMNS:
            row[col] = json.dumps(row[col], sort_keys=True, allow_nan=True)
        values = [row[c] for c in _RECORD_COLUMNS]
        try:
            with self._transaction():
                self._conn.execute(
                    f"INSERT INTO results ({', '.join(_RECORD_COLUMNS)}, plant_version, "
                    f"criterion, settings_key, run_id, stored_at) VALUES "
                    f"({', '.join('?' * (len(_RECORD_COLUMNS) + 5))})",
                    values + [scope.plant_version, scope.criterion, scope.settings_key,
                              run_id, time.time()])
        except sqlite3.IntegrityError as exc:
            if "UNIQUE" in str(exc):
                raise StoreError(f"{record.family_key!r} is already stored for {scope}") from None
            raise StoreError(f"invalid record for {record.family_key!r}: {exc}") from None

    def done_keys(self, scope: Scope) -> set[str]:
        """Keys of every result already stored in ``scope`` (failed ones included)."""
        rows = self._conn.execute(
            "SELECT family_key FROM results WHERE plant_version=? AND criterion=? "
            "AND settings_key=?", (scope.plant_version, scope.criterion, scope.settings_key))
        return {r[0] for r in rows}

    def run_counts(self, run_id: int) -> dict[str, int]:
        """Rows committed by run ``run_id``, by status (``"ok"``, ``"unstable"``,
        ``"failed"``; absent statuses are 0): what a run stored, whatever interrupted it."""
        counts = {"ok": 0, "unstable": 0, "failed": 0}
        for status, n in self._conn.execute(
                "SELECT status, COUNT(*) FROM results WHERE run_id=? GROUP BY status",
                (run_id,)):
            counts[status] = int(n)
        return counts

    def results(self, scope: Scope, role: str | None = "search") -> list[ResultRecord]:
        """Results in ``scope`` (``role`` "search", "reference" or None for both).

        Ordered by J (failed results last), then element count, then key.
        """
        sql = ("SELECT * FROM results WHERE plant_version=? AND criterion=? AND settings_key=?")
        args: list[Any] = [scope.plant_version, scope.criterion, scope.settings_key]
        if role is not None:
            sql += " AND role=?"
            args.append(role)
        sql += " ORDER BY J IS NULL, J, element_count, family_key"
        return [_record_from_row(r) for r in self._conn.execute(sql, args)]

    def scopes(self) -> list[dict[str, Any]]:
        """Every scope holding results, with its result count and latest storage time."""
        rows = self._conn.execute(
            "SELECT plant_version, criterion, settings_key, COUNT(*) AS n, "
            "MAX(stored_at) AS last FROM results "
            "GROUP BY plant_version, criterion, settings_key ORDER BY last").fetchall()
        return [{"scope": Scope(r["plant_version"], r["criterion"], r["settings_key"]),
                 "count": r["n"], "last_stored_at": r["last"]} for r in rows]

    def save_plan(self, plan_key: str, tasks: list[dict[str, Any]]) -> None:
        """Keep an enumerated task list under ``plan_key`` (replacing an older one)."""
        with self._transaction():
            self._conn.execute("INSERT OR REPLACE INTO plans VALUES (?, ?, ?)",
                               (plan_key, time.time(), json.dumps(tasks)))

    def load_plan(self, plan_key: str) -> list[dict[str, Any]] | None:
        """The task list saved under ``plan_key``, or None."""
        row = self._conn.execute("SELECT tasks FROM plans WHERE plan_key=?",
                                 (plan_key,)).fetchone()
        return None if row is None else json.loads(row[0])

    def settings_of(self, scope: Scope) -> dict[str, Any] | None:
        """The settings recorded by the latest run in ``scope``."""
        row = self._conn.execute(
            "SELECT settings FROM runs WHERE plant_version=? AND criterion=? AND "
            "settings_key=? ORDER BY run_id DESC LIMIT 1",
            (scope.plant_version, scope.criterion, scope.settings_key)).fetchone()
        return None if row is None else json.loads(row[0])


def check_store_file(path: Path) -> None:
    """Refuse, without opening it with SQLite, a path that cannot be a synth store: missing,
    not a regular file, empty, or not starting with the SQLite header."""
    if not path.exists():
        raise StoreError(f"no result store at {path}")
    if not path.is_file():
        raise StoreError(f"{path} is not a file; give the result store's file as --store")
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(_SQLITE_MAGIC))
    except OSError as exc:
        raise StoreError(f"cannot read {path}: {exc.strerror or exc}") from None
    if not head:
        raise StoreError(f"{path} is an empty file, not a synth result store; it was not "
                         "changed; remove it or choose another --store")
    if head != _SQLITE_MAGIC:
        raise StoreError(f"{path} is not an SQLite database (so not a synth result store); "
                         "it was not changed; choose another --store")


class _Transaction:
    """``BEGIN IMMEDIATE`` … ``COMMIT`` (or ``ROLLBACK`` on error) on an autocommit connection.

    A Ctrl-C raises ``KeyboardInterrupt`` at whatever Python line runs when the signal is
    handled; landing just after ``BEGIN`` or just before ``COMMIT`` it leaves a transaction
    open, and the next ``BEGIN`` would fail ("cannot start a transaction within a
    transaction") while the run is closing.  That leftover never committed, so it is
    rolled back here, before the next transaction starts: its row was not stored, and
    :meth:`ResultStore.put` raised, so no caller counted it.
    """

    def __init__(self, conn: sqlite3.Connection):
        self.conn = conn

    def __enter__(self) -> None:
        if self.conn.in_transaction:
            self.conn.execute("ROLLBACK")
        self.conn.execute("BEGIN IMMEDIATE")

    def __exit__(self, exc_type, *_: object) -> None:
        self.conn.execute("ROLLBACK" if exc_type else "COMMIT")


def _record_from_row(row: sqlite3.Row) -> ResultRecord:
    data = {c: row[c] for c in _RECORD_COLUMNS}
    for col in _JSON_COLUMNS:
        data[col] = json.loads(data[col])
    return ResultRecord(**data)


def records_by_key(records: Iterable[ResultRecord]) -> dict[str, ResultRecord]:
    """Index records by family key."""
    return {r.family_key: r for r in records}
