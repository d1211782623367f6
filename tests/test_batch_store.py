"""The run store: resume and skip, the lock, missing files, failed runs, exports."""

from __future__ import annotations

import hashlib
import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from iapf.batch import Fault, RunSpec, RunStore, SerialFactory, StoreError, run_batch
from iapf.batch.export import export_batch
from iapf.batch.npz import KEYS, encode_trajectory
from iapf.batch.store import SCHEMA_VERSION
from iapf.batch.worker import RunOutcome, spec_record
from iapf.bench.batch import kinematic_batch
from iapf.sim.loop import Trajectory
from iapf.sim.metrics import Metrics
from iapf.sim.record import RunRecord, batch_columns


@pytest.fixture(scope="module")
def specs() -> list[RunSpec]:
    return kinematic_batch(6, seed=3, time_limit=4.0)


def _run(specs: list[RunSpec], root: Path, retry_failed: bool = False) -> tuple[int, list[str]]:
    ran: list[str] = []

    def note(spec: RunSpec, record: RunRecord) -> None:
        ran.append(spec.run_hash)

    with RunStore(root) as store:
        report = run_batch(specs, store, SerialFactory(), on_record=note, retry_failed=retry_failed)
    return report.skipped, ran


def test_rerun_skips_done_runs(tmp_path: Path, specs: list[RunSpec]) -> None:
    skipped, ran = _run(specs, tmp_path)
    assert skipped == 0
    assert sorted(ran) == sorted(s.run_hash for s in specs)
    skipped, ran = _run(specs, tmp_path)
    assert skipped == len(specs)
    assert ran == []
    # a larger batch runs only the new runs
    more = kinematic_batch(8, seed=3, time_limit=4.0)
    skipped, ran = _run(more, tmp_path)
    assert skipped == 6
    assert sorted(ran) == sorted(s.run_hash for s in more[6:])


def test_each_run_is_handed_on_as_the_record_stored(tmp_path: Path, specs: list[RunSpec]) -> None:
    heard: dict[str, RunRecord] = {}
    with RunStore(tmp_path) as store:
        run_batch(
            specs, store, SerialFactory(), on_record=lambda s, r: heard.setdefault(s.run_hash, r)
        )
        stored = {r.run_hash: r for r in store.records()}
    assert set(heard) == set(stored) == {s.run_hash for s in specs}
    for run_hash, record in heard.items():
        again = stored[run_hash]
        assert record.trajectory
        assert record.trajectory == again.trajectory
        assert record.finished_at
        assert record.finished_at == again.finished_at
        same = ("scenario", "planner", "plant", "reason", "message", "status", "worker", "seed")
        assert [getattr(record, f) for f in same] == [getattr(again, f) for f in same]
        assert record.metrics == again.metrics


def test_records_and_trajectories_are_stored(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs, tmp_path)
    with RunStore(tmp_path) as store:
        records = store.records()
        assert len(records) == len(specs)
        assert {r.status for r in records} == {"done"}
        for record in records:
            assert record.metrics is not None
            traj = store.load_trajectory(record.run_hash)
            assert set(traj) == set(KEYS)
            assert traj["t"].shape == (record.metrics.steps + 1,)
            assert traj["t"][-1] == pytest.approx(record.metrics.sim_time_s)
        assert store.count() == len(specs)
    db = sqlite3.connect(tmp_path / "runs.sqlite")
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert not list(tmp_path.glob("trajectories/*/*.tmp"))


def test_missing_trajectory_file_means_redo(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs, tmp_path)
    with RunStore(tmp_path) as store:
        store.trajectory_path(specs[2].run_hash).unlink()
    skipped, ran = _run(specs, tmp_path)
    assert ran == [specs[2].run_hash]
    assert skipped == len(specs) - 1
    with RunStore(tmp_path) as store:
        assert store.count() == len(specs)


def test_one_writer_at_a_time(tmp_path: Path) -> None:
    with RunStore(tmp_path), pytest.raises(StoreError, match="another batch"):
        RunStore(tmp_path)
    with RunStore(tmp_path), RunStore(tmp_path, lock=False) as reader:
        assert reader.count() == 0


