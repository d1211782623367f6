"""Run again what an output folder's manifest records, and compare the results file by file.

:func:`reproduce` reads ``DIR/manifest.json`` (:mod:`iapf.provenance.manifest`), validates
the job configuration it records again (:func:`iapf.jobs.config.parse_job`: unknown keys
refused), runs that job through the library into a folder it chose itself, and compares
every file the two manifests list with :func:`compare_folders`. Nothing in a manifest
names an output folder, an executor or a command-line option, so a tampered manifest can
make a re-run differ or be refused, nothing else. Each file gets a :class:`Verdict`:

``identical``
    Same sha256 as recorded.
``identical except volatile``
    A CSV file whose cells are all equal but in the columns the manifest declares
    volatile (wall-clock timing such as ``wall_time_s``), which are not compared; or a
    JSON file equal once the keys of those names are left out.
``volatile, not compared``
    A file the manifest declares volatile as a whole: only its presence is checked.
``within tolerance``
    A CSV file with the same header, the same row count and the same text cells, whose
    numeric cells differ, all within the manifest's tolerance.
``different``
    Anything else, a missing or an extra file included. Figures (PNG) and every other
    non-CSV file are compared by sha256 alone.

The first four pass; the report passes when every file does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Final

from iapf.core.errors import IapfError
from iapf.core.hashing import sha256_json
from iapf.jobs.config import (
    JobConfig,
    job_record,
    parse_job,
)
from iapf.jobs.reproduce_inputs import check_inputs_inside
from iapf.provenance.environment import sha256_file
from iapf.provenance.filecompare import FileComparison as FileComparison
from iapf.provenance.filecompare import Verdict as Verdict
from iapf.provenance.filecompare import compare_csv as compare_csv
from iapf.provenance.filecompare import compare_json
from iapf.provenance.manifest import (
    MANIFEST_NAME,
    FileRecord,
    Manifest,
    ManifestError,
    hash_result_files,
    inside,
    read_manifest,
)
from iapf.provenance.outdir import OutputError, check_out, remove_listed
from iapf.provenance.tolerance import Tolerance

if TYPE_CHECKING:
    pass

#: Suffix of the default folder of a re-run: ``DIR`` is re-run into ``DIR.reproduced``.
REPRODUCED_SUFFIX: Final = ".reproduced"

#: Runs one job configuration into an output folder (the library job, never the CLI).
JobRunner = Callable[[JobConfig, Path], object]


class ReproduceError(IapfError):
    """The recorded command cannot be re-run, or its re-run failed."""


@dataclasses.dataclass(frozen=True)
class ReproduceReport:
    """The outcome of :func:`reproduce` (or of :func:`compare_only`).

    Parameters
    ----------
    original, reproduced
        The recorded folder and the folder of the re-run.
    job
        What was re-run: the job's kind and the sha256 of its configuration; empty
        when nothing was run.
    files
        Per-file comparisons, sorted by path.
    input_differences
        Where the re-run's manifest records other scenarios, parameters or seeds than
        the original's (empty when the same, or when the re-run wrote no manifest).
    environment_differences
        Versions and platform that differ between the two manifests (informative).
    """

    original: Path
    reproduced: Path
    job: str
    files: tuple[FileComparison, ...]
    input_differences: tuple[str, ...] = ()
    environment_differences: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every file is identical or within the stated tolerance."""
        return all(f.verdict.passed for f in self.files)

    def counts(self) -> dict[Verdict, int]:
        """How many files got each verdict (every verdict listed, zeros included)."""
        return {v: sum(f.verdict is v for f in self.files) for v in Verdict}


def default_out(original: Path) -> Path:
    """The default folder of a re-run of ``original``: ``original.reproduced`` beside it."""
    original = Path(original)
    return original.with_name(original.name + REPRODUCED_SUFFIX)


def default_jobs(workers: int = 2) -> dict[str, JobRunner]:
    """The library job of each kind (:data:`iapf.jobs.catalog.JOBS`), run without a
    progress bar on a local pool of ``workers`` processes."""
    from iapf.jobs.catalog import JOBS
    from iapf.jobs.protocol import Launch, Silent

    def runner(kind: str) -> JobRunner:
        def run_job(config: JobConfig, out: Path) -> object:
            return JOBS[kind].run(config, Launch(out, workers=workers), Silent())

        return run_job

    return {kind: runner(kind) for kind in JOBS}


