"""Same batch, same per-run results: serially, on the process pool, on a Dask LocalCluster."""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from iapf.batch import (
    DaskFactory,
    ExecutorFactory,
    ProcessPoolFactory,
    RunSpec,
    RunStore,
    SchedulerError,
    SerialExecutor,
    SerialFactory,
    run_batch,
)
from iapf.batch.export import export_batch
from iapf.batch.runner import chunk_size
from iapf.bench.batch import kinematic_batch
from iapf.sim.record import VOLATILE_COLUMNS

COMPARED = ("status", "reason", "message", "steps", "reached", "collided", "d_trav_m", "e_rg_m",
            "d_min_m", "clearance_min_m", "time_to_goal_s", "sim_time_s")  # fmt: skip


@pytest.fixture(scope="module")
def specs() -> list[RunSpec]:
    return kinematic_batch(8, seed=11, time_limit=4.0)


def _results(factory: ExecutorFactory, specs: list[RunSpec], root: Path) -> dict[str, Any]:
    with RunStore(root) as store:
        report = run_batch(specs, store, factory)
        assert report.done == len(specs)
        records = store.records()
        files = {r.run_hash: store.trajectory_path(r.run_hash).read_bytes() for r in records}
    return {r.run_hash: ({k: r.value(k) for k in COMPARED}, files[r.run_hash]) for r in records}


def _same(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        (ra, fa), (rb, fb) = a[key], b[key]
        for col in COMPARED:
            x, y = ra[col], rb[col]
            assert x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), col
        assert fa == fb  # trajectories identical, bit for bit


@pytest.fixture(scope="module")
def serial(specs: list[RunSpec], tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return _results(SerialFactory(), specs, tmp_path_factory.mktemp("serial"))


@pytest.mark.slow
def test_process_pool_matches_serial(
    specs: list[RunSpec], serial: dict[str, Any], tmp_path: Path
) -> None:
    _same(serial, _results(ProcessPoolFactory(2), specs, tmp_path))


@pytest.fixture(scope="module")
def dask_address() -> Iterator[str]:
    distributed = pytest.importorskip("distributed", reason="needs iapf[cluster]")
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    try:
        yield str(cluster.scheduler_address)
    finally:
        cluster.close()


@pytest.mark.slow
def test_dask_local_cluster_matches_serial(
    specs: list[RunSpec], serial: dict[str, Any], tmp_path: Path, dask_address: str
) -> None:
    factory = DaskFactory(dask_address, chunk=4)
    try:
        assert factory.parallelism == 2
        assert chunk_size(factory, len(specs)) == 2  # several runs per Dask task
        _same(serial, _results(factory, specs, tmp_path))
    finally:
        factory.close()


@pytest.mark.slow  # waits for the connection to time out
def test_unreachable_scheduler_is_a_clear_error() -> None:
    pytest.importorskip("distributed", reason="needs iapf[cluster]")
    with pytest.raises(
        SchedulerError, match=re.escape("cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'")
    ):
        DaskFactory("tcp://127.0.0.1:9", timeout=1.0)
    with pytest.raises(SchedulerError, match="not a Dask scheduler address"):
        DaskFactory("nonsense://", timeout=1.0)


def _bullet_available() -> str | None:
    try:
        from iapf.physics import BulletPlant  # noqa: F401
    except (ImportError, AttributeError) as exc:
        return f"iapf.physics has no BulletPlant yet ({exc})"
    return None


@pytest.mark.slow
@pytest.mark.physics
@pytest.mark.skipif(_bullet_available() is not None, reason=str(_bullet_available()))
def test_bullet_runs_pair_with_their_ideal_twins(tmp_path: Path) -> None:
    (kin,) = kinematic_batch(1, seed=11, time_limit=3.0)
    bullet = RunSpec(kin.scenario, kin.planner, "bullet", kin.seed)
    with RunStore(tmp_path) as store:
        report = run_batch([kin, bullet], store, ProcessPoolFactory(2))
        assert report.done == 2, store.records()
        out = export_batch(store, [kin, bullet], tmp_path, SerialExecutor(), figures=False)
        records = {r.plant: r for r in store.records()}
    assert out.deviations == 1
    assert math.isfinite(records["bullet"].frechet_to_ideal_m)
    assert records["bullet"].frechet_to_ideal_m >= 0.0
    assert math.isnan(records["kinematic"].frechet_to_ideal_m)
    (bul,) = (s for s in out.summaries if s.plant == "bullet")
    assert bul.deviation_pairs == 1


def test_only_volatile_columns_differ_between_identical_batches(
    specs: list[RunSpec], tmp_path: Path
) -> None:
    tables = []
    for name in ("a", "b"):
        with RunStore(tmp_path / name) as store:
            run_batch(specs[:3], store, SerialFactory())
            out = export_batch(store, specs[:3], tmp_path / name, None, figures=False)
        with out.runs_csv.open() as fh:
            tables.append(list(csv.DictReader(fh)))
    differing = {c for ra, rb in zip(*tables, strict=True) for c in ra if ra[c] != rb[c]}
    assert differing <= set(VOLATILE_COLUMNS)
    assert "wall_time_s" in differing  # the check can see a difference


@pytest.mark.slow
def test_cli_on_a_dask_scheduler_matches_the_pool(
    tmp_path: Path, dask_address: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from iapf.cli import main

    common = ["batch", "--random", "2", "--seed", "6", "--time-limit", "3", "--plants",
              "kinematic", "--no-figures"]  # fmt: skip
    assert main([*common, "--scheduler", dask_address, "--out", str(tmp_path / "d")]) == 0
    assert "dask cluster at" in capsys.readouterr().out
    assert main([*common, "--workers", "2", "--out", str(tmp_path / "p")]) == 0
    drop = {"wall_time_s", "worker", "finished_at"}

    def table(folder: Path) -> list[dict[str, str]]:
        with (folder / "runs.csv").open() as fh:
            return [{k: v for k, v in r.items() if k not in drop} for r in csv.DictReader(fh)]

    assert table(tmp_path / "d") == table(tmp_path / "p")