def test_failed_runs_are_kept_and_retried_on_request(tmp_path: Path, specs: list[RunSpec]) -> None:
    bad = RunSpec(specs[0].scenario, "iapf", "kinematic", fault=Fault.RAISE)
    batch = [*specs[:2], bad]
    _run(batch, tmp_path)
    with RunStore(tmp_path) as store:
        (failed,) = store.records([bad.run_hash])
    assert failed.status == "failed"
    assert failed.error.startswith("RuntimeError: injected fault")
    assert "_inject" in failed.error  # the traceback's innermost frames
    assert failed.metrics is None
    assert not failed.reached  # a failed run did not arrive
    assert not failed.collided
    skipped, ran = _run(batch, tmp_path)
    assert ran == []
    assert skipped == 3
    skipped, ran = _run(batch, tmp_path, retry_failed=True)
    assert ran == [bad.run_hash]
    with RunStore(tmp_path) as store:
        assert store.count() == 3


def test_export_only_this_batch(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs, tmp_path)
    with RunStore(tmp_path) as store:
        out = export_batch(store, specs[:4], tmp_path, figures=True)
    lines = out.runs_csv.read_text().splitlines()
    assert len(lines) == 5
    assert {s.planner for s in out.summaries} == {"tapf", "iapf"}
    assert (tmp_path / "figures" / "success_vs_obstacles.png").is_file()


def test_identical_runs_write_identical_files(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs[:2], tmp_path / "a")
    _run(specs[:2], tmp_path / "b")
    for spec in specs[:2]:
        rel = Path("trajectories") / spec.run_hash[:2] / f"{spec.run_hash}.npz"
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes()
        with np.load(tmp_path / "a" / rel) as data:
            assert data["x"].dtype == np.float64


class _ChunkedSerial(SerialFactory):
    """Serial execution, three runs per task: exercises the runner's chunking."""

    chunk = 3
    window = 6


def test_chunked_tasks_record_each_run_on_its_own(tmp_path: Path, specs: list[RunSpec]) -> None:
    bad = RunSpec(specs[0].scenario, "tapf", "kinematic", seed=7, fault=Fault.RAISE)
    batch = [*specs[:2], bad, *specs[2:]]
    with RunStore(tmp_path) as store:
        report = run_batch(batch, store, _ChunkedSerial())
        records = {r.run_hash: r for r in store.records()}
    assert (report.done, report.failed) == (len(specs), 1)
    assert records[bad.run_hash].status == "failed"
    assert all(records[s.run_hash].status == "done" for s in specs)


