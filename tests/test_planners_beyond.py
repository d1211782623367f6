"""The planners beyond the paper: iapf-robust, dwa, navigation-function, sized TAPF/IAPF."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from scenes import as_first_designed

from iapf.core.clearance import build_geometry
from iapf.core.planners import IapfParams, IapfPlanner, TapfParams, TapfPlanner
from iapf.planners import navfn
from iapf.planners.robust import blocking_side
from iapf.sim.declared import context_of
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_planner as build_planner
from iapf.world.scenario import Goal, Obstacle, PlannerSettings, Pose, Scenario, resolve_scenario


def _sarog(radius: float) -> Scenario:
    base = resolve_scenario("EN1")
    return base.model_copy(
        update={
            "name": f"sarog-r{radius:g}",
            "obstacles": (Obstacle(centre=(5.0, 5.0), radius=radius),),
        }
    )


def _diagonal() -> Scenario:
    return resolve_scenario("EN1").model_copy(
        update={
            "name": "sarog-diagonal",
            "start": Pose(x=0.0, y=0.0, theta=math.pi / 4),
            "goal": Goal(x=10.0, y=10.0),
            "obstacles": (Obstacle(centre=(5.0, 5.0), radius=0.5),),
        }
    )


def _check_run(scenario: Scenario, planner: str) -> None:
    result = simulate(scenario, planner, KinematicPlant())
    assert result.reason.value == "reached", result.message
    assert not result.metrics.collided
    assert result.metrics.clearance_min_m > 0.0


@pytest.mark.parametrize("planner", ["iapf-robust", "dwa", "navigation-function"])
def test_big_obstacle_on_the_line_is_passed_without_contact(planner: str) -> None:
    _check_run(_sarog(2.2), planner)


@pytest.mark.parametrize("planner", ["iapf-robust", "navigation-function"])
def test_obstacle_on_the_exact_diagonal_is_not_a_trap(planner: str) -> None:
    _check_run(_diagonal(), planner)


@pytest.mark.parametrize("name", ["EN1", "EN2", "EN3", "EN4", "EN5", "EN6"])
def test_robust_reaches_the_paper_scenes(name: str) -> None:
    _check_run(resolve_scenario(name), "iapf-robust")


def test_the_paper_planners_fail_where_robust_does_not() -> None:
    # The case the robust planner exists for: under the paper's controller (Eq. 13,
    # no limits) centre-only IAPF stalls on the diagonal, where ψ pushes along the line.
    # The default turn-first controller happens to get it round; iapf-robust does not
    # rely on that.
    assert (
        simulate(as_first_designed(_diagonal()), "iapf", KinematicPlant()).reason.value != "reached"
    )
    assert simulate(_diagonal(), "iapf-robust", KinematicPlant()).reason.value == "reached"


def _geometry(centres: list[tuple[float, float]], goal: tuple[float, float]):  # type: ignore[no-untyped-def]
    return build_geometry(centres, [0.5] * len(centres), 0.2, 0.05, (0.3, 1.0), goal)


def test_side_turns_away_from_the_obstacle_and_breaks_ties_to_the_right() -> None:
    goal = (10.0, 0.0)
    above = _geometry([(5.0, 0.3)], goal)
    below = _geometry([(5.0, -0.3)], goal)
    on_line = _geometry([(5.0, 0.0)], goal)
    aside = _geometry([(5.0, 3.0)], goal)
    assert blocking_side(0.0, 0.0, goal, above, 0) == 1  # obstacle left: pass right
    assert blocking_side(0.0, 0.0, goal, below, 0) == -1
    assert blocking_side(0.0, 0.0, goal, on_line, 0) == 1
    assert blocking_side(0.0, 0.0, goal, aside, 0) == 0


def test_impassable_gaps_make_one_cluster_and_passable_ones_do_not() -> None:
    goal = (10.0, 0.0)
    # Inflated radius 0.75: 1.4 m apart overlap (no passage), 2.0 m apart leave 0.5 m.
    geo = _geometry([(5.0, -0.7), (5.0, 0.7), (5.0, 2.7)], goal)
    assert geo.cluster[0] == geo.cluster[1] != geo.cluster[2]
    # The pair, seen as one, blocks the line; the robot goes round, not between.
    assert blocking_side(0.0, 0.0, goal, geo, geo.cluster[0]) != 0


def test_influence_shrinks_with_the_free_space_and_ends_before_the_goal() -> None:
    goal = (10.0, 0.0)
    lone = _geometry([(5.0, 0.0)], goal)
    crowded = _geometry([(5.0, 0.0), (5.0, 2.1)], goal)
    by_goal = _geometry([(9.0, 0.0)], goal)
    assert lone.influence[0] == 1.0
    assert crowded.influence[0] < lone.influence[0]
    assert by_goal.influence[0] < 0.25  # the goal is 0.25 m from its inflated surface


def test_robust_escapes_a_trap_by_following_the_boundary() -> None:
    # A cup open away from the goal: the field alone holds the robot in it.
    cup = [(6.0, 5.0 + dy) for dy in (-1.2, -0.6, 0.0, 0.6, 1.2)] + [(5.4, 6.2), (5.4, 3.8)]
    scenario = resolve_scenario("EN1").model_copy(
        update={
            "name": "cup",
            "obstacles": tuple(Obstacle(centre=c, radius=0.3) for c in cup),
            "allow_overlap": True,
        }
    )
    planner = build_planner("iapf-robust", scenario)
    result = simulate(scenario, planner, KinematicPlant())
    assert result.reason.value == "reached", result.message
    assert planner.escape.escapes >= 1


def test_dwa_commands_respect_the_robot_limits() -> None:
    scenario = resolve_scenario("EN3")
    planner = build_planner("dwa", scenario)
    result = simulate(scenario, planner, KinematicPlant())
    assert result.reason.value == "reached"
    v, w = result.trajectory.v[:-1], result.trajectory.omega[:-1]
    p, robot = planner.params, scenario.robot
    assert np.all(v >= 0.0)
    assert np.all(v <= scenario.controller.v_max + 1e-12)
    assert np.all(
        np.abs(v) + np.abs(w) * robot.effective_track / 2
        <= robot.max_wheel_speed * robot.wheel_radius + 1e-9
    )
    # Held over each replanning period, changed at most by the acceleration limits.
    assert np.max(np.abs(np.diff(v))) <= robot.a_max * p.replan + 1e-9
    assert np.max(np.abs(np.diff(w))) <= robot.alpha_max * p.replan + 1e-9


def test_navigation_function_refuses_scenes_that_are_not_sphere_worlds() -> None:
    with pytest.raises(navfn.NotASphereWorldError, match="moving obstacles"):
        build_planner("navigation-function", resolve_scenario("EN5"))
    touching = resolve_scenario("EN3").model_copy(
        update={
            "obstacles": (
                Obstacle(centre=(5.0, 5.6), radius=0.5),
                Obstacle(centre=(5.0, 4.4), radius=0.5),
            )
        }
    )
    with pytest.raises(navfn.NotASphereWorldError, match="overlap") as err:
        build_planner("navigation-function", touching)
    assert "\n" not in str(err.value)


def test_spurious_minimum_check_can_say_no() -> None:
    # κ = 1 leaves minima beside the EN3 pair; the κ the factory picks leaves none.
    world = navfn.sphere_world(context_of(resolve_scenario("EN3"), navfn.NavfnParams()))
    assert navfn.spurious_minima(world, 1.0, 0.1) > 0
    assert navfn.spurious_minima(world, 16.0, 0.1) == 0


def test_navigation_function_points_downhill() -> None:
    # Without the tie-break the direction is -grad φ: a small step along it goes down.
    # (κ = 4 here: at the factory's κ, φ is flat to double precision away from things.)
    scenario = resolve_scenario("EN3")
    world = navfn.sphere_world(context_of(scenario, navfn.NavfnParams()))
    planner = navfn.NavigationFunctionPlanner(world, 4.0, 0.0)
    view = planner_view(scenario)
    rng = np.random.default_rng(3)
    for x, y in rng.uniform(1.0, 9.0, (50, 2)):
        fx, fy = planner.force(float(x), float(y), (10.0, 5.0), view)
        h = 1e-6 / math.hypot(fx, fy)
        here = navfn.log_phi(planner.world, planner.kappa, np.array(x), np.array(y))
        ahead = navfn.log_phi(
            planner.world, planner.kappa, np.array(x + h * fx), np.array(y + h * fy)
        )
        if np.isfinite(here):
            assert ahead < here


def planner_view(scenario: Scenario):  # type: ignore[no-untyped-def]
    from iapf.core.planning import ObstacleView

    return ObstacleView(
        tuple(o.centre for o in scenario.obstacles),
        tuple(o.radius for o in scenario.obstacles),
        tuple(o.velocity for o in scenario.obstacles),
    )


def make_planner(
    name: str,
    tapf: TapfParams | None = None,
    iapf: IapfParams | None = None,
    sizes: Sequence[float] = (),
) -> TapfPlanner | IapfPlanner:
    """The paper's planners with explicit parameters and sizes (not through a scenario)."""
    if name == "tapf":
        return TapfPlanner(tapf, sizes)
    return IapfPlanner(iapf, "working", sizes)


