"""The generator's input for one source, per strategy, with the provenance of everything in it.

* memory — C(s) from the memory's retrieval API: the screen (screenshot + F(s)), short-term memory
  (≤ ``memory.predecessors`` predecessors, ≤ ``memory.successors`` successors, screenshots +
  functionalities) and long-term memory (≤ ``memory.long_term_k`` functionalities of other screens,
  pairwise cosine < ``memory.diversity_threshold``). Image order — current, predecessor, successors —
  is the prompt's (``format_input``); downscaling is the model layer's image policy.
* coupled — the same prompt, with one exploration session's screenshots instead of the memory: its
  first screen is the current one and the next distinct screens it visited (as many images as the
  memory strategy sends) follow; each with its annotated elements, no long-term memory.
* reverse — one recorded transition: the screen before with the acted-on area boxed, the action,
  the screen after and its elements.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from openmobile_core.config import MemoryConfig
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality
from openmobile_core.llm.prompts.reverse_synthesis import ReverseInput
from openmobile_core.llm.prompts.task_synthesis import SynthesisInput, SynthesisScreen
from openmobile_core.memory.annotate import screen_title
from openmobile_core.memory.retrieval import Retriever
from openmobile_core.store.db import Store
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.memory import FunctionalityRecord
from openmobile_core.store.tasks import SessionStep, TaskRepo, TransitionRef
from openmobile_core.ui.hierarchy import parse_bounds


@dataclass(frozen=True, slots=True)
class SourceContext:
    """What one generation call is built from: the prompt input and where each part came from."""

    source_id: str
    source_screen_id: str
    seed: int | None  # episode seed of the session whose phone state the context shows
    inputs: SynthesisInput | ReverseInput
    provenance: dict[str, Any]
    descriptions: tuple[str, ...]  # the focal screen's functionality descriptions (for the judge)


def _elements(funcs: Sequence[FunctionalityRecord]) -> tuple[ExtractedFunctionality, ...]:
    return tuple(ExtractedFunctionality(f.type, f.label, f.description) for f in funcs)  # type: ignore[arg-type]


def _ids(funcs: Sequence[FunctionalityRecord]) -> list[str]:
    return [f.id for f in funcs]


def memory_context(
    store: Store,
    retriever: Retriever,
    screen_id: str,
    *,
    app: str,
    app_label: str,
    seed: int | None,
    min_tasks: int,
    max_tasks: int,
) -> SourceContext:
    c = retriever.context(screen_id)
    blob = store.blobs.get
    preds, succs = c.short_term.predecessors, c.short_term.successors
    inputs = SynthesisInput(
        app_name=app_label,
        current=SynthesisScreen(blob(c.screen.screenshot_sha), _elements(c.functionalities)),
        preceding=tuple(SynthesisScreen(blob(n.screenshot_sha), _elements(n.functionalities)) for n in preds),
        successors=tuple(
            SynthesisScreen(blob(n.screenshot_sha), _elements(n.functionalities)) for n in succs
        ),
        related=tuple(r.functionality.description for r in c.long_term),
        min_tasks=min_tasks,
        max_tasks=max_tasks,
        app=app,
        seed=seed,
    )
    provenance = {
        "source_screen_id": screen_id,
        "screens": {
            "current": screen_id,
            "predecessors": [n.screen_id for n in preds],
            "successors": [n.screen_id for n in succs],
        },
        "functionalities": {
            "current": _ids(c.functionalities),
            "predecessors": [_ids(n.functionalities) for n in preds],
            "successors": [_ids(n.functionalities) for n in succs],
            "long_term": [r.functionality.id for r in c.long_term],
        },
    }
    return SourceContext(
        screen_id, screen_id, seed, inputs, provenance, tuple(f.description for f in c.functionalities)
    )


def _distinct_screens(steps: Sequence[SessionStep]) -> list[SessionStep]:
    """The session's screens in the order it first visited them (one step per unique screen)."""
    seen: set[str] = set()
    out = []
    for s in steps:
        key = s.screen_id or s.screenshot_sha
        if key not in seen:
            seen.add(key)
            out.append(s)
    return out


def coupled_context(
    store: Store,
    session_id: str,
    *,
    app: str,
    app_label: str,
    seed: int | None,
    funcs_by_screen: Mapping[str, Sequence[FunctionalityRecord]],
    memory: MemoryConfig,
    min_tasks: int,
    max_tasks: int,
) -> SourceContext:
    visited = [s for s in _distinct_screens(TaskRepo(store).session_steps(session_id)) if s.screen_id]
    if not visited:
        raise ValueError(f"session {session_id} visited no screen of the memory")
    first, rest = visited[0], visited[1 : 1 + memory.predecessors + memory.successors]

    def screen(step: SessionStep) -> SynthesisScreen:
        return SynthesisScreen(
            store.blobs.get(step.screenshot_sha), _elements(funcs_by_screen.get(step.screen_id or "", ()))
        )

    inputs = SynthesisInput(
        app_name=app_label,
        current=screen(first),
        successors=tuple(screen(s) for s in rest),
        min_tasks=min_tasks,
        max_tasks=max_tasks,
        app=app,
        seed=seed,
    )
    first_funcs = funcs_by_screen.get(first.screen_id or "", ())
    provenance = {
        "source_session_id": session_id,
        "source_screen_id": first.screen_id,
        "screens": {
            "current": first.screen_id,
            "predecessors": [],
            "successors": [s.screen_id for s in rest],
        },
        "functionalities": {
            "current": _ids(first_funcs),
            "predecessors": [],
            "successors": [_ids(funcs_by_screen.get(s.screen_id or "", ())) for s in rest],
            "long_term": [],
        },
    }
    return SourceContext(
        session_id, first.screen_id or "", seed, inputs, provenance, tuple(f.description for f in first_funcs)
    )


def reverse_context(
    store: Store,
    transition: TransitionRef,
    *,
    app: str,
    app_label: str,
    seed: int | None,
    funcs_by_screen: Mapping[str, Sequence[FunctionalityRecord]],
) -> SourceContext:
    memory = MemoryRepo(store)
    before_sha = memory.observation_sha(transition.from_observation_id)
    after_sha = memory.observation_sha(transition.to_observation_id)
    if before_sha is None or after_sha is None:
        raise ValueError(f"transition {transition.id} names an observation that is not stored")
    after_funcs = funcs_by_screen.get(transition.to_screen_id, ())
    inputs = ReverseInput(
        app_name=app_label,
        before_png=store.blobs.get(before_sha),
        after_png=store.blobs.get(after_sha),
        action_type=transition.action_type,
        target_label=transition.target_label or "",
        action_bounds=parse_bounds(transition.target_bounds) if transition.target_bounds else None,
        before_title=screen_title(memory.hierarchy(transition.from_observation_id) or ""),
        after_title=screen_title(memory.hierarchy(transition.to_observation_id) or ""),
        after_elements=_elements(after_funcs),
        app=app,
        seed=seed,
    )
    provenance = {
        "source_transition_id": transition.id,
        "source_screen_id": transition.to_screen_id,
        "screens": {
            "current": transition.to_screen_id,
            "predecessors": [transition.from_screen_id],
            "successors": [],
        },
        "functionalities": {
            "current": _ids(after_funcs),
            "predecessors": [],
            "successors": [],
            "long_term": [],
        },
    }
    return SourceContext(
        transition.id,
        transition.to_screen_id,
        seed,
        inputs,
        provenance,
        tuple(f.description for f in after_funcs),
    )
