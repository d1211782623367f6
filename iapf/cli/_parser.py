"""The argument parser every subcommand shares: defaults in ``--help``, did-you-mean in errors.

:class:`Parser` is the class of the top-level parser and, through argparse, of every
subcommand's parser. A mistyped subcommand, choice or option gets the closest known
names (``iapf rn`` -> did you mean 'run'?), and an option unknown to a subcommand is
reported with that subcommand's usage, not the top-level one.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from collections.abc import Iterable, Sequence
from typing import Any, NoReturn

_ROLE = re.compile(r":\w+:`~?([^`]*)`")
_CHOICE = re.compile(r"invalid choice: '([^']*)' \(choose from (.*)\)")


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Descriptions as written (examples keep their lines), defaults after each help that
    does not already state its own."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if "default" in text or action.default in (None, False, [], ()):
            return text
        return super()._get_help_string(action)


def suggest(word: str, known: Iterable[str]) -> str:
    """`` (did you mean 'X'?)`` for the names of ``known`` closest to ``word``, or ``""``."""
    close = difflib.get_close_matches(word, list(known), n=2, cutoff=0.6)
    if not close:
        return ""
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)"


class Parser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors name the closest valid names."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        if isinstance(kwargs.get("description"), str):  # a module docstring: no reST markup
            text = _ROLE.sub(r"\1", kwargs["description"])
            kwargs["description"] = text.replace("``", "").replace("::", ":")
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        match = _CHOICE.search(message)
        if match is not None:
            message += suggest(match.group(1), re.findall(r"'([^']*)'", match.group(2)))
        super().error(message)

    def unknown_options(self, extras: Sequence[str]) -> NoReturn:
        """Refuse ``extras`` (arguments this parser does not know), naming close options."""
        first = next((e for e in extras if e.startswith("-")), extras[0])
        name = first.split("=", 1)[0]
        hint = suggest(name, [o for o in self._option_string_actions if o.startswith("--")])
        self.error(f"unrecognized arguments: {' '.join(extras)}{hint}")


def subcommand_parser(parser: argparse.ArgumentParser, command: str) -> Parser | None:
    """The parser of subcommand ``command`` of ``parser``, if it has one."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found = action.choices.get(command)
            return found if isinstance(found, Parser) else None
    return None


def parse(parser: Parser, argv: Sequence[str] | None) -> argparse.Namespace:
    """``parser.parse_args(argv)``, but unknown options are refused by their subcommand."""
    args, extras = parser.parse_known_args(sys.argv[1:] if argv is None else list(argv))
    if extras:
        sub = subcommand_parser(parser, getattr(args, "command", "") or "")
        (sub or parser).unknown_options(extras)
    return args
