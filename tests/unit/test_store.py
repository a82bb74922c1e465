"""The store: migrations, idempotent upserts, all-or-nothing transactions, verified blobs."""

from __future__ import annotations

import duckdb
import pytest

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, ConfigError, StoreError
from openmobile_core.store import Store
from openmobile_core.store.db import DB_FILENAME
from openmobile_core.store.ids import stable_id
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.schema import LATEST_VERSION, MIGRATIONS


def _obs_rows(n: int, session: str = "s1") -> list[dict]:
    return [
        {
            "id": stable_id("obs", session, i),
            "run_id": "r1",
            "session_id": session,
            "app": "com.android.settings",
            "step": i,
            "screenshot_sha": "0" * 64,
            "gt_state_id": None,
        }
        for i in range(n)
    ]


def test_schema_is_migrated_once(data_dir):
    assert [m[0] for m in MIGRATIONS] == [1, 2, 3, 4, 5, 6, 7, 8] and LATEST_VERSION == 8
    with Store(data_dir) as store:
        assert store.schema_version() == 8
        assert store.count("schema_version") == 8
    with Store(data_dir) as store:  # reopening applies nothing twice
        assert store.schema_version() == 8
        versions = store.cursor().execute("SELECT version FROM schema_version ORDER BY version").fetchall()
        assert [v[0] for v in versions] == [1, 2, 3, 4, 5, 6, 7, 8]


def _v3_database(data_dir) -> None:
    """A data dir as code at schema v3 left it: migrations 1..3 only, with a few rows."""
    data_dir.mkdir(parents=True, exist_ok=True)
    con = duckdb.connect(str(data_dir / DB_FILENAME))
    con.execute(
        "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, description VARCHAR, "
        "applied_at TIMESTAMP DEFAULT current_timestamp)"
    )
    for version, description, statements in MIGRATIONS[:3]:
        for statement in statements:
            con.execute(statement)
        con.execute("INSERT INTO schema_version (version, description) VALUES (?, ?)", [version, description])
    con.execute(
        "INSERT INTO observations (id, run_id, session_id, app, step, screenshot_sha, phash) "
        "VALUES ('o1', 'r1', 's1', 'com.a', 0, ?, 'ff00'), ('o2', 'r1', 's1', 'com.a', 1, ?, 'ff01')",
        ["a" * 64, "b" * 64],
    )
    con.execute(
        "INSERT INTO screens (id, run_id, app, representative_observation_id, phash, member_count, "
        "annotation_status, ordinal) VALUES ('scr1', 'r1', 'com.a', 'o1', 'ff00', 2, 'done', 0)"
    )
    con.execute(
        "INSERT INTO functionalities (id, run_id, app, screen_id, type, label, description, ordinal) "
        "VALUES ('f1', 'r1', 'com.a', 'scr1', 'functionality', 'Add', 'Adds an item.', 0)"
    )
    con.execute(
        "INSERT INTO llm_calls (id, role, model, status, request_hash) VALUES ('c1', 'annotator', 'm', 'ok', 'h')"
    )
    con.close()


def test_a_v3_file_is_upgraded_with_its_data(tmp_path):
    data_dir = tmp_path / "old"
    _v3_database(data_dir)
    with Store(data_dir) as store:
        assert store.schema_version() == LATEST_VERSION == 8
        assert store.count("observations") == 2 and store.count("llm_calls") == 1
        columns = {r[0] for r in store.cursor().execute("DESCRIBE observations").fetchall()}
        assert "phash" not in columns  # v4 dropped it; the rows survived
        repo = MemoryRepo(store)
        [screen] = repo.screens("r1")
        assert screen.annotation_status == "done" and screen.annotation_producer is None
        [func] = repo.functionalities("r1")
        assert (func.label, func.description, func.producer) == ("Add", "Adds an item.", None)
        # Rows from before provenance was stored name no producer, so any configured one redoes them.
        configured = Producer("offline", "offline:tree-annotator", "functionality_extraction", "1")
        assert [s.id for s in repo.screens_to_annotate("r1", producer=configured)] == ["scr1"]
        assert repo.screens_to_annotate("r1") == []
    with Store(data_dir) as store:  # and reopening the upgraded file applies nothing again
        assert store.count("schema_version") == 8


