"""The output folder's ``index.html``: made from the folder's files, escaped, self-contained."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from PIL import Image

from iapf.report import markdown
from iapf.report.html import MAX_ROWS, page_context, render_index, write_index

TABLE2 = """# Table 2: paper and ours

Each cell: `paper / ours`.

## iapf

| criterion | EN1 |
|---|---|
| GR | Y / Y |

## tapf

| criterion | EN1 |
|---|---|
| GR | Y ≠ N |
"""

SUMMARY = (
    "planner,plant,runs,successes,success_rate,success_ci95_low,success_ci95_high,"
    "d_trav_mean_m,d_trav_std_m\n"
    "iapf,bullet,4,1,0.25,0.0456,0.6994,8.3406,0.5\n"
)


def _folder(tmp_path: Path) -> Path:
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    (out / "animations").mkdir()
    (out / "trajectories").mkdir()
    (out / "table2.md").write_text(TABLE2, encoding="utf-8")
    (out / "notes.md").write_text("# Notes\n\n<script>alert(1)</script> | a \\| b\n", "utf-8")
    (out / "summary.csv").write_text(SUMMARY, encoding="utf-8")
    (out / "trajectories" / "r1.npz").write_bytes(b"x")
    (out / "runs.csv").write_text(
        "run,trajectory,note\n1,trajectories/r1.npz,ok\n2,../outside.txt,ok\n"
        "3,trajectories/missing.npz,<b>bold</b>\n",
        encoding="utf-8",
    )
    (tmp_path / "outside.txt").write_text("secret", encoding="utf-8")
    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(out / "figures" / "figure4.png")
    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(out / "animations" / "EN1_iapf.gif")
    (out / "animations" / "EN1_iapf.mp4").write_bytes(b"mp4")
    manifest = {
        "iapf_version": "0.1.0",
        "git_commit": "abc123",
        "git_dirty": False,
        "job": {"kind": "evaluate", "config": {"planners": ["iapf"]}},
        "packages": {"numpy": "2.0"},
        "files": {"summary.csv": {"sha256": "f" * 64, "size": 1}},
    }
    (out / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    return out


def test_page_holds_tables_figures_animations_and_provenance(tmp_path: Path) -> None:
    out = _folder(tmp_path)
    html = write_index(out).read_text(encoding="utf-8")
    assert "iapf evaluate" in html
    assert "Job: <code>evaluate</code>" in html  # the recorded job, not a command line
    assert 'src="figures/figure4.png"' in html
    assert 'src="animations/EN1_iapf.gif"' in html
    assert 'href="animations/EN1_iapf.mp4"' in html
    assert "0.25 [0.0456, 0.6994]" in html  # the interval joins its rate
    assert "8.341 ± 0.5" in html  # the spread joins its mean
    assert "abc123" in html
    assert "numpy" in html
    # Table 2's planners side by side, and a differing outcome marked.
    assert 'class="side"' in html
    assert re.search(r'<td class="bad">Y ≠ N</td>', html)


def test_text_from_files_is_escaped(tmp_path: Path) -> None:
    html = render_index(_folder(tmp_path))
    assert "<script>alert(1)</script>" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "<b>bold</b>" not in html


def test_links_only_to_files_inside_the_folder(tmp_path: Path) -> None:
    out = _folder(tmp_path)
    html = render_index(out)
    hrefs = re.findall(r'(?:href|src)="([^"]*)"', html)
    assert 'href="trajectories/r1.npz"' in html
    for href in hrefs:
        if href.startswith("#") or href.startswith("data:"):
            continue
        assert "://" not in href, href
        assert not href.startswith("/"), href
        assert (out / href).resolve().is_relative_to(out.resolve()), href
        assert (out / href).is_file(), f"dangling link {href}"
    assert "../outside.txt" not in [h for h in hrefs]


def test_long_tables_are_capped(tmp_path: Path) -> None:
    out = tmp_path / "big"
    out.mkdir()
    rows = "".join(f"{i},x\n" for i in range(MAX_ROWS + 10))
    (out / "runs.csv").write_text("i,x\n" + rows, encoding="utf-8")
    (table,) = page_context(out)["tables"]
    assert table.total == MAX_ROWS + 10
    assert len(table.rows) == MAX_ROWS


def test_a_folder_without_manifest_still_gets_a_page(tmp_path: Path) -> None:
    out = tmp_path / "bare"
    out.mkdir()
    (out / "summary.csv").write_text("a,b\n1,2\n", encoding="utf-8")
    html = write_index(out).read_text(encoding="utf-8")
    assert "summary.csv" in html
    assert "Provenance" not in html


def test_markdown_pipes_and_sections() -> None:
    blocks = markdown.parse("# T\n\n| a | b |\n|---|---|\n| x \\| y | z |\n\ntext `code`\n")
    table = next(b for b in blocks if b.kind == "table")
    assert table.header == ["a", "b"]
    assert table.rows == [["x | y", "z"]]
    title, groups = markdown.sections(markdown.parse(TABLE2))
    assert title == "Table 2: paper and ours"
    assert [g.title for g in groups] == ["", "iapf", "tapf"]
    assert markdown.code_spans("a `b` c") == [("a ", False), ("b", True), (" c", False)]


def test_a_manifest_of_the_wrong_shape_does_not_break_the_page(tmp_path: Path) -> None:
    out = tmp_path / "odd"
    out.mkdir()
    odd = {"packages": ["numpy"], "job": "evaluate", "scenarios": {"a": 1}, "git_commit": 7}
    (out / "manifest.json").write_text(json.dumps(odd), encoding="utf-8")
    html = write_index(out).read_text(encoding="utf-8")
    assert "iapf results" in html  # no job mapping: the kind is not guessed from a string
    assert "Provenance" in html


def test_verdict_cells_are_marked(tmp_path: Path) -> None:
    out = tmp_path / "verdicts"
    out.mkdir()
    (out / "ideal_vs_physics.md").write_text(
        "# Ideal against physics\n\n| pair | verdict |\n|---|---|\n"
        "| EN1 | agrees |\n| EN2 | differs: stuck vs reached |\n| EN3 | 0.25 |\n",
        encoding="utf-8",
    )
    html = render_index(out)
    assert '<td class="good">agrees</td>' in html
    assert '<td class="bad">differs: stuck vs reached</td>' in html
    assert "<td>0.25</td>" in html


def test_the_agreement_verdict_is_marked_by_its_parts() -> None:
    from iapf.report.html import _verdict

    assert _verdict("agrees") == "good"
    for failed in ("outcome", "path", "timing", "path+timing", "outcome+path+timing"):
        assert _verdict(failed) == "bad"
    assert _verdict("tie") == ""  # neither: the ideal run is bistable
