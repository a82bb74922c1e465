"""The device cells of the fault matrix (issue 17 item 1): each device fault of the simulated phone,
in each stage that uses a device (explore, rollout), run through the real flows on a temporary Prefect
server; the error is recorded with its kind, transient faults are replayed within their budget, and
after ``rerun --failed`` the data dir equals a fault-free run's with the same seed
(``tests.reliability.datadiff``: every table, every blob). docs/reliability/faults-device.md.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest

from flows.sharding import ShardsFailed
from openmobile_core.config import Settings
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from tasks.runtime import close_all, pool_for, store_for
from tests.fakes.planted import plant
from tests.reliability.datadiff import diff_data_dirs

pytestmark = [pytest.mark.prefect, pytest.mark.slow]

RUN, SEED = "faults", 11
APP = "com.google.android.contacts"
SESSIONS, STEPS = 2, 6
ROLLOUT_APP, ROLLOUT_TASKS = "com.android.settings", 2

# Each device fault as its knobs (devices.sim.*) and the error class its shard records when its
# replays run out. Rates are per device call (disconnect) or per input (crash, ANR) or per read.
FAULTS: dict[str, tuple[dict[str, Any], str]] = {
    "disconnect": ({"disconnect_rate": 0.05}, "DeviceDisconnectedError"),
    "crash": ({"crash_rate": 0.12}, "AppCrashedError"),
    "anr": ({"anr_rate": 0.12}, "AppNotRespondingError"),
    "bad_hierarchy": ({"bad_hierarchy_rate": 0.7}, "HierarchyParseError"),
    "blank_screenshot": ({"blank_screenshot_rate": 0.5}, "BlankScreenshotError"),
}
# The default run's seeded subset (the rest with --exhaustive): every fault but the disconnect once,
# in one stage or the other (a rollout cell costs ~2× an explore cell), and the quarantine cell of
# explore (a disconnect). Disconnects and their rerun are in the default run already:
# tests/flows/test_explore_flow.py and test_rollout_flow.py.
DEFAULT = {
    ("explore", "crash"),
    ("explore", "anr"),
    ("explore", "bad_hierarchy"),
    ("rollout", "blank_screenshot"),
}


def _config(data_dir: Path, *, sim: dict[str, Any] | None = None, **sections: Any) -> dict[str, Any]:
    base: dict[str, Any] = {
        "data_dir": str(data_dir),
        "seed": SEED,
        "devices": {"spec": "sim:1", "sim": sim or {}},
        # No task retries: what a fault leaves is the shard's own replays, then a failed shard.
        "orchestration": {"retries": 0, "retry_delay": 0},
        "explore": {"session_attempts": 2},
        "rollout": {"tasks_per_shard": 1, "planner_budget": 1000, "max_steps": 12, "episode_attempts": 2},
    }
    for key, value in sections.items():
        base[key] = {**base.get(key, {}), **value}
    return Settings.model_validate(base).model_dump(mode="json")


def _explore(config: dict[str, Any]) -> dict[str, Any]:
    from flows.explore import explore_flow

    try:
        return explore_flow(run=RUN, apps=[APP], sessions_per_app=SESSIONS, steps=STEPS, config=config)
    except ShardsFailed as exc:
        return exc.summary


def _rollout(config: dict[str, Any]) -> dict[str, Any]:
    from flows.rollout import rollout_flow

    try:
        return rollout_flow(run=RUN, strategy="expert", limit=ROLLOUT_TASKS, config=config)
    except ShardsFailed as exc:
        return exc.summary


def _rerun(config: dict[str, Any]) -> None:
    from flows.rerun import rerun_flow

    rerun_flow(run=RUN, config=config)


def _copy(src: Path, dst: Path) -> Path:
    close_all()
    shutil.copytree(src, dst)
    return dst


def _shards(data_dir: Path, stage: str) -> list:
    return [s for s in RunRepo(store_for(data_dir)).shards(run_id=RUN) if s.stage.startswith(stage)]


def _assert_same(clean: Path, faulty: Path) -> None:
    close_all()
    diff = diff_data_dirs(clean, faulty)
    assert diff.empty, f"after rerun the data differs from the fault-free run:\n{diff}"


@pytest.fixture(scope="module")
def explored(prefect_server, tmp_path_factory) -> Path:
    """The fault-free exploration: the reference of the explore cells and the input of the rest."""
    data_dir = tmp_path_factory.mktemp("clean-explore") / "data"
    summary = _explore(_config(data_dir))
    assert list(summary["done"]) == [APP] and not summary["failed"], summary
    close_all()
    return data_dir


def plant_tasks(data_dir: Path, app: str = ROLLOUT_APP, count: int = ROLLOUT_TASKS) -> list[str]:
    """Rollout's input without running explore, memory and synthesis first (the faults of those
    stages are other cells): ``count`` accepted tasks of ``app`` from the offline recipes."""
    store = store_for(data_dir)
    RunRepo(store).ensure_run(RUN, _config(data_dir), SEED)
    ids = plant(TaskRepo(store), RUN, app, count)
    assert len(ids) == count
    return ids


@pytest.fixture(scope="module")
def synthesized(prefect_server, tmp_path_factory) -> Path:
    """A run with accepted tasks (planted): the input of every rollout run."""
    data_dir = tmp_path_factory.mktemp("synth") / "data"
    plant_tasks(data_dir)
    close_all()
    return data_dir


@pytest.fixture(scope="module")
def rolled(synthesized, tmp_path_factory) -> Path:
    """The fault-free rollout (expert, two tasks, one per shard): the reference of the rollout cells."""
    data_dir = _copy(synthesized, tmp_path_factory.mktemp("clean-rollout") / "data")
    summary = _rollout(_config(data_dir))
    assert len(summary["done"]) == ROLLOUT_TASKS and not summary["failed"], summary
    close_all()
    return data_dir


def _cells() -> list:
    cells = []
    for stage in ("explore", "rollout"):
        for fault in FAULTS:
            marks = [] if (stage, fault) in DEFAULT else [pytest.mark.exhaustive]
            cells.append(pytest.param(stage, fault, marks=marks, id=f"{stage}-{fault}"))
    return cells


@pytest.mark.parametrize(("stage", "fault"), _cells())
def test_fault_is_recorded_and_rerun_gives_the_clean_rows(stage, fault, request, tmp_path) -> None:
    knobs, error = FAULTS[fault]
    if stage == "explore":
        clean = request.getfixturevalue("explored")
        data_dir = tmp_path / "data"
        run = _explore
    else:
        clean = request.getfixturevalue("rolled")
        data_dir = _copy(request.getfixturevalue("synthesized"), tmp_path / "data")
        run = _rollout
    summary = run(_config(data_dir, sim=knobs))
    close_all()
    # The fault fired and shows: a shard failed with the error's class, or its replays absorbed it.
    shards = _shards(data_dir, stage)
    failed = [s for s in shards if s.status == "failed"]
    assert all((s.last_error or "").startswith(f"{error}:") for s in failed), [s.last_error for s in failed]
    replays = _replays(data_dir, stage, summary)
    assert failed or replays, f"the {fault} fault never fired: raise its rate ({knobs})"
    if not failed:  # every fault absorbed by replays: the faulty run alone has the clean rows
        _assert_same(clean, data_dir)
    # The figures of docs/reliability/faults-device.md (`pytest -s` shows them).
    print(
        f"\nCELL {stage}/{fault} {knobs}: {len(failed)}/{len(shards)} shard(s) failed {error}, {replays} replay(s) in the plays that completed"
    )
    # Nothing half-written: every transition and step belongs to a whole session / trajectory.
    _assert_no_orphan_rows(data_dir)
    close_all()
    _rerun(_config(data_dir))
    close_all()
    assert {s.status for s in _shards(data_dir, stage)} == {"done"}
    _assert_same(clean, data_dir)
    # A second rerun has nothing to do and writes nothing.
    counts = store_for(data_dir).table_counts()
    close_all()
    _rerun(_config(data_dir))
    close_all()
    assert store_for(data_dir).table_counts() == counts
    close_all()


def _replays(data_dir: Path, stage: str, summary: dict[str, Any]) -> int:
    """Plays cut short by a fault and played again: the explore shards' ``replays``, the rollout
    trajectories' ``attempts`` beyond the first."""
    if stage == "explore":
        return sum(int(r.get("replays", 0)) for r in summary["done"].values() if isinstance(r, dict))
    rows = store_for(data_dir).cursor().execute("SELECT coalesce(sum(attempts - 1), 0) FROM trajectories")
    return int(rows.fetchone()[0])


