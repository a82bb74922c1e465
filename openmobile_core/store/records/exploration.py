"""Frozen records of one exploration session (session, observations, transitions, blacklist entries)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SessionRow:
    id: str
    run_id: str
    shard_id: str | None
    app: str
    session_index: int
    seed: int
    policy: str
    device_serial: str
    steps: int
    left_app_count: int


@dataclass(frozen=True, slots=True)
class ObservationRow:
    """One recorded screen; the screenshot itself is a blob named by ``screenshot_sha``."""

    id: str
    run_id: str
    session_id: str
    app: str
    step: int
    screenshot_sha: str
    hierarchy: str
    package: str
    activity: str
    width: int
    height: int
    gt_state_id: str | None


@dataclass(frozen=True, slots=True)
class TransitionRow:
    """(screen, action, next screen): ``action`` is the mobile_use JSON of the action executed."""

    id: str
    run_id: str
    session_id: str
    app: str
    step: int
    from_observation_id: str
    to_observation_id: str
    action: str
    action_type: str
    target_signature: str | None
    target_label: str | None
    target_class: str | None
    target_bounds: str | None
    changed: bool
    left_app: bool


@dataclass(frozen=True, slots=True)
class BlacklistEntry:
    id: str
    run_id: str
    app: str
    signature: str
    label: str


@dataclass(frozen=True, slots=True)
class SessionRecord:
    """Everything one exploration session produced, written together or not at all."""

    session: SessionRow
    observations: tuple[ObservationRow, ...]
    transitions: tuple[TransitionRow, ...]
    blacklist: tuple[BlacklistEntry, ...]


@dataclass(frozen=True, slots=True)
class StepHistory:
    """A stored step as a resumed shard replays it: what was tried on which screen, and its outcome."""

    session_index: int
    step: int
    action_type: str
    target_signature: str | None
    changed: bool
    left_app: bool
    from_hierarchy: str
    from_package: str
