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
from collections.abc import Callable, Iterable, Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Final

from iapf.analysis.agreement import (
    FRECHET_TOLERANCE_M,
    PARTS,
    TIE,
    EnvelopeCell,
    loads,
    stress_note,
    verdict_rule,
)
from iapf.batch import RunSpec, RunStore, make_factory, run_batch
from iapf.batch.executors import ExecutorFactory
from iapf.batch.runner import BatchReport, OnRecord
from iapf.batch.spec import with_sensing
from iapf.batch.verdicts import TwinJudge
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
from iapf.jobs.protocol import (
    Job,
    Launch,
    Option,
    Progress,
    force_option,
    quiet_option,
    run_on_executor,
)
from iapf.provenance.outdir import check_out, prepare_out


def judge_envelope(store: RunStore, specs: Mapping[EnvelopeKey, RunSpec]) -> list[EnvelopeCell]:
    """Judge every pair of :data:`PAIRS` of each setting, scene and planner."""
    records = {r.run_hash: r for r in store.records(s.run_hash for s in specs.values())}
    judge = TwinJudge(store, specs.values(), records.values())
    cells = []
    groups = sorted({k[:4] for k in specs}, key=lambda k: (k[0] != "default", *k))
    for axis, value, env, planner in groups:
        for ref, other in PAIRS:
            a = records[specs[(axis, value, env, planner, ref)].run_hash]
            b = records[specs[(axis, value, env, planner, other)].run_hash]
            where = (axis, value, env, planner, ref, other, a.reason, b.reason)
            if not (a.done and b.done):
                why = "a run failed: " + (a.error or b.error)
                cell = EnvelopeCell(*where, math.nan, False, why, agreement="failed")
            else:
                verdict = judge.judge(a, b)
                extras = dict(b.extras)
                cell = EnvelopeCell(
                    *where,
                    verdict.frechet_m,
                    verdict.agrees,
                    verdict.reason,
                    agreement=verdict.agreement,
                    rms_m=verdict.rms_m,
                    time_delta_s=verdict.time_delta_s,
                    torque_saturated_fraction=_figure(extras, "torque_saturated_fraction"),
                    slip_peak_mps=_figure(extras, "slip_peak_mps"),
                )
            cells.append(cell)
    return cells


