"""Output folders: checked before any work, never mixed, and cleared only of our own files.

:func:`check_out` refuses an ``--out`` that cannot be an output folder (an existing
file, a path under a file, a folder that cannot be written) and creates it.
:func:`prepare_out` decides whether a folder already holding files may be used:

- empty (or new): yes;
- it holds a manifest of the same job (same kind and configuration): yes, after
  removing the files that manifest lists, but a resumable store's files, which the
  job reuses (runs already done are not redone);
- it holds a manifest of another job: no, unless ``force``; then exactly the files
  that manifest lists and that lie inside the folder are removed, and nothing else;
- it holds no manifest but a resumable store (an interrupted job): yes, the store is
  resumed;
- it holds files and no manifest: no, whatever ``force`` says; it is not an iapf
  output folder.

Files that stay behind are never certified: a manifest lists only what its job wrote.

Every file a job writes into the folder goes through :mod:`iapf.core.outfile`
(:func:`~iapf.core.outfile.write_output`, :func:`~iapf.core.outfile.open_output`,
:func:`~iapf.core.outfile.output_dir` for a subfolder): never through a link planted
in the folder, never half a file. A new job calls those, not ``open``/``write_text``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path, PurePosixPath
from typing import Any

from iapf.core.errors import IapfError
from iapf.provenance.manifest import MANIFEST_NAME, Manifest, inside, read_manifest


class OutputError(IapfError):
    """An output folder that cannot be used (one line naming it)."""


def check_out(out: Path) -> Path:
    """Refuse an unusable output folder, else create it; returns ``out``.

    Raises
    ------
    OutputError
        ``out`` is an existing non-folder, lies under a file, or cannot be created
        or written.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out}: exists and is not a folder")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"--out {out}: lies under {parent}, which is a file")
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    return out


def prepare_out(
    out: Path,
    job: Mapping[str, Any],
    *,
    force: bool = False,
    store_file: Callable[[str], bool] | None = None,
    store_marker: str | None = None,
) -> list[str]:
    """Make ``out`` ready for ``job`` (see the module docstring); returns what was removed.

    Parameters
    ----------
    out
        The output folder (checked and created by :func:`check_out` first).
    job
        The job record, ``{"kind": ..., "config": {...}}``.
    force
        Replace another job's output: remove the files its manifest lists.
    store_file
        True for a relative path that belongs to the job's resumable store (kept
        when the same job runs again); None when the job has no store.
    store_marker
        The file whose presence marks an interrupted job's store, if the job has one.

    Raises
    ------
    OutputError
        The folder holds another job's output (without ``force``), or files and no
        manifest.
    iapf.provenance.tolerance.ManifestError
        Its manifest is malformed.
    """
    out = check_out(out)
    if not any(out.iterdir()):
        return []
    if not (out / MANIFEST_NAME).is_file():
        if store_marker is not None and (out / store_marker).is_file():
            return []  # an interrupted job: its store is resumed
        raise OutputError(
            f"--out {out}: holds files but no {MANIFEST_NAME}; it is not an iapf output "
            "folder, so nothing in it is touched; choose another folder"
        )
    previous = read_manifest(out)
    if dict(previous.job) == dict(job):
        keep = store_file or (lambda _rel: False)
        return remove_listed(out, previous, keep=keep)
    if not force:
        raise OutputError(
            f"--out {out}: holds the output of another {previous.job['kind']} job; choose "
            "another folder, or pass --force to remove the files its manifest lists"
        )
    return remove_listed(out, previous)


def remove_listed(
    out: Path, manifest: Manifest, keep: Callable[[str], bool] | None = None
) -> list[str]:
    """Remove the files ``manifest`` lists that lie inside ``out`` (not ``keep``), then it.

    Only regular files and links inside ``out`` are removed (a link is removed, never
    its target); folders left empty by the removal are removed too. Everything the
    manifest does not list stays.

    Returns
    -------
    list of str
        The removed paths, relative to ``out``.
    """
    removed: list[str] = []
    for rel in sorted(manifest.files):
        if keep is not None and keep(rel):
            continue
        path = inside(out, rel)
        if path is None or not (path.is_file() or path.is_symlink()):
            continue
        path.unlink()
        removed.append(rel)
        _prune(out, PurePosixPath(rel).parent)
    (out / MANIFEST_NAME).unlink(missing_ok=True)
    return removed


def _prune(out: Path, rel_dir: PurePosixPath) -> None:
    """Remove ``out/rel_dir`` and its parents below ``out`` while they are empty."""
    while rel_dir.parts:
        folder = out / rel_dir
        with contextlib.suppress(OSError):  # not empty, or already gone: stop
            if folder.is_symlink() or next(os.scandir(folder), None) is not None:
                return
            folder.rmdir()
        rel_dir = rel_dir.parent
