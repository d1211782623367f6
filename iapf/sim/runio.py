"""Writing one run to disk: the trajectory as CSV and a JSON summary of its record."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Final

import numpy as np

from iapf.core.outfile import open_output, write_output
from iapf.sim.loop import Trajectory
from iapf.sim.record import RunRecord, cell_text, summary_json

TRAJECTORY_COLUMNS: Final = ("t_s", "x_m", "y_m", "theta_rad", "v_mps", "omega_radps")
TRAJECTORY_NAME: Final = "trajectory.csv"
SUMMARY_NAME: Final = "summary.json"
#: Nine significant digits: below a micrometre on the scenes' scale of metres.
_TRAJECTORY_FORMAT: Final = ".9g"


def write_trajectory_csv(trajectory: Trajectory, path: Path) -> Path:
    """The sampled trajectory, one row per control step, columns :data:`TRAJECTORY_COLUMNS`."""
    tr = trajectory
    data = np.column_stack([tr.t, tr.x, tr.y, tr.theta, tr.v, tr.omega])
    with open_output(Path(path), newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(TRAJECTORY_COLUMNS)
        for row in data.tolist():
            writer.writerow([cell_text(float(v), _TRAJECTORY_FORMAT) for v in row])
    return Path(path)


def write_summary_json(record: RunRecord, path: Path) -> Path:
    """``summary.json``: :func:`iapf.sim.record.summary_json` of ``record``."""
    text = json.dumps(summary_json(record), indent=2, allow_nan=False) + "\n"
    return write_output(Path(path), text)


def write_run(record: RunRecord, trajectory: Trajectory, out_dir: Path) -> tuple[Path, Path]:
    """Write ``trajectory.csv`` and ``summary.json`` of one run into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    traj = write_trajectory_csv(trajectory, out_dir / TRAJECTORY_NAME)
    summary = write_summary_json(record, out_dir / SUMMARY_NAME)
    return traj, summary