def _corrupt(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF  # one flipped byte in the middle of the zip
    path.write_bytes(bytes(data))


def test_each_row_holds_the_sha256_of_its_file(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs[:2], tmp_path)
    db = sqlite3.connect(tmp_path / "runs.sqlite")
    for spec in specs[:2]:
        (digest,) = db.execute(
            "SELECT sha256 FROM runs WHERE run_hash = ?", (spec.run_hash,)
        ).fetchone()
        data = (tmp_path / "trajectories" / spec.run_hash[:2] / f"{spec.run_hash}.npz").read_bytes()
        assert digest == hashlib.sha256(data).hexdigest()


def test_corrupt_trajectory_file_means_redo(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs, tmp_path)
    with RunStore(tmp_path) as store:
        path = store.trajectory_path(specs[1].run_hash)
    good = path.read_bytes()
    _corrupt(path)
    with RunStore(tmp_path) as store, pytest.raises(StoreError, match="sha256"):
        store.load_trajectory(specs[1].run_hash)  # refused, not decoded
    skipped, ran = _run(specs, tmp_path)
    assert ran == [specs[1].run_hash]
    assert skipped == len(specs) - 1
    assert path.read_bytes() == good  # the redone run wrote the same bytes


def _twins(spec: RunSpec) -> list[RunSpec]:
    return [RunSpec(spec.scenario, spec.planner, plant) for plant in ("kinematic", "bullet")]


@pytest.mark.physics
def test_corrupt_file_with_its_deviation_pending_is_redone(
    tmp_path: Path, specs: list[RunSpec]
) -> None:
    pair = _twins(specs[0])
    _run(pair, tmp_path)  # recorded, not exported: the pair's deviation is pending
    with RunStore(tmp_path) as store:
        _corrupt(store.trajectory_path(pair[0].run_hash))
    _, ran = _run(pair, tmp_path)
    assert ran == [pair[0].run_hash]
    with RunStore(tmp_path) as store:
        assert export_batch(store, pair, tmp_path, figures=False).deviations == 1
        (physics,) = [r for r in store.records() if r.plant == "bullet"]
    assert physics.frechet_to_ideal_m >= 0


@pytest.mark.physics
def test_redoing_a_run_clears_its_pair_deviation(tmp_path: Path, specs: list[RunSpec]) -> None:
    pair = _twins(specs[0])
    _run(pair, tmp_path)
    with RunStore(tmp_path) as store:
        assert export_batch(store, pair, tmp_path, figures=False).deviations == 1
        store.trajectory_path(pair[0].run_hash).unlink()
    _run(pair, tmp_path)
    with RunStore(tmp_path) as store:
        # computed again from the new file, not kept from the old one
        assert export_batch(store, pair, tmp_path, figures=False).deviations == 1


def test_store_without_sha256_is_upgraded_and_checked(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs[:3], tmp_path)
    db = sqlite3.connect(tmp_path / "runs.sqlite")
    with db:  # what a store of the schema before looks like: no sha256 column
        db.execute("ALTER TABLE runs DROP COLUMN sha256")
        db.execute("UPDATE meta SET value = ? WHERE key = 'schema'", (str(SCHEMA_VERSION - 1),))
    db.close()
    with RunStore(tmp_path) as store:
        _corrupt(store.trajectory_path(specs[2].run_hash))
    _, ran = _run(specs[:3], tmp_path)
    assert ran == [specs[2].run_hash]  # the two intact files are kept, the corrupt one redone
    db = sqlite3.connect(tmp_path / "runs.sqlite")
    assert db.execute("SELECT COUNT(*) FROM runs WHERE sha256 IS NULL").fetchone() == (0,)


def _same_cells(a: RunRecord, b: RunRecord, columns: list[str]) -> None:
    """Equal in every column, NaN equal to NaN (the store's "no value")."""
    for column in columns:
        x, y = a.value(column), b.value(column)
        if isinstance(x, float) and math.isnan(x):
            assert isinstance(y, float), column
            assert math.isnan(y), column
        else:
            assert x == y, column
            assert type(x) is type(y), column


def _samples() -> bytes:
    t = np.linspace(0.0, 1.0, 5)
    zero = np.zeros_like(t)
    return encode_trajectory(Trajectory(t, t, zero, zero, zero, zero, np.zeros((t.size, 0, 2))))


def test_a_record_reads_back_as_it_was_written(tmp_path: Path, specs: list[RunSpec]) -> None:
    spec = RunSpec(specs[0].scenario.model_copy(update={"sensing": "lidar"}), "iapf", "bullet")
    metrics = Metrics(
        d_trav_m=10.123456789012345,
        e_rg_m=0.05,
        d_min_m=math.inf,  # a value: no obstacle anywhere
        clearance_min_m=-0.01,
        reached=False,
        collided=True,
        time_to_goal_s=math.nan,  # no value: never arrived
        steps=321,
        sim_time_s=3.21,
    )
    written = spec_record(
        spec,
        reason="collision",
        message="hit the obstacle",
        metrics=metrics,
        wall_time_s=0.125,
        worker="h:1",
        extras=(("peak_slip", math.inf), ("peak_tilt_rad", 0.25), ("unset", math.nan)),
    )
    failed_spec = RunSpec(specs[1].scenario, "tapf", "kinematic", seed=4, overrides=(("xi", 2.5),))
    failed = spec_record(
        failed_spec, worker="h:2", status="failed", error="RuntimeError: boom\ntraceback"
    )
    with RunStore(tmp_path) as store:
        stored = [
            store.record(spec, RunOutcome(written, _samples())),
            store.record(failed_spec, RunOutcome(failed)),
        ]
        read = {r.run_hash: r for r in store.records()}
    columns = [*batch_columns(stored), "sensing", "error"]
    for record in stored:
        again = read[record.run_hash]
        _same_cells(record, again, columns)
        assert again.extras[:2] == record.extras[:2]
        assert again.overrides == record.overrides
        assert (again.reached, again.collided, again.done) == (
            record.reached,
            record.collided,
            record.done,
        )
    lidar = read[spec.run_hash]
    assert lidar.sensing == "lidar"
    assert lidar.metrics is not None
    assert lidar.metrics.d_min_m == math.inf
    assert math.isnan(lidar.number("time_to_goal_s"))
    assert math.isnan(lidar.number("unset"))
    assert read[failed_spec.run_hash].overrides == (("xi", 2.5),)
    assert read[failed_spec.run_hash].metrics is None


def test_a_damaged_row_names_its_store(tmp_path: Path, specs: list[RunSpec]) -> None:
    _run(specs[:2], tmp_path)
    db = sqlite3.connect(tmp_path / "runs.sqlite")
    with db:
        db.execute("UPDATE runs SET extras = '{not json' WHERE run_hash = ?", (specs[1].run_hash,))
    db.close()
    with RunStore(tmp_path) as store, pytest.raises(StoreError) as caught:
        store.records([specs[0].run_hash])  # any damaged row is refused, not skipped
    message = str(caught.value)
    assert str(tmp_path / "runs.sqlite") in message
    assert specs[1].run_hash[:12] in message
