"""Batch evaluation at scale: many runs, on a process pool or a Dask cluster, into a store.

A run is a :class:`RunSpec` (scenario, planner, parameter overrides, plant, seed)
with a content hash. :func:`build_specs` turns a :class:`BatchPlan` (scenario
folders, random scenes, sweeps) into runs; :func:`run_batch` executes those not yet
in the :class:`RunStore` on an executor from :func:`make_factory`, recording each as it
finishes; :func:`export_batch` writes ``runs.csv``, ``summary.csv`` and figures.
"""

from __future__ import annotations

from iapf.batch.errors import (
    BatchError,
    PlantUnavailableError,
    SceneGenerationError,
    SchedulerError,
    StoreError,
    SweepError,
)
from iapf.batch.executors import (
    DaskFactory,
    ExecutorFactory,
    ProcessPoolFactory,
    SerialExecutor,
    SerialFactory,
    make_factory,
)
from iapf.batch.export import Exported, export_batch
from iapf.batch.runner import BatchReport, run_batch
from iapf.batch.scenes import SceneConfig, generate_scene, generate_scenes, path_exists
from iapf.batch.sources import BatchPlan, build_specs, check_plants, scenarios_from_dir
from iapf.batch.spec import Fault, RunSpec
from iapf.batch.store import RunStore
from iapf.batch.summary import GroupSummary, summarize, wilson_interval
from iapf.batch.sweep import SweepAxis, apply_overrides, expand, parse_axis
from iapf.batch.worker import RunOutcome, execute

__all__ = [
    "BatchError",
    "BatchPlan",
    "BatchReport",
    "DaskFactory",
    "ExecutorFactory",
    "Exported",
    "Fault",
    "GroupSummary",
    "PlantUnavailableError",
    "ProcessPoolFactory",
    "RunOutcome",
    "RunSpec",
    "RunStore",
    "SceneConfig",
    "SceneGenerationError",
    "SchedulerError",
    "SerialExecutor",
    "SerialFactory",
    "StoreError",
    "SweepAxis",
    "SweepError",
    "apply_overrides",
    "build_specs",
    "check_plants",
    "execute",
    "expand",
    "export_batch",
    "generate_scene",
    "generate_scenes",
    "make_factory",
    "parse_axis",
    "path_exists",
    "run_batch",
    "scenarios_from_dir",
    "summarize",
    "wilson_interval",
]
