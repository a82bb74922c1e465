"""The blob cells of the fault matrix (issue 17 item 1): a full disk during explore, rollout and export,
and a blob whose bytes were changed on disk, on the stage flows and the session's Prefect server.

A full disk is a ``BlobStore`` subclass handed to the flow's store (its ``_write``/``_link`` hooks): the
next write gets half its bytes out, then ENOSPC. Expected: the shard fails with the error's kind, no
partial blob and no row pointing at a missing blob; after the space is freed, a rerun gives the rows
and blobs of a clean run (``diff_data_dirs``). A corrupt blob is detected and never served."""

from __future__ import annotations

import errno
import json
import logging
import os
import shutil
from pathlib import Path
from typing import Any, BinaryIO

import pytest

from openmobile_core.config import Settings
from openmobile_core.errors import BlobCorruptError, BlobWriteError
from openmobile_core.store import Store
from openmobile_core.store.blobs import BlobStore
from tasks.runtime import close_all, store_for
from tests.reliability.datadiff import diff_data_dirs

pytestmark = [pytest.mark.prefect]
RUN, APP = "b1", "com.arduia.expense"


class FullDisk(BlobStore):
    """A blob folder whose disk fills up after ``room`` more files: the next write gets half its bytes
    out, then ENOSPC (a hard link needs a directory entry: refused the same way)."""

    def __init__(self, root: Path, room: int) -> None:
        super().__init__(root)
        self.room = room
        self.refused = 0

    def _full(self) -> bool:
        if self.room <= 0:
            self.refused += 1
            return True
        self.room -= 1
        return False

    def _write(self, fh: BinaryIO, data: bytes) -> None:
        if self._full():
            fh.write(data[: len(data) // 2])
            fh.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        fh.write(data)

    def _link(self, source: Path, target: Path) -> None:
        if self._full():
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        os.link(source, target)


def config(data_dir: Path) -> dict[str, Any]:
    return Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": "sim:1"},
            "explore": {"steps": 4, "sessions_per_app": 1},
            "synthesis": {"max_screens_per_app": 2},
            "rollout": {"max_steps": 8, "planner_budget": 200, "tasks_per_shard": 2},
            "orchestration": {"retries": 0, "retry_delay": 0.0},
        }
    ).model_dump(mode="json")


def explore(d: Path) -> dict:
    from flows.explore import explore_flow
    from flows.sharding import summary_of

    return summary_of(lambda: explore_flow(run=RUN, apps=[APP], config=config(d)))


def memory_and_synthesize(d: Path) -> None:
    from flows.memory import memory_flow
    from flows.synthesize import synthesize_flow

    memory_flow(run=RUN, apps=[APP], config=config(d))
    synthesize_flow(run=RUN, apps=[APP], config=config(d))


def rollout(d: Path) -> dict:
    from flows.rollout import rollout_flow
    from flows.sharding import summary_of

    return summary_of(lambda: rollout_flow(run=RUN, strategy="expert", apps=[APP], limit=1, config=config(d)))


def export(d: Path) -> dict:
    from flows.export import export_flow

    return export_flow(run=RUN, config=config(d), overwrite=True)


def rerun(d: Path) -> dict:
    from flows.rerun import rerun_flow

    return rerun_flow(run=RUN, config=config(d))


def snapshot(d: Path, to: Path) -> Path:
    close_all()  # the flows' store closed: its file is whole on disk
    shutil.copytree(d, to)
    return to


def copy(src: Path, to: Path) -> Path:
    shutil.copytree(src, to)
    return to


def shard(d: Path, stage_prefix: str):
    from openmobile_core.store.runs import RunRepo

    return [s for s in RunRepo(store_for(d)).shards(run_id=RUN) if s.stage.startswith(stage_prefix)]


