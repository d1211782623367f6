"""What the plants of every physics engine share: a step that never raises.

A simulator error inside a step (a lost connection, a NaN the engine refuses) must end
the run with reason ``fault``, as a tipped robot does, never with a traceback; and once
faulted a plant stays faulted. An engine's plant implements :meth:`FaultSafeStep._advance`
and inherits :meth:`step` and :attr:`state` from here.
"""

from __future__ import annotations

import logging

from iapf.core.control import Command
from iapf.sim.plant import State

logger = logging.getLogger(__name__)


class FaultSafeStep:
    """``step`` around an engine's ``_advance``: a fault stays set, an error becomes one."""

    name: str
    _state: State

    def _advance(self, command: Command, dt: float, t_next: float) -> State:
        """Apply ``command`` for ``dt`` [s] and return the state at ``t_next`` [s]."""
        raise NotImplementedError

    def step(self, command: Command, dt: float) -> State:
        """Hold ``command`` for ``dt`` [s] of physics; never raises (faults go in the state)."""
        last = self._state
        if last.fault is not None:
            return last
        t_next = last.t + dt
        try:
            self._state = self._advance(command, dt, t_next)
        except Exception as exc:  # a run must end with reason 'fault', never a traceback
            logger.exception("%s step failed at t = %.3f s", self.name, t_next)
            self._state = State(last.x, last.y, last.theta, t_next, fault=f"simulator error: {exc}")
        return self._state

    @property
    def state(self) -> State:
        """The latest state."""
        return self._state
