"""The memory stage's plain records (frozen dataclasses): what the store persists and the algorithms share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from openmobile_core.store.records.producer import Producer

Direction = Literal["predecessor", "successor"]
FunctionalityType = Literal["functionality", "data"]


@dataclass(frozen=True, slots=True)
class ObservationRecord:
    """One raw screen of an exploration session (what dedup needs of an ``observations`` row)."""

    id: str
    run_id: str
    session_id: str
    session_index: int
    app: str  # the app the session explored
    package: str | None  # the foreground package when it was observed
    step: int
    screenshot_sha: str
    gt_state_id: str | None = None


@dataclass(frozen=True, slots=True)
class TransitionRecord:
    from_observation_id: str
    to_observation_id: str
    action_type: str = ""
    target_bounds: str | None = None
    target_label: str | None = None
    changed: bool | None = None  # whether the action changed the screen (None: not recorded)


@dataclass(frozen=True, slots=True)
class Neighbor:
    """``neighbor_id`` leads to ``screen_id`` (predecessor) or is reached from it (successor)."""

    screen_id: str
    neighbor_id: str
    direction: Direction
    transition_count: int


@dataclass(frozen=True, slots=True)
class ScreenRecord:
    """One unique screen (a dedup cluster) as stored."""

    id: str
    run_id: str
    app: str
    representative_observation_id: str
    screenshot_sha: str
    phash: str
    member_count: int
    ordinal: int  # creation order of the cluster within its app (first seen first)
    gt_state_id: str | None = None
    annotation_status: str = "pending"
    annotation_error: str | None = None
    annotation_error_transient: bool | None = None  # whether that failure may pass on a retry
    annotation_producer: Producer | None = None  # None: not annotated, or annotated before v5


@dataclass(frozen=True, slots=True)
class FunctionalityRecord:
    """One annotated element of a unique screen: F(s) in the paper."""

    id: str
    run_id: str
    app: str
    screen_id: str
    ordinal: int  # position in the screen's annotation
    type: str  # "functionality" | "data"
    label: str
    description: str
    element_bounds: str | None = None
    embedding_model: str | None = None
    producer: Producer | None = None  # who wrote it (offline annotator or model); None before v5
