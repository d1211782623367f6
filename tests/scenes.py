"""Small hand-made scenes shared by several test modules."""

from __future__ import annotations

from typing import Any

#: TAPF with a GNRON minimum beyond the goal on the axis: the obstacle 1.2 m before
#: the goal and inside its 2 m influence radius.
TAPF_GNRON: dict[str, Any] = {
    "name": "GNRON-T",
    "problem": "GNRON",
    "start": {"x": 0.0, "y": 5.0},
    "goal": {"x": 10.0, "y": 5.0},
    "obstacles": [{"centre": [8.8, 5.0], "radius": 0.5}],
    "planners": {"tapf": {"xi": 2.0, "eta": 20.0, "r": 2.0}},
}
