"""The closed loop timed against bare engine steps: one measurement for every engine.

An engine's plant records the wheel torques of a run (``torque_log``) and counts its
physics steps; the engine supplies ``raw_seconds``, which replays those torques in a
fresh world with bare steps and returns (CPU s, wall s, CPU s with the torque calls),
timed by :func:`time_replay`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar

from iapf.drive.timing import PhysicsLoopBench
from iapf.sim.loop import simulate
from iapf.sim.plant import Plant
from iapf.world.scenario import Scenario

Torques = list[tuple[float, float]]
#: ``(wheel torques [N·m], physics steps under them)``, one per engine step call.
Runs = Sequence[tuple[tuple[float, float], int]]


class LoggedPlant(Plant, Protocol):
    """A physics plant that logs its wheel torques and counts its physics steps."""

    torque_log: Torques | None

    @property
    def physics_steps(self) -> int:
        """Physics steps since the last reset."""
        ...


P = TypeVar("P", bound=LoggedPlant)


def time_replay(
    runs: Runs,
    apply: Callable[[tuple[float, float]], None],
    step: Callable[[int], None],
) -> tuple[float, float, float]:
    """Time a replay: each run's torques through ``apply``, its steps through ``step``.

    Returns CPU seconds and wall seconds inside ``step``, and CPU seconds inside
    ``apply`` and ``step`` together. Each step is timed on its own, so the clocks'
    own cost (about 0.6 µs of CPU a step here, ~2 % of a Bullet call) would count as
    physics; the same loop run with calls that do nothing measures it, and it is
    subtracted.
    """
    timed = _timed_runs(runs, apply, step)
    idle = _timed_runs(runs, _idle, _idle)
    cpu, wall, actuated = (max(0.0, a - b) for a, b in zip(timed, idle, strict=True))
    return cpu, wall, actuated


def _idle(_: object) -> None:
    return None


def _timed_runs(
    runs: Runs,
    apply: Callable[[tuple[float, float]], None],
    step: Callable[[int], None],
) -> tuple[float, float, float]:
    cpu, wall = time.process_time, time.perf_counter
    spent_cpu = spent_wall = actuated_cpu = 0.0
    for torques, count in runs:
        a0 = cpu()
        apply(torques)
        c0, w0 = cpu(), wall()
        step(count)
        spent_wall += wall() - w0
        c1 = cpu()
        spent_cpu += c1 - c0
        actuated_cpu += c1 - a0
    return spent_cpu, spent_wall, actuated_cpu


def bench_loop(
    plant: P,
    scenario: Scenario,
    planner: str,
    repeats: int,
    raw_seconds: Callable[[P, Scenario, Torques], tuple[float, float, float]],
) -> PhysicsLoopBench:
    """Run ``planner`` on ``scenario`` in ``plant``, then time bare steps of that world.

    A first, untimed run records the wheel torques (runs are deterministic, so every
    run applies the same ones); the timed runs log nothing, so the loop is timed as
    it runs in use. The fastest of ``repeats`` (at least 1) loop and replay runs
    count, in CPU time.
    """
    plant.torque_log = []
    result = simulate(scenario, planner, plant)
    steps = plant.physics_steps
    torques = plant.torque_log
    plant.torque_log = None
    loop_cpu: list[float] = []
    loop_wall: list[float] = []
    raw_cpu: list[float] = []
    raw_wall: list[float] = []
    actuated: list[float] = []
    for _ in range(max(1, repeats)):
        started = time.process_time()
        result = simulate(scenario, planner, plant)
        loop_cpu.append(time.process_time() - started)
        loop_wall.append(result.wall_time_s)
        cpu, wall, with_torques = raw_seconds(plant, scenario, torques)
        actuated.append(with_torques)
        raw_cpu.append(cpu)
        raw_wall.append(wall)
    return PhysicsLoopBench(
        loop_steps_per_s=steps / min(loop_cpu),
        raw_steps_per_s=steps / min(raw_cpu),
        ratio=min(raw_cpu) / min(loop_cpu),
        ratio_actuated=min(actuated) / min(loop_cpu),
        ratio_wall=min(raw_wall) / min(loop_wall),
        physics_steps=steps,
        control_steps=len(result.trajectory.t) - 1,
        loop_wall_s=min(loop_wall),
        reason=result.reason.value,
    )
