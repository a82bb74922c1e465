"""Shard files: dump → ingest → a re-ingest adds nothing; a changed row replaces the old one; a folder
without its manifest, a file that does not match it, or a blob whose bytes do not hash to its name is
refused with nothing written; shared-storage URLs of unknown or uninstalled protocols are ConfigErrors."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, ConfigError, StoreError
from openmobile_core.store import Store
from openmobile_core.store.shard_files import (
    OUTPUT_TABLES,
    Manifest,
    all_rows,
    explore_inputs,
    ingest_shard_files,
    ingested,
    shard_folder,
    write_shard_files,
)
from openmobile_core.store.shared import SharedStorage
from tests.fakes.rows import observation_row, transition_row

RUN, APP, SID = "r1", "com.example.app", "shard_1"
EXPLORE = OUTPUT_TABLES["explore"]
ROLLOUT = OUTPUT_TABLES["rollout"]


def _header(attempt: int = 1, stage: str = "explore") -> Manifest:
    return Manifest(
        RUN, stage, SID, APP, attempt, host="host-a", kind="output", status="done", tables={}, blobs={}
    )


def _explored(store: Store, hits: int = 1) -> list[str]:
    """One session of two screens, a transition, a blacklist entry and a model call; returns the shas."""
    shas = [store.blobs.put(f"png-{i}".encode(), "png") for i in range(2)]
    store.upsert("observations", [observation_row(RUN, "s1", APP, i, shas[i]) for i in range(2)])
    store.upsert("transitions", [transition_row(RUN, "s1", APP, 1, "click", action='{"type": "click"}')])
    store.upsert("sessions", [{"id": "s1", "run_id": RUN, "app": APP, "session_index": 0, "shard_id": SID}])
    store.upsert("blacklist", [{"id": "b1", "run_id": RUN, "app": APP, "signature": "sig", "hits": hits}])
    store.upsert(
        "llm_calls",
        [
            {
                "id": "c1",
                "run_id": RUN,
                "shard_id": SID,
                "role": "text_input",
                "model": "offline",
                "status": "ok",
            }
        ],
    )
    return shas


@pytest.fixture()
def stores(tmp_path: Path):
    with Store(tmp_path / "host") as src, Store(tmp_path / "parent") as dst:
        yield src, dst, SharedStorage(str(tmp_path / "shared"))


def _counts(store: Store, tables=EXPLORE) -> dict[str, int]:
    return {t: store.count(t) for t in tables}


def test_dump_ingest_and_a_reingest_adds_nothing(stores):
    src, dst, shared = stores
    shas = _explored(src)
    folder = shard_folder(RUN, SID, 1)
    manifest = write_shard_files(src, shared, folder, all_rows(EXPLORE), _header())
    assert manifest.rows == {
        "sessions": 1,
        "observations": 2,
        "transitions": 1,
        "blacklist": 1,
        "llm_calls": 1,
    }
    assert sorted(manifest.blobs) == sorted(shas)

    first = ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert not first.already and first.added == manifest.rows and first.blobs_added == 2
    assert _counts(dst) == _counts(src)
    assert all(dst.blobs.get(sha) == src.blobs.get(sha) for sha in shas)
    [record] = ingested(dst, RUN)
    assert (record["shard_id"], record["attempt"], record["host"]) == (SID, 1, "host-a")
    assert record["row_counts"] == manifest.rows and record["manifest_sha"] == first.manifest_sha

    again = ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert again.already and again.rows_added == 0 and len(ingested(dst)) == 1
    # Even without the mark the rows are the ones already there (stable ids): nothing is added.
    unmarked = ingest_shard_files(dst, shared, folder, allowed=EXPLORE, mark=False)
    assert unmarked.rows_added == 0 and unmarked.blobs_added == 0 and _counts(dst) == _counts(src)


def test_a_later_attempt_replaces_changed_rows_and_only_ships_new_blobs(stores):
    src, dst, shared = stores
    _explored(src)
    write_shard_files(src, shared, shard_folder(RUN, SID, 1), all_rows(EXPLORE), _header(1))
    ingest_shard_files(dst, shared, shard_folder(RUN, SID, 1), allowed=EXPLORE)
    # The next attempt got the first one's rows as inputs (their blobs are the parent's: not shipped).
    inputs = write_shard_files(
        dst, shared, f"{shard_folder(RUN, SID, 2)}/input", explore_inputs(RUN, APP, SID), _header(2)
    )
    _explored(src, hits=2)
    out = write_shard_files(
        src, shared, shard_folder(RUN, SID, 2), all_rows(EXPLORE), _header(2), skip_blobs=inputs.blobs
    )
    assert out.blobs == {} and inputs.rows == _counts(src)
    result = ingest_shard_files(dst, shared, shard_folder(RUN, SID, 2), allowed=EXPLORE)
    assert result.rows_added == 0 and len(ingested(dst)) == 2
    assert dst.cursor().execute("SELECT hits FROM blacklist WHERE id = 'b1'").fetchone() == (2,)


def _trajectory(store: Store, steps: int) -> None:
    store.upsert(
        "trajectories",
        [{"id": "t1", "run_id": RUN, "task_id": "task1", "app": APP, "strategy": "expert", "round": 0,
          "status": "done", "instruction": "do it", "steps": steps, "end_reason": "terminate",
          "expert_model": "offline", "error_recoveries": 0, "interventions": 0, "expert_steps": steps,
          "learner_steps": 0, "attempts": 1}],
    )  # fmt: skip
    sha = store.blobs.put(b"step-png", "png")
    store.cursor().execute("DELETE FROM steps WHERE trajectory_id = 't1'")
    store.upsert(
        "steps",
        [{"id": f"st{i}", "trajectory_id": "t1", "run_id": RUN, "step_index": i, "actor": "expert",
          "action": '{"type": "wait"}', "screenshot_sha": sha, "width": 1, "height": 1, "intervention": False,
          "error_recovery": False} for i in range(steps)],
    )  # fmt: skip


def test_a_replayed_episode_leaves_none_of_its_old_steps(stores):
    src, dst, shared = stores
    _trajectory(dst, 3)
    _trajectory(src, 2)
    folder = shard_folder(RUN, SID, 1)
    write_shard_files(src, shared, folder, all_rows(ROLLOUT), _header(stage="rollout.expert"))
    ingest_shard_files(dst, shared, folder, allowed=ROLLOUT)
    steps = dst.cursor().execute("SELECT id FROM steps ORDER BY id").fetchall()
    assert steps == [("st0",), ("st1",)]
    assert dst.cursor().execute("SELECT steps FROM trajectories").fetchone() == (2,)


def _nothing_written(dst: Store) -> bool:
    blobs = [p for p in dst.blobs.root.rglob("*") if p.is_file()] if dst.blobs.root.exists() else []
    return sum(_counts(dst).values()) == 0 and dst.count("shard_outputs") == 0 and not blobs


def test_a_folder_without_its_manifest_is_refused_and_nothing_is_written(stores):
    src, dst, shared = stores
    _explored(src)
    folder = shard_folder(RUN, SID, 1)
    write_shard_files(src, shared, folder, all_rows(EXPLORE), _header())
    Path(shared.path(f"{folder}/manifest.json")).unlink()  # as a host that died before writing it leaves it
    with pytest.raises(StoreError, match=r"no manifest\.json: they are incomplete"):
        ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert _nothing_written(dst)


def test_a_blob_that_does_not_hash_to_its_name_is_refused(stores):
    src, dst, shared = stores
    shas = _explored(src)
    folder = shard_folder(RUN, SID, 1)
    write_shard_files(src, shared, folder, all_rows(EXPLORE), _header())
    Path(shared.path(f"{folder}/blobs/{max(shas)}.png")).write_bytes(b"something else")
    with pytest.raises(BlobCorruptError, match="do not hash to its name"):
        ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert sum(_counts(dst).values()) == 0 and dst.count("shard_outputs") == 0
    assert not dst.blobs.exists(max(shas))  # the corrupt one never lands (a good one may: unreferenced)


def test_a_missing_blob_a_changed_table_file_or_a_foreign_table_is_refused(stores):
    src, dst, shared = stores
    shas = _explored(src)
    folder = shard_folder(RUN, SID, 1)
    write_shard_files(src, shared, folder, all_rows(EXPLORE), _header(), skip_blobs=shas[:1])
    with pytest.raises(BlobNotFoundError, match="neither shipped nor in"):
        ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert sum(_counts(dst).values()) == 0

    write_shard_files(src, shared, folder, all_rows(EXPLORE), _header())
    with pytest.raises(StoreError, match=r"which explore shards do not write \(they write sessions\)"):
        ingest_shard_files(dst, shared, folder, allowed=("sessions",))
    path = Path(shared.path(f"{folder}/tables/observations.parquet"))
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(StoreError, match="does not match its manifest"):
        ingest_shard_files(dst, shared, folder, allowed=EXPLORE)
    assert sum(_counts(dst).values()) == 0 and dst.count("shard_outputs") == 0


def test_shared_storage_urls(tmp_path: Path):
    with pytest.raises(ConfigError, match="unknown protocol 'nosuch'"):
        SharedStorage("nosuch://bucket/x")
    with pytest.raises(ConfigError, match="empty"):
        SharedStorage(" ")
    if importlib.util.find_spec("s3fs") is None:
        with pytest.raises(ConfigError, match="needs s3fs"):
            SharedStorage("s3://bucket/openmobile")
    local, url = SharedStorage(str(tmp_path / "a")), SharedStorage(f"file://{tmp_path / 'a'}")
    local.put_bytes("r1/x/manifest.json", b"{}")
    assert url.read_bytes("r1/x/manifest.json") == b"{}" and url.glob("r1/*/manifest.json") == [
        "r1/x/manifest.json"
    ]
    assert not list((tmp_path / "a" / "r1" / "x").glob("*.tmp-*"))  # written through a temp file and a rename
    with pytest.raises(StoreError, match="bad shared-storage path"):
        local.read_bytes("r1/../../etc/passwd")
    with pytest.raises(StoreError, match="does not exist"):
        local.read_bytes("r1/missing")
