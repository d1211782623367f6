"""Each kind of ``index.html`` opened in headless Chromium: images load, links resolve,
the console stays clean; a screenshot of each page is kept beside it.

Set ``IAPF_ARTIFACTS=DIR`` to keep the checked folders (and their screenshots) in DIR
(CI does, and keeps DIR as an artifact); by default they go to pytest's temporary folder.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from browser import check_page, chromium, problems
from test_report_html import _folder

from iapf.cli import main
from iapf.report.html import write_index

BROWSER = chromium()
pytestmark = [
    pytest.mark.skipif(BROWSER is None, reason="needs Chromium (.ci/chromium.sh installs it)"),
    pytest.mark.slow,
]
ROOT = Path(__file__).resolve().parents[1]


def _out(tmp_path: Path, name: str) -> Path:
    base = Path(os.environ["IAPF_ARTIFACTS"]) if os.environ.get("IAPF_ARTIFACTS") else tmp_path
    base.mkdir(parents=True, exist_ok=True)  # --out creates only its leaf
    out = base / name
    shutil.rmtree(out, ignore_errors=True)
    return out


def _check(folder: Path) -> list[str]:
    assert BROWSER is not None
    shot = folder / "screenshot.png"
    report = check_page(BROWSER, folder / "index.html", shot)
    assert shot.stat().st_size > 1000, "no screenshot"
    assert report["images"], "a page without a single image"
    return problems(folder, report)


def test_evaluate_page_loads_cleanly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = _out(tmp_path, "evaluate")
    args = ["evaluate", "--out", str(out), "--scenario", str(ROOT / "scenarios" / "en3.yaml")]
    assert main([*args, "--planners", "iapf", "--workers", "1", "--animate", "--quiet"]) == 0
    assert capsys.readouterr().out.strip().endswith(f"report: {out / 'index.html'}")
    assert len(list((out / "animations").glob("EN3-*_iapf.gif"))) == 1  # slug + content hash
    assert _check(out) == []


def test_batch_page_loads_cleanly(tmp_path: Path) -> None:
    out = _out(tmp_path, "batch")
    args = ["batch", "--random", "3", "--seed", "2", "--plants", "kinematic", "--workers", "0"]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    assert (out / "index.html").is_file()
    assert _check(out) == []


def test_any_folder_page_loads_cleanly(tmp_path: Path) -> None:
    out = _folder(_out(tmp_path, "generic"))
    write_index(out)
    assert _check(out) == []


def test_broken_images_and_dangling_links_are_caught(tmp_path: Path) -> None:
    out = _folder(_out(tmp_path, "broken"))
    write_index(out)
    (out / "figures" / "figure4.png").write_bytes(b"not a png")  # there, but no image
    (out / "animations" / "EN1_iapf.gif").unlink()  # gone: the browser logs a failed load
    (out / "trajectories" / "r1.npz").unlink()
    found = _check(out)
    assert "image does not load: figures/figure4.png" in found
    assert "image does not load: animations/EN1_iapf.gif" in found
    assert "link does not resolve: trajectories/r1.npz" in found
    assert any(p.startswith("console:") and "EN1_iapf.gif" in p for p in found), found
