"""One exploration session: reset, launch, then act/observe/record for N steps; written atomically.

A session is recorded whole or not at all: a device fault (a lost device, a crash or ANR dialog, a
hierarchy or screenshot that stays bad) raises a transient error and nothing of the session is kept,
not even its screenshots (blobs are written only once the walk is complete), so a replay from its
seed writes exactly what an undisturbed walk would (``explore/shard.py`` replays it).
"""

from __future__ import annotations

import hashlib
import random
from dataclasses import dataclass

from openmobile_core.device.base import Device
from openmobile_core.device.capture import raise_if_app_dialog
from openmobile_core.explore.ledger import ExplorationLedger, pseudo_key
from openmobile_core.explore.moves import Step, TextSource, plan, still_due
from openmobile_core.explore.observe import Observation, observe
from openmobile_core.explore.policy import Policy
from openmobile_core.explore.scroll import ScrollPositions
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.exploration import observation_id, session_id, transition_id
from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.exploration import (
    BlacklistEntry,
    ObservationRow,
    SessionRecord,
    SessionRow,
    TransitionRow,
)
from openmobile_core.ui.actuation import perform


@dataclass(frozen=True, slots=True)
class SessionSpec:
    run_id: str
    app: str
    index: int
    steps: int
    run_seed: int
    shard_id: str | None = None

    @property
    def id(self) -> str:
        return session_id(self.run_id, self.app, self.index)

    @property
    def seed(self) -> int:
        """The session's own seed: from the run seed, the app and the session index."""
        digest = hashlib.sha256(f"{self.run_seed}:{self.app}:{self.index}".encode()).hexdigest()
        return int(digest[:12], 16)


@dataclass(frozen=True, slots=True)
class SessionStats:
    steps: int
    changed: int
    left_app: int
    blacklisted: int


def run_session(
    device: Device,
    spec: SessionSpec,
    policy: Policy,
    ledger: ExplorationLedger,
    text: TextSource,
    blobs: BlobStore,
    *,
    stable_timeout: float = 5.0,
) -> tuple[SessionRecord, SessionStats]:
    """Explore one session and return its rows (nothing is written to the database here, and the
    screenshots go to ``blobs`` only after the last step: a session that dies leaves nothing)."""
    rng = random.Random(f"explore:{spec.seed}")
    sid = spec.id
    device.reset_app(spec.app, spec.seed)
    device.launch_app(spec.app)
    seen: list[Observation] = []
    transitions: list[TransitionRow] = []
    new_blacklist: dict[str, BlacklistEntry] = {}

    def look(where: str) -> Observation:
        o = observe(device, stable_timeout)
        raise_if_app_dialog(o.elements, f"{sid} {where}")
        return o

    def add_obs(o: Observation) -> str:
        seen.append(o)
        return observation_id(sid, len(seen) - 1)

    obs = look("start")
    current_id = add_obs(obs)
    changed_count = left_count = 0
    pending: Step | None = None
    scrolls = ScrollPositions()
    for step in range(spec.steps):
        if pending is None:
            move = policy.choose(obs, ledger, rng, scrolls.offered(obs.elements))
            now, pending = plan(move, obs, spec.app, text, rng)
        else:
            now, pending = pending, None
        move, action = now.move, now.action
        perform(device, action)
        after = look(f"step {step}")
        changed = after.fingerprint() != obs.fingerprint()
        left = after.package != spec.app
        after_id = add_obs(after)
        element = move.element
        transitions.append(
            TransitionRow(
                id=transition_id(sid, step),
                run_id=spec.run_id,
                session_id=sid,
                app=spec.app,
                step=step,
                from_observation_id=current_id,
                to_observation_id=after_id,
                action=action.to_json(),
                action_type=move.kind,
                target_signature=element.signature() if element else None,
                target_label=element.label if element else None,
                target_class=element.class_name if element else None,
                target_bounds=element.bounds.to_string() if element else None,
                changed=changed,
                left_app=left,
            )
        )
        key = element.signature() if element else pseudo_key(move.kind, obs.elements, obs.package)
        if ledger.record(key, is_element=element is not None, changed=changed, left_app=left):
            assert element is not None
            new_blacklist[key] = BlacklistEntry(
                id=stable_id("bl", spec.run_id, spec.app, key),
                run_id=spec.run_id,
                app=spec.app,
                signature=key,
                label=element.label,
            )
        scrolls.after(move.kind, obs.elements, changed)
        changed_count += changed
        if pending is not None:
            pending = None if left else still_due(pending, after)
        if left:
            left_count += 1
            scrolls = ScrollPositions()
            device.launch_app(spec.app)
            after = look(f"relaunch after step {step}")
            after_id = add_obs(after)
        obs, current_id = after, after_id
    observations = [
        ObservationRow(
            id=observation_id(sid, i),
            run_id=spec.run_id,
            session_id=sid,
            app=spec.app,
            step=i,
            screenshot_sha=blobs.put(o.screenshot, "png"),
            hierarchy=o.hierarchy,
            package=o.package,
            activity=o.activity,
            width=o.size[0],
            height=o.size[1],
            gt_state_id=o.gt_state_id,
        )
        for i, o in enumerate(seen)
    ]
    session_row = SessionRow(
        id=sid,
        run_id=spec.run_id,
        shard_id=spec.shard_id,
        app=spec.app,
        session_index=spec.index,
        seed=spec.seed,
        policy=policy.name,
        device_serial=device.serial,
        steps=spec.steps,
        left_app_count=left_count,
    )
    record = SessionRecord(
        session_row, tuple(observations), tuple(transitions), tuple(new_blacklist.values())
    )
    return record, SessionStats(spec.steps, changed_count, left_count, len(new_blacklist))
