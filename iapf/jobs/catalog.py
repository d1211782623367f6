"""Every job of the package by name (:class:`iapf.jobs.protocol.Job`).

The command line registers one subcommand per job from this table and ``iapf
reproduce`` runs the job a manifest's ``kind`` names from it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Final

from iapf.jobs import barn, batch, envelope, evaluate, run, study
from iapf.jobs.protocol import Job

JOBS: Final[Mapping[str, Job[Any, Any]]] = {
    m.JOB.name: m.JOB for m in (run, evaluate, batch, study, envelope, barn)
}
