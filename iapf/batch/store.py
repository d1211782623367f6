"""The crash-safe, resumable run store: SQLite rows plus one compressed ``.npz`` per run.

Layout of the store folder::

    runs.sqlite                      one row per run, keyed by the run hash (WAL mode)
    trajectories/ab/abcdef....npz    the run's samples (t, x, y, theta, v, omega, obstacles)
    store.lock                       held (flock) by the one batch writing the store

A run is recorded in two steps: its trajectory is written to a temporary file in the
target folder and atomically renamed into place, then its row is inserted and
committed. A process killed at any point leaves either no row (the run is redone on
restart and its file overwritten) or a complete row with its file, so a restarted
batch ends with every run exactly once. The hash is the primary key, so no run can be
recorded twice.

Each row holds the sha256 of its ``.npz``. A resumed batch checks every ``done``
row's file against it (:meth:`RunStore.statuses`): a row whose file has gone
missing or changed (a power loss, a bad disk, a stray edit) counts as not done and
is redone, and redoing a run clears the deviations of its ideal-vs-physics pair so
that they are computed again from the new file. Reading a file that does not match
its row (:meth:`RunStore.load_trajectory`) raises :class:`StoreError` instead of
decoding it. A store of the schema before (no sha256 column) is upgraded on open;
its rows' files are checked by decoding them, and their sha256 then recorded.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import fcntl
import json
import logging
import math
import os
import sqlite3
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from iapf.batch.errors import StoreError
from iapf.batch.npz import decode_trajectory
from iapf.batch.spec import RunSpec, sensing_of
from iapf.batch.worker import RunOutcome
from iapf.core.closing import Closing
from iapf.core.hashing import sha256_hex
from iapf.core.outfile import check_not_link, write_output
from iapf.sim.metrics import Metrics
from iapf.sim.record import METRIC_COLUMNS as METRIC_COLUMNS
from iapf.sim.record import RunRecord, float_from_json, float_from_sql, json_value, sql_value

DB_NAME: Final = "runs.sqlite"
TRAJ_DIR: Final = "trajectories"
LOCK_NAME: Final = "store.lock"
SCHEMA_VERSION: Final = 3

#: Text and integer columns of a row, taken from the record as they are.
_PLAIN_COLUMNS: Final = (
    *("run_hash", "pair_key", "status", "error", "scenario", "planner", "plant", "seed"),
    *("n_obstacles", "n_moving", "reason", "message", "worker", "finished_at"),
)
#: Numeric columns of a row, under the one NaN/inf convention (:func:`sql_value`).
_NUMERIC_COLUMNS: Final = (*METRIC_COLUMNS, "frechet_to_ideal_m", "rms_to_ideal_m", "wall_time_s")

_SCHEMA: Final = f"""
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    run_hash TEXT PRIMARY KEY,
    pair_key TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    error TEXT NOT NULL DEFAULT '',
    scenario TEXT NOT NULL,
    planner TEXT NOT NULL,
    plant TEXT NOT NULL,
    seed INTEGER NOT NULL,
    n_obstacles INTEGER NOT NULL,
    n_moving INTEGER NOT NULL,
    overrides TEXT NOT NULL,
    reason TEXT NOT NULL DEFAULT '',
    message TEXT NOT NULL DEFAULT '',
    {", ".join(f"{c} REAL" for c in METRIC_COLUMNS)},
    frechet_to_ideal_m REAL,
    rms_to_ideal_m REAL,
    wall_time_s REAL,
    worker TEXT NOT NULL DEFAULT '',
    trajectory TEXT,
    finished_at TEXT NOT NULL,
    extras TEXT NOT NULL DEFAULT '{{}}',
    spec TEXT NOT NULL,
    sha256 TEXT
);
CREATE INDEX IF NOT EXISTS runs_pair ON runs (pair_key);
"""


_LOG = logging.getLogger(__name__)


class RunStore(Closing):
    """Open (creating if needed) the store in ``root``.

    Parameters
    ----------
    root
        The store folder (the batch's ``--out``).
    lock
        Hold an exclusive lock so that one batch at a time writes the store; a
        reader that only inspects rows can pass False.

    Raises
    ------
    StoreError
        Another batch holds the lock, or the database is unreadable or from another
        schema version.
    """

    def __init__(self, root: Path | str, *, lock: bool = True) -> None:
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        for name in (LOCK_NAME, DB_NAME, f"{DB_NAME}-wal", f"{DB_NAME}-shm", f"{DB_NAME}-journal"):
            check_not_link(self.root / name)  # SQLite opens them by name: no link there
        self._lock_fd: int | None = None
        if lock:
            flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
            self._lock_fd = os.open(self.root / LOCK_NAME, flags, 0o644)
            try:
                fcntl.flock(self._lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(self._lock_fd)
                self._lock_fd = None
                raise StoreError(f"{self.root}: another batch is writing this store") from None
        try:
            self._db = sqlite3.connect(self.root / DB_NAME, timeout=30.0)
            self._db.row_factory = sqlite3.Row
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_SCHEMA)
            self._check_version()
        except sqlite3.DatabaseError as exc:
            self.close()
            raise StoreError(f"{self.root / DB_NAME}: cannot open the run store ({exc})") from None
        if lock:
            self._remove_temporaries()

    def _check_version(self) -> None:
        row = self._db.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()
        if row is None:
            with self._db:
                self._db.execute(
                    "INSERT INTO meta (key, value) VALUES ('schema', ?)", (str(SCHEMA_VERSION),)
                )
        elif row["value"] == str(SCHEMA_VERSION - 1):  # the one before had no sha256 column
            with self._db:
                self._db.execute("ALTER TABLE runs ADD COLUMN sha256 TEXT")
                self._db.execute(
                    "UPDATE meta SET value = ? WHERE key = 'schema'", (str(SCHEMA_VERSION),)
                )
        elif row["value"] != str(SCHEMA_VERSION):
            raise sqlite3.DatabaseError(f"schema version {row['value']}, expected {SCHEMA_VERSION}")

    def _remove_temporaries(self) -> None:
        for tmp in (self.root / TRAJ_DIR).glob("*/*.tmp"):
            tmp.unlink(missing_ok=True)

    def close(self) -> None:
        """Close the database and release the lock."""
        db = getattr(self, "_db", None)
        if db is not None:
            with contextlib.suppress(sqlite3.Error):  # fold the WAL back into the database
                db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
            db.close()
            self._db = None  # type: ignore[assignment]
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def trajectory_path(self, run_hash: str) -> Path:
        """Where the run's ``.npz`` lives."""
        return self.root / TRAJ_DIR / run_hash[:2] / f"{run_hash}.npz"

    def statuses(self) -> dict[str, str]:
        """Every recorded run's status (``done``/``failed``), by hash.

        A ``done`` run whose trajectory file is missing or does not match the sha256
        in its row is left out (it will be redone).
        """
        out: dict[str, str] = {}
        rows = self._db.execute("SELECT run_hash, status, trajectory, sha256 FROM runs")
        for row in rows.fetchall():
            if row["status"] == "done" and not self._file_intact(row):
                _LOG.warning("run %s: trajectory file missing or corrupt, redoing it", row[0])
                continue
            out[row["run_hash"]] = row["status"]
        return out

    def _file_intact(self, row: sqlite3.Row) -> bool:
        """True when a done row's file exists and matches its sha256 (or, from an
        upgraded store, decodes)."""
        rel = row["trajectory"]
        path = self.root / rel if rel else None
        if path is None or not path.is_file():
            return False
        data = path.read_bytes()
        if row["sha256"] is not None:
            return bool(sha256_hex(data) == row["sha256"])
        try:  # a row from before the sha256 column: the file must at least decode
            decode_trajectory(data)
        except Exception:  # any failure to decode means corrupt
            return False
        with self._db:
            self._db.execute(
                "UPDATE runs SET sha256 = ? WHERE run_hash = ?",
                (sha256_hex(data), row["run_hash"]),
            )
        return True

    def record(self, spec: RunSpec, outcome: RunOutcome) -> RunRecord:
        """Store one outcome: trajectory file first (atomic rename), then the row; the
        record as stored (where its samples are kept, when it was recorded)."""
        rel: str | None = None
        digest: str | None = None
        if outcome.npz is not None:
            path = self.trajectory_path(spec.run_hash)
            write_output(path, outcome.npz, root=self.root)
            rel = str(path.relative_to(self.root))
            digest = sha256_hex(outcome.npz)
        finished = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
        rec = replace(outcome.record, trajectory=rel or "", finished_at=finished)
        row: dict[str, Any] = {c: getattr(rec, c) for c in _PLAIN_COLUMNS}
        row |= {c: sql_value(rec.value(c)) for c in _NUMERIC_COLUMNS}
        row |= {"overrides": json.dumps(dict(spec.overrides)), "trajectory": rel}
        row["extras"] = json.dumps({k: json_value(v) for k, v in rec.extras}, allow_nan=False)
        row["spec"] = spec.canonical
        row["sha256"] = digest
        names = ", ".join(row)
        marks = ", ".join("?" * len(row))
        with self._db:
            # a redone run's pair must compare against its new file: clear the pair's values
            self._db.execute(
                "UPDATE runs SET frechet_to_ideal_m = NULL, rms_to_ideal_m = NULL "
                "WHERE pair_key = ?",
                (spec.pair_key,),
            )
            self._db.execute(
                f"INSERT OR REPLACE INTO runs ({names}) VALUES ({marks})", list(row.values())
            )
        return rec

    def set_deviations(self, values: Iterable[tuple[str, float, float]]) -> None:
        """Store (hash, Fréchet distance [m], time-aligned RMS [m]) to each run's ideal twin."""
        with self._db:
            self._db.executemany(
                "UPDATE runs SET frechet_to_ideal_m = ?, rms_to_ideal_m = ? WHERE run_hash = ?",
                [(sql_value(f), sql_value(r), h) for h, f, r in values],
            )

    def records(self, hashes: Iterable[str] | None = None) -> list[RunRecord]:
        """The stored runs (all, or those of ``hashes``), sorted by scenario, planner,
        plant, hash.

        A failed run has no metrics; a value stored as NULL reads NaN; ``sensing``
        comes from the run's stored spec.

        Raises
        ------
        StoreError
            A row's overrides, extras or spec are not the JSON the store writes.
        """
        db = self.root / DB_NAME
        records = [_record(r, db) for r in self._db.execute("SELECT * FROM runs")]
        if hashes is not None:
            wanted = set(hashes)
            records = [r for r in records if r.run_hash in wanted]
        records.sort(key=lambda r: (r.scenario, r.planner, r.plant, r.run_hash))
        return records

    def load_trajectory(self, run_hash: str) -> dict[str, NDArray[np.float64]]:
        """The stored samples of a run (keys t, x, y, theta, v, omega, obstacles).

        Raises
        ------
        StoreError
            The file is missing, does not match the sha256 in its row, or does not
            decode; running the batch again redoes the run.
        """
        path = self.trajectory_path(run_hash)
        row = self._db.execute("SELECT sha256 FROM runs WHERE run_hash = ?", (run_hash,)).fetchone()
        redo = "run the same batch again to redo it"
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise StoreError(f"{path}: cannot read trajectory ({exc.strerror}); {redo}") from None
        expected = None if row is None else row["sha256"]
        if expected is not None and sha256_hex(data) != expected:
            raise StoreError(f"{path}: trajectory does not match its sha256; {redo}")
        try:
            return decode_trajectory(data)
        except Exception as exc:  # zip, npy header, dtype: all mean corrupt
            raise StoreError(f"{path}: corrupt trajectory ({type(exc).__name__}); {redo}") from None

    def count(self) -> int:
        """Number of rows."""
        return int(self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])


