"""``iapf run`` as a library job: one scenario, one planner, one plant, written to a folder.

Writes ``trajectory.csv`` and ``summary.json`` (:mod:`iapf.sim.runio`) from the run's
record, then ``manifest.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from iapf.core.hashing import safe_stem, sha256_json
from iapf.jobs.config import RunConfig, job_record
from iapf.provenance.manifest import write_manifest
from iapf.provenance.outdir import prepare_out
from iapf.report.recorder import FrameRecorder
from iapf.sim.loop import RunResult, simulate
from iapf.sim.record import RunRecord
from iapf.sim.registry import make_planner, make_plant, plant_takes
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
    record = RunRecord.from_result(result)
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
