"""The one way every output file is written: inside the output folder, never through a link.

A job writes only below the folder the user named (``--out``). A link planted at an
output name (``index.html -> /somewhere/else``) or at a folder on the way
(``trajectories -> /elsewhere``) must not carry the write outside it. Every writer
therefore goes through :func:`open_output` (a text handle; :func:`open_binary_output`
for bytes), :func:`write_output`
(bytes or text) or :func:`replacing` (a fresh path for a tool that wants a name,
such as a video encoder):

- every folder from ``root`` down to the file is opened with ``O_NOFOLLOW``
  relative to its parent (missing ones are created the same way); a link there is
  refused with :class:`UnsafeOutputError`, naming it;
- the bytes go to a fresh temporary file created with ``O_EXCL | O_NOFOLLOW`` in
  that folder, then renamed over the name: a link at the name is replaced, never
  followed, and a reader never sees half a file;
- on any error the temporary file is removed and the old file stays as it was.

``root`` itself is the user's choice and may be a link; it defaults to the file's
own folder, so a caller writing below a subfolder passes the output folder as
``root`` to have the subfolders checked too.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Final

from iapf.core.errors import IapfError

_NOFOLLOW: Final = getattr(os, "O_NOFOLLOW", 0)
_DIRECTORY: Final = getattr(os, "O_DIRECTORY", 0)
_CLOEXEC: Final = getattr(os, "O_CLOEXEC", 0)


class UnsafeOutputError(IapfError):
    """An output path that would write outside the output folder (one line naming it)."""


def _relative(path: Path, root: Path | None) -> tuple[Path, tuple[str, ...]]:
    path = Path(path)
    base = path.parent if root is None else Path(root)
    try:
        rel = path.relative_to(base)
    except ValueError:
        raise UnsafeOutputError(f"{path}: lies outside the output folder {base}") from None
    parts = rel.parts
    if not parts or any(p in ("..", ".") for p in parts):
        raise UnsafeOutputError(f"{path}: not a file name inside the output folder {base}")
    return base, parts


def _refuse_link(base: Path, parts: tuple[str, ...], what: str) -> UnsafeOutputError:
    where = base.joinpath(*parts)
    return UnsafeOutputError(f"{where}: {what}; refusing to write through it")


@contextlib.contextmanager
def output_folder(path: Path, root: Path | None = None) -> Iterator[int]:
    """An open descriptor of ``path``'s folder, every folder below ``root`` checked.

    Missing folders are created. Raises :class:`UnsafeOutputError` when one of them
    is a link or not a folder.
    """
    base, parts = _relative(path, root)
    fd = os.open(base, os.O_RDONLY | _DIRECTORY | _CLOEXEC)
    try:
        for depth, part in enumerate(parts[:-1]):
            with contextlib.suppress(FileExistsError):
                os.mkdir(part, 0o755, dir_fd=fd)
            try:
                child = os.open(part, os.O_RDONLY | _DIRECTORY | _NOFOLLOW | _CLOEXEC, dir_fd=fd)
            except OSError:
                link = os.path.islink(base.joinpath(*parts[: depth + 1]))
                what = "is a link" if link else "is not a folder"
                raise _refuse_link(base, parts[: depth + 1], what) from None
            os.close(fd)
            fd = child
        yield fd
    finally:
        os.close(fd)


def check_not_link(path: Path, root: Path | None = None) -> Path:
    """Refuse ``path`` if it, or a folder between ``root`` and it, is a link; returns it.

    For files another library opens by name (a database): the folders are checked
    (and created) as :func:`output_folder` does, and the name itself must be absent
    or a regular file.
    """
    base, parts = _relative(path, root)
    with output_folder(path, root) as fd:
        try:
            st = os.stat(parts[-1], dir_fd=fd, follow_symlinks=False)
        except FileNotFoundError:
            return Path(path)
    if stat.S_ISLNK(st.st_mode):
        raise _refuse_link(base, parts, "is a link")
    if not stat.S_ISREG(st.st_mode):
        raise _refuse_link(base, parts, "is not a regular file")
    return Path(path)


@contextlib.contextmanager
def _temporary(path: Path, root: Path | None) -> Iterator[tuple[int, str, int]]:
    """A fresh temporary file beside ``path``: (folder fd, its name, its fd); renamed over
    ``path`` on success, removed on failure."""
    base, parts = _relative(path, root)
    name = parts[-1]
    with output_folder(path, root) as dir_fd:
        with contextlib.suppress(FileNotFoundError):
            if stat.S_ISDIR(os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_mode):
                raise _refuse_link(base, parts, "is a folder")
        tmp = f".tmp-{secrets.token_hex(6)}-{name[-100:]}"  # keeps the suffix for tools
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC
        fd = os.open(tmp, flags, 0o644, dir_fd=dir_fd)
        try:
            yield dir_fd, tmp, fd
            os.replace(tmp, name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp, dir_fd=dir_fd)
            raise


@contextlib.contextmanager
def open_output(
    path: Path, *, root: Path | None = None, newline: str | None = None
) -> Iterator[IO[str]]:
    """Open ``path`` for writing UTF-8 text the safe way (see the module docstring):
    folders from ``root`` checked, a fresh temporary file, an atomic rename over
    ``path`` when the block ends without error."""
    with (
        _temporary(path, root) as (_dir_fd, _tmp, fd),
        os.fdopen(fd, "w", encoding="utf-8", newline=newline) as handle,
    ):
        yield handle


@contextlib.contextmanager
def open_binary_output(path: Path, *, root: Path | None = None) -> Iterator[IO[bytes]]:
    """:func:`open_output` for bytes."""
    with _temporary(path, root) as (_dir_fd, _tmp, fd), os.fdopen(fd, "wb") as handle:
        yield handle


def write_output(path: Path, data: str | bytes, *, root: Path | None = None) -> Path:
    """Write ``data`` (text as UTF-8) to ``path`` the safe way; returns ``path``."""
    blob = data.encode("utf-8") if isinstance(data, str) else data
    with _temporary(path, root) as (_dir_fd, _tmp, fd), os.fdopen(fd, "wb") as handle:
        handle.write(blob)
    return Path(path)


@contextlib.contextmanager
def replacing(path: Path, *, root: Path | None = None) -> Iterator[Path]:
    """A fresh, empty temporary file's path for a tool that writes by name; renamed over
    ``path`` when the block ends without error (the tool writes into a file this
    process just created, in a checked folder)."""
    with _temporary(path, root) as (_dir_fd, tmp, fd):
        os.close(fd)
        yield Path(path).parent / tmp


def output_dir(root: Path, rel: str | Path) -> Path:
    """``root/rel`` as a real folder (created, no link on the way), for the files a job
    writes below it; returns its path.

    Raises :class:`UnsafeOutputError` when a folder on the way is a link or a file.
    """
    folder = Path(root) / rel
    with output_folder(folder / "_", root):
        pass
    return folder