def test_upserting_twice_leaves_counts_unchanged(data_dir):
    with Store(data_dir) as store:
        store.upsert("observations", _obs_rows(5))
        store.upsert("observations", _obs_rows(5))
        assert store.count("observations") == 5
        changed = _obs_rows(5)
        changed[0]["step"] = 42
        store.upsert("observations", changed)
        assert store.count("observations") == 5
        step = (
            store.cursor()
            .execute("SELECT step FROM observations WHERE id = ?", [changed[0]["id"]])
            .fetchone()[0]
        )
        assert step == 42


def test_exception_inside_transaction_leaves_no_rows(data_dir):
    with Store(data_dir) as store:
        with pytest.raises(RuntimeError), store.transaction() as cur:
            store.upsert("observations", _obs_rows(3), cur=cur)
            store.upsert("sessions", [{"id": "s1", "run_id": "r1", "app": "a", "session_index": 0}], cur=cur)
            raise RuntimeError("device vanished mid-session")
        assert store.count("observations") == 0
        assert store.count("sessions") == 0
        # The connection is still usable afterwards.
        store.upsert("observations", _obs_rows(2))
        assert store.count("observations") == 2


def test_blob_roundtrip_and_corruption(data_dir):
    with Store(data_dir) as store:
        data = b"\x89PNG fake image bytes" * 100
        sha = store.blobs.put(data)
        assert store.blobs.path(sha).parent.name == sha[:2]
        assert store.blobs.get(sha) == data
        assert store.blobs.put(data) == sha  # idempotent
        path = store.blobs.path(sha)
        path.write_bytes(data[:50])  # truncated on disk
        with pytest.raises(BlobCorruptError, match="corrupt"):
            store.blobs.get(sha)
        with pytest.raises(BlobNotFoundError):
            store.blobs.get("f" * 64)
        with pytest.raises(StoreError):
            store.blobs.path("../../etc/passwd")


def test_put_repairs_a_corrupt_blob_of_the_right_size(data_dir):
    with Store(data_dir) as store:
        data = b"\x89PNG fake image bytes" * 100
        sha = store.blobs.put(data)
        path = store.blobs.path(sha)
        flipped = bytearray(data)
        flipped[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(flipped))  # same size, wrong bytes: bit rot, a torn copy
        with pytest.raises(BlobCorruptError):
            store.blobs.get(sha)
        assert store.blobs.put(data) == sha
        assert path.read_bytes() == data and store.blobs.get(sha) == data
        path.write_bytes(data[:10])  # truncated: repaired too
        store.blobs.put(data)
        assert store.blobs.get(sha) == data
        path.unlink()  # missing: written again
        store.blobs.put(data)
        assert store.blobs.get(sha) == data


def test_no_temp_files_left_after_put(data_dir):
    with Store(data_dir) as store:
        sha = store.blobs.put(b"abc")
        leftovers = [p for p in store.blobs.path(sha).parent.iterdir() if p.name.startswith(".tmp")]
        assert leftovers == []


def test_shard_lifecycle(data_dir):
    with Store(data_dir) as store:
        runs = RunRepo(store)
        runs.ensure_run("r1", {"a": 1}, seed=7)
        runs.ensure_run("r1", {"a": 1}, seed=7)
        assert store.count("runs") == 1
        sid = runs.ensure_shard("r1", "explore", "com.android.settings")
        assert runs.ensure_shard("r1", "explore", "com.android.settings") == sid
        runs.mark_running(sid)
        runs.mark_failed(sid, "DeviceDisconnectedError: gone")
        shard = runs.shard(sid)
        assert shard is not None and shard.status == "failed" and shard.attempts == 1
        assert "gone" in (shard.last_error or "")
        runs.mark_running(sid)
        runs.mark_done(sid)
        shard = runs.shard(sid)
        assert (
            shard is not None and shard.status == "done" and shard.attempts == 2 and shard.last_error is None
        )
        assert [s.id for s in runs.shards(run_id="r1", status="done")] == [sid]


