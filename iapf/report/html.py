"""``index.html`` of an output folder, built from the files the folder holds.

The page is made from what is on disk (Markdown and CSV tables, figures,
animations, ``manifest.json``), not from in-memory results, so any command's folder
(``evaluate``, ``batch``, and folders of other commands) gets the same kind of page.
It is self-contained: every link and image is relative to the folder, nothing is
fetched from the network, it reads without JavaScript, and a small inline script
only adds sorting and filtering to the tables. Text from the files is escaped
(Jinja2 autoescape); a link is made only to a regular file inside the folder.
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import quote

from jinja2 import Environment, PackageLoader, select_autoescape

from iapf.core.outfile import write_output
from iapf.core.text import visible
from iapf.report import markdown

INDEX = "index.html"
#: Rows of a CSV table shown on the page; the CSV itself is linked for the rest.
MAX_ROWS = 500
#: Files listed individually; past it the rest are counted per folder.
MAX_FILES = 400
#: Markdown files first in this order, then the rest by name.
_MD_ORDER = ("table2.md", "ideal_vs_physics.md")
#: CSV files first in this order, then the rest by name.
_CSV_ORDER = ("summary.csv", "runs.csv")
#: Manifest fields the page reads, and the JSON type each must have to be shown.
_SHAPES: dict[str, type] = {
    "packages": dict,
    "platform": dict,
    "scenarios": dict,
    "files": dict,
    "job": dict,
    "seeds": list,
}
_IMAGES = (".png", ".svg", ".jpg", ".jpeg")
#: Figures first by these name prefixes (the paper's figure, then ideal against physics).
_FIGURE_ORDER = ("figure", "overlay", "field")
#: How a verdict cell begins, and the CSS class it gets ("agrees", "within tolerance", ...).
_VERDICTS = (
    ("disagree", "bad"),
    ("differ", "bad"),
    ("outside", "bad"),
    ("fail", "bad"),
    # the agreement verdict's failed parts (iapf.analysis.agreement.PARTS)
    ("outcome", "bad"),
    ("path", "bad"),
    ("timing", "bad"),
    ("agree", "good"),
    ("within", "good"),
    ("pass", "good"),
)


@dataclass
class Cell:
    """One table cell: display text, sort key, optional link and tooltip."""

    text: str
    sort: str = ""
    href: str = ""
    title: str = ""
    css: str = ""


@dataclass
class Table:
    """A CSV file as shown: header, rows (at most :data:`MAX_ROWS`), row count."""

    name: str
    header: list[str]
    rows: list[list[Cell]]
    total: int


@dataclass
class Media:
    """A figure or an animation: its relative URL, caption and companion files."""

    src: str
    caption: str
    extra: list[tuple[str, str]] = field(default_factory=list)


def _href(rel: Path) -> str:
    return quote(rel.as_posix())


def _inside(folder: Path, value: str) -> Path | None:
    """``value`` as a path of a regular file inside ``folder`` (no symlinks), else None."""
    if not value or len(value) > 500 or "\x00" in value or value.startswith(("/", "\\")):
        return None
    candidate = folder / value
    try:
        resolved = candidate.resolve()
        if resolved.is_relative_to(folder.resolve()) and candidate.is_file():
            return resolved.relative_to(folder.resolve())
    except (OSError, ValueError):
        return None
    return None


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _fmt(text: str) -> str:
    value = _number(text)
    if value is None or text.strip().lstrip("-").isdigit():
        return text
    return f"{value:.4g}"


def _verdict(text: str) -> str:
    if "≠" in text:  # Table 2 marks an outcome unlike the paper's so
        return "bad"
    lowered = text.strip().lower()
    return next((css for start, css in _VERDICTS if lowered.startswith(start)), "")


def _merged_columns(header: list[str]) -> list[tuple[str, list[int], str]]:
    """(display name, source column indices, style) with intervals and spreads merged.

    ``P_ci95_low`` and ``P_ci95_high`` right after a column named ``P...`` join it as
    ``value [low, high]``; ``X_std_U`` right after ``X_mean_U`` joins it as
    ``mean ± std``.
    """
    out: list[tuple[str, list[int], str]] = []
    i = 0
    while i < len(header):
        name, ahead = header[i], header[i + 1 : i + 3]
        if (
            len(ahead) == 2
            and ahead[0].endswith("_ci95_low")
            and ahead[1] == ahead[0][: -len("low")] + "high"
            and name.startswith(ahead[0][: -len("_ci95_low")])
        ):
            out.append((f"{name} [95% CI]", [i, i + 1, i + 2], "ci"))
        elif "_mean_" in name and ahead[:1] == [name.replace("_mean_", "_std_")]:
            out.append((name.replace("_mean_", " mean ± std "), [i, i + 1], "pm"))
        else:
            out.append((name, [i], ""))
        i += len(out[-1][1])
    return out


def _cell(folder: Path, values: list[str], style: str) -> Cell:
    main = values[0]
    sort = main if _number(main) is not None else main.lower()
    if style == "ci":
        return Cell(f"{_fmt(main)} [{_fmt(values[1])}, {_fmt(values[2])}]", sort)
    if style == "pm":
        spread = f" ± {_fmt(values[1])}" if values[1] else ""
        return Cell(_fmt(main) + spread, sort)
    path_like = ("/" in main or "." in main) and _number(main) is None
    target = _inside(folder, main) if path_like else None
    if target is not None:
        return Cell(target.name, main, href=_href(target), title=main)
    if len(main) == 64 and all(c in "0123456789abcdef" for c in main):
        return Cell(main[:12] + "…", main, title=main)  # a hash: short, full in the tooltip
    return Cell(_fmt(main), sort, css=_verdict(main))


def read_table(folder: Path, path: Path) -> Table:
    """A CSV file of ``folder`` as a :class:`Table` (formatted, linked, capped)."""
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader, [])
        rows = list(reader)
    columns = _merged_columns(header)
    shown = []
    for row in rows[:MAX_ROWS]:
        padded = row + [""] * (len(header) - len(row))
        shown.append([_cell(folder, [padded[i] for i in cols], s) for _, cols, s in columns])
    return Table(path.relative_to(folder).as_posix(), [c[0] for c in columns], shown, len(rows))


def _ordered(paths: list[Path], first: tuple[str, ...]) -> list[Path]:
    rank = {name: i for i, name in enumerate(first)}
    return sorted(paths, key=lambda p: (rank.get(p.name, len(rank)), p.as_posix()))


def _document(folder: Path, path: Path) -> dict[str, Any]:
    title, groups = markdown.sections(markdown.parse(path.read_text(encoding="utf-8")))
    named = [g for g in groups if g.title]
    return {
        "name": path.relative_to(folder).as_posix(),
        "title": title or path.stem,
        "intro": [g for g in groups if not g.title],
        "sections": named,
        # Several same-shaped sections (one per planner, say) read best side by side.
        "side_by_side": len(named) > 1,
    }


def _files(folder: Path) -> list[Path]:
    """Regular files under ``folder`` (relative), symlinks and hidden entries left out."""
    found = []
    for root, dirs, names in os.walk(folder):
        dirs[:] = sorted(
            d for d in dirs if not d.startswith(".") and not Path(root, d).is_symlink()
        )
        for name in sorted(names):
            path = Path(root, name)
            if not name.startswith(".") and not path.is_symlink() and name != INDEX:
                found.append(path.relative_to(folder))
    return found


def _media(files: list[Path]) -> tuple[list[Media], list[Media]]:
    """Figures (static images) and animations (GIFs, with their MP4 beside them)."""
    names = {f.as_posix() for f in files}
    figures, animations = [], []
    for f in files:
        caption = f.stem.replace("_", " ")
        if f.suffix.lower() == ".gif":
            mp4 = f.with_suffix(".mp4").as_posix()
            extra = [(quote(mp4), "MP4")] if mp4 in names else []
            animations.append(Media(_href(f), caption, extra))
        elif f.suffix.lower() in _IMAGES and not f.name.startswith("screenshot"):
            figures.append(Media(_href(f), caption))

    def rank(m: Media) -> tuple[int, str]:
        name = m.src.rsplit("/", 1)[-1]
        first = [i for i, p in enumerate(_FIGURE_ORDER) if name.startswith(p)]
        return (first[0] if first else len(_FIGURE_ORDER), m.src)

    return sorted(figures, key=rank), animations


def _manifest(folder: Path) -> dict[str, Any] | None:
    path = folder / "manifest.json"
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict):
        return None
    # The page reads these shapes; a field of another shape is left out, not trusted.
    clean = {k: v for k, v in data.items() if k not in _SHAPES or isinstance(v, _SHAPES[k])}
    scenarios = clean.get("scenarios", {})
    clean["scenarios"] = {k: v for k, v in scenarios.items() if isinstance(v, dict)}
    files = clean.get("files", {})
    clean["files"] = {k: v for k, v in files.items() if isinstance(v, dict)}
    return clean


def page_context(folder: Path) -> dict[str, Any]:
    """Everything the template shows, read from the files in ``folder``."""
    files = _files(folder)
    manifest = _manifest(folder)
    top = [f for f in files if len(f.parts) == 1]
    docs = [
        _document(folder, folder / f)
        for f in _ordered([f for f in top if f.suffix == ".md"], _MD_ORDER)
    ]
    tables = [
        read_table(folder, folder / f)
        for f in _ordered([f for f in top if f.suffix == ".csv"], _CSV_ORDER)
    ]
    figures, animations = _media(files)
    hashes = (manifest or {}).get("files", {})
    listing = [
        {
            "href": _href(f),
            "name": f.as_posix(),
            "size": (folder / f).stat().st_size,
            "sha256": (hashes.get(f.as_posix()) or {}).get("sha256", ""),
        }
        for f in files[:MAX_FILES]
    ]
    job = (manifest or {}).get("job") or {}
    kind = str(job.get("kind") or "results")
    return {
        "title": f"iapf {kind}: {folder.resolve().name}",
        "kind": kind,
        "manifest": manifest,
        "manifest_json": json.dumps(manifest, indent=2, sort_keys=True) if manifest else "",
        "job_config": config_rows(job.get("config", {})) if job else [],
        "documents": docs,
        "tables": tables,
        "figures": figures,
        "animations": animations,
        "files": listing,
        "more_files": max(0, len(files) - MAX_FILES),
        "max_rows": MAX_ROWS,
        "code_spans": markdown.code_spans,
        "verdict": _verdict,
    }


def _environment() -> Environment:
    return Environment(
        loader=PackageLoader("iapf.report", "templates"),
        autoescape=select_autoescape(("html", "j2")),
        trim_blocks=True,
        lstrip_blocks=True,
    )


def config_rows(config: Any) -> list[tuple[str, str]]:
    """A job's configuration as (setting, value) rows: nested settings dotted, lists
    joined by commas, other values as JSON."""
    rows: list[tuple[str, str]] = []

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict) and value:
            for key in sorted(value):
                walk(f"{prefix}.{key}" if prefix else str(key), value[key])
        elif isinstance(value, list | tuple):
            rows.append((prefix, ", ".join(str(v) for v in value) if value else "(none)"))
        elif isinstance(value, str):
            rows.append((prefix, value))
        else:
            rows.append((prefix, json.dumps(value)))

    walk("", config if isinstance(config, dict) else {"config": config})
    return rows


def render_index(folder: Path) -> str:
    """The HTML of ``folder``'s page (see :func:`write_index`)."""
    return _environment().get_template("index.html.j2").render(**page_context(folder))


def write_index(folder: Path) -> Path:
    """Write ``folder/index.html`` from the files in ``folder`` and return its path."""
    return write_output(folder / INDEX, visible(render_index(folder)))
