"""The public surface: what a plug-in or a script imports.

Everything named here keeps its name and meaning across minor versions; the modules
behind it may move. A planner plug-in needs its declaration and what it is handed and
returns (``PlannerDeclaration``, ``Offers``, ``Style``, ``PlannerContext``,
``RobotView``, ``ObstacleView``, ``Pose``, ``Command``, ``param``, ``STRICT``); a plant
plug-in the contract and what every plant applies (``Plant``, ``State``,
``CommandLimiter``, ``WheelMapper``, ``RobotSpec``); a script scenes, runs and the
ideal-vs-physics verdict (``resolve_scenario``, ``simulate``, ``make_plant``,
``compare_runs``, ``judge``)::

    from iapf.api import Command, ObstacleView, PlannerDeclaration, Pose, param, STRICT

Each name is the object of the module in brackets; their documentation lives there
(``help(iapf.api.simulate)`` shows it).
"""

from __future__ import annotations

from iapf.analysis.agreement import Agreement, Tolerances, judge
from iapf.analysis.deviation import IdealVsPhysics, compare_runs
from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.declare import (
    NoParams,
    Offers,
    PlannerContext,
    PlannerDeclaration,
    RobotView,
    Style,
)
from iapf.core.errors import IapfError, InputFileError
from iapf.core.numerics import ARRAY, SCALAR
from iapf.core.params import STRICT, param, unit_of
from iapf.core.planning import CommandPlanner, ForcePlanner, ObstacleView, Output, Planner, Pose
from iapf.sim.limits import CommandLimiter, CommandLimits
from iapf.sim.loop import RunResult, Trajectory, simulate
from iapf.sim.plant import KinematicPlant, Plant, State
from iapf.sim.record import RunRecord
from iapf.sim.registry import (
    RegistryError,
    make_planner,
    make_plant,
    planner_names,
    plant_names,
)
from iapf.sim.termination import Reason
from iapf.sim.wheels import WheelMapper
from iapf.world.robot import RobotSpec, load_robot_spec, robot_names
from iapf.world.scenario import Goal, Obstacle, Scenario, load_scenario, resolve_scenario

__all__ = [
    "ARRAY",
    "SCALAR",
    "STRICT",
    "Agreement",
    "Command",
    "CommandLimiter",
    "CommandLimits",
    "CommandPlanner",
    "ControllerParams",
    "ForcePlanner",
    "Goal",
    "IapfError",
    "IdealVsPhysics",
    "InputFileError",
    "KinematicPlant",
    "NoParams",
    "Obstacle",
    "ObstacleView",
    "Offers",
    "Output",
    "Planner",
    "PlannerContext",
    "PlannerDeclaration",
    "Plant",
    "Pose",
    "Reason",
    "RegistryError",
    "RobotSpec",
    "RobotView",
    "RunRecord",
    "RunResult",
    "Scenario",
    "State",
    "Style",
    "Tolerances",
    "Trajectory",
    "WheelMapper",
    "compare_runs",
    "judge",
    "load_robot_spec",
    "load_scenario",
    "make_planner",
    "make_plant",
    "param",
    "planner_names",
    "plant_names",
    "polar_law",
    "resolve_scenario",
    "robot_names",
    "simulate",
    "unit_of",
]
