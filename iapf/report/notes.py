"""Notes printed under Table 2: why our cells differ from the paper's, by planner."""

from __future__ import annotations

from typing import Final

TABLE2_NOTES: Final = {
    "tapf": (
        "Why TAPF's cells differ: the paper leaves η and r of Eq. 2 unstated; we use "
        "r = 2 m and η = 2000 so that TAPF stalls at the edge of the influence radius as "
        "the paper's D_min of 2.00 m says. EN1 and EN5 (SAROG): robot, obstacle and goal lie "
        "exactly on y = 5 and the force has no y component anywhere on that line. Under the "
        "paper's controller with no robot limits TAPF stalls there (tests/test_tapf_symmetry.py); "
        "with the robot's acceleration limits the force flips behind the robot, α wraps to -π, "
        "the robot turns clockwise while it slows, leaves the line and passes: a property of "
        "the controller and the limits, not support for the paper's claim. D_trav of stalled "
        "runs counts the back-and-forth at the stall until the stuck detector ends the run. "
        "The paper's EN6 row is inconsistent in itself (D_trav 1.6 m from a start 10 m away, "
        "E_rg 5.37 m)."
    ),
    "iapf": (
        "The working variant departs from the print in the gating of ψ, in the virtual "
        "obstacle's distance and radius, and in its pair test (docs/interpretation.md). Its "
        "gains and reaches were calibrated on these same six cells (scripts/calibrate_iapf.py), "
        "so agreement here is a fit, not an independent confirmation. E_rg is the distance at "
        "the step the goal tolerance of 0.1 m is first met, so ours is 0.10 m by construction: "
        "the E_rg differences say only that the paper stopped closer."
    ),
    "iapf-literal": (
        "Eq. 4-8 exactly as printed: ψ is global and still pushes at the goal, and the virtual "
        "obstacle of Eq. 7 (S_aor divided by 2r) outweighs the attraction around the SSOD pair."
    ),
}
