"""Text from a file shown as written: control characters made visible, never obeyed.

A scenario name or a plug-in's message reaches a terminal, a page and a spreadsheet.
There an ANSI escape would recolour or rewrite the terminal, U+202E would reverse what
follows it on the page, and a cell starting with ``=`` would be run as a formula.
:func:`visible` and :func:`spreadsheet_safe` are the one place these are neutralised.
"""

from __future__ import annotations

import re
from typing import Final

#: Characters shown as ``[U+XXXX]``: C0 and C1 controls (ESC of ANSI sequences among
#: them), DEL, and the bidirectional controls that reorder text.
_HIDDEN: Final = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")
#: First characters a spreadsheet reads as the start of a formula.
_FORMULA_START: Final = ("=", "+", "-", "@", "\t", "\r")


def visible(text: str) -> str:
    """``text`` with every control and bidirectional character shown as ``[U+XXXX]``
    (tabs and line breaks kept)."""
    return _HIDDEN.sub(lambda m: f"[U+{ord(m.group()):04X}]", text)


def spreadsheet_safe(text: str) -> str:
    """A text cell a spreadsheet shows as text: one starting like a formula (``=``,
    ``+``, ``-``, ``@``, a tab, a carriage return) and not a number gets a leading ``'``."""
    if not text.startswith(_FORMULA_START):
        return text
    try:
        float(text)
    except ValueError:
        return "'" + text
    return text
