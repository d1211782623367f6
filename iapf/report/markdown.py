"""The small Markdown subset the package's own tables use, parsed into blocks.

Headings (``#``), paragraphs, bulleted lists (lines starting ``- ``), pipe tables
(``\\|`` inside a cell is a literal bar) and inline code spans. The result is plain data
for the HTML template, which escapes every piece of text: nothing in a Markdown file
reaches the page as markup.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_SPLIT = re.compile(r"(?<!\\)\|")
_RULE = re.compile(r"^\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


@dataclass
class Block:
    """One block: ``kind`` is ``"heading"``, ``"paragraph"``, ``"list"`` or ``"table"``.

    Attributes
    ----------
    kind
        What the block is.
    level
        Heading level (1-6); 0 for other blocks.
    text
        Heading or paragraph text.
    items
        A list's items.
    header, rows
        Table cells (header row and body rows).
    """

    kind: str
    level: int = 0
    text: str = ""
    items: list[str] = field(default_factory=list)
    header: list[str] = field(default_factory=list)
    rows: list[list[str]] = field(default_factory=list)


@dataclass
class Section:
    """Blocks under one level-2 heading (or before the first one)."""

    title: str
    blocks: list[Block] = field(default_factory=list)


def _cells(line: str) -> list[str]:
    body = line.strip()
    body = body[1:] if body.startswith("|") else body
    body = body[:-1] if body.endswith("|") and not body.endswith("\\|") else body
    return [c.strip().replace("\\|", "|") for c in _SPLIT.split(body)]


def parse(text: str) -> list[Block]:
    """The blocks of ``text`` in order; lines that fit no rule join a paragraph."""
    blocks: list[Block] = []
    lines = text.splitlines()
    i = 0
    paragraph: list[str] = []

    def flush() -> None:
        if paragraph:
            blocks.append(Block("paragraph", text=" ".join(paragraph)))
            paragraph.clear()

    while i < len(lines):
        line = lines[i]
        heading = re.match(r"^(#{1,6})\s+(.*)$", line)
        if heading:
            flush()
            blocks.append(Block("heading", len(heading[1]), heading[2].strip()))
        elif line.lstrip().startswith("|") and i + 1 < len(lines) and _RULE.match(lines[i + 1]):
            flush()
            table = Block("table", header=_cells(line))
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                table.rows.append(_cells(lines[i]))
                i += 1
            blocks.append(table)
            continue
        elif line.lstrip().startswith("- "):
            flush()
            if not (blocks and blocks[-1].kind == "list"):
                blocks.append(Block("list"))
            blocks[-1].items.append(line.strip()[2:].strip())
        elif line.strip():
            if blocks and blocks[-1].kind == "list" and not paragraph and line.startswith("  "):
                blocks[-1].items[-1] += " " + line.strip()  # an item's continued line
                i += 1
                continue
            paragraph.append(line.strip())
        else:
            flush()
        i += 1
    flush()
    return blocks


def sections(blocks: list[Block]) -> tuple[str, list[Section]]:
    """The level-1 title and the blocks grouped by level-2 heading."""
    title = ""
    groups = [Section("")]
    for block in blocks:
        if block.kind == "heading" and block.level == 1 and not title:
            title = block.text
        elif block.kind == "heading" and block.level == 2:
            groups.append(Section(block.text))
        else:
            groups[-1].blocks.append(block)
    return title, [g for g in groups if g.blocks or g.title]


def code_spans(text: str) -> list[tuple[str, bool]]:
    """``text`` cut into (piece, is_code) around backtick code spans."""
    parts = re.split(r"(`[^`]*`)", text)
    return [(p[1:-1], True) if p.startswith("`") else (p, False) for p in parts if p]


def cell(text: str) -> str:
    """``text`` as one pipe-table cell: on one line, each ``|`` escaped (``\\|``)."""
    return " ".join(str(text).split()).replace("|", "\\|")
