"""Run descriptions, their hashes, and parameter sweeps."""

from __future__ import annotations

import hashlib
import json
import pickle

import pytest

from iapf.batch import BatchError, RunSpec, SweepError, apply_overrides, expand, parse_axis
from iapf.batch.spec import Fault
from iapf.core.hashing import canonical_json
from iapf.world.scenario import Scenario, resolve_scenario


@pytest.fixture(scope="module")
def en3() -> Scenario:
    return resolve_scenario("EN3")


def test_hash_is_sha256_of_canonical_json(en3: Scenario) -> None:
    spec = RunSpec(en3, "iapf", "kinematic", seed=4)
    text = json.dumps(spec.description(), sort_keys=True, separators=(",", ":"))
    assert spec.run_hash == hashlib.sha256(text.encode()).hexdigest()
    assert canonical_json(spec.description()) == text


def test_hash_covers_every_part_of_the_description(en3: Scenario) -> None:
    base = RunSpec(en3, "iapf", "kinematic")
    moved = en3.model_copy(update={"goal": en3.goal.model_copy(update={"x": 9.5})})
    variants = [
        RunSpec(en3, "tapf", "kinematic"),
        RunSpec(en3, "iapf", "bullet"),
        RunSpec(en3, "iapf", "kinematic", seed=1),
        RunSpec(en3, "iapf", "kinematic", overrides=(("xi", 2.0),)),
        RunSpec(en3, "iapf", "kinematic", fault=Fault.RAISE),
        RunSpec(moved, "iapf", "kinematic"),
    ]
    hashes = {base.run_hash, *(v.run_hash for v in variants)}
    assert len(hashes) == len(variants) + 1
    assert RunSpec(en3, "iapf", "kinematic").run_hash == base.run_hash


def test_pair_key_ignores_only_the_plant(en3: Scenario) -> None:
    a, b = RunSpec(en3, "iapf", "kinematic"), RunSpec(en3, "iapf", "bullet")
    assert a.pair_key == b.pair_key
    assert a.run_hash != b.run_hash
    assert RunSpec(en3, "tapf", "bullet").pair_key != a.pair_key


def test_hash_survives_pickling(en3: Scenario) -> None:
    spec = RunSpec(en3, "iapf", "kinematic", overrides=(("r", 1.5),))
    assert pickle.loads(pickle.dumps(spec)).run_hash == spec.run_hash


def test_unknown_planner_or_plant_is_refused(en3: Scenario) -> None:
    with pytest.raises(BatchError, match="unknown planner"):
        RunSpec(en3, "apf", "kinematic")
    with pytest.raises(BatchError, match="unknown plant"):
        RunSpec(en3, "iapf", "gazebo")


def test_parse_axis() -> None:
    axis = parse_axis("xi=1,2.5,4")
    assert axis.name == "xi"
    assert axis.values == (1.0, 2.5, 4.0)
    assert parse_axis("iapf.n=2").values == (2.0,)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("xii=1,2", "unknown sweep parameter 'xii'; did you mean 'xi'"),
        ("chi=1,2", "unknown sweep parameter 'chi'.*parameters: .*xi"),
        ("iapf.q=1", "unknown sweep parameter 'iapf.q'"),
        ("robot.track=1", "unknown sweep section 'robot'"),
        ("xi", "not of the form"),
        ("xi=1,two", "'two' is not a number"),
        ("xi=nan", "finite"),
    ],
)
def test_bad_sweeps_are_refused_clearly(text: str, message: str) -> None:
    with pytest.raises(SweepError, match=message):
        parse_axis(text)


def test_bare_names_apply_to_the_runs_own_planner(en3: Scenario) -> None:
    tapf, applied = apply_overrides(en3, "tapf", [("xi", 3.0), ("n", 3.0)])
    assert tapf.planners.tapf.xi == 3.0
    assert tapf.planners.iapf == en3.planners.iapf
    assert applied == (("xi", 3.0),)
    iapf, applied = apply_overrides(en3, "iapf", [("xi", 3.0), ("n", 3.0), ("v_max", 0.3)])
    assert (iapf.planners.iapf.xi, iapf.planners.iapf.n) == (3.0, 3.0)
    assert iapf.planners.tapf == en3.planners.tapf
    assert iapf.controller.v_max == 0.3
    assert applied == (("xi", 3.0), ("n", 3.0), ("v_max", 0.3))
    same, applied = apply_overrides(en3, "tapf", [("iapf.r", 1.0)])
    assert same == en3
    assert applied == ()


def test_grid_expansion_dedupes_runs_a_parameter_does_not_touch(en3: Scenario) -> None:
    axes = (parse_axis("xi=1,2"), parse_axis("n=1,2,3"))
    specs = expand([(en3, 0)], ("tapf", "iapf"), ("kinematic",), axes)
    by_planner = {p: [s for s in specs if s.planner == p] for p in ("tapf", "iapf")}
    assert len(by_planner["iapf"]) == 6  # 2 × 3
    assert len(by_planner["tapf"]) == 2  # n does not apply to TAPF
    assert len({s.run_hash for s in specs}) == len(specs)


def test_out_of_range_sweep_value_names_the_field(en3: Scenario) -> None:
    with pytest.raises(SweepError, match=r"planners\.iapf\.n"):
        expand([(en3, 0)], ("iapf",), ("kinematic",), (parse_axis("n=0.5"),))


def test_axis_swept_twice_is_refused(en3: Scenario) -> None:
    with pytest.raises(SweepError, match="swept twice"):
        expand([(en3, 0)], ("iapf",), ("kinematic",), (parse_axis("xi=1"), parse_axis("xi=2")))


@pytest.mark.parametrize("text", ["xi=1_0", "xi=0x10", "xi=1,2_5"])
def test_sweep_values_are_plain_decimals(text: str) -> None:
    # float() alone reads "1_0" as 10 and would sweep a value nobody wrote
    with pytest.raises(SweepError, match="is not a number"):
        parse_axis(text)
    assert parse_axis("xi=1,2.5,-3e-2,.5").values == (1.0, 2.5, -0.03, 0.5)


def test_with_sensing_runs_each_run_under_each_sensing(en3: Scenario) -> None:
    from iapf.batch.spec import sensing_of, with_sensing

    specs = [RunSpec(en3, "iapf", "kinematic"), RunSpec(en3, "tapf", "kinematic")]
    assert [s.run_hash for s in with_sensing(specs, ("truth",))] == [s.run_hash for s in specs]
    both = with_sensing(specs, ("truth", "lidar"))
    assert [s.scenario.sensing for s in both] == ["truth", "truth", "lidar", "lidar"]
    assert len({s.run_hash for s in both}) == 4  # a lidar run is another computation
    assert [sensing_of(s.canonical) for s in both] == ["truth", "truth", "lidar", "lidar"]
    assert sensing_of("") == "truth"
