"""Optional plant capabilities are explicit protocols: a plant that has the method gets
the feature, one that has not is run without it."""

from __future__ import annotations

from collections.abc import Mapping

from iapf.core.control import Command
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant, ReportingPlant, State
from iapf.world.scenario import Scenario, resolve_scenario


class _Plain:
    """The ideal unicycle behind the bare contract: no figures of its own."""

    name = "kinematic"

    def __init__(self) -> None:
        self._plant = KinematicPlant()

    def reset(self, scenario: Scenario) -> State:
        return self._plant.reset(scenario)

    def step(self, command: Command, dt: float) -> State:
        return self._plant.step(command, dt)

    @property
    def state(self) -> State:
        return self._plant.state

    def close(self) -> None:
        self._plant.close()


class _Reporting(_Plain):
    def extras(self) -> Mapping[str, float]:
        return {"wheel_wear_mm": 0.25}


def test_a_plant_s_own_figures_reach_the_run_and_a_plain_plant_adds_none() -> None:
    scenario = resolve_scenario("EN1")
    assert isinstance(_Reporting(), ReportingPlant)
    assert not isinstance(_Plain(), ReportingPlant)
    assert simulate(scenario, "iapf", _Reporting()).extras == {"wheel_wear_mm": 0.25}
    assert simulate(scenario, "iapf", _Plain()).extras == {}
