"""The ``iapf`` command line. Only this package prints or exits.

Each module of this package adds one subcommand through ``register(subparsers)`` and
sets ``func(args) -> int`` on its parser; they are found automatically. Modules whose
name starts with ``_`` are helpers, not subcommands. A job's subcommand is a
:class:`iapf.cli._job.Command` (its ``register``), built from the job's declaration.
"""

from __future__ import annotations

import errno
import importlib
import logging
import pkgutil
import sqlite3
import sys
from collections.abc import Sequence

from iapf import __version__
from iapf.cli._parser import Parser, parse
from iapf.core.errors import IapfError
from iapf.core.text import visible

#: Exit status after Ctrl-C (128 + SIGINT), as a shell reports it.
INTERRUPTED = 130
#: OS errors that mean the disk (or the user's quota) is full.
_FULL = frozenset({errno.ENOSPC, errno.EDQUOT})


def build_parser() -> Parser:
    """The argument parser with every subcommand registered."""
    parser = Parser(prog="iapf", description="IAPF motion planning for a differential-drive robot.")
    parser.add_argument("--version", action="version", version=f"iapf {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit status (2 for bad input, 130 on Ctrl-C)."""
    parser = build_parser()
    args = parse(parser, argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        status: int = args.func(args)
    except IapfError as exc:
        print(f"iapf: error: {visible(str(exc))}", file=sys.stderr)
        for more in getattr(exc, "more", ()) if args.verbose else ():
            print(f"iapf: error: also {visible(more)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # files already written stay; a batch resumes from its store when run again
        print("iapf: interrupted", file=sys.stderr)
        return INTERRUPTED
    except (OSError, sqlite3.OperationalError) as exc:
        full = getattr(exc, "errno", None) in _FULL or "disk is full" in str(exc)
        if not full:
            raise
        print(f"iapf: error: {_disk_full(args)}", file=sys.stderr)
        return 2
    return status


def _disk_full(args: object) -> str:
    """The one line for a disk that filled up while a job wrote its outputs."""
    out = getattr(args, "out", None)
    where = f"writing to {visible(str(out))}" if out is not None else "writing the outputs"
    return (
        f"no space left on the device while {where}; what was written before is kept "
        "whole (a batch keeps its finished runs): free some space and run the same "
        "command again"
    )
