"""The paper's Table 2 beside ours, as written by ``iapf evaluate`` into ``table2.md``.

``runs.csv`` is written from the run records (:func:`iapf.sim.record.write_runs_csv`).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources

from iapf.report import markdown
from iapf.sim.metrics import Metrics
from iapf.sim.record import RunRecord

PAPER_PLANNERS = {"TAPF": "tapf", "IAPF": "iapf"}


@dataclass(frozen=True, slots=True)
class PaperCell:
    """One environment's column of the paper's Table 2 for one algorithm."""

    goal_reached: bool
    d_trav_m: float
    e_rg_m: float
    d_min_m: float


def paper_table2() -> dict[tuple[str, str], PaperCell]:
    """The paper's Table 2, keyed by (planner name, environment)."""
    text = resources.files("iapf").joinpath("data/paper_table2.csv").read_text(encoding="utf-8")
    table: dict[tuple[str, str], PaperCell] = {}
    for row in csv.DictReader(text.splitlines()):
        planner = PAPER_PLANNERS[row["algorithm"]]
        table[(planner, row["environment"])] = PaperCell(
            row["goal_reached"] == "Y",
            float(row["d_trav_m"]),
            float(row["e_rg_m"]),
            float(row["d_min_m"]),
        )
    return table


def _cell(paper: float | None, ours: float, digits: int = 2) -> str:
    if paper is None:
        return f"{ours:.{digits}f}"
    return f"{paper:.{digits}f} / {ours:.{digits}f} ({ours - paper:+.{digits}f})"


def _gr(paper: bool | None, ours: bool) -> str:
    mark = "Y" if ours else "N"
    if paper is None:
        return mark
    same = "" if paper == ours else " ≠"
    return f"{'Y' if paper else 'N'} / {mark}{same}"


def _by_label(
    records: Sequence[RunRecord], label: Callable[[RunRecord], str]
) -> dict[tuple[str, str], RunRecord]:
    return {(r.planner, label(r)): r for r in records if r.metrics is not None}


def _metrics(record: RunRecord) -> Metrics:
    assert record.metrics is not None  # only done runs are tabled
    return record.metrics


def table2_markdown(
    records: Sequence[RunRecord],
    notes: Mapping[str, str] | None = None,
    label: Callable[[RunRecord], str] | None = None,
) -> str:
    """The paper's Table 2 beside ours, cell by cell: ``paper / ours (ours - paper)``.

    ``records`` are kinematic runs (failed ones are left out); planners without a
    paper column (``iapf-literal``) are listed with our numbers only. ``notes``
    explain differing cells, by planner. ``label`` names a record's column (default:
    its scenario name; two scenarios sharing a name need distinct labels).
    """
    label = label or (lambda r: r.scenario)
    paper = paper_table2()
    by_key = _by_label(records, label)
    envs = sorted({env for _, env in by_key})
    planners = list(dict.fromkeys(planner for planner, _ in by_key))
    lines = [
        "# Table 2: the paper beside this package (kinematic plant)",
        "",
        "Each cell: `paper / ours (ours - paper)`; GR is goal reachability, "
        "≠ marks a different outcome. Distances in metres.",
        "",
    ]
    for planner in planners:
        header = " | ".join(markdown.cell(e) for e in envs)
        lines += [f"## {planner}", "", "| criterion | " + header + " |"]
        lines.append("|---|" + "---|" * len(envs))
        rows: dict[str, list[str]] = {"GR": [], "D_trav (m)": [], "E_rg (m)": [], "D_min (m)": []}
        for env in envs:
            res = by_key.get((planner, env))
            if res is None:
                for cells in rows.values():
                    cells.append("-")
                continue
            ref = paper.get((planner, res.scenario))
            m = _metrics(res)
            rows["GR"].append(_gr(ref.goal_reached if ref else None, m.reached))
            rows["D_trav (m)"].append(_cell(ref.d_trav_m if ref else None, m.d_trav_m))
            rows["E_rg (m)"].append(_cell(ref.e_rg_m if ref else None, m.e_rg_m))
            rows["D_min (m)"].append(_cell(ref.d_min_m if ref else None, m.d_min_m))
        lines += [f"| {name} | " + " | ".join(cells) + " |" for name, cells in rows.items()]
        reasons = ", ".join(
            f"{env}: {by_key[(planner, env)].reason}" for env in envs if (planner, env) in by_key
        )
        lines += ["", f"Termination: {reasons}.", ""]
        if ref_mean := _mean_dmin(planner, envs, by_key, paper):
            lines += [ref_mean, ""]
        if notes and planner in notes:
            lines += [notes[planner], ""]
    return "\n".join(lines)


def _mean_dmin(
    planner: str,
    envs: Sequence[str],
    by_key: Mapping[tuple[str, str], RunRecord],
    paper: Mapping[tuple[str, str], PaperCell],
) -> str:
    mine = [by_key[(planner, e)] for e in envs if (planner, e) in by_key]
    ours = [_metrics(r).d_min_m for r in mine]
    refs = [paper[(planner, r.scenario)].d_min_m for r in mine if (planner, r.scenario) in paper]
    if not ours or len(refs) != len(envs):
        return ""
    mo, mp = sum(ours) / len(ours), sum(refs) / len(refs)
    return f"Mean D_min: paper {mp:.2f} m, ours {mo:.2f} m ({mo - mp:+.2f})."
