"""Coast-down and launch of each bundled robot in Bullet and MuJoCo, against the spec.

Prints, per robot, the deceleration the spec's own figures give
(:func:`iapf.drive.rolling.coast_down_deceleration`) and what each engine measures with
the motors off (:func:`iapf.drive.rolling.measure_coast_down`), then the acceleration
from rest with both motors holding 0.1 N·m, predicted with and without the reflected
rotor inertia, and measured (:func:`iapf.drive.rolling.measure_launch`).

Usage::

    python scripts/coast_down.py [diffbot turtlebot3_burger jackal]
"""

from __future__ import annotations

import argparse
from dataclasses import asdict

from iapf.drive.rolling import (
    coast_down_deceleration,
    launch_acceleration,
    measure_coast_down,
    measure_launch,
)
from iapf.sim.registry import make_plant
from iapf.world.robot import RobotSpec, robot_names
from iapf.world.scenario import scenario_from_mapping

#: Torque each motor holds in the launch [N·m]: well inside every robot's traction.
LAUNCH_TORQUE = 0.1


def main(robots: list[str]) -> None:
    print(
        "| robot | coast-down: spec | Bullet | MuJoCo "
        "| launch: spec | without rotor | Bullet | MuJoCo |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for robot in robots:
        scenario = scenario_from_mapping(
            {
                "name": "coast",
                "robot": robot,
                "start": {"x": 0.0, "y": 0.0, "theta": 0.3},
                "goal": {"x": 40.0, "y": 12.0},
                "simulation": {"time_limit": 60.0},
            }
        )
        spec, gravity = scenario.robot, scenario.physics.gravity
        bare = RobotSpec(**(asdict(spec) | {"rotor_inertia": 0.0}))
        coast, launch = [], []
        for engine in ("bullet", "mujoco"):
            with make_plant(engine) as plant:
                coast.append(measure_coast_down(plant, scenario))
                launch.append(measure_launch(plant, scenario, LAUNCH_TORQUE))
        cells = [
            coast_down_deceleration(spec, gravity),
            *coast,
            launch_acceleration(spec, gravity, LAUNCH_TORQUE),
            launch_acceleration(bare, gravity, LAUNCH_TORQUE),
            *launch,
        ]
        print(f"| {robot} | " + " | ".join(f"{c:.4f}" for c in cells) + " |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", default=robot_names())
    main(parser.parse_args().robots)