def test_obstacle_size_is_off_by_default_and_repels_from_the_surface_when_on() -> None:
    """Off, radii are ignored; on, the obstacle repels from its surface, 0.7 m nearer
    than its centre: harder than the centre-only field at the same point."""
    at, goal, obstacle = (2.7, 5.2), (10.0, 5.0), [(5.0, 5.0)]
    for name in ("tapf", "iapf"):
        free = make_planner(name).force_at(*at, goal, [])
        plain = make_planner(name).force_at(*at, goal, obstacle)
        ignored = make_planner(name, sizes=[0.7]).force_at(*at, goal, obstacle)
        sized = make_planner(
            name, TapfParams(obstacle_size=True), IapfParams(obstacle_size=True), [0.7]
        ).force_at(*at, goal, obstacle)
        assert ignored == plain
        assert sized[0] < plain[0] <= free[0]  # pushed back from the obstacle ahead
        assert sized[0] < 0.0 < free[0]
    # TAPF's centre-only field does not reach 2.3 m (r = 2 m); its surface, 1.6 m away, does.
    assert make_planner("tapf").force_at(*at, goal, obstacle) == make_planner("tapf").force_at(
        *at, goal, []
    )


def test_sized_tapf_keeps_off_a_big_obstacle_that_centre_tapf_hits() -> None:
    big = _sarog(2.2)
    sized = big.model_copy(
        update={"planners": PlannerSettings(tapf=TapfParams(obstacle_size=True))}
    )
    assert simulate(big, "tapf", KinematicPlant()).metrics.collided
    assert not simulate(sized, "tapf", KinematicPlant()).metrics.collided


def test_run_command_refuses_a_scene_that_is_not_a_sphere_world(
    tmp_path, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    from iapf.cli import main

    args = ["run", "EN5", "--planner", "navigation-function", "--out", str(tmp_path / "r")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "EN5 has moving obstacles" in err
    assert not (tmp_path / "r").exists()
