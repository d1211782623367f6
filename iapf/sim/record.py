"""The one record of a finished run, and the one way every output writes it.

A :class:`RunRecord` is what a run leaves behind: where it ran (scenario, planner,
plant), how it ended (status, reason, message), its metrics, its ideal-vs-physics
deviation, who ran it and where its samples are. Every per-run output is written
from it: ``runs.csv`` of ``evaluate`` and of ``batch`` (:func:`write_runs_csv`),
``summary.json`` of ``iapf run`` (:func:`summary_json`) and the store's SQLite row
(:func:`sql_value`).

One convention for values that are not finite numbers, in every output:

========  ==============  ===============  ==========
value     CSV cell        JSON             SQLite
========  ==============  ===============  ==========
NaN       empty           null             NULL
+inf      ``inf``         ``"inf"``        REAL inf
-inf      ``-inf``        ``"-inf"``       REAL -inf
========  ==============  ===============  ==========

NaN means "no value" (a time to goal that was never reached); an infinity is a
value (the obstacle distance of a scene without obstacles) and stays one.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Final, Literal

from iapf.core.outfile import open_output
from iapf.core.text import spreadsheet_safe
from iapf.sim.metrics import Metrics
from iapf.sim.termination import Reason

Status = Literal["done", "failed"]

#: Columns of ``runs.csv`` for every run, in order (the output contract).
RUN_COLUMNS: Final = (
    "scenario",
    "planner",
    "plant",
    "reached",
    "reason",
    "d_trav_m",
    "e_rg_m",
    "d_min_m",
    "clearance_min_m",
    "collided",
    "steps",
    "sim_time_s",
    "wall_time_s",
    "frechet_to_ideal_m",
    "rms_to_ideal_m",
    "time_to_goal_s",
    "message",
)
#: Columns a batch adds before :data:`RUN_COLUMNS`: identity and outcome.
BATCH_LEADING_COLUMNS: Final = ("run_hash", "pair_key", "status", "error")
#: Columns a batch adds after :data:`RUN_COLUMNS` (then ``sweep_<name>`` and extras).
BATCH_SCENE_COLUMNS: Final = ("seed", "n_obstacles", "n_moving")
#: Columns a batch ends with: where and when the run was done, and its samples.
BATCH_TRAILING_COLUMNS: Final = ("worker", "trajectory", "finished_at")
#: Columns that measure the machine, not the run: they differ between identical re-runs.
VOLATILE_COLUMNS: Final = ("wall_time_s", "worker", "finished_at")
#: Prefix of the columns holding swept parameter values.
SWEEP_PREFIX: Final = "sweep_"
#: Metric columns, as named in :class:`iapf.sim.metrics.Metrics`.
METRIC_COLUMNS: Final = tuple(f.name for f in fields(Metrics))
#: Cell formats of numeric columns; other floats are written in shortest round-trip form.
COLUMN_FORMATS: Final[Mapping[str, str]] = {
    "d_trav_m": ".6f",
    "e_rg_m": ".6f",
    "d_min_m": ".6f",
    "clearance_min_m": ".6f",
    "frechet_to_ideal_m": ".6f",
    "rms_to_ideal_m": ".6f",
    "sim_time_s": ".3f",
    "time_to_goal_s": ".3f",
    "wall_time_s": ".4f",
}
#: Columns kept on a failed run (it has no metrics, but it took time somewhere).
_FAILED_KEEPS: Final = frozenset(
    {
        *BATCH_LEADING_COLUMNS,
        *("scenario", "planner", "plant", "message", "sensing", "trajectory"),
        *BATCH_SCENE_COLUMNS,
        *VOLATILE_COLUMNS,
    }
)

Cell = str | int | float | bool | None


@dataclass(frozen=True)
class RunRecord:
    """One finished run, as every output records it.

    Attributes
    ----------
    scenario, planner, plant
        Names of the scenario, the planner and the plant.
    reason
        The :class:`iapf.sim.loop.Reason` value; empty when the run failed.
    message
        What ended the run, in words (or why it failed).
    metrics
        The run's metrics; None when it failed.
    wall_time_s
        Wall-clock time of the run [s].
    status
        ``"done"`` (ended with a reason, any reason) or ``"failed"`` (raised, or its
        worker died).
    error
        The failure's text; empty when done.
    frechet_to_ideal_m, rms_to_ideal_m
        Discrete Fréchet distance and time-aligned RMS to the kinematic twin [m];
        NaN when there is none (kinematic runs included).
    run_hash, pair_key
        The run description's content hash, and the hash shared by its ideal and
        physics twins; empty outside the batch engine.
    seed, n_obstacles, n_moving
        Scene seed, obstacle count and moving obstacle count.
    sensing
        What the planner saw: ``truth`` (the scenario's obstacles) or ``lidar``.
    overrides
        Swept parameters as (name, value) pairs.
    worker, trajectory, finished_at
        ``host:pid`` of the process that ran it, the path of its samples inside the
        store, and the UTC time it was recorded.
    extras
        Further named per-run values (e.g. physics peaks), as (column, value) pairs.
    """

    scenario: str
    planner: str
    plant: str
    reason: str
    message: str
    metrics: Metrics | None
    wall_time_s: float
    status: Status = "done"
    error: str = ""
    frechet_to_ideal_m: float = math.nan
    rms_to_ideal_m: float = math.nan
    run_hash: str = ""
    pair_key: str = ""
    seed: int = 0
    n_obstacles: int = 0
    n_moving: int = 0
    sensing: str = "truth"
    overrides: tuple[tuple[str, float], ...] = ()
    worker: str = ""
    trajectory: str = ""
    finished_at: str = ""
    extras: tuple[tuple[str, Cell], ...] = ()

    @property
    def done(self) -> bool:
        """True when the run ended with a termination reason (not a failure)."""
        return self.status == "done"

    @property
    def reached(self) -> bool:
        """True when the run reached the goal (a failed run did not)."""
        return self.metrics is not None and self.metrics.reached

    @property
    def collided(self) -> bool:
        """True when the run collided (a failed run has no collision on record)."""
        return self.metrics is not None and self.metrics.collided

    def number(self, column: str) -> float:
        """The value of a numeric column (:meth:`value`) as a float; NaN where the run
        has none (a failed run's metrics, a missing extra)."""
        value = self.value(column)
        return float(value) if isinstance(value, int | float) else math.nan

    def value(self, column: str) -> Cell:
        """The value of one output column (None where the run has none)."""
        if not self.done and column not in _FAILED_KEEPS:
            return None
        if column == "message" and not self.done:
            return self.message or self.error.partition("\n")[0]  # say why it failed
        if column in METRIC_COLUMNS:
            return None if self.metrics is None else getattr(self.metrics, column)
        if column.startswith(SWEEP_PREFIX):
            return dict(self.overrides).get(column.removeprefix(SWEEP_PREFIX))
        extras = dict(self.extras)
        if column in extras:
            return extras[column]
        if column in _FIELD_NAMES:
            value: Cell = getattr(self, column)
            return value
        return None


_FIELD_NAMES: Final = frozenset(f.name for f in fields(RunRecord)) - {"metrics", "extras"}


def cell_text(value: Cell, fmt: str | None = None) -> str:
    """One CSV cell under the convention of this module.

    Parameters
    ----------
    value
        The value; None and NaN give an empty cell, booleans ``true``/``false``.
    fmt
        Format spec of a finite float (e.g. ``".6f"``); None writes the shortest
        round-trip form.
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value) if fmt is None else format(value, fmt)
    return spreadsheet_safe(str(value))


def json_value(value: Any) -> Any:
    """``value`` under the JSON convention of this module (NaN null, inf ``"inf"``)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def float_from_json(value: Any) -> float:
    """The float a :func:`json_value` stands for (null is NaN)."""
    return math.nan if value is None else float(value)  # float("inf") reads "inf"


def sql_value(value: Cell) -> Cell:
    """``value`` for an SQLite cell: NaN NULL, booleans 0/1, infinities as REAL."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def float_from_sql(value: Any) -> float:
    """The float an SQLite cell holds (NULL is NaN)."""
    return math.nan if value is None else float(value)


def row_cells(record: RunRecord, columns: Sequence[str]) -> list[str]:
    """The CSV cells of ``record`` in ``columns`` (formats from :data:`COLUMN_FORMATS`)."""
    return [cell_text(record.value(c), COLUMN_FORMATS.get(c)) for c in columns]


def extra_names(records: Iterable[RunRecord]) -> list[str]:
    """Every extra column name appearing in ``records``, sorted."""
    return sorted({name for r in records for name, _ in r.extras})


def swept_names(records: Iterable[RunRecord]) -> list[str]:
    """Every swept parameter name appearing in ``records``, sorted."""
    return sorted({name for r in records for name, _ in r.overrides})


def run_columns(records: Sequence[RunRecord]) -> list[str]:
    """Columns of an ``evaluate`` ``runs.csv``: :data:`RUN_COLUMNS`, then any extras."""
    return [*RUN_COLUMNS, *extra_names(records)]


def batch_columns(records: Sequence[RunRecord]) -> list[str]:
    """Columns of a batch ``runs.csv``: identity, :data:`RUN_COLUMNS`, scene, sweeps, extras."""
    sweeps = [SWEEP_PREFIX + n for n in swept_names(records)]
    return [
        *BATCH_LEADING_COLUMNS,
        *RUN_COLUMNS,
        *BATCH_SCENE_COLUMNS,
        *sweeps,
        *extra_names(records),
        *BATCH_TRAILING_COLUMNS,
    ]


def write_runs_csv(
    path: Path, records: Sequence[RunRecord], columns: Sequence[str] | None = None
) -> Path:
    """Write ``runs.csv``: a header, then one row a record, in order.

    ``columns`` defaults to :func:`run_columns` of ``records``.
    """
    header = run_columns(records) if columns is None else list(columns)
    with open_output(Path(path), newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(header)
        for record in records:
            writer.writerow(row_cells(record, header))
    return Path(path)


def summary_json(record: RunRecord) -> dict[str, Any]:
    """Outcome and metrics of one run as plain JSON types (``summary.json`` of ``iapf run``)."""
    metrics = {c: json_value(record.value(c)) for c in METRIC_COLUMNS}
    return {
        "scenario": record.scenario,
        "planner": record.planner,
        "plant": record.plant,
        "success": record.reason == Reason.REACHED.value,
        "reason": record.reason,
        "message": record.message,
        "metrics": metrics,
        "extras": {k: json_value(v) for k, v in record.extras},
        "wall_time_s": json_value(record.wall_time_s),
    }
