"""Evidence for the choices in docs/interpretation.md that are not in Table 2 tests."""

from __future__ import annotations

import pytest

from iapf.planners import IapfParams, IapfPlanner
from iapf.plant import KinematicPlant
from iapf.scenario import resolve_scenario
from iapf.simulate import Reason, simulate


@pytest.mark.parametrize("env", ["EN1", "EN3"])
def test_psi_gated_at_the_cone_edge_turns_too_late(env: str) -> None:
    late = simulate(resolve_scenario(env), IapfPlanner(IapfParams(psi_reach=1.0)), KinematicPlant())
    assert late.reason is Reason.STUCK


@pytest.mark.parametrize("env", ["EN1", "EN3"])
def test_psi_gated_a_little_outside_the_cone_turns_in_time(env: str) -> None:
    early = simulate(
        resolve_scenario(env), IapfPlanner(IapfParams(psi_reach=1.1)), KinematicPlant()
    )
    assert early.reason is Reason.REACHED


def test_unit_of_t_fast_reading_also_reaches() -> None:
    from iapf.assets import scenarios_dir
    from iapf.scenario import load_scenario

    for name in ("en5_fast.yaml", "en6_fast.yaml"):
        scenario = load_scenario(scenarios_dir() / "extra" / name)
        assert scenario.obstacles[0].velocity == (-0.1, 0.0)
        assert simulate(scenario, "iapf", KinematicPlant()).reason is Reason.REACHED
