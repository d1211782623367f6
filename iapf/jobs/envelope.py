"""The validation envelope: where the kinematic result holds under contact dynamics.

Around the default robot and world, one setting at a time is moved along five axes
(:data:`AXES`, :mod:`iapf.jobs.envelope_grid`): wheel friction, motor stall torque,
payload, acceleration limit and sensing latency. Every setting runs the chosen scenes
(EN1-EN6 by default) with IAPF and TAPF on the kinematic, the Bullet and the MuJoCo
plant through the batch engine (:mod:`iapf.batch`: runs are hashed, stored and
resumable in ``DIR/store``), and each physics run is judged against its ideal twin,
and Bullet against MuJoCo, with the declared criterion (:mod:`iapf.analysis.agreement`).

:func:`envelope` is the library job of ``iapf envelope``: an :class:`EnvelopeConfig`
run into ``out`` on the caller's executor, ending with a manifest that lists exactly
the files it wrote, so ``iapf reproduce`` can run it again.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Final

import numpy as np
from numpy.typing import NDArray

from iapf.analysis.agreement import FRECHET_TOLERANCE_M, EnvelopeCell, judge_paths
from iapf.batch import RunSpec, RunStore, make_factory, run_batch
from iapf.batch.executors import ExecutorFactory
from iapf.batch.runner import BatchReport, OnRecord
from iapf.core.outfile import open_output, output_dir, write_output
from iapf.jobs.config import EnvelopeConfig, job_record, make_config
from iapf.jobs.envelope_grid import (
    AXES,
    ENVS,
    PAIRS,
    PLANNERS,
    PLANTS,
    EnvelopeError,
    EnvelopeKey,
    envelope_specs,
    settings,
    vary,
)
from iapf.jobs.outputs import (
    STORE_MARKER,
    finish_store_job,
    is_store_file,
    scenario_sources,
)
from iapf.provenance.outdir import check_out, prepare_out


def judge_envelope(store: RunStore, specs: Mapping[EnvelopeKey, RunSpec]) -> list[EnvelopeCell]:
    """Judge every pair of :data:`PAIRS` of each setting, scene and planner."""
    rows = {r["run_hash"]: r for r in store.rows(s.run_hash for s in specs.values())}
    cells = []
    groups = sorted({k[:4] for k in specs}, key=lambda k: (k[0] != "default", *k))
    for axis, value, env, planner in groups:
        for ref, other in PAIRS:
            a = specs[(axis, value, env, planner, ref)].run_hash
            b = specs[(axis, value, env, planner, other)].run_hash
            if rows[a]["status"] != "done" or rows[b]["status"] != "done":
                why = "a run failed: " + (rows[a]["error"] or rows[b]["error"])
                cell = (rows[a]["reason"], rows[b]["reason"], math.nan, False, why)
            else:
                pa, pb = store.load_trajectory(a), store.load_trajectory(b)
                verdict = judge_paths(
                    (ref, rows[a]["reason"], _xy(pa)), (other, rows[b]["reason"], _xy(pb))
                )
                cell = (
                    rows[a]["reason"],
                    rows[b]["reason"],
                    verdict.frechet_m,
                    verdict.agrees,
                    verdict.reason,
                )
            cells.append(EnvelopeCell(axis, value, env, planner, ref, other, *cell))
    return cells


def _xy(samples: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
    """Positions (S+1, 2) [m] of stored samples."""
    return np.stack([samples["x"], samples["y"]], axis=-1)


def write_csv(cells: Sequence[EnvelopeCell], path: Path) -> Path:
    """``envelope.csv``: one row per judged pair."""
    fields = [f.name for f in dataclasses.fields(EnvelopeCell)]
    with open_output(path, newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        for cell in cells:
            writer.writerow(dataclasses.asdict(cell))
    return path


def verdict_markdown(cells: Sequence[EnvelopeCell]) -> str:
    """The short verdict: per axis, where the kinematic result holds and where it breaks."""
    lines = [
        "# Validation envelope",
        "",
        "Two runs agree when they end for the same reason and their paths' discrete "
        f"Fréchet distance is at most {FRECHET_TOLERANCE_M:g} m. One setting is moved "
        "at a time from the default robot and world.",
        "",
        "| planner | axis | value | ideal↔bullet agree | ideal↔mujoco agree | "
        "bullet↔mujoco agree | worst Fréchet ideal↔physics [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(c.planner, c.axis, c.value) for c in cells}, key=_order)
    for planner, axis, value in keys:
        group = [c for c in cells if (c.planner, c.axis, c.value) == (planner, axis, value)]
        counts = []
        for ref, other in PAIRS:
            pair = [c for c in group if (c.reference, c.other) == (ref, other)]
            counts.append(f"{sum(c.agrees for c in pair)}/{len(pair)}")
        ideal = [c.frechet_m for c in group if c.reference == "kinematic"]
        worst = max((f for f in ideal if not math.isnan(f)), default=math.nan)
        shown = "" if axis == "default" else f"{value:g}"
        lines.append(f"| {planner} | {axis} | {shown} | {' | '.join(counts)} | {worst:.3f} |")
    broken = [c for c in cells if not c.agrees and c.reference == "kinematic"]
    lines += ["", "## Where the kinematic result does not hold", ""]
    if not broken:
        lines.append("Nowhere in this sweep.")
    for c in broken:
        setting = "default" if c.axis == "default" else f"{c.axis} = {c.value:g}"
        lines.append(f"- {c.planner} {c.env}, {setting}, {c.other}: {c.why}")
    return "\n".join(lines) + "\n"


def _order(key: tuple[str, str, float]) -> tuple[str, int, str, float]:
    planner, axis, value = key
    return (planner, axis != "default", axis, value)


#: The run store's folder inside the output folder.
STORE_DIR: Final = "store"


@dataclasses.dataclass(frozen=True)
class EnvelopeOutput:
    """What :func:`envelope` did.

    Parameters
    ----------
    report
        The batch engine's account of the runs (done, skipped, failed).
    cells
        The judged pairs.
    files
        The written files by kind: ``csv``, ``verdict``, one ``heatmap_<planner>``
        each, ``manifest`` and the folder's ``index``.
    """

    report: BatchReport
    cells: tuple[EnvelopeCell, ...]
    files: Mapping[str, Path]


def write_results(cells: Sequence[EnvelopeCell], out: Path) -> dict[str, Path]:
    """``envelope.csv``, ``envelope.md`` and one heatmap per planner, by kind."""
    from iapf.report.envelope import write_heatmaps  # matplotlib only when asked

    files = {"csv": write_csv(cells, out / "envelope.csv")}
    verdict = out / "envelope.md"
    write_output(verdict, verdict_markdown(cells))
    files["verdict"] = verdict
    files.update(write_heatmaps(cells, out))
    return files


def _parameters(config: EnvelopeConfig, runs: int) -> dict[str, object]:
    return {
        "plants": list(PLANTS),
        "pairs": [list(pair) for pair in PAIRS],
        "settings": {axis: list(AXES[axis]) for axis in config.axes},
        "frechet_tolerance_m": FRECHET_TOLERANCE_M,
        "runs": runs,
    }


def envelope(
    config: EnvelopeConfig,
    out: Path,
    factory: ExecutorFactory,
    *,
    force: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> EnvelopeOutput:
    """Run (or resume) the envelope into ``out``; write the results and the manifest.

    ``out`` is checked before any run; an earlier output of the same envelope (or an
    interrupted one) is resumed from ``out/store``, another job's output is refused
    unless ``force`` (see :func:`iapf.provenance.outdir.prepare_out`). ``on_record``
    and ``on_start`` report progress as in :func:`iapf.batch.run_batch`.
    """
    check_out(out)
    specs = envelope_specs(config.envs, config.planners, config.axes)
    job = job_record(config)
    prepare_out(
        out,
        job,
        force=force,
        store_file=partial(is_store_file, under=STORE_DIR),
        store_marker=f"{STORE_DIR}/{STORE_MARKER}",
    )
    with RunStore(output_dir(out, STORE_DIR)) as store:  # no link on the way
        report = run_batch(
            list(specs.values()), store, factory, on_record=on_record, on_start=on_start
        )
        cells = judge_envelope(store, specs)
    written = write_results(cells, out)
    _, manifest, index = finish_store_job(  # once the store is closed
        out,
        store,
        [s.run_hash for s in specs.values()],
        written.values(),
        job=job,
        scenarios=scenario_sources(specs.values()),
        parameters=_parameters(config, len(specs)),
        under=STORE_DIR,
    )
    return EnvelopeOutput(report, tuple(cells), {**written, "manifest": manifest, "index": index})


def run_envelope(
    out: Path,
    *,
    envs: Sequence[str] = ENVS,
    planners: Sequence[str] = PLANNERS,
    axes: Sequence[str] = tuple(AXES),
    workers: int | None = None,
    force: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> tuple[list[EnvelopeCell], dict[str, Path]]:
    """:func:`envelope` of these names on a local pool of ``workers`` (0: this process).

    Returns
    -------
    cells, files
        The judged pairs, and the written files by kind (see :class:`EnvelopeOutput`).

    Raises
    ------
    iapf.jobs.config.JobConfigError
        An unknown scene, planner or axis (one line, naming the field).
    """
    data = {"envs": list(envs), "planners": list(planners), "axes": list(axes)}
    config = make_config("envelope", data)
    assert isinstance(config, EnvelopeConfig)
    factory = make_factory(workers)
    try:
        done = envelope(config, out, factory, force=force, on_record=on_record, on_start=on_start)
    finally:
        factory.close()
    return list(done.cells), dict(done.files)


__all__ = [
    "AXES",
    "ENVS",
    "PLANNERS",
    "EnvelopeError",
    "EnvelopeOutput",
    "envelope",
    "envelope_specs",
    "judge_envelope",
    "run_envelope",
    "settings",
    "vary",
    "verdict_markdown",
    "write_csv",
    "write_results",
]
