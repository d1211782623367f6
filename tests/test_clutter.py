"""Many static cylinders: grouped into a few static bodies in Bullet, every one still hit."""

from __future__ import annotations

from typing import Any

import pytest

from iapf.core.control import Command
from iapf.world.scenario import Scenario, scenario_from_mapping

pytestmark = pytest.mark.physics
p = pytest.importorskip("pybullet")
world = pytest.importorskip("iapf.physics.world")
BulletPlant = pytest.importorskip("iapf.physics.bullet_plant").BulletPlant


def _field(target: tuple[float, float], count: int) -> Scenario:
    """``count`` cylinders on a grid far off, and one at ``target`` listed last."""
    obstacles: list[dict[str, Any]] = [
        {"centre": [3.0 + 0.3 * (k % 20), 3.0 + 0.3 * (k // 20)], "radius": 0.075}
        for k in range(count)
    ]
    obstacles.append({"centre": list(target), "radius": 0.075})
    return scenario_from_mapping(
        {
            "name": "field",
            "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
            "goal": {"x": 2.0, "y": -2.0},
            "obstacles": obstacles,
            "allow_overlap": True,
            "simulation": {"time_limit": 30.0},
        }
    )


def test_a_cluttered_world_is_a_few_bodies() -> None:
    scene = _field((1.0, 0.0), 300)
    with BulletPlant() as plant:
        plant.reset(scene)
        built = plant._world
        assert built is not None
        bodies = set(built.obstacles)
        # 301 cylinders in groups of at most 16: at least 19 bodies, far fewer than 301.
        assert 19 <= len(bodies) <= 40
        assert p.getNumBodies(physicsClientId=built.client) == len(bodies) + 2  # + ground, robot


@pytest.mark.parametrize("count", [10, 300])
def test_every_cylinder_is_still_solid(count: int) -> None:
    """The last-listed cylinder stops the robot where its geometry says, grouped or not."""
    scene = _field((1.0, 0.0), count)
    with BulletPlant() as plant:
        state = plant.reset(scene)
        for _ in range(300):
            state = plant.step(Command(0.5, 0.0), 0.01)
            if state.contact:
                break
        assert state.contact
        # The chassis (radius 0.2 m) meets the cylinder's face at 1.0 - 0.075 - 0.2.
        assert state.x == pytest.approx(0.725, abs=0.01)
        assert plant._world is not None
        assert world.closest_clearance(plant._world) < 0.005


def test_the_grouping_keeps_neighbours_together_and_every_index_once() -> None:
    scene = _field((1.0, 0.0), 300)
    grid = list(range(300))  # the 20 x 15 grid, 0.3 m apart (5.7 x 4.2 m)
    groups = world._neighbours(scene.obstacles, grid)
    flat = sorted(k for g in groups for k in g)
    assert flat == grid
    assert max(len(g) for g in groups) <= world.CYLINDERS_PER_BODY
    # A group is a patch of neighbours (16 of them span about 1 m), not a strip.
    for g in groups:
        xs = [scene.obstacles[k].centre[0] for k in g]
        ys = [scene.obstacles[k].centre[1] for k in g]
        assert max(xs) - min(xs) + max(ys) - min(ys) < 2.0
