"""``iapf run`` as a library job: one scenario, one planner, one plant, written to a folder.

Writes ``trajectory.csv`` and ``summary.json`` (:mod:`iapf.sim.runio`) from the run's
record, then ``manifest.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from iapf.core.hashing import safe_stem, sha256_json, slug
from iapf.jobs.config import RunConfig, job_record
from iapf.jobs.protocol import Job, Launch, Option, Progress, absolute_if_exists, force_option
from iapf.provenance.manifest import write_manifest
from iapf.provenance.outdir import prepare_out
from iapf.report.recorder import FrameRecorder
from iapf.sim.loop import RunResult, simulate
from iapf.sim.record import RunRecord
from iapf.sim.registry import make_planner, make_plant, planner_names, plant_names, plant_takes
from iapf.sim.runio import write_run
from iapf.world.scenario import resolve_scenario


@dataclass(frozen=True)
class RunOutput:
    """What :func:`run` produced: the result, its record and the files written."""

    result: RunResult
    record: RunRecord
    files: tuple[Path, ...]


def run(config: RunConfig, out: Path, *, force: bool = False, gui: bool = False) -> RunOutput:
    """Run ``config`` and write its files into ``out`` (checked before the run starts).

    ``gui`` opens PyBullet's window (bullet plant only); it changes nothing recorded.
    """
    scenario = resolve_scenario(config.scenario)
    if config.sensing is not None:
        scenario = scenario.model_copy(update={"sensing": config.sensing})
    job = job_record(config)
    # Planner and plant are built first: a broken plug-in leaves no folder behind.
    planner = make_planner(config.planner, scenario)
    # A plant without a window refuses gui by name (its factory says so).
    options: dict[str, Any] = {"gui": True} if gui else {}
    if config.animate and plant_takes(config.plant, "camera"):
        options["camera"] = True  # the animation shows the simulated robot itself
    plant = make_plant(config.plant, **options)
    recorder = FrameRecorder(plant) if config.animate else None
    try:
        prepare_out(out, job, force=force)
        # Under lidar the loop builds the planner by name, from the laser's map only.
        chosen = config.planner if scenario.sensing == "lidar" else planner
        result = simulate(scenario, chosen, recorder or plant)
    finally:
        plant.close()
    record = result.record
    traj, summary = write_run(record, result.trajectory, out)
    made: list[Path] = []
    if recorder is not None:
        from iapf.report.animation import animate_run  # matplotlib only when animating

        made = animate_run(out, scenario, result, recorder.frames())
    path = Path(config.scenario)
    source = path if path.is_file() else scenario.model_dump_json().encode("utf-8")
    manifest = write_manifest(
        out,
        job=job,
        files=[traj.name, summary.name, *(p.relative_to(out).as_posix() for p in made)],
        scenarios={safe_stem(scenario.name, sha256_json(scenario.model_dump(mode="json"))): source},
        parameters={"planner": config.planner, "plant": config.plant},
        seeds=[],
    )
    return RunOutput(result, record, (traj, summary, *made, manifest))


def default_out(config: RunConfig) -> Path:
    """``run-<scenario>-<planner>-<plant>`` in the current folder (names made safe)."""
    stem = slug(Path(config.scenario).stem)
    return Path(f"run-{stem}-{slug(config.planner)}-{slug(config.plant)}")


def _run(config: RunConfig, launch: Launch, progress: Progress) -> RunOutput:
    return run(config, launch.folder(), force=launch.force, gui=launch.gui)  # one run: no bar


JOB: Job[RunConfig, RunOutput] = Job(
    name="run",
    help="run one scenario with one planner on one plant",
    config=RunConfig,
    options=lambda: (
        Option(
            "scenario",
            field="scenario",
            type=None,
            help="bundled name (EN1..EN6) or a scenario YAML file",
            to_config=absolute_if_exists,
        ),
        Option("--planner", field="planner", choices=planner_names(), help="the planner"),
        Option("--plant", field="plant", choices=plant_names(), help="the plant"),
        Option(
            "--out",
            type=Path,
            default=None,
            help="output folder (default: run-SCENARIO-PLANNER-PLANT, one folder per job, so a "
            "second run of another scenario does not collide with the first)",
        ),
        Option(
            "--sensing",
            field="sensing",
            type=None,
            choices=("truth", "lidar"),
            help="what the planner sees: the true obstacles, or the laser's "
            "(default: the scenario's)",
        ),
        Option("--gui", action="store_true", help="open PyBullet's window (bullet plant)"),
        force_option(),
        Option(
            "--animate",
            field="animate",
            action="store_true",
            help="write animation.gif (+ .mp4); a bullet run is drawn over its ideal twin, "
            "with the simulated robot's camera frames",
        ),
        Option(
            "--check",
            action="store_true",
            help="exit with status 1 when the run does not reach the goal (for scripts)",
        ),
    ),
    run=_run,
    resumable=False,
    default_out=default_out,
)
