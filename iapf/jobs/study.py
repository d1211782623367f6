"""``iapf study`` as a library job: a :class:`StudyJobConfig` run into a resumable store.

The scenes, the runs and the study's tables come from :mod:`iapf.batch.study`; the
caller chooses the executor. Into ``out`` go the run store, the batch engine's
``runs.csv`` and ``summary.csv``, the study's ``study.csv``, ``study_by_count.csv``,
``study.md`` and ``success_vs_obstacles.png``, then the manifest (listing exactly those
files) and the folder's ``index.html``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from iapf.batch.executors import ExecutorFactory
from iapf.batch.export import Exported, export_batch
from iapf.batch.runner import BatchReport, OnRecord, run_batch
from iapf.batch.sources import check_plants
from iapf.batch.spec import RunSpec, with_sensing
from iapf.batch.store import RunStore
from iapf.batch.study import (
    StudyConfig,
    shortest_path_length,
    study_scenes,
    study_specs,
    write_study,
)
from iapf.jobs.config import StudyJobConfig, job_record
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
    names_of,
    quiet_option,
    run_on_executor,
    sensing_option,
)
from iapf.provenance.outdir import check_out, prepare_out
from iapf.sim.registry import PAIR_PLANTS, planner_names, plant_names


@dataclass(frozen=True)
class StudyOutput:
    """What :func:`study` did.

    Parameters
    ----------
    report
        The batch engine's account of the runs (done, skipped, failed).
    scenes
        How many scenes the study generated.
    exported
        The batch engine's tables (``runs.csv``, ``summary.csv``).
    written
        The study's own files: ``study.csv``, ``study_by_count.csv``, ``study.md``
        and the figure, when there is one.
    manifest, index
        The manifest and the folder's page.
    """

    report: BatchReport
    scenes: int
    exported: Exported
    written: tuple[Path, ...]
    manifest: Path
    index: Path

    @property
    def markdown(self) -> Path:
        """The study table as Markdown (``study.md``)."""
        return next(p for p in self.written if p.name == "study.md")


def study_settings(config: StudyJobConfig) -> StudyConfig:
    """The :class:`StudyConfig` of ``config`` (the remaining settings at their defaults)."""
    return StudyConfig(
        seed=config.seed,
        scenes_per_count=config.scenes_per_count,
        max_obstacles=config.max_obstacles,
    )


def _seeds(settings: StudyConfig) -> list[int]:
    """The run seed and the scene seed of each obstacle count."""
    counts = range(settings.min_obstacles, settings.max_obstacles + 1)
    return sorted({settings.seed, *(settings.seed + c for c in counts)})


def _parameters(
    config: StudyJobConfig, settings: StudyConfig, specs: list[RunSpec]
) -> dict[str, object]:
    return {
        "study": asdict(settings),
        "planners": list(config.planners),
        "plants": list(config.plants),
        "sensing": list(config.sensing),
        "runs": len(specs),
    }


def study(
    config: StudyJobConfig,
    out: Path,
    factory: ExecutorFactory,
    *,
    force: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> StudyOutput:
    """Run every run of the study not yet in ``out``'s store, export, write the manifest.

    ``out`` is checked before any scene is generated; an earlier output of the same
    study (or an interrupted one) is resumed, another job's output is refused unless
    ``force`` (see :func:`iapf.provenance.outdir.prepare_out`). ``on_record`` and
    ``on_start`` report progress as in :func:`iapf.batch.run_batch`.
    """
    check_out(out)
    check_plants(config.plants)
    settings = study_settings(config)
    scenes = study_scenes(settings)
    specs = with_sensing(
        study_specs(scenes, config.planners, config.plants, settings.seed), config.sensing
    )
    shortest = {
        sc.name: shortest_path_length(sc, settings.scene_config(len(sc.obstacles))) for sc in scenes
    }
    job = job_record(config)
    prepare_out(out, job, force=force, store_file=is_store_file, store_marker=STORE_MARKER)
    hashes = [s.run_hash for s in specs]
    with RunStore(out) as store:
        report = run_batch(specs, store, factory, on_record=on_record, on_start=on_start)
        exported = export_batch(store, specs, out, figures=False)
        records = store.records(hashes)
    written = write_study(out, records, shortest)
    _, manifest, index = finish_store_job(  # once the store is closed
        out,
        store,
        hashes,
        [exported.runs_csv, exported.summary_csv, *written],
        job=job,
        scenarios=scenario_sources(specs),
        parameters=_parameters(config, settings, specs),
        seeds=_seeds(settings),
    )
    return StudyOutput(report, len(scenes), exported, tuple(written), manifest, index)


def _run(config: StudyJobConfig, launch: Launch, progress: Progress) -> StudyOutput:
    return run_on_executor(study, config, launch, progress)


JOB: Job[StudyJobConfig, StudyOutput] = Job(
    name="study",
    help="robustness study: every planner on random solvable scenes, on each plant",
    config=StudyJobConfig,
    options=lambda: (
        Option("--out", type=Path, required=True, help="output folder (and run store)"),
        Option("--seed", field="seed", help="scene seed (default 2000)"),
        Option(
            "--scenes-per-count",
            field="scenes_per_count",
            help="random solvable scenes for each obstacle count",
        ),
        Option("--max-obstacles", field="max_obstacles", help="obstacle counts 1..N are studied"),
        Option(
            "--planners",
            field="planners",
            type=names_of(planner_names()),
            help="comma-separated (default: all)",
        ),
        Option(
            "--plants",
            field="plants",
            type=names_of(plant_names()),
            help=f"comma-separated (default: {','.join(PAIR_PLANTS)})",
        ),
        sensing_option(),
        Option("--workers", type=int, default=None, help="processes (0: in this process)"),
        quiet_option(),
        force_option(),
    ),
    run=_run,
)
