"""``iapf barn`` as a library job: a :class:`BarnConfig` run into a resumable store.

The worlds come from :mod:`iapf.batch.barn` (reading :mod:`iapf.world.barn`), the runs
from the batch engine, on the executor the caller chooses. Into ``out`` go the run
store, the batch engine's ``runs.csv`` and ``summary.csv``, the challenge's tables
(``barn.md``, ``barn_runs.csv``, ``barn_summary.csv``, ``barn_worlds.csv``), the
figure of score against difficulty, the worst worlds animated (``animate`` of them),
then the manifest (listing exactly those files) and the folder's ``index.html``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from iapf.batch.barn import (
    BarnRun,
    BarnSummary,
    BarnWorldInfo,
    available_worlds,
    barn_specs,
    judge_records,
    load_barn_worlds,
    select_worlds,
    summarize_barn,
    worst_worlds,
)
from iapf.batch.barn_tables import write_barn_figure, write_barn_tables
from iapf.batch.executors import ExecutorFactory
from iapf.batch.export import Exported, export_batch
from iapf.batch.runner import BatchReport, OnRecord, run_batch
from iapf.batch.sources import check_plants
from iapf.batch.spec import RunSpec
from iapf.batch.store import RunStore
from iapf.batch.summary import IDEAL_PLANT
from iapf.jobs.config import BarnConfig, job_record
from iapf.jobs.outputs import STORE_MARKER, finish_store_job, is_store_file, scenario_sources
from iapf.jobs.protocol import (
    Job,
    Launch,
    Option,
    Progress,
    field_default,
    force_option,
    names_of,
    quiet_option,
    run_on_executor,
)
from iapf.provenance.outdir import check_out, prepare_out
from iapf.sim.loop import RunResult, Trajectory
from iapf.sim.registry import planner_names, plant_names
from iapf.world.barn import worlds_folder


@dataclass(frozen=True)
class BarnOutput:
    """What :func:`barn` did.

    Parameters
    ----------
    report
        The batch engine's account of the runs (done, skipped, failed).
    worlds
        The worlds run.
    runs, summaries
        Every finished run as the challenge judges it, and the summary per planner ×
        plant.
    exported
        The batch engine's tables (``runs.csv``, ``summary.csv``).
    written
        The job's own files (tables, figure, animations).
    manifest, index
        The manifest and the folder's page.
    """

    report: BatchReport
    worlds: tuple[BarnWorldInfo, ...]
    runs: tuple[BarnRun, ...]
    summaries: tuple[BarnSummary, ...]
    exported: Exported
    written: tuple[Path, ...]
    manifest: Path
    index: Path

    @property
    def markdown(self) -> Path:
        """The summary as Markdown (``barn.md``)."""
        return next(p for p in self.written if p.name == "barn.md")


def barn_worlds(config: BarnConfig) -> list[BarnWorldInfo]:
    """The worlds ``config`` selects, read and validated (every file before any run).

    Raises
    ------
    iapf.core.errors.InputFileError
        The folder or a world or path file is missing or invalid.
    iapf.batch.errors.BatchError
        The selection names no world of the folder, or samples more than it holds.
    """
    folder = worlds_folder(Path(config.folder))
    chosen = select_worlds(available_worlds(folder), config.worlds, config.sample, config.seed)
    worlds = load_barn_worlds(folder, chosen, config.robot)
    if config.sensing == "truth":
        return worlds
    sensed = {"sensing": config.sensing}
    return [replace(w, scenario=w.scenario.model_copy(update=sensed)) for w in worlds]


def barn(
    config: BarnConfig,
    out: Path,
    factory: ExecutorFactory,
    *,
    force: bool = False,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> BarnOutput:
    """Run every run of ``config`` not yet in ``out``'s store, judge, write, manifest.

    Every world is read, then ``out`` checked, before any run; an earlier output of the
    same job (or an interrupted one) is resumed, another job's output is refused unless
    ``force`` (see :func:`iapf.provenance.outdir.prepare_out`). ``on_record`` and
    ``on_start`` report progress as in :func:`iapf.batch.run_batch`.
    """
    check_plants(config.plants)
    worlds = barn_worlds(config)  # every input read before anything is written
    check_out(out)
    specs = barn_specs(worlds, config.planners, config.plants)
    job = job_record(config)
    prepare_out(out, job, force=force, store_file=is_store_file, store_marker=STORE_MARKER)
    hashes = [s.run_hash for s in specs]
    with RunStore(out) as store:
        report = run_batch(
            specs, store, factory, retry_failed=retry_failed, on_record=on_record, on_start=on_start
        )
        exported = export_batch(store, specs, out, figures=False)  # fills the deviations
        records = store.records(hashes)
        runs = judge_records(records, worlds, exported.verdicts)
        summaries = summarize_barn(runs, failed=sum(not r.done for r in records))
        written = write_barn_tables(out, runs, summaries, worlds, config.sensing)
        if config.figures and runs:
            written.append(write_barn_figure(out, runs))
        if config.animate:
            written += _animations(out, store, specs, runs, config)
    _, manifest, index = finish_store_job(  # once the store is closed
        out,
        store,
        hashes,
        [exported.runs_csv, exported.summary_csv, *written],
        job=job,
        scenarios=scenario_sources(specs),
        parameters={
            "worlds": [w.index for w in worlds],
            "robot": config.robot,
            "planners": list(config.planners),
            "plants": list(config.plants),
            "runs": len(specs),
        },
        seeds=[config.seed] if config.sample else [],
    )
    return BarnOutput(
        report,
        tuple(worlds),
        tuple(runs),
        tuple(summaries),
        exported,
        tuple(written),
        manifest,
        index,
    )


def _result(store: RunStore, spec: RunSpec) -> RunResult | None:
    (record,) = store.records([spec.run_hash])
    if not record.done:
        return None
    a = store.load_trajectory(spec.run_hash)
    traj = Trajectory(a["t"], a["x"], a["y"], a["theta"], a["v"], a["omega"], a["obstacles"])
    return RunResult(record, traj)


def _animations(
    out: Path,
    store: RunStore,
    specs: Sequence[RunSpec],
    runs: Sequence[BarnRun],
    config: BarnConfig,
) -> list[Path]:
    """The worst worlds of the first planner: its ideal and first physics run overlaid."""
    from iapf.report.animation import write_animation  # matplotlib on demand

    planner = config.planners[0]
    written: list[Path] = []
    for k in worst_worlds(runs, planner, config.animate):
        name = f"BARN-{k}"
        mine = [s for s in specs if s.scenario.name == name and s.planner == planner]
        mine.sort(key=lambda s: s.plant != IDEAL_PLANT)
        results = [r for r in (_result(store, s) for s in mine[:2]) if r is not None]
        if results:
            path = out / "animations" / f"barn_{k}_{planner}.gif"
            written += write_animation(path, mine[0].scenario, results)
    return written


def _run(config: BarnConfig, launch: Launch, progress: Progress) -> BarnOutput:
    return run_on_executor(barn, config, launch, progress)


_ROBOT = field_default(BarnConfig, "robot")
_PLANNERS = ",".join(field_default(BarnConfig, "planners"))
_PLANTS = ",".join(field_default(BarnConfig, "plants"))

JOB: Job[BarnConfig, BarnOutput] = Job(
    name="barn",
    help="BARN benchmark: its worlds, the challenge's task and score, every plant",
    config=BarnConfig,
    options=lambda: (
        Option(
            "folder",
            field="folder",
            type=Path,
            help="BARN folder (world_K.world, path_files/)",
            to_config=str,
        ),
        Option("--out", type=Path, default=None, help="output folder (and run store)"),
        Option("--export", type=Path, default=None, help="write scenario files here"),
        Option(
            "--worlds",
            field="worlds",
            type=None,
            help="world numbers, e.g. 0-299 or 0,2,10-20 (default: all)",
        ),
        Option("--sample", field="sample", help="uniform sample of N worlds (seeded)"),
        Option("--seed", field="seed", help="seed of the sample (default 0)"),
        Option("--robot", field="robot", type=None, help=f"robot (default {_ROBOT})"),
        Option(
            "--planners",
            field="planners",
            type=names_of(planner_names()),
            help=f"comma-separated (default: {_PLANNERS})",
        ),
        Option(
            "--plants",
            field="plants",
            type=names_of(plant_names()),
            help=f"comma-separated (default: {_PLANTS})",
        ),
        Option(
            "--animate",
            field="animate",
            type=int,
            default=3,
            help="animate the N worst worlds (default 3)",
        ),
        Option(
            "--sensing",
            field="sensing",
            type=None,
            choices=("truth", "lidar"),
            help="what the planners see: the true cylinders, or the laser's (default truth)",
        ),
        Option(
            "--no-figures",
            field="figures",
            action="store_true",
            default=False,
            help="no figure",
            to_config=lambda skip: not skip,
        ),
        Option("--workers", type=int, default=None, help="processes (0: in this process)"),
        Option(
            "--scheduler",
            type=None,
            default=None,
            help="Dask scheduler address (instead of a pool)",
        ),
        quiet_option(),
        force_option(),
    ),
    run=_run,
)
