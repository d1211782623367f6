"""``iapf evaluate``: every scenario x planner x plant on the batch engine, tables and figures.

The runs are :class:`~iapf.batch.spec.RunSpec` executed by the batch runner into the
run store kept in the output folder, so an interrupted evaluation resumes: finished
runs are not redone. Writes into the output folder:

- ``runs.csv``: one row a run (:data:`iapf.sim.record.RUN_COLUMNS`);
- ``table2.md``: the paper's Table 2 beside ours (kinematic plant);
- ``ideal_vs_physics.md``: ideal | physics per metric, and the deviation per pair;
- ``figures/``: Figure 4 reproduced, a field map per scenario and planner, and an
  ideal-vs-physics overlay per scenario and planner, named by a safe slug of the
  scenario's name and a short hash of its content;
- ``runs.sqlite``, ``trajectories/``: the run store;
- ``manifest.json``: last (:mod:`iapf.provenance.manifest`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from iapf.analysis.stationary_search import has_field
from iapf.batch.executors import make_factory
from iapf.batch.options import check_workers
from iapf.batch.runner import run_batch
from iapf.batch.spec import RunSpec
from iapf.batch.store import RunStore
from iapf.batch.summary import IDEAL_PLANT, fill_deviations
from iapf.batch.verdicts import TwinJudge
from iapf.core.errors import IapfError
from iapf.core.hashing import safe_stem, sha256_json, slug
from iapf.core.outfile import output_dir, write_output
from iapf.jobs.config import EvaluateConfig, job_record
from iapf.jobs.outputs import (
    STORE_MARKER,
    finish_store_job,
    is_store_file,
)
from iapf.jobs.physics_check import judge_evaluation, with_verdicts
from iapf.jobs.protocol import Job, Launch, Option, Progress, force_option, names_of, quiet_option
from iapf.provenance.outdir import prepare_out
from iapf.report.notes import TABLE2_NOTES
from iapf.report.physics_check import ideal_vs_physics_markdown
from iapf.report.tables import table2_markdown
from iapf.sim.loop import RunResult, Trajectory
from iapf.sim.record import RunRecord, write_runs_csv
from iapf.sim.registry import planner_names, plant_names
from iapf.world.scenario import Scenario, bundled_scenarios, load_scenario

OnRecord = Callable[[RunRecord], None]


@dataclass(frozen=True)
class Evaluation:
    """Everything one ``evaluate`` produced.

    Attributes
    ----------
    records
        Every run, in scenario, planner, plant order.
    files
        Every file written, relative to the output folder (the manifest included).
    skipped
        Runs found finished in the folder's store and not redone.
    index
        The folder's report page, ``index.html`` (not in the manifest: it is rebuilt
        from the folder's files, see :mod:`iapf.report.html`).
    """

    records: tuple[RunRecord, ...]
    files: tuple[Path, ...]
    skipped: int = 0
    index: Path | None = None

    @property
    def failed(self) -> int:
        """Runs that raised or whose worker died."""
        return sum(not r.done for r in self.records)


@dataclass(frozen=True)
class _Scene:
    """One scenario of the evaluation: where it came from, its label and its file stem."""

    path: Path
    scenario: Scenario
    label: str
    stem: str


def scenario_files(config: EvaluateConfig) -> list[Path]:
    """The configured scenario files, or the bundled EN1-EN6."""
    return [Path(p) for p in config.scenarios] or list(bundled_scenarios())


def _scenes(files: Sequence[Path]) -> list[_Scene]:
    """Load every file (failing early on a bad one) and name each scenario uniquely.

    A scenario is labelled by its name; when two different scenarios share a name,
    each label gets a short hash of the content, so they share no report row.
    """
    loaded = [(p, load_scenario(p)) for p in files]
    digests = [sha256_json(sc.model_dump(mode="json")) for _, sc in loaded]
    by_name: dict[str, set[str]] = {}
    for (_, sc), digest in zip(loaded, digests, strict=True):
        by_name.setdefault(sc.name, set()).add(digest)
    scenes = []
    for (path, sc), digest in zip(loaded, digests, strict=True):
        stem = safe_stem(sc.name, digest)
        label = sc.name if len(by_name[sc.name]) == 1 else f"{sc.name} ({digest[:8]})"
        scenes.append(_Scene(path, sc, label, stem))
    return scenes


def write_figures(
    out: Path,
    scenes: Sequence[_Scene],
    results: dict[str, RunResult],
    specs: Sequence[RunSpec],
    planners: Sequence[str],
) -> list[Path]:
    """Figure 4, field maps and overlays into ``out/figures``; ``results`` by run hash."""
    from iapf.report import figures as plots  # matplotlib only when figures are wanted
    from iapf.report import overlay as compare_plots

    fig_dir = output_dir(out, "figures")
    scene_of = {id(s.scenario): s for s in scenes}
    kinematic: dict[str, list[RunResult]] = {}
    for spec in specs:
        if spec.plant == IDEAL_PLANT and spec.run_hash in results:
            label = scene_of[id(spec.scenario)].label
            kinematic.setdefault(label, []).append(results[spec.run_hash])
    by_label = {s.label: s.scenario for s in scenes}
    written = [plots.figure4(kinematic, fig_dir / "figure4.png", scenarios=by_label)]
    for scene in dict((s.stem, s) for s in scenes).values():
        for planner in planners:
            if not has_field(planner, scene.scenario):
                continue  # it declares no field to map (dwa, iapf-robust, ...), or refuses it
            name = f"field_{scene.stem}_{slug(planner)}.png"
            written.append(plots.field_map(scene.scenario, planner, fig_dir / name))
    ideal = {
        s.pair_key: results[s.run_hash]
        for s in specs
        if s.plant == IDEAL_PLANT and s.run_hash in results  # a failed twin has no path
    }
    for spec in specs:
        if spec.plant == IDEAL_PLANT or spec.run_hash not in results or spec.pair_key not in ideal:
            continue
        scene = scene_of[id(spec.scenario)]
        path = fig_dir / f"overlay_{scene.stem}_{slug(spec.planner)}_{slug(spec.plant)}.png"
        written.append(
            compare_plots.overlay_figure(
                ideal[spec.pair_key], results[spec.run_hash], path, scenario=scene.scenario
            )
        )
    return list(dict.fromkeys(written))


def _trajectory(store: RunStore, run_hash: str) -> Trajectory:
    a = store.load_trajectory(run_hash)
    return Trajectory(a["t"], a["x"], a["y"], a["theta"], a["v"], a["omega"], a["obstacles"])


def evaluate(
    config: EvaluateConfig,
    out: Path,
    *,
    workers: int = 2,
    force: bool = False,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> Evaluation:
    """Run the evaluation ``config`` describes and write its tables and figures into ``out``.

    Parameters
    ----------
    config
        What to evaluate.
    out
        The output folder; see :func:`iapf.provenance.outdir.prepare_out` for when an
        existing one is used (an interrupted evaluation's folder is resumed).
    workers
        Worker processes (0: in this process).
    force
        Replace another job's output in ``out`` (only the files its manifest lists).
    retry_failed
        Run again the runs the store holds as failed.
    on_record
        Called with each run's record as it is stored (progress).
    on_start
        Called once with (runs to do, runs already stored) before the first run.
    """
    scenes = _scenes(scenario_files(config))  # every file validated before any work
    job = job_record(config)
    prepare_out(out, job, force=force, store_file=is_store_file, store_marker=STORE_MARKER)
    specs = [
        RunSpec(scene.scenario, planner, plant)
        for scene in scenes
        for planner in config.planners
        for plant in config.plants
    ]
    label = {s.run_hash: next(x.label for x in scenes if x.scenario is s.scenario) for s in specs}
    hashes = [s.run_hash for s in specs]

    def recorded(spec: RunSpec, record: RunRecord) -> None:
        if on_record is not None:
            on_record(record)

    factory = make_factory(workers)
    try:
        with RunStore(out) as store:
            report = run_batch(
                specs,
                store,
                factory,
                retry_failed=retry_failed,
                on_record=recorded,
                on_start=on_start,
            )
            fill_deviations(store, hashes, None)
            by_hash = {r.run_hash: r for r in store.records(hashes)}
            records = [by_hash[h] for h in hashes]
            results = {
                h: RunResult(by_hash[h], _trajectory(store, h)) for h in by_hash if by_hash[h].done
            }
            verdicts = judge_evaluation(TwinJudge(store, specs, records), records, label)
    finally:
        factory.close()
    records = with_verdicts(records, verdicts)
    written = [write_runs_csv(out / "runs.csv", records)]
    kinematic = [r for r in records if r.plant == IDEAL_PLANT]
    if kinematic:
        text = table2_markdown(kinematic, TABLE2_NOTES, lambda r: label[r.run_hash])
        written.append(out / "table2.md")
        write_output(written[-1], text)
    if verdicts:
        written.append(out / "ideal_vs_physics.md")
        write_output(written[-1], ideal_vs_physics_markdown(verdicts))
    if config.figures:
        written += write_figures(out, scenes, results, specs, config.planners)
    if config.animate:
        written += _animations(out, scenes, results, specs, workers)
    files, manifest, index = finish_store_job(  # the store is closed
        out,
        store,
        hashes,
        written,
        job=job,
        scenarios={s.stem: s.path for s in scenes},
        parameters={"planners": list(config.planners), "plants": list(config.plants)},
    )
    rel = [Path(f) for f in files] + [manifest.relative_to(out)]
    return Evaluation(tuple(records), tuple(rel), report.skipped, index)


def _animations(
    out: Path,
    scenes: Sequence[_Scene],
    results: dict[str, RunResult],
    specs: Sequence[RunSpec],
    workers: int,
    planner: str = "iapf",
) -> list[Path]:
    """One animation per scene of ``planner``'s runs, the ideal one and every physics one
    overlaid."""
    from iapf.report.animation import write_evaluation_animations  # matplotlib on demand

    order = {IDEAL_PLANT: 0}
    jobs = []
    for scene in scenes:
        runs = sorted(
            (
                results[s.run_hash]
                for s in specs
                if s.scenario is scene.scenario and s.planner == planner and s.run_hash in results
            ),
            key=lambda r: order.get(r.plant, 1),
        )[:3]  # the ideal robot and its physics twins, each labelled by its plant
        if runs:
            folder = output_dir(out, "animations")
            jobs.append((folder / f"{scene.stem}_{planner}.gif", scene.path, runs))
    return write_evaluation_animations(jobs, workers=workers)


def _check(launch: Launch) -> None:
    workers = 2 if launch.workers is None else launch.workers
    if workers < 0:
        raise IapfError(f"--workers must be at least 0, got {workers}")
    check_workers(workers)


def _run(config: EvaluateConfig, launch: Launch, progress: Progress) -> Evaluation:
    def on_record(record: RunRecord) -> None:
        progress.advance(failed=not record.done or record.reason == "fault")

    return evaluate(
        config,
        launch.folder(),
        workers=2 if launch.workers is None else launch.workers,
        force=launch.force,
        retry_failed=launch.retry_failed,
        on_record=on_record,
        on_start=progress.start,
    )


JOB: Job[EvaluateConfig, Evaluation] = Job(
    name="evaluate",
    help="run the bundled scenarios with every planner on every plant (ideal, Bullet, MuJoCo)",
    config=EvaluateConfig,
    options=lambda: (
        Option("--out", type=Path, default=Path("results"), help="output folder"),
        Option("--planners", field="planners", type=names_of(planner_names()), help=None),
        Option("--plants", field="plants", type=names_of(plant_names()), help=None),
        Option(
            "--scenario",
            field="scenarios",
            type=Path,
            action="append",
            default=None,
            help="scenario file (repeatable)",
            to_config=lambda paths: [str(p.absolute()) for p in paths],  # any cwd reproduces
        ),
        Option(
            "--workers",
            type=int,
            default=2,
            help="worker processes (default 2; 0 runs in this one)",
        ),
        Option(
            "--no-figures",
            field="figures",
            action="store_true",
            default=False,
            help="skip the figures",
            to_config=lambda skip: not skip,
        ),
        Option("--retry-failed", action="store_true", help="rerun runs stored as failed"),
        force_option(),
        Option(
            "--animate",
            field="animate",
            action="store_true",
            help="animate the IAPF runs, every plant's robot overlaid and labelled",
        ),
        quiet_option(),
    ),
    run=_run,
    check=_check,
)
