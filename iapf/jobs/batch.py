"""``iapf batch`` as a library job: a :class:`BatchConfig` run into a resumable store.

The caller chooses the executor (a local pool or a Dask cluster: how to run, not
what), so nothing recorded in a manifest can name a scheduler. The store, the
exports (:func:`iapf.batch.export.export_batch`) and the manifest go into ``out``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from iapf.batch.errors import BatchError
from iapf.batch.executors import ExecutorFactory
from iapf.batch.export import Exported, export_batch
from iapf.batch.options import DEFAULT_RUN_TIMEOUT, scene_config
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
from iapf.jobs.protocol import (
    Job,
    Launch,
    Option,
    Progress,
    force_option,
    quiet_option,
    run_on_executor,
    sensing_option,
)
from iapf.provenance.outdir import check_out, prepare_out
from iapf.sim.registry import PAIR_PLANTS, PAPER_PLANNERS


@dataclass(frozen=True)
class BatchOutput:
    """What :func:`batch` did: the run report, the exports, the manifest and the page,
    and the kind of executor the runs ran on."""

    report: BatchReport
    exported: Exported
    manifest: Path
    index: Path
    executor: str = ""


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
    return BatchOutput(report, exported, manifest, index, factory.kind)


def _run(config: BatchConfig, launch: Launch, progress: Progress) -> BatchOutput:
    batch_plan(config)  # refuse a bad plan before connecting to anything
    return run_on_executor(batch, config, launch, progress, retry_failed=launch.retry_failed)


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _range(text: str) -> tuple[float, float]:
    lo, sep, hi = text.partition("-")
    try:
        a = float(lo)
        b = float(hi) if sep else a
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NUMBER or MIN-MAX") from None
    return a, b


def _obstacles(span: tuple[float, float]) -> dict[str, int]:
    lo, hi = span
    if lo != int(lo) or hi != int(hi):
        raise BatchError(f"--obstacles takes whole numbers, got {lo:g}-{hi:g}")
    return {"min_obstacles": int(lo), "max_obstacles": int(hi)}


def _scene_option(flag: str, name: str, kind: type, metavar: str, help: str) -> Option:
    return Option(
        flag,
        field="scene",
        type=kind,
        default=None,
        metavar=metavar,
        help=help,
        group="random scenes",
        to_config=lambda value: {name: value},
    )


def _check_scene(data: dict[str, Any]) -> None:
    scene_config(data.get("scene", {}))  # a bad random-scene option: one line naming its flag


JOB: Job[BatchConfig, BatchOutput] = Job(
    name="batch",
    help="run many scenarios x planners x parameters x plants into a resumable store",
    config=BatchConfig,
    options=lambda: (
        Option(
            "--scenarios",
            field="scenario_dirs",
            type=Path,
            action="append",
            default=[],
            metavar="DIR",
            help="folder of scenario files (repeatable)",
            group="sources",
            to_config=lambda dirs: [str(d.absolute()) for d in dirs],  # any cwd reproduces
        ),
        Option(
            "--random",
            field="random",
            type=int,
            metavar="N",
            help="N random scenes",
            group="sources",
        ),
        Option(
            "--seed",
            field="seed",
            type=int,
            help="seed of the random scenes (default 0)",
            group="sources",
        ),
        Option(
            "--sweep",
            field="sweep",
            action="append",
            type=None,
            default=[],
            metavar="NAME=V1,V2,...",
            help="grid over a parameter: xi, r, n, eta, ... or SECTION.FIELD "
            "(SECTION a planner's parameter section, as tapf., iapf., dwa., or controller., "
            "simulation., physics.); repeatable",
            group="sources",
        ),
        Option(
            "--obstacles",
            field="scene",
            type=_range,
            default=None,
            metavar="MIN-MAX",
            help="obstacle count (default 1-8)",
            group="random scenes",
            to_config=_obstacles,
        ),
        Option(
            "--radius",
            field="scene",
            type=_range,
            default=None,
            metavar="MIN-MAX",
            help="obstacle radius [m] (default 0.3-0.7)",
            group="random scenes",
            to_config=lambda span: {"min_radius": span[0], "max_radius": span[1]},
        ),
        _scene_option(
            "--min-gap", "min_gap", float, "M", "smallest gap between obstacles [m] (default 0.5)"
        ),
        _scene_option(
            "--clearance",
            "endpoint_clearance",
            float,
            "M",
            "obstacle clearance of start and goal [m] (default 1.0)",
        ),
        _scene_option(
            "--moving-fraction",
            "moving_fraction",
            float,
            "F",
            "probability that an obstacle moves (default 0)",
        ),
        _scene_option(
            "--time-limit",
            "time_limit",
            float,
            "S",
            "simulation time limit of random scenes [s] (default 60)",
        ),
        Option(
            "--planners",
            field="planners",
            type=_names,
            help=f"comma-separated (default {','.join(PAPER_PLANNERS)})",
            group="runs",
        ),
        Option(
            "--plants",
            field="plants",
            type=_names,
            help=f"comma-separated (default {','.join(PAIR_PLANTS)})",
            group="runs",
        ),
        Option(
            "--workers",
            type=int,
            default=None,
            metavar="N",
            help="local worker processes (default: CPU count; 0 runs in this process)",
            group="runs",
        ),
        Option(
            "--scheduler",
            default=None,
            type=None,
            metavar="ADDRESS",
            help="run on an existing Dask cluster (needs iapf[cluster])",
            group="runs",
        ),
        Option(
            "--scheduler-timeout",
            type=float,
            default=10.0,
            metavar="S",
            help="how long to wait for the Dask scheduler [s] (default 10)",
            group="runs",
        ),
        Option(
            "--run-timeout",
            type=float,
            default=DEFAULT_RUN_TIMEOUT,
            metavar="S",
            help="wall-clock limit of one run [s]; a run past it is recorded as failed and the "
            f"batch goes on (default {DEFAULT_RUN_TIMEOUT:g})",
            group="runs",
        ),
        sensing_option(group="runs"),
        Option(
            "--retry-failed",
            action="store_true",
            help="rerun runs stored as failed",
            group="runs",
        ),
        Option(
            "--out",
            type=Path,
            default=Path("batch"),
            metavar="DIR",
            help="store and exports (default ./batch)",
            group="output",
        ),
        Option(
            "--no-figures",
            field="figures",
            action="store_true",
            default=False,
            help="skip the figures",
            group="output",
            to_config=lambda skip: not skip,
        ),
        quiet_option(group="output"),
        force_option(group="output"),
    ),
    run=_run,
    check_data=_check_scene,
)