def _figure(extras: Mapping[str, object], name: str) -> float:
    """A physics figure of a run's extras (NaN when the run has none)."""
    value = extras.get(name)
    return float(value) if isinstance(value, int | float) else math.nan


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
    """The short verdict: per setting, where the kinematic result holds and where it
    breaks, which part of the verdict broke, and what the motors and wheels did."""
    lines = [
        "# Validation envelope",
        "",
        verdict_rule(),
        "",
        "Per setting, agreeing pairs out of the scenes (ties, where the ideal run is",
        "bistable, in brackets), the parts that failed, the worst Fréchet and time-aligned",
        "RMS against the ideal, the largest time-to-goal difference, and the largest torque",
        "saturation and wheel slip of the physics runs.",
        "",
        "| planner | axis | value | ideal↔bullet | ideal↔mujoco | bullet↔mujoco | failed "
        "| Fréchet [m] | RMS [m] | Δt [s] | torque saturated | slip [m/s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(c.planner, c.axis, c.value) for c in cells}, key=_order)
    for planner, axis, value in keys:
        group = [c for c in cells if (c.planner, c.axis, c.value) == (planner, axis, value)]
        counts = []
        for ref, other in PAIRS:
            pair = [c for c in group if (c.reference, c.other) == (ref, other)]
            tied = sum(c.agreement == TIE for c in pair)
            counts.append(
                f"{sum(c.agrees for c in pair)}/{len(pair)}" + (f" ({tied})" if tied else "")
            )
        ideal = [c for c in group if c.reference == "kinematic"]
        failed = sorted({p for c in ideal for p in c.agreement.split("+") if p in PARTS})
        shown = "" if axis == "default" else f"{value:g}"
        lines.append(
            f"| {planner} | {axis} | {shown} | {' | '.join(counts)} | {'+'.join(failed) or '-'} "
            f"| {_worst(c.frechet_m for c in ideal):.3f} | {_worst(c.rms_m for c in ideal):.3f} "
            f"| {_worst(abs(c.time_delta_s) for c in ideal):.1f} "
            f"| {_worst(c.torque_saturated_fraction for c in ideal):.1%} "
            f"| {_worst(c.slip_peak_mps for c in ideal):.2f} |"
        )
    lines += ["", *_causes(cells)]
    default = [_figures(c) for c in cells if c.axis == "default" and c.reference == "kinematic"]
    note = stress_note(default)
    if note:
        lines += ["", f"At the default setting: {note[0].lower()}{note[1:]}"]
    broken = [c for c in cells if c.reference == "kinematic" and not c.agrees]
    lines += ["", "## Where the kinematic result does not hold", ""]
    differing = [c for c in broken if c.agreement != TIE]
    if not differing:
        lines.append("Nowhere in this sweep.")
    lines += [f"- {_where(c)}: {c.why}" for c in differing]
    ties = [c for c in broken if c.agreement == TIE]
    lines += ["", "## Ties: the ideal run is bistable, no plant to blame", ""]
    if not ties:
        lines.append("None.")
    lines += [f"- {_where(c)}: {c.why}" for c in ties]
    return "\n".join(lines) + "\n"


def _figures(c: EnvelopeCell) -> dict[str, float]:
    """The physics figures of a cell's other run, by extra name (finite ones)."""
    named = {
        "torque_saturated_fraction": c.torque_saturated_fraction,
        "slip_peak_mps": c.slip_peak_mps,
    }
    return {k: v for k, v in named.items() if math.isfinite(v)}


def _causes(cells: Sequence[EnvelopeCell]) -> list[str]:
    """Per setting where an ideal pair disagrees: what the physics runs loaded there
    (motors, traction) or, when neither, contact; and which parts failed."""
    lines = ["## Where motors, traction and contact change the result", ""]
    settings_: dict[tuple[str, str, float], list[EnvelopeCell]] = {}
    for c in cells:
        if c.reference == "kinematic" and not c.agrees and c.agreement not in (TIE, "failed"):
            settings_.setdefault((c.planner, c.axis, c.value), []).append(c)
    if not settings_:
        lines.append("Nowhere in this sweep.")
    for (planner, axis, value), group in sorted(settings_.items(), key=lambda kv: _order(kv[0])):
        causes = sorted({x for c in group for x in (loads(_figures(c)) or ("contact",))})
        parts = sorted({p for c in group for p in c.agreement.split("+")})
        setting = "default" if axis == "default" else f"{axis} = {value:g}"
        lines.append(
            f"- {planner}, {setting}: {' and '.join(causes)} "
            f"({len(group)} pairs; failed {', '.join(parts)})"
        )
    return lines


def _where(c: EnvelopeCell) -> str:
    setting = "default" if c.axis == "default" else f"{c.axis} = {c.value:g}"
    return f"{c.planner} {c.env}, {setting}, {c.other}"


def _worst(values: Iterable[float]) -> float:
    """The largest finite value (NaN when there is none)."""
    return max((v for v in values if math.isfinite(v)), default=math.nan)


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
        "sensing": config.sensing,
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
    sensed = with_sensing(list(specs.values()), (config.sensing,))
    specs = dict(zip(specs, sensed, strict=True))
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


def _run(config: EnvelopeConfig, launch: Launch, progress: Progress) -> EnvelopeOutput:
    return run_on_executor(envelope, config, launch, progress)


def _names(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _scenes(names: Sequence[str]) -> list[str]:
    """Scenario files as absolute paths (any cwd can reproduce); names as given."""
    return [str(Path(n).absolute()) if Path(n).is_file() else n for n in names]


JOB: Job[EnvelopeConfig, EnvelopeOutput] = Job(
    name="envelope",
    help="sweep friction, torque, payload, acceleration and latency; judge agreement",
    config=EnvelopeConfig,
    options=lambda: (
        Option("--out", type=Path, required=True, help="output folder (resumable)"),
        Option(
            "--envs",
            field="envs",
            type=_names,
            default=list(ENVS),
            help="comma-separated bundled scene names or scenario files (default EN1-EN6)",
            to_config=_scenes,
        ),
        Option(
            "--planners",
            field="planners",
            type=_names,
            default=list(PLANNERS),
            help="any of iapf, tapf",
        ),
        Option(
            "--axes",
            field="axes",
            type=_names,
            default=list(AXES),
            help=f"any of {', '.join(AXES)}",
        ),
        Option(
            "--sensing",
            field="sensing",
            type=None,
            choices=("truth", "lidar"),
            help="what the planners see: the true obstacles, or the laser's (default truth)",
        ),
        Option("--workers", type=int, default=None, help="processes (0: in this one)"),
        quiet_option(),
        force_option(),
    ),
    run=_run,
)


__all__ = [
    "AXES",
    "ENVS",
    "JOB",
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
