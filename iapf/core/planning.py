"""The planner contract: what a planner sees each control step, and what it returns.

A planner is built once per run by the factory of its declaration
(:class:`iapf.core.declare.PlannerDeclaration`, looked up by :mod:`iapf.sim.registry`),
which is given a :class:`~iapf.core.declare.PlannerContext`: the robot's footprint and
command limits, the obstacles at t = 0 and its own validated parameters. Each control
step the loop then hands it

- the robot's :class:`Pose` (position, heading, and the command applied last),
- the goal ``(x, y)`` [m],
- an :class:`ObstacleView`: every obstacle's centre, radius and velocity *at this
  instant* (moving obstacles already moved),

and the planner answers in one of two ways, named by its ``output`` attribute:

``"force"``
    :meth:`ForcePlanner.force` returns the force ``(F_x, F_y)`` of a potential field
    (Eq. 9); the loop turns its direction into ``(v, ω)`` with the polar law
    (Eq. 11-14), as the paper does.
``"command"``
    :meth:`CommandPlanner.command` returns ``(v, ω)`` directly (a dynamic window
    approach, say); the loop applies it as it is.

Everything here is plain Python (named tuples of floats): the loop builds one view a
step, and a named tuple is the cheapest immutable record to build.
"""

from __future__ import annotations

from typing import ClassVar, Literal, NamedTuple, Protocol, runtime_checkable

from iapf.core.control import Command

Output = Literal["force", "command"]


class ObstacleView(NamedTuple):
    """The obstacles at the current instant (K of them; all tuples have length K).

    Attributes
    ----------
    centres
        Centre of each cylinder ``(x, y)`` [m], at this instant.
    radii
        Radius of each cylinder [m].
    velocities
        Velocity of each cylinder ``(v_x, v_y)`` [m/s] (zero for a static one).
    """

    centres: tuple[tuple[float, float], ...]
    radii: tuple[float, ...]
    velocities: tuple[tuple[float, float], ...]

    @property
    def size(self) -> int:
        """The number of obstacles K (``len()`` is the tuple's, 3, as for any named tuple)."""
        return len(self.radii)


class Pose(NamedTuple):
    """The robot as the planner sees it.

    Attributes
    ----------
    x, y
        Position of the robot's centre [m].
    theta
        Heading [rad].
    v, omega
        The command applied over the last control period [m/s], [rad/s] (zero at t = 0).
    t
        Time [s].
    """

    x: float
    y: float
    theta: float
    v: float = 0.0
    omega: float = 0.0
    t: float = 0.0


@runtime_checkable
class ForcePlanner(Protocol):
    """A potential-field planner: the loop follows its force with the polar law."""

    name: str
    output: ClassVar[Output]

    def force(
        self, x: float, y: float, goal: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """Force ``(F_x, F_y)`` at ``(x, y)`` [m] (Eq. 9; any positive scale)."""
        ...


@runtime_checkable
class CommandPlanner(Protocol):
    """A planner that chooses ``(v, ω)`` itself."""

    name: str
    output: ClassVar[Output]

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """The command ``(v [m/s], ω [rad/s])`` for the next control period."""
        ...


Planner = ForcePlanner | CommandPlanner