def _record(row: sqlite3.Row, db: Path) -> RunRecord:
    """The record a row holds (see :meth:`RunStore.records`)."""
    try:
        overrides = dict(json.loads(row["overrides"]))
        extras = {str(k): float_from_json(v) for k, v in dict(json.loads(row["extras"])).items()}
        sensing = sensing_of(row["spec"])
    except (TypeError, ValueError, KeyError, AttributeError, RecursionError):
        raise StoreError(
            f"{db}: run {str(row['run_hash'])[:12]}: its overrides, extras or spec are not "
            "the JSON the store writes; the store was edited or is damaged (remove that "
            "run's row, or the folder, and run again)"
        ) from None
    numbers = {c: float_from_sql(row[c]) for c in _NUMERIC_COLUMNS}
    metrics = None
    if row["status"] == "done":
        values: dict[str, float | bool | int] = {c: numbers[c] for c in METRIC_COLUMNS}
        values["reached"] = bool(numbers["reached"])
        values["collided"] = bool(numbers["collided"])
        values["steps"] = 0 if math.isnan(numbers["steps"]) else int(numbers["steps"])
        metrics = Metrics(**values)  # type: ignore[arg-type]
    return RunRecord(
        **{c: row[c] for c in _PLAIN_COLUMNS},
        metrics=metrics,
        wall_time_s=numbers["wall_time_s"],
        frechet_to_ideal_m=numbers["frechet_to_ideal_m"],
        rms_to_ideal_m=numbers["rms_to_ideal_m"],
        sensing=sensing,
        overrides=tuple(overrides.items()),
        trajectory=row["trajectory"] or "",
        extras=tuple(sorted(extras.items())),
    )