def dangling(d: Path) -> list[str]:
    """Rows that point at a blob the folder does not hold, and left-over partial files."""
    store = store_for(d)
    cur = store.cursor()
    shas = [r[0] for r in cur.execute("SELECT screenshot_sha FROM observations").fetchall()]
    shas += [
        r[0]
        for r in cur.execute("SELECT screenshot_sha FROM steps WHERE screenshot_sha IS NOT NULL").fetchall()
    ]
    missing = [s for s in shas if not store.blobs.exists(s)]
    partial = [str(p) for p in (d / "blobs").rglob(".tmp-*")] if (d / "blobs").exists() else []
    return missing + partial


@pytest.fixture(scope="module")
def clean(tmp_path_factory, prefect_server) -> dict[str, Path]:
    """The fault-free reference, kept after each stage: explore, synthesize, rollout, export."""
    root = tmp_path_factory.mktemp("blob-clean")
    d = root / "live"
    out = {}
    explore(d)
    out["explore"] = snapshot(d, root / "explore")
    memory_and_synthesize(d)
    out["synthesize"] = snapshot(d, root / "synthesize")
    rollout(d)
    out["rollout"] = snapshot(d, root / "rollout")
    export(d)
    out["export"] = snapshot(d, root / "export")
    close_all()
    with Store(out["rollout"]) as store:
        assert store.count("steps") > 0 and store.count("observations") > 0  # the reference has data
    return out


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def test_disk_full_during_explore_fails_the_shard_cleanly_and_a_rerun_equals_a_clean_run(clean, tmp_path):
    d = tmp_path / "faulty"
    store = store_for(d)
    store.blobs = full = FullDisk(store.blobs.root, room=2)
    summary = explore(d)
    assert summary["failed"], summary
    [s] = shard(d, "explore")
    assert s.status == "failed" and s.last_error.startswith("BlobWriteError: cannot write blob")
    assert "No space left on device (ENOSPC)" in s.last_error and full.refused == 1
    assert dangling(d) == [] and store.count("sessions") == 0 and store.count("observations") == 0

    store.blobs = BlobStore(store.blobs.root)  # space freed
    rerun(d)
    assert shard(d, "explore")[0].status == "done"
    close_all()
    diff = diff_data_dirs(clean["explore"], d)
    assert diff.empty, str(diff)


def test_disk_full_during_rollout_fails_the_shard_cleanly_and_a_rerun_equals_a_clean_run(clean, tmp_path):
    d = copy(clean["synthesize"], tmp_path / "faulty")
    store = store_for(d)
    store.blobs = FullDisk(store.blobs.root, room=3)
    rollout(d)
    failed = [s for s in shard(d, "rollout") if s.status == "failed"]
    assert failed and all(s.last_error.startswith("BlobWriteError") for s in failed), shard(d, "rollout")
    assert dangling(d) == [] and store.count("steps") == 0, dangling(d)

    store.blobs = BlobStore(store.blobs.root)
    rerun(d)
    assert all(s.status == "done" for s in shard(d, "rollout"))
    close_all()
    diff = diff_data_dirs(clean["rollout"], d)
    assert diff.empty, str(diff)


def test_disk_full_during_export_leaves_no_dataset_and_a_retry_writes_the_clean_one(clean, tmp_path):
    d = copy(clean["rollout"], tmp_path / "faulty")
    store = store_for(d)
    store.blobs = FullDisk(store.blobs.root, room=1)
    with pytest.raises(BlobWriteError, match=r"cannot place blob .* No space left on device \(ENOSPC\)"):
        export(d)
    assert not (d / "export").exists()
    assert not [p.name for p in d.iterdir() if p.name.startswith(".export")]  # no half-written dataset

    store.blobs = BlobStore(store.blobs.root)
    export(d)
    close_all()
    diff = diff_data_dirs(clean["export"], d)
    assert diff.empty, str(diff)
    files = sorted(p.relative_to(d / "export") for p in (d / "export").rglob("*") if p.is_file())
    assert files == sorted(
        p.relative_to(clean["export"] / "export")
        for p in (clean["export"] / "export").rglob("*")
        if p.is_file()
    )
    for rel in files:
        assert (d / "export" / rel).read_bytes() == (clean["export"] / "export" / rel).read_bytes(), rel


