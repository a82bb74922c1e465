"""Functionality annotation of unique screens with the ``annotator`` role (the paper's prompt).

Context per screen: its representative screenshot, and — when some member of the cluster was reached
by a recorded action — the preceding screen with the acted-on element boxed in red, the action type
and the app name. Screens already annotated are skipped, so a rerun makes no model call for them; a
screen whose annotation fails is marked failed (with the error) and retried on the next run.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from openmobile_core.errors import HierarchyParseError, OpenMobileError
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION, AnnotationInput
from openmobile_core.store.db import Store
from openmobile_core.store.memory import FunctionalityWrite, MemoryRepo
from openmobile_core.store.records.memory import ScreenRecord, TransitionRecord
from openmobile_core.ui.hierarchy import parse_bounds, parse_hierarchy

BATCH = 32  # screens whose screenshots are in memory at once


@dataclass(frozen=True, slots=True)
class AnnotateOutcome:
    app: str
    annotated: int
    failed: tuple[tuple[str, str], ...]  # (screen id, error)
    already_done: int


def screen_title(xml: str) -> str:
    """The screen's title as a user reads it: the toolbar or dialog title, else the first text."""
    try:
        elements = parse_hierarchy(xml)
    except HierarchyParseError:
        return ""
    for e in elements:
        if e.text and e.resource_id.endswith((":id/title", ":id/alertTitle")) and not e.clickable:
            return e.text
    return next((e.text for e in elements if e.text), "")


def _entry_transition(repo: MemoryRepo, screen: str) -> TransitionRecord | None:
    """A recorded action that led into this screen (from any member, representative first)."""
    members = repo.members(screen)
    for observation_id, _similarity in members:
        transition = repo.transition_into(observation_id)
        if transition is not None:
            return transition
    return None


def annotation_input(store: Store, repo: MemoryRepo, screen: ScreenRecord, app_name: str) -> AnnotationInput:
    png = store.blobs.get(screen.screenshot_sha)
    xml = repo.hierarchy(screen.representative_observation_id) or ""
    title = screen_title(xml)
    transition = _entry_transition(repo, screen.id)
    if transition is None:
        return AnnotationInput(app_name, png, xml, breadcrumb=title)
    before_sha = repo.observation_sha(transition.from_observation_id)
    before_png = store.blobs.get(before_sha) if before_sha else None
    before_title = screen_title(repo.hierarchy(transition.from_observation_id) or "")
    bounds = parse_bounds(transition.target_bounds) if transition.target_bounds else None
    breadcrumb = " > ".join(t for t in (before_title, title) if t and t != app_name) or title
    return AnnotationInput(
        app_name,
        png,
        xml,
        breadcrumb=breadcrumb,
        action_type=transition.action_type or "click",
        before_png=before_png,
        action_bounds=bounds,
    )


def _batches(items: Sequence[ScreenRecord], size: int) -> Iterator[Sequence[ScreenRecord]]:
    for start in range(0, len(items), size):
        yield items[start : start + size]


def annotate_app(store: Store, client: ModelClient, run_id: str, app: str, app_name: str) -> AnnotateOutcome:
    """Annotate every screen of ``app`` not yet done, fanned out with the annotator's concurrency."""
    repo = MemoryRepo(store)
    todo = repo.screens_to_annotate(run_id, app)
    total = len(repo.screens(run_id, app))
    annotated = 0
    failed: list[tuple[str, str]] = []
    for batch in _batches(todo, BATCH):
        inputs: list[AnnotationInput] = []
        ready: list[ScreenRecord] = []
        for screen in batch:
            try:
                inputs.append(annotation_input(store, repo, screen, app_name))
                ready.append(screen)
            except OpenMobileError as exc:  # a missing or corrupt blob: record it, go on
                repo.mark_annotation_failed(screen.id, f"{type(exc).__name__}: {exc}")
                failed.append((screen.id, str(exc)))
        for screen, outcome in zip(ready, client.map(FUNCTIONALITY_EXTRACTION, inputs), strict=True):
            if outcome.error is not None:
                message = f"{type(outcome.error).__name__}: {outcome.error}"
                repo.mark_annotation_failed(screen.id, message)
                failed.append((screen.id, message))
                continue
            writes = [
                FunctionalityWrite(f.type, f.label, f.description, f.bounds.to_string() if f.bounds else None)
                for f in outcome.unwrap()
            ]
            repo.replace_functionalities(run_id, screen.id, writes)
            annotated += 1
    return AnnotateOutcome(app, annotated, tuple(failed), total - len(todo))
