"""The ``iapf`` command line. Only this package prints or exits.

Each module of this package adds one subcommand through ``register(subparsers)`` and
sets ``func(args) -> int`` on its parser; they are found automatically. Modules whose
name starts with ``_`` are helpers, not subcommands.
"""

from __future__ import annotations

import importlib
import logging
import pkgutil
import sys
from collections.abc import Sequence

from iapf import __version__
from iapf.cli._parser import Parser, parse
from iapf.core.errors import IapfError
from iapf.core.text import visible

#: Exit status after Ctrl-C (128 + SIGINT), as a shell reports it.
INTERRUPTED = 130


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
    return status