def reproduce(
    original: Path,
    out: Path | None = None,
    *,
    force: bool = False,
    jobs: Mapping[str, JobRunner] | None = None,
) -> ReproduceReport:
    """Re-run the job ``original/manifest.json`` records into ``out`` and compare.

    Parameters
    ----------
    original
        An output folder holding ``manifest.json``.
    out
        Folder of the re-run; default :func:`default_out`. It must not exist, or be
        empty, or (with ``force``) be an earlier iapf output folder.
    force
        Remove from ``out`` exactly the files its own manifest lists, and that manifest.
    jobs
        The job runner of each kind; default :func:`default_jobs`.

    Raises
    ------
    ManifestError
        When the manifest is missing or malformed.
    iapf.jobs.config.JobConfigError
        When the recorded job configuration is invalid or holds an unknown key.
    ReproduceError
        When ``out`` is in the way, or the re-run fails.
    """
    original = Path(original)
    manifest = read_manifest(original)
    config = parse_job(manifest.job, f"{original / MANIFEST_NAME}: job")
    check_inputs_inside(config, original)
    out = default_out(original) if out is None else Path(out)
    if out.resolve() == original.resolve():
        raise ReproduceError(f"{out}: the re-run needs a folder other than the original")
    _clear_out(out, force=force)
    runner = (jobs if jobs is not None else default_jobs())[config.kind]
    try:
        runner(config, out)
    except IapfError as exc:
        raise ReproduceError(f"re-running the recorded {config.kind} job failed: {exc}") from None
    if not (out / MANIFEST_NAME).is_file():
        raise ReproduceError(f"re-running the recorded {config.kind} job wrote no manifest")
    return _report(original, out, manifest, describe_job(config))


def describe_job(config: JobConfig) -> str:
    """``<kind> job, config sha256 <first 12 hex digits>``."""
    return f"{config.kind} job, config sha256 {sha256_json(job_record(config))[:12]}"


def compare_only(original: Path, reproduced: Path) -> ReproduceReport:
    """Compare an existing folder with the one ``original``'s manifest records; run nothing.

    Raises
    ------
    ManifestError
        When ``original``'s manifest is missing or malformed.
    ReproduceError
        When ``reproduced`` is not a folder.
    """
    original, reproduced = Path(original), Path(reproduced)
    manifest = read_manifest(original)
    if not reproduced.is_dir():
        raise ReproduceError(f"{reproduced}: no such folder to compare with")
    return _report(original, reproduced, manifest, "")


def compare_folders(
    original: Path,
    reproduced: Path,
    tolerance: Tolerance,
    recorded: Mapping[str, FileRecord] | None = None,
    produced: Mapping[str, FileRecord] | None = None,
) -> tuple[FileComparison, ...]:
    """Compare every result file of two folders (``manifest.json`` excluded).

    Parameters
    ----------
    original, reproduced
        The two folders.
    tolerance
        What ``reproduced`` is held to.
    recorded
        The original's files as its manifest records them; default: hashed from disk.
        A file whose bytes on disk no longer match its record is reported ``different``.
    produced
        The re-run's files (as :func:`listed_files` of its manifest); default: every
        file under ``reproduced``.

    Returns
    -------
    tuple of FileComparison
        Sorted by path; missing and extra files included.
    """
    original, reproduced = Path(original), Path(reproduced)
    on_disk = hash_result_files(original)
    expected = dict(on_disk if recorded is None else recorded)
    got = dict(hash_result_files(reproduced) if produced is None else produced)
    results: list[FileComparison] = []
    for rel in sorted(set(expected) | set(got)):
        if rel not in got:
            results.append(FileComparison(rel, Verdict.DIFFERENT, "missing from the re-run"))
        elif rel not in expected:
            results.append(FileComparison(rel, Verdict.DIFFERENT, "extra: not in the original"))
        elif got[rel].sha256 == expected[rel].sha256:
            results.append(FileComparison(rel, Verdict.IDENTICAL))
        elif tolerance.is_volatile_file(rel):
            results.append(FileComparison(rel, Verdict.VOLATILE, "declared volatile; bytes differ"))
        elif rel not in on_disk or on_disk[rel].sha256 != expected[rel].sha256:
            results.append(
                FileComparison(
                    rel,
                    Verdict.DIFFERENT,
                    "sha256 differs, and the original file no longer matches its manifest",
                )
            )
        elif rel.lower().endswith(".csv"):
            results.append(compare_csv(original / rel, reproduced / rel, tolerance, rel))
        elif rel.lower().endswith(".json"):
            results.append(compare_json(original / rel, reproduced / rel, tolerance, rel))
        else:
            results.append(FileComparison(rel, Verdict.DIFFERENT, "sha256 differs"))
    return tuple(results)