def test_bad_run_name_is_rejected(data_dir):
    with Store(data_dir) as store, pytest.raises(ConfigError, match="bad run name"):
        RunRepo(store).ensure_run("../evil", {}, 0)


def test_metrics_upsert(data_dir):
    with Store(data_dir) as store:
        runs = RunRepo(store)
        runs.put_metrics("r1", "memory", "app", {"purity": 0.9})
        runs.put_metrics("r1", "memory", "app", {"purity": 0.97})
        assert runs.metrics("r1") == [{"stage": "memory", "app": "app", "name": "purity", "value": 0.97}]


def test_migrations_load_from_numbered_sql_files(tmp_path):
    from openmobile_core.store.schema import MIGRATIONS, load_migrations

    assert [v for v, _, _ in MIGRATIONS] == list(range(1, len(MIGRATIONS) + 1))
    (tmp_path / "0001_first.sql").write_text(
        "-- two tables\nCREATE TABLE a (x INTEGER);\n\n-- a comment; with a semicolon\nCREATE TABLE b (y INTEGER);\n"
    )
    assert load_migrations(tmp_path) == [
        (1, "two tables", ["CREATE TABLE a (x INTEGER)", "CREATE TABLE b (y INTEGER)"])
    ]
    (tmp_path / "0003_gap.sql").write_text("-- after a gap\nSELECT 1;\n")
    with pytest.raises(ValueError, match="without gaps"):
        load_migrations(tmp_path)
    (tmp_path / "0003_gap.sql").unlink()
    (tmp_path / "0002_bare.sql").write_text("SELECT 1;\n")
    with pytest.raises(ValueError, match="description"):
        load_migrations(tmp_path)


def test_trajectory_replace_never_duplicates_steps(data_dir):
    from openmobile_core.store.records.producer import Producer
    from openmobile_core.store.records.rollout import (
        MonitorRecord,
        StepRecord,
        TrajectoryRecord,
        trajectory_id,
    )
    from openmobile_core.store.rollout import TrajectoryRepo
    from openmobile_core.ui.actions import Action

    tid = trajectory_id("r", "t", "expert", 0)
    planner = Producer("offline", "offline:planner", "agent_step", "1")
    traj = TrajectoryRecord(
        tid, "r", "t", "app", "expert", 0, "done", "do x", 3, 2, "terminated", "offline:planner"
    )
    steps = [
        StepRecord(tid, i, "expert", Action.click(i, 2), "t", "Click", "a" * 64, (1080, 2400), planner)
        for i in range(3)
    ]
    steps[1] = StepRecord(
        tid,
        1,
        "learner",
        Action.terminate("success"),
        "t",
        "Done",
        "b" * 64,
        (1080, 2400),
        planner,
        monitor=MonitorRecord(True, "went off", "half done", planner),
        call_ids=("c1",),
        distance=4,
    )
    with Store(data_dir) as store:
        repo = TrajectoryRepo(store)
        repo.replace(traj, steps)
        repo.replace(traj, steps[:2])  # a replayed episode with fewer steps replaces, never adds
        assert repo.steps(tid) == steps[:2] and store.count("steps") == 2
        assert repo.trajectory(tid) == traj and repo.done_task_ids("r", "expert", 0) == {"t"}
        with pytest.raises(ValueError, match="do not belong"):
            repo.replace(
                traj, [StepRecord("other", 0, "expert", Action.wait(), "", "", "a" * 64, (1, 1), planner)]
            )
        assert store.count("steps") == 2