def _assert_no_orphan_rows(data_dir: Path) -> None:
    cur = store_for(data_dir).cursor()
    for sql in (
        "SELECT count(*) FROM transitions t WHERE NOT EXISTS (SELECT 1 FROM sessions s WHERE s.id = t.session_id)",
        "SELECT count(*) FROM observations o WHERE NOT EXISTS (SELECT 1 FROM sessions s WHERE s.id = o.session_id)",
        "SELECT count(*) FROM steps s WHERE NOT EXISTS (SELECT 1 FROM trajectories t WHERE t.id = s.trajectory_id)",
    ):
        assert cur.execute(sql).fetchone()[0] == 0, sql


@pytest.mark.parametrize("stage", ["explore", pytest.param("rollout", marks=pytest.mark.exhaustive)])
def test_a_device_that_never_comes_back_is_quarantined_and_its_shard_moves(stage, request, tmp_path) -> None:
    """sim-0 of a two-device pool never answers: its shard fails with the disconnect, the device is
    quarantined, and the rerun (same pool, same process) runs the shard on sim-1 to the clean rows."""
    if stage == "explore":
        clean = request.getfixturevalue("explored")
        data_dir = tmp_path / "data"
        run = _explore
    else:
        clean = request.getfixturevalue("rolled")
        data_dir = _copy(request.getfixturevalue("synthesized"), tmp_path / "data")
        run = _rollout
    config = _config(data_dir, sim={"dead_devices": ["sim-0"]})
    config["devices"].update(spec="sim:2", quarantine_after=1)
    settings = Settings.model_validate(config)
    summary = run(config)
    failed = [s for s in _shards(data_dir, stage) if s.status == "failed"]
    assert failed and all("DeviceDisconnectedError" in (s.last_error or "") for s in failed), summary
    pool = pool_for(settings.devices, settings.seed)
    assert pool.quarantined() == ["sim-0"] and pool.size == 1
    # The same pool (still one dead device) serves the rerun: the shard goes to sim-1.
    _rerun(config)
    assert {s.status for s in _shards(data_dir, stage)} == {"done"}
    if stage == "explore":
        serials = store_for(data_dir).cursor().execute("SELECT DISTINCT device_serial FROM sessions")
        assert [r[0] for r in serials.fetchall()] == ["sim-1"]
    _assert_same(clean, data_dir)