def _corrupt_one(d: Path, table: str) -> str:
    """Change the bytes of one screenshot blob that ``table`` references (same length, new content)."""
    with Store(d) as store:
        sha = store.cursor().execute(f"SELECT screenshot_sha FROM {table} ORDER BY 1 LIMIT 1").fetchone()[0]
        path = store.blobs.path(sha)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    return sha


def test_a_blob_changed_on_disk_is_never_served_by_memory_export_or_report(clean, tmp_path, caplog):
    from flows.memory import memory_flow
    from flows.sharding import summary_of
    from openmobile_core.report.site import write_report

    # memory: the observation's pHash fails naming the blob; no screen is built from its bytes
    d = copy(clean["explore"], tmp_path / "memory")
    sha = _corrupt_one(d, "observations")
    caplog.set_level(logging.WARNING, logger="openmobile_core")
    summary_of(lambda: memory_flow(run=RUN, apps=[APP], config=config(d)))
    store = store_for(d)
    cur = store.cursor()
    skipped = cur.execute("SELECT value FROM metrics WHERE stage = 'memory' AND name = 'skipped'").fetchone()
    # one blob may be the screenshot of several observations (a screen seen again: same bytes, one blob)
    sharing = store.count("observations", "screenshot_sha = ?", [sha])
    assert sharing >= 1 and skipped == (float(sharing),)  # every observation of the blob counted ...
    named = [r.getMessage() for r in caplog.records if sha in r.getMessage()]
    assert named and "BlobCorruptError" in named[0] and "left out" in named[0]  # ... and named in the log
    built = cur.execute(
        "SELECT count(*) FROM screen_members m JOIN observations o ON o.id = m.observation_id "
        "WHERE o.screenshot_sha = ?",
        [sha],
    ).fetchone()[0]
    assert built == 0 and store.count("screens") > 0  # the others were deduplicated, not this one
    close_all()

    # export: refused naming the blob, no dataset written
    d = copy(clean["rollout"], tmp_path / "export")
    sha = _corrupt_one(d, "steps")
    with pytest.raises(BlobCorruptError, match=sha):
        export(d)
    assert not (d / "export").exists()
    close_all()

    # report: the screen is left out with its reason recorded; no image is made from the bad bytes
    d = copy(clean["rollout"], tmp_path / "report")
    sha = _corrupt_one(d, "steps")
    with Store(d) as store:
        summary = write_report(store, RUN, d / "report")
    marker = json.loads((d / "report" / "report.json").read_text())
    assert summary.missing_images >= 1 and sha in marker["bad_images"]
    assert "BlobCorruptError" in marker["bad_images"][sha]
    assert not [p for p in (d / "report").rglob(f"*{sha[:24]}*")]


def test_store_verify_lists_bad_blobs_and_exits_non_zero(clean, tmp_path):
    from typer.testing import CliRunner

    from openmobile_cli.main import app

    d = copy(clean["explore"], tmp_path / "verify")
    runner = CliRunner()
    ok = runner.invoke(app, ["--data-dir", str(d), "store", "verify"])
    assert ok.exit_code == 0 and "0 bad" in " ".join(ok.output.split()), ok.output
    sha = _corrupt_one(d, "observations")
    (d / "blobs" / "ab").mkdir(exist_ok=True)
    (d / "blobs" / "ab" / ".tmp-leftover").write_bytes(b"half")
    bad = runner.invoke(app, ["--data-dir", str(d), "store", "verify"])
    assert bad.exit_code == 1, bad.output
    text = " ".join(bad.output.split())
    assert sha in text and "corrupt" in text and ".tmp-leftover" in text and "2 bad" in text
