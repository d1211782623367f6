"""The replay timer behind ``physics_loop_vs_raw_step``: it takes out its own cost only."""

from __future__ import annotations

import time

from iapf.drive.loop_bench import time_replay

RUNS = [((0.1, -0.1), 1)] * 20_000


def _nothing(_: object) -> None:
    return None


def _spin(_: int) -> None:
    """About 20 µs of CPU work, the order of one physics call."""
    end = time.process_time() + 20e-6
    while time.process_time() < end:
        pass


def test_the_clocks_own_cost_is_not_counted_as_steps() -> None:
    # Unsubtracted, 20,000 timed windows cost ~12 ms of CPU on a quiet machine (0.6 µs
    # each); subtracted, what is left is the noise between two such loops, which a loaded
    # machine raises: the best of three replays is judged. (Wall time is not asserted: a
    # preemption inside one window would show in it.)
    replays = [time_replay(RUNS, _nothing, _nothing) for _ in range(3)]
    assert min(cpu for cpu, _, _ in replays) < 2e-3
    assert min(actuated for _, _, actuated in replays) < 2e-3


def test_real_work_inside_the_step_is_counted() -> None:
    runs = RUNS[:2_000]
    cpu, _, actuated = time_replay(runs, _nothing, _spin)
    # 2,000 steps of >= 20 µs each: at least 40 ms, and the subtraction cannot eat it.
    assert cpu >= 0.9 * len(runs) * 20e-6
    assert actuated >= 0.9 * len(runs) * 20e-6
