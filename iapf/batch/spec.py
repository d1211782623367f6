"""A run as data: (scenario, planner, parameter overrides, plant, seed), with a content hash.

The hash is the sha256 of the canonical JSON (:mod:`iapf.core.hashing`) of
the whole description, the scenario's full validated content included, so two runs
share a hash exactly when they are the same computation. The store keys its rows on
it, which is what makes a batch resumable and every run present at most once.
"""

from __future__ import annotations

import enum
import json
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, Final

from iapf.batch.errors import BatchError
from iapf.core.hashing import canonical_json, sha256_hex
from iapf.sim.registry import check_scenario, planner_names, planner_params, plant_names
from iapf.world.scenario import Scenario

#: Bumped when the meaning of a description changes, so old stores are not reused silently.
SPEC_VERSION: Final = 1


class Fault(enum.StrEnum):
    """A fault the worker injects instead of running (used by tests of crash handling).

    ``RAISE`` raises an exception; ``ABORT`` calls ``os.abort()`` (SIGABRT);
    ``SEGFAULT`` reads address 0 (SIGSEGV). The last two kill the worker process.
    """

    RAISE = "raise"
    ABORT = "abort"
    SEGFAULT = "segfault"


@dataclass(frozen=True)
class RunSpec:
    """Everything one run depends on.

    Attributes
    ----------
    scenario
        The validated scenario, parameter overrides already applied.
    planner
        A registered planner name (:func:`iapf.sim.registry.planner_names`).
    plant
        A registered plant name (:func:`iapf.sim.registry.plant_names`).
    seed
        Seed the scene was generated from (0 for scenes read from files); recorded
        for provenance, and part of the hash.
    overrides
        The swept parameters applied to ``scenario``, as (name, value) pairs in
        sweep order, e.g. ``(("xi", 2.0), ("r", 1.5))``; labels for summaries.
    fault
        Test-only fault injection (see :class:`Fault`); None for real runs.
    """

    scenario: Scenario
    planner: str
    plant: str
    seed: int = 0
    overrides: tuple[tuple[str, float], ...] = ()
    fault: Fault | None = None

    def __post_init__(self) -> None:
        if self.planner not in planner_names():
            raise BatchError(
                f"unknown planner {self.planner!r}; choose from {', '.join(planner_names())}"
            )
        if self.plant not in plant_names():
            raise BatchError(
                f"unknown plant {self.plant!r}; choose from {', '.join(plant_names())}"
            )
        # The scenario's planners: sections, refused before any run when a value is bad.
        check_scenario(self.scenario)
        planner_params(self.planner, self.scenario)

    def description(self, *, with_plant: bool = True) -> dict[str, Any]:
        """The JSON-able description the hash is taken over."""
        desc: dict[str, Any] = {
            "version": SPEC_VERSION,
            "scenario": self.scenario.model_dump(mode="json"),
            "planner": self.planner,
            "seed": self.seed,
            "overrides": [[name, value] for name, value in self.overrides],
            "fault": None if self.fault is None else str(self.fault),
        }
        if with_plant:
            desc["plant"] = self.plant
        return desc

    @cached_property
    def canonical(self) -> str:
        """The canonical JSON of :meth:`description` (what the hash is taken over)."""
        return canonical_json(self.description())

    @cached_property
    def run_hash(self) -> str:
        """sha256 (hex) of :attr:`canonical`."""
        return sha256_hex(self.canonical)

    @cached_property
    def pair_key(self) -> str:
        """Hash of the description without the plant: equal for the ideal and physics twin."""
        return sha256_hex(canonical_json(self.description(with_plant=False)))

    @property
    def label(self) -> str:
        """Short human-readable name: ``scenario/planner/plant[/name=value...]``."""
        extra = "".join(f"/{name}={value:g}" for name, value in self.overrides)
        return f"{self.scenario.name}/{self.planner}/{self.plant}{extra}"


#: What a planner can be shown of the obstacles (a scenario's ``sensing:``).
SENSINGS: Final = ("truth", "lidar")


def with_sensing(specs: list[RunSpec], sensings: tuple[str, ...]) -> list[RunSpec]:
    """Each run of ``specs`` under each of ``sensings`` (its scenario's ``sensing`` set),
    sensing by sensing; ``("truth",)`` leaves a truth scenario, so its hash, as it was."""
    return [
        spec
        if spec.scenario.sensing == sensing
        else replace(spec, scenario=spec.scenario.model_copy(update={"sensing": sensing}))
        for sensing in sensings
        for spec in specs
    ]


def sensing_of(canonical: str) -> str:
    """The sensing of a run from its spec's canonical text (:attr:`RunSpec.canonical`,
    as the store keeps it; ``truth`` when the text is empty or names none)."""
    if not canonical:
        return "truth"
    return str(json.loads(canonical)["scenario"].get("sensing", "truth"))


def unique_specs(specs: list[RunSpec]) -> list[RunSpec]:
    """``specs`` without repeated hashes, first occurrence kept, order preserved."""
    seen: set[str] = set()
    out: list[RunSpec] = []
    for spec in specs:
        if spec.run_hash not in seen:
            seen.add(spec.run_hash)
            out.append(spec)
    return out
