"""What the store-backed jobs (``evaluate``, ``batch``, ``study``, ``envelope``) keep in
their output folder.

The run store (:mod:`iapf.batch.store`) lives in the output folder itself (``envelope``
keeps it in a ``store/`` folder inside), so an interrupted job resumes where it
stopped. Its database and lock change with every write (timestamps, page layout) and
are declared volatile; each run's ``.npz`` is a pure function of the run and is
certified like any result file. A job's own files are written with
:mod:`iapf.core.outfile` (see :mod:`iapf.provenance.outdir`), the store's by the store.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Final

from iapf.batch.spec import RunSpec
from iapf.batch.store import DB_NAME, LOCK_NAME, TRAJ_DIR, RunStore
from iapf.core.hashing import canonical_json, safe_stem, sha256_hex
from iapf.provenance.manifest import write_manifest
from iapf.report.html import write_index
from iapf.sim.record import VOLATILE_COLUMNS

#: Store files whose bytes differ between identical runs: only their presence is checked.
STORE_VOLATILE_FILES: Final = (DB_NAME, f"{DB_NAME}-wal", f"{DB_NAME}-shm", LOCK_NAME)
#: The file that marks a folder as holding a (possibly interrupted) job's store.
STORE_MARKER: Final = DB_NAME


def _prefix(under: str) -> str:
    return f"{under.strip('/')}/" if under else ""


def is_store_file(rel: str, under: str = "") -> bool:
    """True for a path (relative to the output folder) that belongs to the run store.

    ``under`` is the store's folder relative to the output folder (``""``: the
    output folder itself).
    """
    prefix = _prefix(under)
    if not rel.startswith(prefix):
        return False
    rest = rel[len(prefix) :]
    return rest in STORE_VOLATILE_FILES or rest.startswith(f"{TRAJ_DIR}/")


def store_files(out: Path, store: RunStore, hashes: Iterable[str]) -> list[str]:
    """The store files of the runs ``hashes``: database, lock and their trajectories,
    relative to ``out`` (the store's own folder may lie below it)."""
    files = [
        (store.root / name).relative_to(out).as_posix()
        for name in STORE_VOLATILE_FILES
        if (store.root / name).is_file()
    ]
    for run_hash in hashes:
        path = store.trajectory_path(run_hash)
        if path.is_file():
            files.append(path.relative_to(out).as_posix())
    return files


def store_tolerance(under: str = "") -> Mapping[str, Any]:
    """The tolerance of a store-backed folder: volatile columns and store files."""
    prefix = _prefix(under)
    return {
        "volatile_columns": list(VOLATILE_COLUMNS),
        "volatile_files": [prefix + name for name in STORE_VOLATILE_FILES],
    }


def scenario_sources(specs: Iterable[RunSpec]) -> dict[str, str | Path | bytes]:
    """Each distinct scenario of ``specs`` by a safe name, as its canonical JSON bytes."""
    sources: dict[str, str | Path | bytes] = {}
    for spec in specs:
        content = canonical_json(spec.scenario.model_dump(mode="json")).encode("utf-8")
        sources.setdefault(safe_stem(spec.scenario.name, sha256_hex(content)), content)
    return sources


def finish_store_job(
    out: Path,
    store: RunStore,
    hashes: Iterable[str],
    written: Iterable[Path],
    *,
    job: Mapping[str, Any],
    scenarios: Mapping[str, str | Path | bytes],
    parameters: Mapping[str, Any],
    seeds: Sequence[int] = (),
    under: str = "",
) -> tuple[list[str], Path, Path]:
    """End a store-backed job: the manifest, then the folder's page.

    The manifest lists the store's files of the runs ``hashes`` and the job's own
    ``written`` files, and declares the store volatile (:func:`store_tolerance`;
    ``under`` is the store's folder). Call it once the store is closed, so no
    ``-wal``/``-shm`` file is listed.

    Returns
    -------
    files, manifest, index
        The listed files relative to ``out``, ``manifest.json`` and ``index.html``.
    """
    files = store_files(out, store, hashes)
    files += [p.relative_to(out).as_posix() for p in written]
    manifest = write_manifest(
        out,
        job=job,
        files=files,
        scenarios=scenarios,
        parameters=parameters,
        seeds=list(seeds),
        tolerance=store_tolerance(under),
    )
    index = write_index(out)  # built from the folder's files, after the manifest
    return files, manifest, index
