"""Functionality annotation of unique screens with the ``annotator`` role (the paper's prompt).

Context per screen: its representative screenshot (the screen's stored screenshot) and — when a
recorded action that changed the screen led into that very observation — the preceding screen
with the acted-on element boxed in red, the action type and the app name; otherwise the screen
alone (the no-predecessor prompt). Every stored functionality says who produced it (``Producer``).

Which screens are annotated: those not done (pending or failed), and those done by another
producer than the one configured now (another model, backend or prompt version, or unknown), so
configuring a model after an offline run re-annotates instead of keeping the offline rows.
``reannotate=True`` redoes every screen and asks the model again past the response cache. A failed
screen is marked failed with the error and whether it is transient; ``retry_permanent=False`` (an
automatic retry) leaves the permanently failed ones for the next run instead of paying again.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from openmobile_core.errors import HierarchyParseError, OpenMobileError, is_transient
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION, AnnotationInput
from openmobile_core.store.db import Store
from openmobile_core.store.memory import FunctionalityWrite, MemoryRepo, needs_annotation
from openmobile_core.store.records.memory import ScreenRecord, TransitionRecord
from openmobile_core.ui.hierarchy import parse_bounds, parse_hierarchy

BATCH = 32  # screens whose screenshots are in memory at once


@dataclass(frozen=True, slots=True)
class AnnotationFailure:
    screen_id: str
    error: str
    transient: bool  # whether a retry may succeed (rate limit, timeout, 5xx) or not (4xx, invalid reply)


@dataclass(frozen=True, slots=True)
class AnnotateOutcome:
    app: str
    annotated: int
    failed: tuple[AnnotationFailure, ...]
    already_done: int  # done by the configured producer, left alone
    replaced: int = 0  # of ``annotated``: screens that had an earlier annotation (now replaced)
    deferred: int = 0  # of ``failed``: permanent failures not retried now (``retry_permanent=False``)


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


def entry_transition(repo: MemoryRepo, screen: ScreenRecord) -> TransitionRecord | None:
    """The first recorded action into the screen's representative observation (the screenshot the
    annotator is shown) that changed the screen and came from another screen; None: no such action
    (a launch screen), and the annotator gets the no-predecessor prompt."""
    own = {observation_id for observation_id, _similarity in repo.members(screen.id)}
    own.add(screen.representative_observation_id)
    for transition in repo.transitions_into(screen.representative_observation_id):
        if transition.changed is False or transition.from_observation_id in own:
            continue  # a no-op (or a move within the same unique screen) explains nothing
        return transition
    return None


def annotation_input(store: Store, repo: MemoryRepo, screen: ScreenRecord, app_name: str) -> AnnotationInput:
    png = store.blobs.get(screen.screenshot_sha)
    xml = repo.hierarchy(screen.representative_observation_id) or ""
    # The offline annotator names the screen by its own title, never by where the explorer came from.
    title = screen_title(xml)
    transition = entry_transition(repo, screen)
    if transition is None:
        return AnnotationInput(app_name, png, xml, breadcrumb=title)
    before_sha = repo.observation_sha(transition.from_observation_id)
    before_png = store.blobs.get(before_sha) if before_sha else None
    if before_png is None:
        return AnnotationInput(app_name, png, xml, breadcrumb=title)
    bounds = parse_bounds(transition.target_bounds) if transition.target_bounds else None
    return AnnotationInput(
        app_name,
        png,
        xml,
        breadcrumb=title,
        action_type=transition.action_type or "click",
        before_png=before_png,
        action_bounds=bounds,
    )


def _batches(items: Sequence[ScreenRecord], size: int) -> Iterator[Sequence[ScreenRecord]]:
    for start in range(0, len(items), size):
        yield items[start : start + size]


def _failure(screen: ScreenRecord, exc: OpenMobileError) -> AnnotationFailure:
    return AnnotationFailure(screen.id, f"{type(exc).__name__}: {exc}", is_transient(exc))


def annotate_app(
    store: Store,
    client: ModelClient,
    run_id: str,
    app: str,
    app_name: str,
    *,
    reannotate: bool = False,
    retry_permanent: bool = True,
) -> AnnotateOutcome:
    """Annotate the screens of ``app`` that need it (see the module docstring), fanned out with the
    annotator's concurrency."""
    repo = MemoryRepo(store)
    producer = client.producer(FUNCTIONALITY_EXTRACTION)
    screens = repo.screens(run_id, app)
    todo = screens if reannotate else [s for s in screens if needs_annotation(s, producer)]
    failed: list[AnnotationFailure] = []
    if not retry_permanent:
        # Still failed (the shard is not complete), but not paid for again until the next run.
        left = [s for s in todo if s.annotation_status == "failed" and s.annotation_error_transient is False]
        failed += [AnnotationFailure(s.id, s.annotation_error or "failed", False) for s in left]
        todo = [s for s in todo if s not in left]
    deferred = len(failed)
    annotated = replaced = 0
    for batch in _batches(todo, BATCH):
        inputs: list[AnnotationInput] = []
        ready: list[ScreenRecord] = []
        for screen in batch:
            try:
                inputs.append(annotation_input(store, repo, screen, app_name))
                ready.append(screen)
            except OpenMobileError as exc:  # a missing or corrupt blob: record it, go on
                failure = _failure(screen, exc)
                repo.mark_annotation_failed(screen.id, failure.error, transient=failure.transient)
                failed.append(failure)
        outcomes = client.map(FUNCTIONALITY_EXTRACTION, inputs, use_cache=not reannotate)
        for screen, outcome in zip(ready, outcomes, strict=True):
            if outcome.error is not None:
                failure = _failure(screen, outcome.error)
                repo.mark_annotation_failed(screen.id, failure.error, transient=failure.transient)
                failed.append(failure)
                continue
            assert outcome.info is not None  # a value always comes with its call info
            writes = [
                FunctionalityWrite(f.type, f.label, f.description, f.bounds.to_string() if f.bounds else None)
                for f in outcome.unwrap()
            ]
            repo.replace_functionalities(run_id, screen.id, writes, outcome.info.producer)
            annotated += 1
            replaced += screen.annotation_status == "done" or screen.annotation_producer is not None
    return AnnotateOutcome(
        app, annotated, tuple(failed), len(screens) - len(todo) - deferred, replaced, deferred
    )
