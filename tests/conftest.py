"""Shared fixtures and the hypothesis profiles of the test suite.

Profiles: ``default`` (derandomized, so a CI run is repeatable), ``dev``
(random, more examples). Pick one with ``HYPOTHESIS_PROFILE=dev``.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default",
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None, max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

DATA = Path(__file__).parent / "data"
BAD_SCENARIOS = DATA / "bad_scenarios"


def bad_scenario_table() -> dict[str, dict[str, str]]:
    """``tests/data/bad_scenarios/expected.toml``: file -> expected field and message."""
    with (BAD_SCENARIOS / "expected.toml").open("rb") as handle:
        table: dict[str, dict[str, str]] = tomllib.load(handle)
    return table


def bad_scenario_files() -> list[Path]:
    """Every malformed scenario file (``*.yaml``) in ``tests/data/bad_scenarios/``."""
    return sorted(BAD_SCENARIOS.glob("*.yaml"))


@pytest.fixture
def valid_mapping() -> dict[str, Any]:
    """A small valid scenario as plain data; tests break one thing at a time."""
    return {
        "name": "T",
        "start": {"x": 0.0, "y": 5.0, "theta": 0.0},
        "goal": {"x": 10.0, "y": 5.0},
        "obstacles": [
            {"centre": [5.0, 6.5], "radius": 0.5},
            {"centre": [5.0, 3.5], "radius": 0.5, "velocity": [-0.1, 0.0]},
        ],
    }
