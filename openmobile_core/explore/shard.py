"""An exploration shard: the sessions of one app on one leased device, each written when it completes.

A session that hits a transient device fault (a lost device, a crash or ANR dialog, a bad hierarchy
or a blank screenshot) is replayed from its start, up to ``explore.session_attempts`` plays, on a
copy of the ledger as it was before the session; the last play's error fails the shard (the
sessions already written stay, and a rerun plays only the missing ones).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from openmobile_core.config import ExploreConfig
from openmobile_core.device.base import Device
from openmobile_core.errors import DeviceError, HierarchyParseError, ImageDecodeError
from openmobile_core.explore.ledger import ExplorationLedger
from openmobile_core.explore.moves import TextSource
from openmobile_core.explore.policy import make_policy
from openmobile_core.explore.session import SessionSpec, run_session
from openmobile_core.store.db import Store
from openmobile_core.store.exploration import ExplorationRepo


@dataclass(frozen=True, slots=True)
class ShardResult:
    app: str
    sessions_run: int
    sessions_skipped: int
    transitions: int
    blacklisted: int
    left_app: int
    replays: int = 0  # session plays cut short by a transient device fault and played again


def explore_app(
    store: Store,
    device: Device,
    *,
    run_id: str,
    app: str,
    session_indices: Sequence[int],
    run_seed: int,
    cfg: ExploreConfig,
    text: TextSource,
    stable_timeout: float = 5.0,
    shard_id: str | None = None,
    on_session: Callable[[int], None] | None = None,
) -> ShardResult:
    """Run the sessions not yet in the store (resume after a failure picks up where it stopped)."""
    repo = ExplorationRepo(store)
    done = repo.done_sessions(run_id, app)
    # Rebuilt from the stored steps by the rule the live walk applies: a resumed shard goes on
    # exactly as an uninterrupted one would.
    ledger = ExplorationLedger.replay(repo.step_history(run_id, app))
    policy = make_policy(cfg)
    ran = transitions = blacklisted = left = replays = 0
    for index in session_indices:
        if index in done:
            continue
        spec = SessionSpec(run_id, app, index, cfg.steps, run_seed, shard_id)
        for attempt in range(1, cfg.session_attempts + 1):
            trial = ledger.copy()
            try:
                record, stats = run_session(
                    device, spec, policy, trial, text, store.blobs, stable_timeout=stable_timeout
                )
            except (DeviceError, HierarchyParseError, ImageDecodeError) as exc:
                if not exc.transient or attempt == cfg.session_attempts:
                    raise
                replays += 1
                continue
            break
        ledger = trial
        repo.write_session(record)
        ran += 1
        transitions += len(record.transitions)
        blacklisted += stats.blacklisted
        left += stats.left_app
        if on_session is not None:
            on_session(index)
    return ShardResult(app, ran, len(session_indices) - ran, transitions, blacklisted, left, replays)
