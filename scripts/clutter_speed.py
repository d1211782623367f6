"""What a cluttered world costs each engine, and how a skid-steer base turns.

1. CPU time of one bare engine step with the robot standing in a field of N static
   cylinders (radius 0.075 m on a 0.3 m grid, as BARN lays them), for N = 0, 100, 200,
   400, on Bullet (its built world, static cylinders grouped into bodies of 16) and
   on MuJoCo (the rendered MJCF, cylinders as world geoms); the fastest of three
   repeats. In Bullet a field of separate static bodies is measured beside it, which
   is how every obstacle was built before.
2. The turn a skid-steer base makes of a commanded turn: the base's mean turn rate
   over the last second of 3 s at (v, ω), against ω, on each engine.
3. With ``--runs``: whole runs of a planner (default ``iapf-robust``) in the BARN
   worlds shipped with the tests (``sim_assets/barn``), on Bullet and MuJoCo: the
   real-time factor on CPU time, and without the planner's share (timed apart).

Usage::

    python scripts/clutter_speed.py [ROBOT]                  # default jackal
    python scripts/clutter_speed.py ROBOT --runs [PLANNER]
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any

import mujoco
import pybullet as p

from iapf.core.control import Command
from iapf.core.planning import Planner
from iapf.physics.urdf import committed_urdf_path
from iapf.physics.world import build_world, configure
from iapf.physics_mujoco.mjcf import render_mjcf
from iapf.sim.loop import simulate
from iapf.sim.registry import make_planner, make_plant
from iapf.world.barn import barn_scenario, world_indices
from iapf.world.scenario import Scenario, scenario_from_mapping


def field(robot: str, count: int) -> Scenario:
    """``count`` cylinders on a 0.3 m grid from (1, -3), the robot at the origin."""
    columns = 20
    obstacles = [
        {"centre": [1.0 + 0.3 * (k % columns), -3.0 + 0.3 * (k // columns)], "radius": 0.075}
        for k in range(count)
    ]
    data: dict[str, Any] = {
        "name": f"field-{count}",
        "robot": robot,
        "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
        "goal": {"x": -3.0, "y": 0.0},
        "obstacles": obstacles,
        "allow_overlap": True,
        "simulation": {"time_limit": 30.0},
    }
    return scenario_from_mapping(data)


def bullet_step_us(scenario: Scenario, *, separate: bool, steps: int = 2000) -> float:
    """CPU µs of one Bullet physics step (the robot at rest), fastest of three."""
    client = int(p.connect(p.DIRECT))
    try:
        dt = scenario.physics.physics_dt
        configure(client, scenario, dt)
        world = build_world(client, scenario, committed_urdf_path(scenario.robot))
        if separate and len(set(world.obstacles)) < len(world.obstacles):
            for body in set(world.obstacles):
                p.removeBody(body, physicsClientId=client)
            height = scenario.physics.obstacle_height
            for obs in scenario.obstacles:
                shape = p.createCollisionShape(
                    p.GEOM_CYLINDER, radius=obs.radius, height=height, physicsClientId=client
                )
                x, y = obs.centre
                p.createMultiBody(
                    0.0, shape, basePosition=(x, y, 0.5 * height), physicsClientId=client
                )
        for _ in range(200):
            p.stepSimulation(physicsClientId=client)
        best = float("inf")
        for _ in range(3):
            started = time.process_time()
            for _ in range(steps):
                p.stepSimulation(physicsClientId=client)
            best = min(best, (time.process_time() - started) / steps)
        return best * 1e6
    finally:
        p.disconnect(physicsClientId=client)


def mujoco_step_us(scenario: Scenario, steps: int = 4000) -> float:
    """CPU µs of one MuJoCo physics step (the robot at rest), fastest of three."""
    model = mujoco.MjModel.from_xml_string(render_mjcf(scenario))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 200)
    best = float("inf")
    for _ in range(3):
        started = time.process_time()
        mujoco.mj_step(model, data, steps)
        best = min(best, (time.process_time() - started) / steps)
    return best * 1e6


def turn_ratio(robot: str, plant_name: str, command: Command) -> float:
    """The base's mean turn rate over the last second of 3 s at ``command``, over ω."""
    scenario = field(robot, 0)
    plant = make_plant(plant_name)
    try:
        state = plant.reset(scenario)
        dt = scenario.simulation.dt
        headings = [state.theta]
        for _ in range(round(3.0 / dt)):
            state = plant.step(command, dt)
            headings.append(state.theta)
        last = round(1.0 / dt)
        return (headings[-1] - headings[-1 - last]) / command.omega
    finally:
        plant.close()


class TimedPlanner:
    """A planner whose calls are timed (CPU seconds in :attr:`spent`)."""

    def __init__(self, inner: Planner) -> None:
        self.inner, self.spent = inner, 0.0
        self.name, self.output = inner.name, inner.output

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def _timed(self, method: str, *args: Any) -> Any:
        started = time.process_time()
        try:
            return getattr(self.inner, method)(*args)
        finally:
            self.spent += time.process_time() - started

    def command(self, *args: Any) -> Any:
        return self._timed("command", *args)

    def force(self, *args: Any) -> Any:
        return self._timed("force", *args)


def runs(robot: str, planner: str, folder: str = "sim_assets/barn") -> None:
    print(f"robot {robot}, {planner}; load average {os.getloadavg()[0]:.1f}")
    for index in world_indices(folder):
        scenario = barn_scenario(folder, index, robot)
        for name in ("bullet", "mujoco"):
            plant = make_plant(name)
            timed = TimedPlanner(make_planner(planner, scenario))
            started = time.process_time()
            result = simulate(scenario, timed, plant)  # type: ignore[arg-type]
            spent = time.process_time() - started
            plant.close()
            sim = float(result.trajectory.t[-1])
            print(
                f"world {index} {name}: {result.reason} after {sim:.1f} s; "
                f"{sim / spent:.1f}x real time, {sim / (spent - timed.spent):.1f}x without "
                f"the planner ({timed.spent / spent:.0%} of the CPU)"
            )


def main(robot: str) -> None:
    print(f"robot {robot}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    print("cylinders  bullet us/step  bullet separate  mujoco us/step")
    for count in (0, 100, 200, 400):
        scenario = field(robot, count)
        grouped = bullet_step_us(scenario, separate=False)
        separate = bullet_step_us(scenario, separate=True)
        print(f"{count:9d}  {grouped:14.1f}  {separate:15.1f}  {mujoco_step_us(scenario):14.1f}")
    for command in (Command(0.0, 2.0), Command(1.0, 1.0)):
        ratios = {name: turn_ratio(robot, name, command) for name in ("bullet", "mujoco")}
        shown = ", ".join(f"{name} {ratio:.2f}" for name, ratio in ratios.items())
        print(f"turn made of the commanded at v={command.v:g}, w={command.omega:g}: {shown}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--runs" in args:
        at = args.index("--runs")
        runs(args[0] if at > 0 else "jackal", args[at + 1] if len(args) > at + 1 else "iapf-robust")
    else:
        main(args[0] if args else "jackal")
