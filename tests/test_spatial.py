"""The many-obstacle kernel and its spatial index equal the pair loop (Eq. 4-9)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core import fastpath, spatial
from iapf.core.numerics import SCALAR
from iapf.core.planners import IapfParams, IapfPlanner


def _scene(seed: int, count: int, density: float) -> list[tuple[float, float]]:
    rng = np.random.default_rng(seed)
    side = float(np.sqrt(count * density))
    return [(float(a), float(b)) for a, b in rng.uniform(0.0, side, (count, 2))]


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    count=st.integers(fastpath.VECTOR_FROM, 48),
    density=st.floats(1.0, 12.0),
    u=st.floats(-0.2, 1.2),
    v=st.floats(-0.2, 1.2),
    xi=st.floats(0.5, 5),
    r=st.floats(0.3, 2.5),
)
def test_many_obstacle_kernel_equals_composed_fields(
    seed: int, count: int, density: float, u: float, v: float, xi: float, r: float
) -> None:
    obstacles = _scene(seed, count, density)
    side = float(np.sqrt(count * density))
    x, y, goal = u * side, v * side, (side, 0.5 * side)
    planner = IapfPlanner(IapfParams(xi=xi, r=r))
    fx, fy = planner.force_at(x, y, goal, obstacles)  # >= VECTOR_FROM: the vectorized path
    t = planner.term((x, y), goal, obstacles, SCALAR)
    scale = 1.0 + max(abs(t.dx), abs(t.dy))
    assert abs(fx + t.dx) <= 1e-11 * scale
    assert abs(fy + t.dy) <= 1e-11 * scale


def test_close_pairs_match_the_pair_test_on_the_boundary() -> None:
    # Three posts exactly 3.6 m apart in a row (2 r pair_reach with r = 1.5): the first
    # two pairs are in, the outer pair (7.2 m) is out; moving one post a hair out drops it.
    centres = np.array([[0.0, 0.0], [3.6, 0.0], [7.2, 0.0]])
    assert spatial.close_pairs(centres, 3.6).tolist() == [[0, 1], [1, 2]]
    centres[2, 0] += 1e-6
    assert spatial.close_pairs(centres, 3.6).tolist() == [[0, 1]]


def test_index_is_rebuilt_when_obstacles_move() -> None:
    params = IapfParams()
    still = _scene(3, 40, 4.0)
    moved = [(cx + 0.7, cy) for cx, cy in still]
    at, goal = (5.0, 5.0), (12.0, 6.0)
    cache = spatial.IndexCache()  # one planner's cache: built for `still`, then moved
    a = fastpath.iapf_force_many(*at, goal, still, params, cache)
    b = fastpath.iapf_force_many(*at, goal, moved, params, cache)
    expect = IapfPlanner(params).term(at, goal, moved, SCALAR)
    assert a != b
    np.testing.assert_allclose(b, (-expect.dx, -expect.dy), rtol=1e-11, atol=1e-11)


def test_dropped_switches_are_exactly_zero() -> None:
    # The cut-off is where the scalar kernel's own terms underflow to 0.0: one obstacle
    # just past it adds exactly nothing, bit for bit, and well inside it adds something.
    params = IapfParams()
    cut = params.r * params.psi_reach + spatial.SWITCH_ZERO / (0.1 * params.eta)
    factor = (50.0, 3.0, 1.0)

    def alone(s: float) -> tuple[float, float]:
        return fastpath.obstacle_gradient(
            s, 0.0, 0.0, 0.0, params.r, params.eta, params.psi_reach, factor, SCALAR
        )

    assert alone(cut) == (0.0, 0.0)
    assert alone(cut - 1.0) != (0.0, 0.0)
    with_far = fastpath.iapf_force(0.0, 0.0, (9.0, 0.0), [(3.0, 0.5), (0.0, cut)], params)
    assert with_far == fastpath.iapf_force(0.0, 0.0, (9.0, 0.0), [(3.0, 0.5)], params)


def test_cost_grows_gently_against_the_pair_loop(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # Same process, same points: at 512 obstacles the indexed kernel beats the pair loop
    # by far more than any load on the machine could hide (measured ~250x).
    import time

    from iapf.bench.kinematic import crowd_scenario

    sc = crowd_scenario(512)
    obstacles = [o.centre for o in sc.obstacles]
    goal, params = (sc.goal.x, sc.goal.y), IapfParams()

    def seconds_per_call(calls: int) -> float:
        started = time.perf_counter()
        for i in range(calls):
            fastpath.iapf_force(1.0 + 0.1 * i, 2.0, goal, obstacles, params)
        return (time.perf_counter() - started) / calls

    indexed = min(seconds_per_call(200) for _ in range(3))
    monkeypatch.setattr(fastpath, "VECTOR_FROM", 10**9)
    pair_loop = seconds_per_call(3)
    assert pair_loop > 20.0 * indexed


def test_bench_reports_every_planner_at_every_count() -> None:
    from iapf.bench.kinematic import FORCE_COUNTS, planner_evals_per_s
    from iapf.cli.bench import FIGURES
    from iapf.sim.registry import planner_names

    for name in planner_names():
        for count in FORCE_COUNTS:
            assert f"planner_evals_per_s_{name}_{count}" in FIGURES
    assert planner_evals_per_s("iapf-robust", 32, seconds=0.05) > 0.0


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    points=st.integers(0, 40),
    centres=st.integers(0, 40),
    limit=st.floats(0.0, 2.0),
)
def test_within_finds_every_pair_a_scan_finds(
    seed: int, points: int, centres: int, limit: float
) -> None:
    rng = np.random.default_rng(seed)
    p = rng.uniform(-2.0, 2.0, (points, 2))
    c = rng.uniform(-2.0, 2.0, (centres, 2))
    i, j = spatial.within(p, c, limit)
    found = set(zip(i.tolist(), j.tolist(), strict=True))
    d = np.hypot(p[:, None, 0] - c[None, :, 0], p[:, None, 1] - c[None, :, 1])
    assert {(a, b) for a, b in zip(*np.nonzero(d <= limit), strict=True)} <= found
    # Nothing far past the limit (the tree's widening is a part in 10^9).
    assert all(d[a, b] <= limit * (1 + 1e-8) + 1e-12 for a, b in found)