def format_report(report: ReproduceReport) -> str:
    """The report as a plain-text table, one line a file, with a closing summary."""
    width = max([len("file"), *(len(f.path) for f in report.files)])
    vwidth = max(len(v.value) for v in Verdict)
    lines = []
    if report.job:
        lines.append(f"re-ran: the recorded {report.job}")
    lines.append(f"original: {report.original}   re-run: {report.reproduced}")
    lines += [f"note: inputs differ: {d}" for d in report.input_differences]
    lines += [f"note: environment differs: {d}" for d in report.environment_differences]
    lines.append(f"{'file':<{width}}  {'result':<{vwidth}}  detail")
    lines.append(f"{'-' * width}  {'-' * vwidth}  {'-' * 6}")
    for f in report.files:
        lines.append(f"{f.path:<{width}}  {f.verdict.value:<{vwidth}}  {f.detail}".rstrip())
    counts = ", ".join(f"{n} {v.value}" for v, n in report.counts().items() if n)
    outcome = "reproduced" if report.passed else "NOT reproduced"
    lines.append(f"{len(report.files)} files: {counts or 'none'}: {outcome}")
    return "\n".join(lines)


def listed_files(folder: Path, manifest: Manifest) -> dict[str, FileRecord]:
    """The files ``manifest`` lists that exist inside ``folder``, hashed from disk."""
    out: dict[str, FileRecord] = {}
    for rel in manifest.files:
        path = inside(folder, rel)
        if path is not None and path.is_file():
            out[rel] = FileRecord(sha256_file(path), path.stat().st_size)
    return out


def _report(original: Path, reproduced: Path, manifest: Manifest, job: str) -> ReproduceReport:
    inputs: tuple[str, ...] = ()
    env: tuple[str, ...] = ()
    produced: dict[str, FileRecord] | None = None
    if (reproduced / MANIFEST_NAME).is_file():
        try:
            again = read_manifest(reproduced)
        except ManifestError as exc:
            inputs = (f"the re-run's manifest is unreadable: {exc}",)
        else:
            produced = listed_files(reproduced, again)
            inputs = _input_differences(manifest, again)
            env = _environment_differences(manifest, again)
    files = compare_folders(original, reproduced, manifest.tolerance, manifest.files, produced)
    return ReproduceReport(original, reproduced, job, files, inputs, env)


def _input_differences(a: Manifest, b: Manifest) -> tuple[str, ...]:
    out = []
    for name in sorted(set(a.scenarios) | set(b.scenarios)):
        ra, rb = a.scenarios.get(name), b.scenarios.get(name)
        if ra is None or rb is None:
            out.append(f"scenario {name} only in the {'re-run' if ra is None else 'original'}")
        elif ra.sha256 != rb.sha256:
            out.append(f"scenario {name}: sha256 {ra.sha256[:12]} vs {rb.sha256[:12]}")
    if a.parameters_sha256 != b.parameters_sha256:
        out.append(f"parameters: sha256 {a.parameters_sha256[:12]} vs {b.parameters_sha256[:12]}")
    if a.seeds != b.seeds:
        out.append(f"seeds: {list(a.seeds)[:5]} vs {list(b.seeds)[:5]}")
    return tuple(out)


def _environment_differences(a: Manifest, b: Manifest) -> tuple[str, ...]:
    ea, eb = a.environment(), b.environment()
    return tuple(
        f"{key}: {ea.get(key)} vs {eb.get(key)}"
        for key in sorted(set(ea) | set(eb))
        if ea.get(key) != eb.get(key)
    )


def _clear_out(out: Path, *, force: bool) -> None:
    try:
        check_out(out)
    except OutputError as exc:
        raise ReproduceError(str(exc)) from None
    if not any(out.iterdir()):
        return
    if not force:
        raise ReproduceError(f"{out}: exists and is not empty; remove it, or pass --force")
    if not (out / MANIFEST_NAME).is_file():
        raise ReproduceError(f"{out}: not an iapf output folder (no manifest); not removing it")
    remove_listed(out, read_manifest(out))
