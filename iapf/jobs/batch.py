"""``iapf batch`` as a library job: a :class:`BatchConfig` run into a resumable store.

The caller chooses the executor (a local pool or a Dask cluster: how to run, not
what), so nothing recorded in a manifest can name a scheduler. The store, the
exports (:func:`iapf.batch.export.export_batch`) and the manifest go into ``out``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from iapf.batch.executors import ExecutorFactory
from iapf.batch.export import Exported, export_batch
from iapf.batch.runner import BatchReport, OnRecord, run_batch
from iapf.batch.sources import BatchPlan, build_specs, check_plants
from iapf.batch.spec import with_sensing
from iapf.batch.store import RunStore
from iapf.batch.summary import IDEAL_PLANT
from iapf.batch.sweep import parse_axis
from iapf.jobs.config import BatchConfig, job_record
from iapf.jobs.outputs import (
    STORE_MARKER,
    finish_store_job,
    is_store_file,
    scenario_sources,
)
from iapf.provenance.outdir import check_out, prepare_out


@dataclass(frozen=True)
class BatchOutput:
    """What :func:`batch` did: the run report, the exports, the manifest and the page."""

    report: BatchReport
    exported: Exported
    manifest: Path
    index: Path


def batch_plan(config: BatchConfig) -> BatchPlan:
    """The :class:`BatchPlan` of ``config`` (sweep axes parsed, plants checked)."""
    plan = BatchPlan(
        scenario_dirs=tuple(Path(d) for d in config.scenario_dirs),
        random=config.random,
        seed=config.seed,
        scene=config.scene,
        planners=config.planners,
        plants=config.plants,
        sweep=tuple(parse_axis(s) for s in config.sweep),
    )
    check_plants(plan.plants)
    return plan


def batch(
    config: BatchConfig,
    out: Path,
    factory: ExecutorFactory,
    *,
    force: bool = False,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> BatchOutput:
    """Run every run of ``config`` not yet in ``out``'s store, export, write the manifest.

    ``out`` is checked before any scene is generated; an earlier output of the same
    batch (or an interrupted one) is resumed, another job's output is refused unless
    ``force`` (see :func:`iapf.provenance.outdir.prepare_out`).
    """
    check_out(out)
    plan = batch_plan(config)
    specs = with_sensing(build_specs(plan), config.sensing)
    job = job_record(config)
    prepare_out(out, job, force=force, store_file=is_store_file, store_marker=STORE_MARKER)
    with RunStore(out) as store:
        report = run_batch(
            specs, store, factory, retry_failed=retry_failed, on_record=on_record, on_start=on_start
        )
        # ideal-vs-physics pairs are computed on the executor, if there can be any
        pairs = IDEAL_PLANT in plan.plants and len(plan.plants) > 1
        executor = factory.new() if pairs else None
        try:
            exported = export_batch(store, specs, out, executor, figures=config.figures)
        finally:
            if executor is not None:
                executor.shutdown(wait=True)
    _, manifest, index = finish_store_job(  # once the store is closed
        out,
        store,
        [s.run_hash for s in specs],
        [exported.runs_csv, exported.summary_csv, *exported.figures],
        job=job,
        scenarios=scenario_sources(specs),
        parameters={
            "planners": list(plan.planners),
            "plants": list(plan.plants),
            "sensing": list(config.sensing),
            "sweep": {a.name: list(a.values) for a in plan.sweep},
            "random": plan.random,
            "scene": asdict(plan.scene),
            "runs": len(specs),
        },
        seeds=[plan.seed] if plan.random else [],
    )
    return BatchOutput(report, exported, manifest, index)
