"""The store: migrations, idempotent upserts, all-or-nothing transactions, verified blobs."""

from __future__ import annotations

import pytest

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, StoreError
from openmobile_core.store import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.runs import RunRepo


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
    with Store(data_dir) as store:
        v = store.schema_version()
        assert v >= 1
    with Store(data_dir) as store:  # reopening applies nothing twice
        assert store.schema_version() == v
        assert store.count("schema_version") == v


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
    with Store(data_dir) as store, pytest.raises(StoreError, match="bad run name"):
        RunRepo(store).ensure_run("../evil", {}, 0)


def test_metrics_upsert(data_dir):
    with Store(data_dir) as store:
        runs = RunRepo(store)
        runs.put_metrics("r1", "memory", "app", {"purity": 0.9})
        runs.put_metrics("r1", "memory", "app", {"purity": 0.97})
        assert runs.metrics("r1") == [{"stage": "memory", "app": "app", "name": "purity", "value": 0.97}]
